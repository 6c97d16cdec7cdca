# written by camdyn; restyle and run: gnuplot fig8_spring_force_deformation_velocity.gp
if (!exists('outfile')) outfile = 'fig8_spring_force_deformation_velocity.pdf'
set terminal pdfcairo size 9.00in,7.80in enhanced font 'Sans,10'
set output outfile
set datafile separator '\t'
set grid
set key top right
set xrange [160:200]

set lmargin at screen 0.12
set rmargin at screen 0.96
set multiplot layout 3,1 title 'Fig. 8: spring force, spring deformation, deformation velocity — camdyn, paper''s valve train, motor drive (stall 10 N m, no-load 3200 rpm)'
set ylabel 'spring.force [N]'
unset xlabel
plot 'fig8_spring_force_deformation_velocity.dat' using 1:2 with lines lw 1.5 dt 1 title 'spring.force'
set ylabel 'spring.deformation [mm]'
unset xlabel
plot 'fig8_spring_force_deformation_velocity.dat' using 1:3 with lines lw 1.5 dt 2 title 'spring.deformation'
set ylabel 'spring.velocity [m/s]'
set xlabel 't [ms]'
plot 'fig8_spring_force_deformation_velocity.dat' using 1:4 with lines lw 1.5 dt 3 title 'spring.velocity'
unset multiplot
