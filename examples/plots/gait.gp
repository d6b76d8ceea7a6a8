# gnuplot -e "dir='out'" examples/plots/gait.gp  →  out/gait.png
if (!exists("dir")) dir = 'out'
set terminal pngcairo size 900,500 font ",10"
set output dir.'/gait.png'
set datafile separator ','
set key autotitle columnhead top left
set title "Paper gait, eqs. (1)-(2)"
set xlabel "gait phase"
set ylabel "joint angle [deg]"
set grid
plot dir.'/gait.csv' using 1:3 with lines lw 2 title 'hip', \
     '' using 1:4 with lines lw 2 title 'knee'
