# written by camdyn; restyle and run: gnuplot fig6_cam_angular_velocity.gp
if (!exists('outfile')) outfile = 'fig6_cam_angular_velocity.pdf'
set terminal pdfcairo size 9.00in,3.00in enhanced font 'Sans,10'
set output outfile
set datafile separator '\t'
set grid
set key top right
set xrange [160:200]

set lmargin at screen 0.12
set rmargin at screen 0.96
set multiplot layout 1,1 title 'Fig. 6: angular velocity of the cam — camdyn, paper''s valve train, motor drive (stall 10 N m, no-load 3200 rpm)'
set ylabel 'omega [rad/s]'
set xlabel 't [ms]'
plot 'fig6_cam_angular_velocity.dat' using 1:2 with lines lw 1.5 dt 1 title 'omega'
unset multiplot
