# Drawn by ppos_analyze; run from the output directory: gnuplot figures/Swimmer_clip_fraction.gp
set terminal pngcairo size 900,600 noenhanced font ',11'
set output 'figures/Swimmer_clip_fraction.png'
set datafile separator ','
set grid
set key below horizontal
set style fill transparent solid 0.2 noborder
set title "Swimmer (|O|=8): fraction of samples with |r-1| > eps\nmean over seeds, shaded: 60% confidence band of the mean, thin: each seed"
set xlabel 'environment steps'
set ylabel 'fraction of samples with |r-1| > eps'
set format x '%.0s%c'
plot for [c=2:6] 'aggregate/Swimmer_ppo_clip_fraction_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#801f77b4' notitle, \
     for [c=2:6] 'aggregate/Swimmer_pporb_alpha0.3_clip_fraction_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#802ca02c' notitle, \
     for [c=2:6] 'aggregate/Swimmer_ppos_alpha0.3_clip_fraction_seeds.csv' skip 1 using 1:c with lines lw 0.7 lc rgb '#80d62728' notitle, \
     'aggregate/Swimmer_ppo_clip_fraction.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#1f77b4' notitle, \
     'aggregate/Swimmer_ppo_clip_fraction.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'PPO (n=5)', \
     'aggregate/Swimmer_pporb_alpha0.3_clip_fraction.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#2ca02c' notitle, \
     'aggregate/Swimmer_pporb_alpha0.3_clip_fraction.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'PPORB (n=5)', \
     'aggregate/Swimmer_ppos_alpha0.3_clip_fraction.csv' skip 1 using 1:4:5 with filledcurves lc rgb '#d62728' notitle, \
     'aggregate/Swimmer_ppos_alpha0.3_clip_fraction.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'PPOS (n=5)'
