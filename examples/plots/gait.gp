# The desired gait (gait.csv of gait_trajectory) against the human range of
# motion (docs/design.md §2, human_leg_limits()): one panel per joint.
#   gnuplot -e "dir='out'" examples/plots/gait.gp  →  out/gait.png
# gait.csv columns: 1 phase, 2 time_s, 3-4 hip/knee deg, 5-6 hip/knee deg/s.
if (!exists("dir")) dir = 'out'
set terminal pngcairo size 900,700 font ",10" noenhanced
set output dir.'/gait.png'
set datafile separator ','
set grid
set xrange [0:1]
set key outside right top vertical box
set lmargin at screen 0.08
set rmargin at screen 0.72
set rmargin at screen 0.75
# Range of motion, deg: hip -30..120 (flexion +), knee flexion 0..120.
hip_lo = -30; hip_hi = 120; knee_lo = 0; knee_hi = 120
set multiplot layout 2,1 title "Paper gait, eqs. (1)-(2), against the range of motion"
set ylabel "hip angle [deg] (flexion +)"
set yrange [hip_lo - 10 : hip_hi + 10]
plot dir.'/gait.csv' using 1:3 with lines lw 2 lc rgb "blue" title 'hip, eq. (2)', \
     hip_lo with lines dt 2 lw 1.5 lc rgb "black" title 'limits -30 / 120 deg', \
     hip_hi with lines dt 2 lw 1.5 lc rgb "black" notitle
set xlabel "gait phase [cycles] (one period = 3.0006 s)"
set ylabel "knee angle [deg] (flexion +)"
set yrange [knee_lo - 10 : knee_hi + 10]
plot dir.'/gait.csv' using 1:4 with lines lw 2 lc rgb "red" title 'knee, eq. (1)', \
     knee_lo with lines dt 2 lw 1.5 lc rgb "black" title 'limits 0 / 120 deg', \
     knee_hi with lines dt 2 lw 1.5 lc rgb "black" notitle
unset multiplot
