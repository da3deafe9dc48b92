# Regenerate with: gnuplot fig_learning_curve.gp (run inside this folder)
set title 'learning curves of the learners that simulate' noenhanced
set xlabel 'simulated episodes' noenhanced
set ylabel 'value of the current controller (mean return, validation episodes)' noenhanced
set key below maxrows 4 noenhanced
set grid
set terminal pngcairo size 1000,700 noenhanced
set output 'fig_learning_curve.png'
plot 'fig_learning_curve.dat' index 0 using 1:2:3 with yerrorlines lw 2 title 'Monte-Carlo EM (beyond the paper, simulates) rho=0.5 K=500 Q=1', \
     'fig_learning_curve.dat' index 1 using 1:2:3 with yerrorlines lw 2 title 'row search (beyond the paper, simulates) rho=0.5 K=500 Q=1', \
     'fig_learning_curve.dat' index 2 using 1:2:3 with yerrorlines lw 2 title 'Monte-Carlo EM (beyond the paper, simulates) rho=0.5 K=500 Q=3', \
     'fig_learning_curve.dat' index 3 using 1:2:3 with yerrorlines lw 2 title 'Monte-Carlo EM (beyond the paper, simulates) rho=0.85 K=500 Q=1', \
     'fig_learning_curve.dat' index 4 using 1:2:3 with yerrorlines lw 2 title 'row search (beyond the paper, simulates) rho=0.85 K=500 Q=1', \
     'fig_learning_curve.dat' index 5 using 1:2:3 with yerrorlines lw 2 title 'Monte-Carlo EM (beyond the paper, simulates) rho=0.85 K=500 Q=3', \
     1.352315 with lines dt 2 lw 2 title 'frequency baseline rho=0.5 K=500 (on-policy)', \
     1.407575 with lines dt 2 lw 2 title 'frequency baseline rho=0.85 K=500 (on-policy)', \
     1.442211 with lines dt 3 lw 1 title 'expert (on-policy)'
set terminal svg size 1000,700 dynamic noenhanced
set output 'fig_learning_curve.svg'
replot
unset output
