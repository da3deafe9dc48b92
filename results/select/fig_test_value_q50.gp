# Regenerate with: gnuplot fig_test_value_q50.gp (run inside this folder)
set title 'iSEM selection: value vs |Q_n| (K = 500, M = 8, rho = 0.5)' noenhanced
set xlabel 'controller nodes |Q_n|' noenhanced
set ylabel 'test (hold-out) value, eq. 1' noenhanced
set key below maxrows 4 noenhanced
set grid
set linetype 1 lc rgb '#1f77b4'
set linetype 2 lc rgb '#d62728'
set linetype 3 lc rgb '#2ca02c'
set linetype 4 lc rgb '#ff7f0e'
set linetype 5 lc rgb '#9467bd'
set linetype 6 lc rgb '#8c564b'
set linetype 7 lc rgb '#e377c2'
set linetype 8 lc rgb '#7f7f7f'
set linetype 9 lc rgb '#bcbd22'
set linetype 10 lc rgb '#17becf'
set linetype 11 lc rgb '#000080'
set linetype 12 lc rgb '#800000'
set linetype 13 lc rgb '#008080'
set linetype 14 lc rgb '#808000'
set linetype 15 lc rgb '#ff00ff'
set linetype 16 lc rgb '#000000'
set linetype cycle 16
set xrange [0.5:10.5]
set xtics (1, 10)
set terminal pngcairo size 1000,700 noenhanced
set output 'fig_test_value_q50.png'
plot 'fig_test_value_q50.dat' index 0 using ($1+-0.270000):2:3 with yerrorlines lw 2 title 'PoEM [simulated episodes 0]', \
     'fig_test_value_q50.dat' index 1 using ($1+-0.135000):2:3 with yerrorlines lw 2 title 'iSEM (select by WPDIS) [simulated episodes 0]', \
     'fig_test_value_q50.dat' index 2 using ($1+0.000000):2:3 with yerrorlines lw 2 title 'iSEM (select by clipped IS) [simulated episodes 0]', \
     'fig_test_value_q50.dat' index 3 using ($1+0.135000):2:3 with yerrorlines lw 2 title 'iSEM (select by eq. 1) [simulated episodes 0]', \
     'fig_test_value_q50.dat' index 4 using ($1+0.270000):2:3 with yerrorlines lw 2 title 'iSEM (select by rollouts, not batch) [simulated episodes 13160-13660]', \
     -1.730085 with lines dt 2 lw 2 title 'frequency baseline [simulated episodes 0]', \
     1.442211 with lines dt 3 lw 1 title 'expert (on-policy)', \
     0.130867 with lines dt 3 lw 1 title 'behaviour rho=0.5 (on-policy)'
set terminal svg size 1000,700 dynamic noenhanced
set output 'fig_test_value_q50.svg'
replot
unset output
