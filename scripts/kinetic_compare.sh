#!/bin/sh
# The kinetic model against an ensemble of particle runs of the paper's
# channel, where the reduction should hold (gammabar = gamma = 50,
# B = A = 10: docs/kinetic.md, "Against the particles"): R runs of the
# particle model (seeds 1 .. R), their histograms and residence counts
# pooled, beside the kinetic model's frames = yes average with
# interactions = no and = walls.  Prints the L1 distances, and the two
# halves' of the ensemble as its sampling scale, and the costs.
#
#   sh scripts/kinetic_compare.sh [R] [DIR] [--set ...]   (R = 64, DIR = out/kinetic_compare)
#
# DX (0.25), ANGLES (18), FLUX (sg), LAG (no) and INTERACTIONS ("no
# walls yes") set the kinetic solves; the --set options go to both models
# (pairs off, walls kept: --set model.eps0=0.001 --set model.wall_factor=1e7).
set -eu
cd "$(dirname "$0")/.."
R=${1:-64}
D=${2:-out/kinetic_compare}
[ $# -ge 2 ] && shift 2 || shift $#
case_ini=cases/channel/channel.ini
fast="--set model.gammabar=50 --set model.B=10 --set model.gamma=50 --set model.A=10"
DX=${DX:-0.25}
INTERACTIONS=${INTERACTIONS:-"no walls yes"}
ANGLES=${ANGLES:-18}
FLUX=${FLUX:-sg}
LAG=${LAG:-no}
kin="--set kinetic.space=grid --set kinetic.frames=yes --set kinetic.dx=$DX --set kinetic.angles=$ANGLES --set kinetic.rtol=1e-6 --set kinetic.atol=1e-10 --set kinetic.flux=$FLUX --set kinetic.lag=$LAG"
mkdir -p "$D"
now() { date +%s.%N; }

t0=$(now)
k=1
while [ "$k" -le "$R" ]; do
  bin/ellipflow run "$case_ini" $fast "$@" --set particles.seed="$k" --out "$D/run$k" >/dev/null
  k=$((k + 1))
done
t1=$(now)
for w in $INTERACTIONS; do
  bin/ellipflow kinetic "$case_ini" $fast $kin "$@" --set kinetic.interactions=$w --out "$D/kinetic_$w" >/dev/null
done
t2=$(now)

# pool counts over runs [a, b] of FILE (column 5 for residence, 3 for the
# histogram) into fractions, one line per bin
pool() { # FILE COLUMN A B
  k=$3; files=""
  while [ "$k" -le "$4" ]; do files="$files $D/run$k/$1"; k=$((k + 1)); done
  awk -F, -v c="$2" 'FNR > 1 { n[FNR] += $c; t += $c; if (FNR > last) last = FNR }
                     END { for (i = 2; i <= last; i++) print n[i] / t }' $files
}
l1() { paste -d, "$1" "$2" | awk -F, '{ s += ($1 > $2 ? $1 - $2 : $2 - $1) } END { printf "%.4f", s }'; }
h=$((R / 2))
pool histogram.csv 3 1 "$R" > "$D/hist_all"; pool histogram.csv 3 1 "$h" > "$D/hist_a"; pool histogram.csv 3 $((h + 1)) "$R" > "$D/hist_b"
pool residence.csv 5 1 "$R" > "$D/res_all"; pool residence.csv 5 1 "$h" > "$D/res_a"; pool residence.csv 5 $((h + 1)) "$R" > "$D/res_b"
printf 'what,histogram_L1,residence_L1\n' > "$D/compare.csv"
printf 'the ensemble halves (%d runs each),%s,%s\n' "$h" "$(l1 "$D/hist_a" "$D/hist_b")" "$(l1 "$D/res_a" "$D/res_b")" >> "$D/compare.csv"
for w in $INTERACTIONS; do
  awk -F, 'NR > 1 { print $3 }' "$D/kinetic_$w/kinetic_histogram.csv" > "$D/khist_$w"
  awk -F, 'NR > 1 { print $6 }' "$D/kinetic_$w/kinetic_density.csv" > "$D/kres_$w"
  printf 'kinetic (%s cm; %s angles; flux %s; lag %s) interactions = %s vs all %d runs,%s,%s\n' "$DX" "$ANGLES" "$FLUX" "$LAG" "$w" "$R" "$(l1 "$D/khist_$w" "$D/hist_all")" "$(l1 "$D/kres_$w" "$D/res_all")" >> "$D/compare.csv"
done
awk -v a="$t0" -v b="$t1" -v c="$t2" -v r="$R" -v w="$INTERACTIONS" 'BEGIN { printf "cost: %d particle runs %.1f s, kinetic solves (%s) %.1f s\n", r, b - a, w, c - b }' | tee "$D/cost.txt"
column -s, -t "$D/compare.csv"
