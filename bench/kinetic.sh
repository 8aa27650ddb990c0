#!/bin/sh
# bench/kinetic.sh — the kinetic model's steady state on the paper's
# channel in the fast-relaxation regime (gammabar = gamma = 50, B = A = 10:
# docs/kinetic.md), issue 16's speed target: 0.1 cm, 36 angles in under a
# minute on 2 cores.  steady_solver = lu (the sparse LU, the default) on
# 0.25, 0.2, 0.125 and 0.1 cm grids, and steady_solver = path beside it on
# the two coarse ones (the ratio measured in one run); with interactions =
# yes on 0.25, 0.2 and 0.1 cm (issue 16's 10 minutes at 0.1 cm, 36
# angles).  Timed whole by GNU time (elapsed, peak RSS); written to
# bench/kinetic.md through a temporary file and mv.
set -eu
cd "$(dirname "$0")/.."
bin=${BENCH_BIN:-bin/ellipflow}
out=${BENCH_KINETIC_OUT:-bench/kinetic.md}
case=cases/channel/channel.ini
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
[ -x "$bin" ] || { echo "bench/kinetic.sh: $bin not found; run 'make' first" >&2; exit 1; }
fast="--set kinetic.space=grid --set model.gammabar=50 --set model.B=10 --set model.gamma=50 --set model.A=10"
key() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
timed() { # DX ANGLES SOLVER [--set ...]: one line of the table
  dx=$1 nth=$2 solver=$3; shift 3
  # shellcheck disable=SC2086
  /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" kinetic "$case" $fast --set kinetic.dx="$dx" --set kinetic.angles="$nth" \
    --set kinetic.steady_solver="$solver" "$@" --quiet --out "$tmp/o" 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  set -- $(cat "$tmp/t")
  i="$tmp/o/kinetic.ini"
  echo "| $dx cm, $nth angles | $(key "$i" unknowns) | $solver | $1 | $(( $2 / 1024 )) | $(key "$i" steps) | $(key "$i" newton_steps) | $(key "$i" gmres_iters) | $(key "$i" lu_seconds) | $(key "$i" moving_rate) | $(key "$i" mass_error) |"
}
timed_mf() { # DX ANGLES: one line of the interactions = yes table
  # shellcheck disable=SC2086
  /usr/bin/time -f "%e %M" -o "$tmp/t" "$bin" kinetic "$case" $fast --set kinetic.dx="$1" --set kinetic.angles="$2" \
    --set kinetic.interactions=yes --quiet --out "$tmp/o" 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  i="$tmp/o/kinetic.ini"
  echo "| $1 cm, $2 angles | $(key "$i" unknowns) | $(cut -d' ' -f1 "$tmp/t") | $(( $(cut -d' ' -f2 "$tmp/t") / 1024 )) | $(key "$i" continuation_steps) | $(key "$i" newton_steps) | $(key "$i" gmres_iters) | $(key "$i" lu_factorisations) | $(key "$i" lu_seconds) | $(key "$i" stability_growth) | $(key "$i" moving_rate) | $(key "$i" mass_error) |"
}
{
  echo "# The kinetic steady state's speed ($(date -u +%Y-%m-%d), $(nproc) cores, \`sh bench/kinetic.sh\`)"
  echo
  echo "The channel, no interactions, from the uniform density to the steady state."
  echo
  echo "| grid | unknowns | steady_solver | elapsed (s) | peak RSS (MB) | CVODE steps | Newton steps | GMRES | LU (s) | moving rate (1/s) | mass error |"
  echo "| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
  for g in "0.25 36" "0.2 36"; do
    # shellcheck disable=SC2086
    timed $g path
    # shellcheck disable=SC2086
    timed $g lu
  done
  timed 0.125 36 lu
  timed 0.1 36 lu
  echo
  echo "Issue 16's target: the channel's steady state (no interaction) on a 0.1 cm grid with 36 angles in under a minute on 2 cores."
  echo
  echo "With interactions = yes (the walls' ghosts and the pairs' mean field): the continuation on the sparse LU, then Newton, then the stability test."
  echo
  echo "| grid | unknowns | elapsed (s) | peak RSS (MB) | continuation steps | Newton steps | GMRES | LU factorisations | LU (s) | stability growth | moving rate (1/s) | mass error |"
  echo "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
  for g in "0.25 18" "0.2 36" "0.1 36"; do
    # shellcheck disable=SC2086
    timed_mf $g
  done
  echo
  echo "Issue 16's target: with interactions, under 10 minutes on 2 cores at 0.1 cm, 36 angles."
} >"$tmp/kinetic.md"
mv "$tmp/kinetic.md" "$out"
cat "$out"
