# Paper Figs. 10 and 11 from trace.csv, per-cycle RMS from cycles.csv.
#   gnuplot -e "dir='out'" examples/plots/tracking_error.gp
#   [-e "preset='...'"]: the RLC gains named in the titles. By default the
#   preset (default | paper | scenario) and the supervisor's tracking-error
#   limits (safety.max_tracking_error_rad) are read from dir/summary.json.
# → dir/position_error.png, dir/velocity_error.png, dir/rms_per_cycle.png
if (!exists("dir")) dir = 'out'
summary = system("python3 -c \"import json,sys,tomllib,math; d=json.load(open(sys.argv[1])); " \
  . "s=tomllib.loads(d['scenario']['toml']); " \
  . "print(d['parameters']['preset'], *[math.degrees(x) for x in s['safety']['max_tracking_error_rad']])\" '" \
  . dir . "/summary.json' 2>/dev/null")
if (!exists("preset")) preset = words(summary) >= 1 ? word(summary, 1) : ''
has_limits = words(summary) == 3
hip_limit = has_limits ? real(word(summary, 2)) : 0
knee_limit = has_limits ? real(word(summary, 3)) : 0
gains = preset eq 'default' ? 'tuned_default()' : \
        preset eq 'paper' ? 'paper Table 2' : \
        preset eq 'scenario' ? 'from the scenario file' : \
        preset eq '' ? 'gains unknown' : preset
set datafile separator ','
set terminal pngcairo size 1000,700 font ",10" noenhanced
set grid
deg = 180.0 / pi
trace = dir.'/trace.csv'
# The time axis ends at the last sample.
stats trace using 1 nooutput
set xrange [0:STATS_max]
set key inside top center horizontal box opaque
# Headroom for the key when no limit sets the y range.
if (!has_limits) set offsets 0, 0, graph 0.25, graph 0.05

# trace.csv columns: 1 time_s, 2-3 desired hip/knee rad, 4-5 desired vel,
# 6-9 PD hip/knee rad and rad/s, 10-11 PD torque, 12-15 RLC, 16-17 RLC torque.
# Error = measured - desired; the reference is zero error. Dotted: the
# supervisor's tracking-error limit (a fault latches beyond it).
set output dir.'/position_error.png'
set multiplot layout 2,1 title "Position tracking error, RLC (".gains.") vs matched PD (paper Fig. 10)"
set ylabel "hip error [deg]"
if (has_limits) set yrange [-1.3 * hip_limit : 1.3 * hip_limit]
plot trace using 1:(($6-$2)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($12-$2)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC', \
     0 with lines lc rgb "black" title 'reference (zero error)', \
     (has_limits ? hip_limit : NaN) with lines dt 3 lw 1.5 lc rgb "black" \
       title (has_limits ? sprintf('supervisor limit +-%.0f deg', hip_limit) : ''), \
     (has_limits ? -hip_limit : NaN) with lines dt 3 lw 1.5 lc rgb "black" notitle
set xlabel "time [s]"
set ylabel "knee error [deg]"
if (has_limits) set yrange [-1.3 * knee_limit : 1.3 * knee_limit]
plot trace using 1:(($7-$3)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($13-$3)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC', \
     0 with lines lc rgb "black" title 'reference (zero error)', \
     (has_limits ? knee_limit : NaN) with lines dt 3 lw 1.5 lc rgb "black" \
       title (has_limits ? sprintf('supervisor limit +-%.0f deg', knee_limit) : ''), \
     (has_limits ? -knee_limit : NaN) with lines dt 3 lw 1.5 lc rgb "black" notitle
unset multiplot
unset xlabel

set output dir.'/velocity_error.png'
set autoscale y
set offsets 0, 0, graph 0.25, graph 0.05   # headroom for the key above the data
set multiplot layout 2,1 title "Velocity tracking error, RLC (".gains.") vs matched PD (paper Fig. 11)"
set ylabel "hip error [deg/s]"
plot trace using 1:(($8-$4)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($14-$4)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC', \
     0 with lines lc rgb "black" title 'reference (zero error)'
set xlabel "time [s]"
set ylabel "knee error [deg/s]"
plot trace using 1:(($9-$5)*deg) every 5 with lines dt 2 lc rgb "blue" title 'PD', \
     trace using 1:(($15-$5)*deg) every 5 with lines lw 1.5 lc rgb "red" title 'RLC', \
     0 with lines lc rgb "black" title 'reference (zero error)'
unset multiplot

# cycles.csv columns: 1 cycle, 2-3 PD pos RMS hip/knee deg, 4-5 RLC pos RMS hip/knee deg.
set output dir.'/rms_per_cycle.png'
set terminal pngcairo size 900,550 font ",10" noenhanced
set title "Position RMS error per gait cycle, RLC (".gains.") vs matched PD"
set xlabel "gait cycle"
set ylabel "RMS error [deg] (log scale)"
stats dir.'/cycles.csv' using 1 nooutput
set xrange [STATS_min:STATS_max]
set logscale y
set offsets 0, 0, 0, 0
set key outside right top vertical box
set lmargin -1
set rmargin at screen 0.8
plot dir.'/cycles.csv' using 1:2 with linespoints dt 2 lc rgb "blue" title 'PD hip', \
     '' using 1:3 with linespoints dt 2 lc rgb "cyan" title 'PD knee', \
     '' using 1:4 with linespoints lw 1.5 lc rgb "red" title 'RLC hip', \
     '' using 1:5 with linespoints lw 1.5 lc rgb "orange" title 'RLC knee'
