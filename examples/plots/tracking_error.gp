# Paper Figs. 10 and 11 from trace.csv, per-cycle RMS from cycles.csv.
#   gnuplot -e "dir='out'" examples/plots/tracking_error.gp
# → dir/position_error.png, dir/velocity_error.png, dir/rms_per_cycle.png
if (!exists("dir")) dir = 'out'
set datafile separator ','
set terminal pngcairo size 1000,700 font ",10"
set grid
deg = 180.0 / pi
trace = dir.'/trace.csv'

# trace.csv columns: 1 time_s, 2-3 desired hip/knee rad, 4-5 desired vel,
# 6-9 PD hip/knee rad and rad/s, 10-11 PD torque, 12-15 RLC, 16-17 RLC torque.
set output dir.'/position_error.png'
set multiplot layout 2,1 title "Position tracking error, RLC vs PD (paper Fig. 10)"
set ylabel "hip error [deg]"
plot trace using 1:(($6-$2)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($12-$2)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
set xlabel "time [s]"
set ylabel "knee error [deg]"
plot trace using 1:(($7-$3)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($13-$3)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
unset multiplot
unset xlabel

set output dir.'/velocity_error.png'
set multiplot layout 2,1 title "Velocity tracking error, RLC vs PD (paper Fig. 11)"
set ylabel "hip error [deg/s]"
plot trace using 1:(($8-$4)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($14-$4)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
set xlabel "time [s]"
set ylabel "knee error [deg/s]"
plot trace using 1:(($9-$5)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($15-$5)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
unset multiplot

# cycles.csv columns: 1 cycle, 2-3 PD pos RMS hip/knee deg, 4-5 RLC pos RMS hip/knee deg.
set output dir.'/rms_per_cycle.png'
set terminal pngcairo size 900,550 font ",10"
set title "Position RMS error per gait cycle"
set xlabel "gait cycle"
set ylabel "RMS error [deg]"
set logscale y
set key bottom left box opaque
plot dir.'/cycles.csv' using 1:2 with linespoints dt 2 lc rgb "blue" title 'PD hip', \
     '' using 1:3 with linespoints dt 2 lc rgb "cyan" title 'PD knee', \
     '' using 1:4 with linespoints lw 1.5 lc rgb "red" title 'RLC hip', \
     '' using 1:5 with linespoints lw 1.5 lc rgb "orange" title 'RLC knee'
