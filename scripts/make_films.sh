#!/bin/sh
# A SYNTHETIC film reference for the motion fit: the channel case at its
# (gammabar, B) = (0.36, 0.5), run N times on the seeds 900001.. (those of
# scripts/make_reference.sh: no fit uses them), each run's frames kept as a
# film of tracks (film,t,track,x,y,theta: what 'ellipflow track' writes), a
# camera that sees every particle exactly.  It stands in for a lab's films.
# Usage: scripts/make_films.sh [N] [OUT] [FIRST_SEED] [CASE] [--set ...]  (seeds
# FIRST_SEED .. FIRST_SEED + N - 1; default 900001; --set arguments go to every run)
set -eu
prog=${ELLIPFLOW:-bin/ellipflow}
n=${1:-8}
out=${2:-out/channel/reference_films.csv}
first=${3:-900001}
case=${4:-cases/channel/channel.ini}
[ $# -ge 4 ] && shift 4 || shift $#
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$(dirname "$out")"
echo "film,t,track,x,y,theta" >"$tmp/films.csv"
s=0
while [ $s -lt "$n" ]; do
  seed=$((first + s))
  "$prog" run "$case" --quiet --out "$tmp/r" --set particles.seed=$seed --set output.vtk=no "$@" >/dev/null
  awk -F, -v f=$seed 'NR > 1 {print f "," $1 "," $2 "," $3 "," $4 "," $7}' "$tmp/r/frames.csv" >>"$tmp/films.csv"
  s=$((s + 1))
done
mv -f "$tmp/films.csv" "$out"
echo "wrote $out ($n films)"
