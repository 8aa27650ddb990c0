#!/bin/sh
# The kinetic model's mean field against N particles (docs/kinetic.md,
# "The mean field against N particles"): cases/mean_field/mean_field.ini,
# Kolmogorov flow in a periodic cell, fast relaxation, the paper's 1/N
# coupling at a fixed eps0, so the mean field is the same at every N and
# a pair's strength is eps0 / N.  At each N, TOTAL / N particle runs (the
# same particle samples at every N, so the same sampling noise) from
# uniform starts (overlaps allowed, as the kinetic start), their
# orientation histograms pooled and set against 'ellipflow kinetic' with
# interactions = yes (the N -> infinity limit) and = no (no mean field),
# both averaged over the particles' frames (frames = yes: the particles'
# histograms count the transient from their uniform start too).  A last
# row: free particles (eps0 = 0) against interactions = no, the
# reduction's own error.  Writes DIR/nstudy.csv and prints it.
#
# The runs at each N are independent of the others: a DIR/N$N/done file
# marks an N whose runs are complete, and a rerun reuses them.
#
#   sh scripts/kinetic_nstudy.sh [DIR] [--set ...]   (DIR = out/kinetic_nstudy; NS="25 100 400 1600", TOTAL=12800)
set -eu
cd "$(dirname "$0")/.."
D=${1:-out/kinetic_nstudy}
[ $# -ge 1 ] && shift
NS=${NS:-"25 100 400 1600"}
TOTAL=${TOTAL:-12800}
case_ini=cases/mean_field/mean_field.ini
mkdir -p "$D"
now() { date +%s.%N; }

t0=$(now)
bin/ellipflow kinetic "$case_ini" "$@" --set kinetic.frames=yes --set kinetic.interactions=yes --out "$D/kinetic" >/dev/null
t1=$(now)
bin/ellipflow kinetic "$case_ini" "$@" --set kinetic.frames=yes --set kinetic.interactions=no --out "$D/kinetic_free" >/dev/null
awk -F, 'NR > 1 { print $3 }' "$D/kinetic/kinetic_histogram.csv" > "$D/k_yes"
awk -F, 'NR > 1 { print $3 }' "$D/kinetic_free/kinetic_histogram.csv" > "$D/k_no"
kcost=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.1f", b - a }')

# pooled frequencies of histogram files (count column 3)
pool() { awk -F, 'FNR > 1 { n[FNR] += $3; t += $3; if (FNR > last) last = FNR } END { for (i = 2; i <= last; i++) print n[i] / t }' "$@"; }
l1() { paste -d, "$1" "$2" | awk -F, '{ s += ($1 > $2 ? $1 - $2 : $2 - $1) } END { printf "%.4f", s }'; }

echo "N,runs,particle_seconds,L1_vs_kinetic,L1_vs_free,L1_halves" > "$D/nstudy.csv"
# runs N: TOTAL / N particle runs (at least 2) into DIR/N$N$2 with eps0 as given
runs() { # N TAG [--set ...]
  N=$1 T=$2; shift 2
  R=$((TOTAL / N))
  [ "$R" -ge 2 ] || R=2
  o="$D/N$N$T"
  mkdir -p "$o"
  if [ ! -e "$o/done" ]; then
    t0=$(now)
    k=1
    while [ "$k" -le "$R" ]; do
      awk -v n="$N" -v s=$((N * 100000 + k)) 'BEGIN { srand(s); pi = atan2(0, -1); print "x,y,vx,vy,theta,omega"
           for (i = 0; i < n; i++) printf "%.9f,%.9f,0,0,%.9f,0\n", 4 * rand(), 4 * rand(), 2 * pi * rand() }' > "$o/init.csv"
      bin/ellipflow run "$case_ini" "$@" --set particles.count="$N" --set particles.initial="$o/init.csv" \
          --set particles.seed="$k" --out "$o/run" >/dev/null
      cp "$o/run/histogram.csv" "$o/hist$k.csv"
      k=$((k + 1))
    done
    rm -rf "$o/run"
    awk -v a="$t0" -v b="$(now)" 'BEGIN { printf "%.1f\n", b - a }' > "$o/done"
  fi
}
for N in $NS; do
  runs "$N" "" "$@"
  R=$((TOTAL / N))
  [ "$R" -ge 2 ] || R=2
  h=$((R / 2))
  all=""; a=""; b=""
  k=1
  while [ "$k" -le "$R" ]; do
    all="$all $D/N$N/hist$k.csv"
    if [ "$k" -le "$h" ]; then a="$a $D/N$N/hist$k.csv"; else b="$b $D/N$N/hist$k.csv"; fi
    k=$((k + 1))
  done
  pool $all > "$D/N$N/p_all"; pool $a > "$D/N$N/p_a"; pool $b > "$D/N$N/p_b"
  printf '%d,%d,%s,%s,%s,%s\n' "$N" "$R" "$(cat "$D/N$N/done")" \
      "$(l1 "$D/N$N/p_all" "$D/k_yes")" "$(l1 "$D/N$N/p_all" "$D/k_no")" "$(l1 "$D/N$N/p_a" "$D/N$N/p_b")" >> "$D/nstudy.csv"
done
# free particles: the reduction's own error
N=${FREE_N:-400}
runs "$N" _free "$@" --set model.eps0=0
pool "$D/N${N}_free"/hist*.csv > "$D/N${N}_free/p_all"
printf 'free %d,%d,%s,,%s,\n' "$N" "$((TOTAL / N))" "$(cat "$D/N${N}_free/done")" "$(l1 "$D/N${N}_free/p_all" "$D/k_no")" >> "$D/nstudy.csv"

echo "kinetic (interactions = yes) solve: $kcost s; no mean field vs mean field: $(l1 "$D/k_yes" "$D/k_no")" | tee "$D/kinetic_cost.txt"
column -s, -t "$D/nstudy.csv"
