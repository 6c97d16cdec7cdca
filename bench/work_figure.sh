#!/bin/sh
# work_figure.sh — the run engine's work-precision figure (issue 21, goal 1):
# figures/work_precision.svg, the paper's train under its motor from rest for
# 2 s, camdyn's train:run (the history at its default 2001 samples, the
# contact force as an event) against GSL's rk8pd driven straight to T from C.
# Left: right-hand-side evaluations against the error |phi(2 s) - reference|
# over 61 tolerances (bench_work evals); right: instructions a run (callgrind,
# each side's run alone, every third tolerance), which a shared, noisy machine
# cannot blur as it blurs times. Run from the source tree after
#   cmake --build build --target bench_work
# Usage: bench/work_figure.sh [build-dir] [out.svg]   (needs gnuplot; valgrind for the right panel)
# (each curve joins its points in order of error: a tolerance grid gives errors
# that are not monotone in the tolerance)
set -eu
BUILD=${1:-build}
OUT=${2:-figures/work_precision.svg}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$BUILD/bench_work" evals > "$TMP/evals.txt"
awk '$1 == "curve" && $2 == "camdyn" { print $3, $4, $5 }' "$TMP/evals.txt" > "$TMP/cd.dat"
awk '$1 == "curve" && $2 == "gsl" { print $3, $4, $5 }' "$TMP/evals.txt" > "$TMP/gsl.dat"
: > "$TMP/cd_ir.dat"
: > "$TMP/gsl_ir.dat"
if command -v valgrind > /dev/null 2>&1; then
  awk 'NR % 3 == 1 { print $1, $2 }' "$TMP/cd.dat" > "$TMP/cd_pick.dat"
  awk 'NR % 3 == 1 { print $1, $2 }' "$TMP/gsl.dat" > "$TMP/gsl_pick.dat"
  # "side file function": instructions of one run of that side at each picked tolerance
  for side in camdyn:cd:camdyn_run peer:gsl:peer_run; do
    name=${side%%:*}; rest=${side#*:}; file=${rest%%:*}; fn=${rest#*:}
    while read -r tol err; do
      n=$(valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect="$fn" \
            "$BUILD/bench_work" "$name" "$tol" 1 2>&1 | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
      echo "$err $n" >> "$TMP/${file}_ir.dat"
    done < "$TMP/${file}_pick.dat"
  done
fi
grep -v '^curve' "$TMP/evals.txt" | sed 's/^/# /' > "$TMP/ratios.txt"
gnuplot <<EOF
set terminal svg size 1000,440 dynamic enhanced font "sans,11"
set output "$OUT"
set multiplot layout 1,2 title "Work and precision: the paper's train, motor from rest, 2 s; camdyn train:run (2001 samples, contact-force event) and GSL rk8pd straight to T"
set logscale xy
set format x "10^{%L}"
set format y "10^{%L}"
# below 1e-11 the errors are the reference's own (the peer at 1e-14)
set xrange [1e-11:1e-1]
set key top right
set xlabel "error |phi(2 s) - reference|, rad"
set grid
set key top right
set ylabel "right-hand-side evaluations"
plot "< sort -g -k2 $TMP/cd.dat" using 2:3 with linespoints lw 1.5 pt 7 ps 0.5 title "camdyn (61 tolerances)", \
     "< sort -g -k2 $TMP/gsl.dat" using 2:3 with linespoints lw 1.5 pt 4 ps 0.5 title "GSL rk8pd to T"
set ylabel "instructions a run (callgrind)"
plot "< sort -g -k1 $TMP/cd_ir.dat" using 1:2 with linespoints lw 1.5 pt 7 ps 0.5 title "camdyn (every third tolerance)", \
     "< sort -g -k1 $TMP/gsl_ir.dat" using 1:2 with linespoints lw 1.5 pt 4 ps 0.5 title "GSL rk8pd to T"
unset multiplot
EOF
cat "$TMP/ratios.txt"
echo "# instructions a run (error, camdyn / GSL):"
paste "$TMP/cd_ir.dat" "$TMP/gsl_ir.dat" | sed 's/^/# /'
echo "wrote $OUT"
