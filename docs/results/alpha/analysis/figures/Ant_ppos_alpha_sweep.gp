# Drawn by ppos_analyze; run from the output directory: gnuplot figures/Ant_ppos_alpha_sweep.gp
set terminal pngcairo size 900,600 noenhanced font ',11'
set output 'figures/Ant_ppos_alpha_sweep.png'
set datafile separator ','
set grid
set key below horizontal
set style fill transparent solid 0.2 noborder
set title "Ant (|O|=111): PPOS evaluation return per alpha\nmean over seeds, shaded: 60% confidence band of the mean, thin: each seed"
set xlabel 'environment steps'
set ylabel 'evaluation return (deterministic test episodes)'
set format x '%.0s%c'
plot for [c=2:6] 'aggregate/Ant_ppos_alpha0_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80e41a1c' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.05_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80377eb8' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.1_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#804daf4a' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.195633_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80984ea3' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.2_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80ff7f00' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.3_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80a65628' notitle, \
     for [c=2:6] 'aggregate/Ant_ppos_alpha0.5_evaluation_return_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80f781bf' notitle, \
     'aggregate/Ant_ppos_alpha0_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#e41a1c' notitle, \
     'aggregate/Ant_ppos_alpha0_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#e41a1c' title 'alpha=0 (n=5)', \
     'aggregate/Ant_ppos_alpha0.05_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#377eb8' notitle, \
     'aggregate/Ant_ppos_alpha0.05_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#377eb8' title 'alpha=0.05 (n=5)', \
     'aggregate/Ant_ppos_alpha0.1_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#4daf4a' notitle, \
     'aggregate/Ant_ppos_alpha0.1_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#4daf4a' title 'alpha=0.1 (n=5)', \
     'aggregate/Ant_ppos_alpha0.195633_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#984ea3' notitle, \
     'aggregate/Ant_ppos_alpha0.195633_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#984ea3' title 'alpha=0.195633 (auto) (n=5)', \
     'aggregate/Ant_ppos_alpha0.2_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#ff7f00' notitle, \
     'aggregate/Ant_ppos_alpha0.2_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#ff7f00' title 'alpha=0.2 (n=5)', \
     'aggregate/Ant_ppos_alpha0.3_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#a65628' notitle, \
     'aggregate/Ant_ppos_alpha0.3_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#a65628' title 'alpha=0.3 (n=5)', \
     'aggregate/Ant_ppos_alpha0.5_evaluation_return.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#f781bf' notitle, \
     'aggregate/Ant_ppos_alpha0.5_evaluation_return.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#f781bf' title 'alpha=0.5 (n=5)'
