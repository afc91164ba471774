# The robustness figure of docs/task_files.md: gnuplot cartpole_robustness.gp (in this folder).
# Each robustness_*.csv is ppos_robustness's output for one checkpoint.
set terminal pngcairo size 860,500 font "Sans,11" noenhanced
set output "cartpole_robustness.png"
set datafile separator ","
set key bottom right
set grid
set xlabel "pole mass and inertia, times nominal (body_mass/pole)"
set ylabel "test return (20 deterministic episodes, mean +- std)"
set title "CartPoleSwingUp, 600,000 steps each: trained on the nominal model or randomised"
set xrange [0.2:3.05]
set yrange [-260:260]
set object 1 rect from 0.5, graph 0 to 2.0, graph 1 fc rgb "#e8f0ff" fs solid noborder behind
set label 1 "randomised in training: 0.5 .. 2.0" at 0.55, 235
plot "robustness_nominal600_s0.csv" every ::1 using 2:3:4 with yerrorlines lw 2 lc rgb "#d04020" pt 7 ps 0.6 title "nominal, seed 0", \
     "robustness_nominal600_s1.csv" every ::1 using 2:3:4 with yerrorlines lw 2 dt 2 lc rgb "#d04020" pt 5 ps 0.6 title "nominal, seed 1", \
     "robustness_randomised600_s0.csv" every ::1 using 2:3:4 with yerrorlines lw 2 lc rgb "#2040c0" pt 7 ps 0.6 title "randomised, seed 0", \
     "robustness_randomised600_s1.csv" every ::1 using 2:3:4 with yerrorlines lw 2 dt 2 lc rgb "#2040c0" pt 5 ps 0.6 title "randomised, seed 1"
