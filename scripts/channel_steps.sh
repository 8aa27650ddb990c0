#!/bin/sh
# The step-size study behind the channel case's [solver] step: for each
# stochastic kind and step h, R seeds of cases/channel/channel.ini; prints
# failed runs (a particle pushed through a wall: the step is too large for
# the stiff wall potential), sigma, and the relative L1 error of the pooled
# orientation histogram against the pooled histogram at the finest step.
# Usage: scripts/channel_steps.sh [R] [extra --set arguments...]
# STEPS="auto 0.005 ..." and KINDS="baoab ..." choose the steps (the last
# is the reference) and the kinds.
set -eu
prog=${ELLIPFLOW:-bin/ellipflow}
case=cases/channel/channel.ini
R=${1:-12}
[ $# -gt 0 ] && shift
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
steps=${STEPS:-"0.004 0.002 0.001 0.0005"}
printf '%-7s %-8s %7s %9s %9s %12s\n' kind step failed sigma e_vs_fine wall_s_per_run
for kind in ${KINDS:-baoab strang}; do
  for h in $steps; do
    : >"$tmp/pool_${kind}_$h"; : >"$tmp/sig_${kind}_$h"
    fails=0 t0=$(date +%s.%N)
    s=1
    while [ $s -le "$R" ]; do
      if "$prog" run "$case" --quiet --out "$tmp/r" --set solver.kind=$kind --set solver.step=$h \
           --set particles.seed=$s --set output.vtk=no "$@" >/dev/null 2>&1; then
        awk -F, 'NR > 1 {print $3}' "$tmp/r/histogram.csv" | paste -sd, >>"$tmp/pool_${kind}_$h"
        grep '^sigma' "$tmp/r/observables.ini" | cut -d' ' -f3 >>"$tmp/sig_${kind}_$h"
      else
        fails=$((fails + 1))
      fi
      s=$((s + 1))
    done
    t1=$(date +%s.%N)
    echo "$kind $h $fails $(awk '{s += $1; n++} END {print (n ? s / n : "nan")}' "$tmp/sig_${kind}_$h" 2>/dev/null || echo nan) $(echo "$t0 $t1 $R" | awk '{printf "%.3f", ($2 - $1) / $3}')" >>"$tmp/rows"
  done
done
fine=$(echo $steps | awk '{print $NF}')
while read -r kind h fails sig t; do
  e=$(awk -F, -v f="$tmp/pool_${kind}_$fine" 'BEGIN {while ((getline line < f) > 0) {n = split(line, a, ","); for (i = 1; i <= n; i++) r[i] += a[i]}}
      {for (i = 1; i <= NF; i++) c[i] += $i} END {for (i = 1; i <= 18; i++) {sc += c[i]; sr += r[i]}
      if (!sc || !sr) {print "nan"; exit}; for (i = 1; i <= 18; i++) e += (c[i] / sc - r[i] / sr) < 0 ? r[i] / sr - c[i] / sc : c[i] / sc - r[i] / sr; printf "%.4f", e}' "$tmp/pool_${kind}_$h")
  printf '%-7s %-8s %4d/%-2d %9.4f %9s %12s\n' "$kind" "$h" "$fails" "$R" "$sig" "$e" "$t"
done <"$tmp/rows"
