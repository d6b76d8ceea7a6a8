# gnuplot -e "dir='out'" examples/plots/tensions.gp  →  dir/tensions.png
if (!exists("dir")) dir = 'out'
set terminal pngcairo size 1000,550 font ",10"
set output dir.'/tensions.png'
set datafile separator ','
set title "Rope tensions over the last gait cycle (bounded solver; dashed: pseudo-inverse, eq. 22)"
set xlabel "gait phase"
set ylabel "tension [N]"
set grid
set key outside right
plot for [i=0:5] dir.'/tensions.csv' using 1:(column(4+i)) with lines lw 2 lc i+1 title sprintf('rope %d', i), \
     for [i=0:5] dir.'/tensions.csv' using 1:(column(10+i)) with lines dt 2 lc i+1 notitle
