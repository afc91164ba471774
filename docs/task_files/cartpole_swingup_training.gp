# The training curve of docs/task_files.md: gnuplot cartpole_swingup_training.gp (in this folder).
set terminal pngcairo size 800,480 font "Sans,11" noenhanced
set output "cartpole_swingup_training.png"
set datafile separator ","
set key bottom right
set grid
set xlabel "environment steps"
set ylabel "test return (5 deterministic episodes)"
set title "CartPoleSwingUp: ppos_train --task CartPoleSwingUp --randomise=false --seed 0"
set yrange [-250:260]
plot "cartpole_swingup_nominal_s0_evaluations.csv" every ::1 using 1:2:3 with yerrorlines lw 2 pt 7 ps 0.6 title "PPOS, mean +- std over the episodes", \
     250 with lines dt 2 lc rgb "gray" title "bound: upright and centred from the first step"
