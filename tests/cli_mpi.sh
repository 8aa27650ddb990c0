#!/bin/sh
# Fits and sweeps over MPI ranks (bin/ellipflow-mpi, `make mpi`): `mpirun
# -np K` with K = 1, 2, 3 writes the fit.csv of a one-process fit of the
# serial build, byte for byte, and its fit.ini but for mpi_ranks = K; the
# motion fit's files likewise; a sweep's sweep.csv and points likewise; a
# command that does not run over ranks is refused with a message.  TAP, like tests/cli.sh.
# The ranks share this machine's cores (--oversubscribe); as root Open MPI
# needs OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM).
set -u
plan=7 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

mpibin=${EF_MPI_BIN:-bin/ellipflow-mpi}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
# one thread a rank (the ranks are the parallelism here), no OpenMP spinning
export OMP_NUM_THREADS=1
# a rank that waits forever (ranks that disagree) is a failure, not a hang
mpirun="timeout 300 mpirun --oversubscribe --bind-to none"

fitcase=tests/data/fit_box.ini
small="--set fit.gammabar=0.6 --set fit.B=0.25,0.5,0.75 --set fit.replicas=4"
"$bin" run "$fitcase" --quiet --out "$tmp/ref" --set particles.seed=31337 --set time.duration=300 >/dev/null 2>&1
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet --threads 1 $small --reference "$tmp/ref/histogram.csv" --out "$tmp/f0" >/dev/null 2>"$tmp/err0"
if [ ! -x "$mpibin" ] || ! command -v mpirun >/dev/null; then
  for k in 1 2 3; do nok "fit over $k ranks" "no $mpibin or no mpirun: 'make mpi' (make test builds it)"; done
else
  for k in 1 2 3; do
    # shellcheck disable=SC2086
    $mpirun -np $k "$mpibin" fit "$fitcase" --quiet --threads 1 $small --reference "$tmp/ref/histogram.csv" \
      --out "$tmp/f$k" >/dev/null 2>"$tmp/err$k"
    rc=$?
    grep -v '^mpi_ranks = ' "$tmp/f0/fit.ini" >"$tmp/a.ini" 2>/dev/null
    grep -v '^mpi_ranks = ' "$tmp/f$k/fit.ini" >"$tmp/b.ini" 2>/dev/null
    if [ $rc -eq 0 ] && [ -s "$tmp/f0/fit.csv" ] && cmp -s "$tmp/f0/fit.csv" "$tmp/f$k/fit.csv" \
       && cmp -s "$tmp/a.ini" "$tmp/b.ini" && grep -q "^mpi_ranks = $k$" "$tmp/f$k/fit.ini"; then
      ok "fit over $k MPI rank(s): fit.csv and fit.ini the one-process fit's bytes (but mpi_ranks = $k)"
    else
      nok "fit over $k ranks" "rc $rc: $(cat "$tmp/err0" "$tmp/err$k" | head -5) $(diff "$tmp/a.ini" "$tmp/b.ini" | head -4)"
    fi
  done
fi
# the motion fit (a run's frames.csv as the tracks reference), with its
# second stage: the motion statistics travel between the ranks too
sed -e 's/^duration = 60$/duration = 30/' "$fitcase" >"$tmp/box.ini"
"$bin" run "$tmp/box.ini" --quiet --out "$tmp/mref" --set particles.seed=4242 >/dev/null 2>&1
msmall="$small --set fit.refine_replicas=3 --set fit.reference_runs=1"
# shellcheck disable=SC2086
"$bin" fit "$tmp/box.ini" --quiet --threads 1 $msmall --reference "$tmp/mref/frames.csv" --out "$tmp/m0" >/dev/null 2>"$tmp/errm0"
# shellcheck disable=SC2086
$mpirun -np 2 "$mpibin" fit "$tmp/box.ini" --quiet --threads 1 $msmall --reference "$tmp/mref/frames.csv" \
  --out "$tmp/m2" >/dev/null 2>"$tmp/errm2"
grep -v '^mpi_ranks = ' "$tmp/m0/fit.ini" >"$tmp/a.ini" 2>/dev/null
grep -v '^mpi_ranks = ' "$tmp/m2/fit.ini" >"$tmp/b.ini" 2>/dev/null
if [ -s "$tmp/m0/fit_motion.csv" ] && cmp -s "$tmp/a.ini" "$tmp/b.ini" && cmp -s "$tmp/m0/fit_motion.csv" "$tmp/m2/fit_motion.csv" \
   && cmp -s "$tmp/m0/motion_stats.csv" "$tmp/m2/motion_stats.csv" && grep -q '^second_stage_runs = 9$' "$tmp/m2/fit.ini"; then
  ok "the motion fit with its second stage over 2 ranks: fit.ini, fit_motion.csv, motion_stats.csv the one-process bytes"
else
  nok "motion fit over 2 ranks" "$(cat "$tmp/errm0" "$tmp/errm2" | head -5) $(diff "$tmp/a.ini" "$tmp/b.ini" | head -4)"
fi
# a sweep over 3 ranks: the one-process sweep.csv and points
grid="--set time.duration=20 --set-grid model.eps0=1000,0 --set-grid model.B=0.25,0.5,1"
# shellcheck disable=SC2086
"$bin" sweep "$fitcase" $grid --threads 1 --quiet --out "$tmp/s0" 2>"$tmp/errs0"
# shellcheck disable=SC2086
$mpirun -np 3 "$mpibin" sweep "$fitcase" $grid --threads 1 --quiet --out "$tmp/s3" 2>"$tmp/errs3"
same=yes
cmp -s "$tmp/s0/sweep.csv" "$tmp/s3/sweep.csv" || same=no
for p in 0 1 2; do cmp -s "$tmp/s0/point_000$p/frames.csv" "$tmp/s3/point_000$p/frames.csv" || same=no; done
if [ -s "$tmp/s0/sweep.csv" ] && [ $same = yes ] && grep -q '^mpi_ranks = 3$' "$tmp/s3/sweep.ini"; then
  ok "a sweep of 6 points (3 failing) over 3 ranks: sweep.csv and the points' frames the one-process bytes"
else
  nok "sweep over 3 ranks" "$(cat "$tmp/errs0" "$tmp/errs3" | head -4) $(diff "$tmp/s0/sweep.csv" "$tmp/s3/sweep.csv" | head -4)"
fi
if grep -q '^mpi_ranks = 1$' "$tmp/f0/fit.ini" 2>/dev/null; then ok "the serial build's fit.ini says mpi_ranks = 1"
else nok "serial mpi_ranks" "$(cat "$tmp/err0")"; fi
msg=$($mpirun -np 2 "$mpibin" run "$fitcase" --quiet --out "$tmp/run2" 2>&1 >/dev/null)
if [ ! -e "$tmp/run2/run.ini" ] && case $msg in *"'run' does not run over MPI ranks (2 here; only fit and sweep"*) true ;; *) false ;; esac; then
  ok "run over 2 ranks is refused with a message (only fit and sweep run over ranks so far)"
else
  nok "run over ranks refused" "$msg"
fi
