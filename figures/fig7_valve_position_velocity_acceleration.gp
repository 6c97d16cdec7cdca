# written by camdyn; restyle and run: gnuplot fig7_valve_position_velocity_acceleration.gp
if (!exists('outfile')) outfile = 'fig7_valve_position_velocity_acceleration.pdf'
set terminal pdfcairo size 9.00in,7.80in enhanced font 'Sans,10'
set output outfile
set datafile separator '\t'
set grid
set key top right
set xrange [160:200]

set lmargin at screen 0.12
set rmargin at screen 0.96
set multiplot layout 3,1 title 'Fig. 7: valve CM position, velocity and acceleration — camdyn, paper''s valve train, motor drive (stall 10 N m, no-load 3200 rpm)'
set ylabel 'valve.z [mm]'
unset xlabel
plot 'fig7_valve_position_velocity_acceleration.dat' using 1:2 with lines lw 1.5 dt 1 title 'valve.z'
set ylabel 'valve.v [m/s]'
unset xlabel
plot 'fig7_valve_position_velocity_acceleration.dat' using 1:3 with lines lw 1.5 dt 2 title 'valve.v'
set ylabel 'valve.a [m/s²]'
set xlabel 't [ms]'
plot 'fig7_valve_position_velocity_acceleration.dat' using 1:4 with lines lw 1.5 dt 3 title 'valve.a'
unset multiplot
