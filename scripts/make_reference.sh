#!/bin/sh
# Make the SYNTHETIC reference histogram cases/channel/reference_synthetic.csv:
# the model itself at the case's (gammabar, B) = (0.36, 0.5), pooled over
# R independent runs with seeds 900001.. (no fit uses them: fit replicas are
# seeded by ef_rng_derive of the case seed).  It stands in for the camera
# data the repository does not have.
# Usage: scripts/make_reference.sh [R] [OUT]
set -eu
prog=${ELLIPFLOW:-bin/ellipflow}
case=cases/channel/channel.ini
R=${1:-8}
out=${2:-cases/channel/reference_synthetic.csv}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
gb=$(awk -F' *= *' '$1 == "gammabar" {print $2; exit}' "$case")
B=$(awk -F' *= *' '$1 == "B" {print $2; exit}' "$case")
s=1
while [ $s -le "$R" ]; do
  seed=$((900000 + s))
  "$prog" run "$case" --quiet --out "$tmp/r" --set particles.seed=$seed --set output.vtk=no >/dev/null
  awk -F, 'NR > 1 {print $3}' "$tmp/r/histogram.csv" | paste -sd, >>"$tmp/counts"
  # theta mod pi of every sample in Omega_H, for the pooled sigma
  awk -F, 'NR > 1 && $3 >= 2.5 && $3 <= 26.5 && $4 > 0 && $4 < 5 && ($4 < 2.25 || $4 > 2.75) {
             t = $7 % 3.141592653589793; if (t < 0) t += 3.141592653589793; print t}' "$tmp/r/frames.csv" >>"$tmp/theta"
  s=$((s + 1))
done
sigma=$(awk '{s += $1; q += $1 * $1; n++} END {m = s / n; printf "%.6f", sqrt((q - n * m * m) / (n - 1))}' "$tmp/theta")
{
  echo "# SYNTHETIC reference, not a measurement: made by ellipflow itself (scripts/make_reference.sh)"
  echo "# case $case at gammabar = $gb, B = $B, $R runs pooled, seeds 900001..$((900000 + R)), $(wc -l <"$tmp/theta") samples"
  echo "# sigma = $sigma"
  echo "# runs = $R"
  echo "bin_lo_deg,bin_hi_deg,count,frequency"
  awk -F, '{for (i = 1; i <= NF; i++) c[i] += $i} END {for (i = 1; i <= 18; i++) s += c[i];
           for (i = 1; i <= 18; i++) printf "%d,%d,%d,%.9g\n", 10 * (i - 1), 10 * i, c[i], c[i] / s}' "$tmp/counts"
} >"$out.part"
mv -f "$out.part" "$out"
echo "wrote $out (sigma = $sigma)"
