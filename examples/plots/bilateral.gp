# Both legs of the bilateral example, one page per leg.
#   gnuplot -e "dir='out/bilateral'" examples/plots/bilateral.gp
# → dir/left_error.png, dir/right_error.png (θ − θ_d over time, PD vs RLC),
#   dir/left_rms.png, dir/right_rms.png (per-cycle RMS, log scale)
if (!exists("dir")) dir = 'out/bilateral'
set datafile separator ','
set terminal pngcairo size 1000,700 font ",10" noenhanced
set grid
deg = 180.0 / pi
trace = dir.'/trace.csv'
cycles = dir.'/cycles.csv'
stats trace using 1 nooutput
set xrange [0:STATS_max]
set key inside top right box opaque

# trace.csv: 1 time, 2-5 PD error [left hip, left knee, right hip, right knee],
# 6-9 RLC error in the same order (rad). cycles.csv: 1 cycle, then per leg
# (left 2-5, right 6-9) PD hip, PD knee, RLC hip, RLC knee RMS (deg).
do for [leg = 0:1] {
  name = leg == 0 ? 'left' : 'right'
  set output dir.'/'.name.'_error.png'
  set multiplot layout 2,1 title sprintf("%s leg: position tracking error, RLC vs matched PD", name)
  set xrange [0:STATS_max]
  unset logscale y
  set ylabel "hip error [deg]"
  plot trace using 1:(column(2 + 2*leg)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
       trace using 1:(column(6 + 2*leg)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
  set xlabel "time [s]"
  set ylabel "knee error [deg]"
  plot trace using 1:(column(3 + 2*leg)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
       trace using 1:(column(7 + 2*leg)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC'
  unset multiplot
  unset xlabel

  set output dir.'/'.name.'_rms.png'
  set title sprintf("%s leg: RMS of the position error per gait cycle", name)
  set xrange [*:*]
  set xlabel "gait cycle"
  set ylabel "RMS [deg]"
  set logscale y
  plot cycles using 1:(column(2 + 4*leg)) every ::1 with linespoints dt 2 lc rgb "blue" title 'PD hip', \
       cycles using 1:(column(3 + 4*leg)) every ::1 with linespoints dt 2 lc rgb "cyan" title 'PD knee', \
       cycles using 1:(column(4 + 4*leg)) every ::1 with linespoints lc rgb "red" title 'RLC hip', \
       cycles using 1:(column(5 + 4*leg)) every ::1 with linespoints lc rgb "orange" title 'RLC knee'
  unset title
  unset xlabel
}
