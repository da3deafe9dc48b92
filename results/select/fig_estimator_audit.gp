# Regenerate with: gnuplot fig_estimator_audit.gp (run inside this folder)
set terminal pngcairo size 1800,450 noenhanced
set output 'fig_estimator_audit.png'
set multiplot layout 1,4 title 'Estimates on D_test against the on-policy truth'
set title 'eq1: Spearman 0.325'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 0 using 1:2 with points pt 7 ps 0.6
set title 'wis: Spearman 0.306'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 1 using 1:2 with points pt 7 ps 0.6
set title 'wpdis: Spearman 0.105'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 2 using 1:2 with points pt 7 ps 0.6
set title 'clipped: Spearman 0.381'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 3 using 1:2 with points pt 7 ps 0.6
unset multiplot
set terminal svg size 1800,450 dynamic noenhanced
set output 'fig_estimator_audit.svg'
set multiplot layout 1,4 title 'Estimates on D_test against the on-policy truth'
set title 'eq1: Spearman 0.325'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 0 using 1:2 with points pt 7 ps 0.6
set title 'wis: Spearman 0.306'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 1 using 1:2 with points pt 7 ps 0.6
set title 'wpdis: Spearman 0.105'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 2 using 1:2 with points pt 7 ps 0.6
set title 'clipped: Spearman 0.381'
set xlabel 'on-policy value (truth)'
set ylabel 'estimate'
set grid
unset key
plot 'fig_estimator_audit.dat' index 3 using 1:2 with points pt 7 ps 0.6
unset multiplot
unset output
