# Drawn by ppos_analyze; run from the output directory: gnuplot figures/Ant_ppos_alpha_scores.gp
set terminal pngcairo size 900,600 noenhanced font ',11'
set output 'figures/Ant_ppos_alpha_scores.png'
set datafile separator ','
set grid
set key below horizontal
set style fill transparent solid 0.2 noborder
$seeds << EOD
0,1239.48621829
0.05,1001.31773747
0.1,978.333102994
0.195633,1074.04691072
0.2,1126.17971553
0.3,1158.81951973
0.5,1017.11038393

0,1054.61221785
0.05,1041.38138496
0.1,1001.13741571
0.195633,1109.66527854
0.2,1002.75335583
0.3,1180.07454173
0.5,1121.45820905

0,757.157379755
0.05,1102.47099026
0.1,926.393500684
0.195633,921.837089717
0.2,962.309010234
0.3,974.026041062
0.5,1025.83998612

0,1026.58840801
0.05,1097.9839164
0.1,1068.9424992
0.195633,1013.67866065
0.2,1084.81204935
0.3,1087.07631541
0.5,1095.73790299

0,993.521327969
0.05,891.197255826
0.1,1066.64594647
0.195633,1058.71605506
0.2,1134.63333734
0.3,1161.12508947
0.5,1123.27142684

EOD
$means << EOD
0,1014.27311037,864.929791058,1147.71367817
0.05,1026.87025698,954.578684269,1088.45823966
0.1,1008.29049301,962.118124613,1054.46286141
0.195633,1035.58879894,976.588675853,1085.22808672
0.2,1062.13749366,1002.9873563,1121.28763102
0.3,1112.22430148,1037.84579606,1168.24375642
0.5,1076.68358179,1036.32772862,1117.03943495
EOD
set title "Ant (|O|=111): PPOS Table 1 statistic per alpha\nthin: each seed; points: mean over seeds, bars: 95% bootstrap interval"
set xlabel 'alpha'
set ylabel 'Table 1 statistic (evaluation return)'
set xrange [-0.02:0.56]
set arrow from 0.195633495008, graph 0 to 0.195633495008, graph 1 nohead dt 2 lw 1.5 lc rgb 'black'
plot $seeds using 1:2 with linespoints lw 0.8 pt 7 ps 0.5 lc rgb '#60707070' title 'each seed', \
     $means using 1:2:3:4 with yerrorbars pt 7 ps 1.3 lw 1.5 lc rgb '#d62728' title 'PPOS mean', \
     1/0 with lines dt 2 lw 1.5 lc rgb 'black' title 'the paper''s rule: alpha = 0.195633', \
     1014.27311037 with lines dt 3 lw 1.5 lc rgb '#1f77b4' title 'PPO mean'
