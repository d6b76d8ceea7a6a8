# Session report from plc_loop --out DIR: tracking error θ − θ_d and rope
# tensions over time from DIR/session_log.csv, the fault (if any) marked on the
# time axis, and the per-cycle RMS from DIR/session_cycles.csv.
#   gnuplot -e "dir='DIR'" examples/plots/session.gp   → DIR/session.png
if (!exists("dir")) dir = 'out'
log = dir.'/session_log.csv'
cycles = dir.'/session_cycles.csv'
set datafile separator ','
set terminal pngcairo size 1000,1000 font ",10" noenhanced
set output dir.'/session.png'
deg = 180.0 / pi
# The first period in state "fault" (column 4), or none.
fault_t = system("awk -F, 'NR > 1 && $4 == \"fault\" { print $2; exit }' '".log."'")
set multiplot layout 3,1 title 'therapy session: '.dir
set grid
set key top right box opaque
set xlabel 'time [s]'
if (strlen(fault_t) > 0) set arrow 1 from first real(fault_t), graph 0 to first real(fault_t), graph 1 nohead lc rgb 'red' lw 2
if (strlen(fault_t) > 0) set label 1 'fault' at first real(fault_t), graph 0.95 tc rgb 'red' offset 0.5,0
set ylabel 'theta - theta_d [deg]'
plot log using 2:(($5 - $9) * deg) with lines title 'hip', \
     log using 2:(($6 - $10) * deg) with lines title 'knee'
set ylabel 'tension [N]'
plot for [i=15:20] log using 2:i with lines title sprintf('rope %d', i - 15)
unset arrow 1
unset label 1
set xlabel 'gait cycle'
set ylabel 'RMS [deg]'
set logscale y
plot cycles using 1:($3 * deg) with linespoints title 'hip', \
     cycles using 1:($4 * deg) with linespoints title 'knee'
unset multiplot
