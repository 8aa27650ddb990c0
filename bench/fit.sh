#!/bin/sh
# bench/fit.sh — how long the fits take (issue 10's speed targets), written
# to bench/fit.md (through a temporary file and mv):
#   - the 2-parameter channel fit: the paper's 5 x 7 grid of (gammabar, B),
#     8 replicas, against 8 synthetic films (scripts/make_films.sh), so the
#     histogram fit and the motion fit (bootstrap, check) both run;
#   - a 4-parameter fit: gammabar x B x gamma x A on 3 values each (81
#     points, the least grid with curvature on every axis), 8 replicas.
# Both on every core (2 here), timed whole by GNU time (elapsed, peak RSS).
set -eu
cd "$(dirname "$0")/.."
bin=${BENCH_BIN:-bin/ellipflow}
out=${BENCH_FIT_OUT:-bench/fit.md}
case=cases/channel/channel.ini
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -x "$bin" ] || { echo "bench/fit.sh: $bin not found; run 'make' first" >&2; exit 1; }
ELLIPFLOW=$bin sh scripts/make_films.sh 8 "$tmp/films.csv" 900001 "$case" >/dev/null
ELLIPFLOW=$bin sh scripts/make_films.sh 8 "$tmp/films_a.csv" 910001 "$case" --set model.A=0.3 >/dev/null
timed() { # NAME ARGS...: one line of the table
  name=$1; shift
  /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" fit "$case" --quiet "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  set -- $(cat "$tmp/t")
  runs=$(awk -F' *= *' '/^\[motion_fit\]/{m=1} m && $1 == "second_stage_runs" {print $2}' "$tmp/o/fit.ini")
  echo "| $name; second stage: $runs runs | $1 | $(( $2 / 1024 )) |"
}
cores=$(nproc)
{
  echo "# The fits' speed ($(date -u +%Y-%m-%d), $cores cores, \`sh bench/fit.sh\`)"
  echo
  echo "| fit | elapsed (s) | peak RSS (MB) |"
  echo "| --- | --- | --- |"
  timed "channel, gammabar x B on the paper's 5 x 7 grid, 8 replicas (280 runs + 2 checks of 8), 8 films: histogram and motion fits" \
    --reference "$tmp/films.csv" --out "$tmp/o"
  timed "channel, gammabar x B x gamma x A on 3 x 3 x 3 x 3, 8 replicas (648 runs + a check of 8), 8 films with A = 0.3: the motion fit" \
    --reference "$tmp/films_a.csv" --out "$tmp/o" --set fit.gammabar=0.28,0.36,0.44 --set fit.B=0.25,0.5,0.75 \
    --set fit.gamma=0.075,0.115,0.155 --set fit.A=0.1,0.3,0.5
  echo
  echo "Issue 10's targets: the 2-parameter channel fit in at most 60 s on 2 cores, a 4-parameter fit in at most 10 minutes."
} >"$tmp/fit.md"
mv "$tmp/fit.md" "$out"
cat "$out"
