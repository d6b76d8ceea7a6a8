# gnuplot -e "dir='out'" examples/plots/tensions.gp  →  dir/tensions.png
# Columns of tensions.csv: phase, τ (2), solver tensions (6), pseudo-inverse (6), T_min, T_max, T_ref.
if (!exists("dir")) dir = 'out'
set terminal pngcairo size 1100,600 font ",10"
set output dir.'/tensions.png'
set datafile separator ','
set title "Rope tensions over the last gait cycle (bounded solver about T_ref; dashed: pseudo-inverse, eq. 22)"
set xlabel "gait phase"
set ylabel "tension [N]"
set grid
set key outside right
plot for [i=0:5] dir.'/tensions.csv' using 1:(column(4+i)) with lines lw 2 lc i+1 title sprintf('rope %d', i), \
     for [i=0:5] dir.'/tensions.csv' using 1:(column(10+i)) with lines dt 2 lc i+1 title sprintf('rope %d, pseudo-inverse', i), \
     dir.'/tensions.csv' using 1:16 with lines lw 2 lc rgb 'black' dt 3 title 'T_{min}', \
     dir.'/tensions.csv' using 1:17 with lines lw 2 lc rgb 'red' dt 3 title 'T_{max}', \
     dir.'/tensions.csv' using 1:18 with lines lw 2 lc rgb 'gray40' dt 4 title 'T_{ref}'
