#!/bin/sh
# Work-precision diagrams (make bench runs this): `ellipflow verify work`'s
# rows (every integrator on the Jeffery orbit with inertial rotation) as
# DIR/workprecision.csv, and two log-log figures, error against
# right-hand-side evaluations and against wall time, DIR/work_rhs.png and
# DIR/work_time.png.  Usage: scripts/workprecision.sh [DIR] (default docs/figures)
set -eu
prog=${ELLIPFLOW:-bin/ellipflow}
dir=${1:-docs/figures}
command -v gnuplot >/dev/null || { echo "workprecision.sh: gnuplot is missing (scripts/deps.sh plot)" >&2; exit 1; }
mkdir -p "$dir"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$prog" verify work >"$tmp/work.txt"
[ -n "${WORK_TABLE:-}" ] && cp "$tmp/work.txt" "$WORK_TABLE"
sed -n '/^method,setting,value,rhs_evals,seconds,error$/,/^  -> /p' "$tmp/work.txt" | grep -v '^  -> ' >"$tmp/work.csv"
# the selection drawn (every method is in the CSV), with its legend
set -- "ARKODE_HEUN_EULER_2_1_2|Heun-Euler (2)" "ARKODE_BOGACKI_SHAMPINE_4_2_3|Bogacki-Shampine (3)" \
       "ARKODE_DORMAND_PRINCE_7_4_5|Dormand-Prince (5)" "ARKODE_CASH_KARP_6_4_5|Cash-Karp (5)" \
       "ARKODE_VERNER_8_5_6|Verner (6)" "ARKODE_FEHLBERG_13_7_8|Fehlberg (8)" \
       "erk adaptive (Dormand-Prince)|ERK adaptive (Dormand-Prince)" "cvode-bdf|CVODE BDF" \
       "cvode-adams|CVODE Adams" "baoab|baoab (A = B = 0)" "em|Euler-Maruyama (A = B = 0)"
for what in rhs time; do
  col=$([ $what = rhs ] && echo 4 || echo 5)
  xl=$([ $what = rhs ] && echo "right-hand-side evaluations" || echo "wall time of a run (s)")
  plot="" k=0
  for entry in "$@"; do
    m=${entry%%|*} title=${entry#*|}
    awk -F, -v m="$m" '$1 == m' "$tmp/work.csv" >"$tmp/m$k.csv"
    plot="$plot${plot:+, }\"$tmp/m$k.csv\" using $col:6 with linespoints title \"$title\""
    k=$((k + 1))
  done
  gnuplot <<EOP
set terminal pngcairo size 900,640 font ",11" noenhanced
set output "$tmp/out.png"
set datafile separator ","
set logscale xy
set format y "1e%L"
set format x "1e%L"
set xlabel "$xl"
set ylabel "largest state error after one Jeffery period"
set key outside right
set grid
plot $plot
EOP
  mv -f "$tmp/out.png" "$dir/work_$what.png"
  echo "wrote $dir/work_$what.png"
done
cp "$tmp/work.csv" "$dir/workprecision.csv"
echo "wrote $dir/workprecision.csv"
