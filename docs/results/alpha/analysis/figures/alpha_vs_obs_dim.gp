# Drawn by ppos_analyze; run from the output directory: gnuplot figures/alpha_vs_obs_dim.gp
set terminal pngcairo size 900,600 noenhanced font ',11'
set output 'figures/alpha_vs_obs_dim.png'
set datafile separator ','
set grid
set key below horizontal
set style fill transparent solid 0.2 noborder
$ppos << EOD
111,0.3,Ant
EOD
set title 'best alpha (highest Table 1 statistic) against observation dimension'
set xlabel 'observation dimension |O|'
set ylabel 'alpha'
set xrange [0:400]
set yrange [0:*]
set samples 400
plot 0.3333*exp(-0.0048*x) with lines lw 2 lc rgb 'black' title 'paper: alpha = 0.3333 exp(-0.0048 |O|)', \
     $ppos using 1:2 with points pt 7 ps 1.5 lc rgb '#d62728' title 'PPOS best alpha', \
     $ppos using 1:2:3 with labels offset char 1,1 left notitle
