# written by camdyn; restyle and run: gnuplot fig9_valve_position.gp
if (!exists('outfile')) outfile = 'fig9_valve_position.pdf'
set terminal pdfcairo size 9.00in,3.00in enhanced font 'Sans,10'
set output outfile
set datafile separator '\t'
set grid
set key top right
set xrange [160:200]

set lmargin at screen 0.12
set rmargin at screen 0.96
set multiplot layout 1,1 title 'Fig. 9: valve CM position — camdyn, paper''s valve train, motor drive (stall 10 N m, no-load 3200 rpm)'
set ylabel 'valve.z [mm]'
set xlabel 't [ms]'
plot 'fig9_valve_position.dat' using 1:2 with lines lw 1.5 dt 1 title 'valve.z'
unset multiplot
