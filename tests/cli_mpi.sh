#!/bin/sh
# Fits and sweeps over MPI ranks (bin/ellipflow-mpi, `make mpi`): `mpirun
# -np K` with K = 1, 2, 3 writes the fit.csv of a one-process fit of the
# serial build, byte for byte, and its fit.ini but for mpi_ranks = K; the
# motion fit's files likewise; a sweep's sweep.csv and points likewise; a
# command that does not run over ranks is refused with a message.  One run
# cut into slabs (ef_decomp) over 1, 2, 3 ranks writes the one-process
# bytes, a checkpoint resumes on another rank count, and what cannot be cut
# is refused once.  TAP, like tests/cli.sh.
# The ranks share this machine's cores (--oversubscribe); as root Open MPI
# needs OMPI_ALLOW_RUN_AS_ROOT(_CONFIRM).
set -u
plan=18 # the number of tests below: add a test, raise it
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
msg=$($mpirun -np 2 "$mpibin" kinetic tests/data/fit_box.ini --quiet --out "$tmp/kin2" 2>&1 >/dev/null)
if [ ! -e "$tmp/kin2/kinetic.ini" ] && case $msg in *"'kinetic' does not run over MPI ranks (2 here; fit, sweep, run and resume do"*) true ;; *) false ;; esac; then
  ok "kinetic over 2 ranks is refused with a message (fit, sweep, run and resume run over ranks)"
else
  nok "kinetic over ranks refused" "$msg"
fi

# --- one run cut into slabs over the ranks (solvers/ef_decomp) ---------------
# 1200 interacting particles in a walled 55 x 35 cm box in shear, baoab
# (tests/data/ck_box.ini, cli_checkpoint.sh's case)
cp tests/data/ck_box.ini "$tmp/dc.ini"
same() { same_run "$1" "$2"; }
"$bin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/dref" 2>"$tmp/errd"
for k in 1 2 3; do
  $mpirun -np $k "$mpibin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/d$k" 2>"$tmp/errd$k"
  rc=$?
  mig=$(sed -n 's/^mpi_migrations = //p' "$tmp/d$k/run.ini" 2>/dev/null)
  if [ $k -eq 1 ]; then want="${mig:-none}" ; else want=$(grep -q "^mpi_ranks = $k$" "$tmp/d$k/run.ini" 2>/dev/null && [ "${mig:-0}" -gt 0 ] && echo yes); fi
  if [ $rc -eq 0 ] && [ -s "$tmp/dref/frames.csv" ] && why=$(same "$tmp/dref" "$tmp/d$k") && [ -n "$want" ]; then
    ok "one run over $k rank(s): every output the one-process bytes (vtk/ too), ${mig:-no} particles handed across slab edges"
  else
    nok "one run over $k ranks" "rc $rc ${why:-} $(cat "$tmp/errd" "$tmp/errd$k" | head -4)"
  fi
done
# 20000 particles under rotation = jeffery on 2 ranks: each rank sends rank
# 0 its 10000 rows in two messages (ef_decomp's gather goes by 8192 rows),
# with Jeffery's rate computed on the rank that owns the particle
cat >"$tmp/big.ini" <<'INI'
[particles]
count = 20000
seed = 5
[model]
B = 0
rotation = jeffery
coupling = pairwise
eps0 = 1
[flow]
kind = shear
rate = 0.5
[domain]
kind = box
xmin = 0
xmax = 300
ymin = 0
ymax = 60
[time]
duration = 0.04
fps = 50
[solver]
kind = baoab
step = 0.002
[output]
vtk = no
INI
"$bin" run "$tmp/big.ini" --quiet --threads 1 --out "$tmp/big1" 2>"$tmp/errb"
$mpirun -np 2 "$mpibin" run "$tmp/big.ini" --quiet --threads 1 --out "$tmp/big2" 2>"$tmp/errb2"
rc=$?
if [ $rc -eq 0 ] && [ "$(wc -l <"$tmp/big1/frames.csv")" -eq 60001 ] && why=$(same "$tmp/big1" "$tmp/big2"); then
  ok "20000 particles on 2 ranks (each rank's rows in several messages, Jeffery's omega from its owner): the one-process bytes"
else
  nok "20000 particles on 2 ranks" "rc $rc ${why:-} $(cat "$tmp/errb" "$tmp/errb2" | head -4)"
fi
# a periodic cell that the flow carries across its seam: halos and
# migrations wrap around the period
cat >"$tmp/per.ini" <<'INI'
[particles]
count = 800
seed = 3
[model]
A = 0.3
B = 0.5
coupling = pairwise
eps0 = 1
[flow]
kind = uniform
ux = 2.5
uy = 0.3
[domain]
kind = periodic
xmin = 0
xmax = 30
ymin = 0
ymax = 20
[time]
duration = 3
fps = 10
[solver]
kind = baoab
step = 0.002
INI
"$bin" run "$tmp/per.ini" --quiet --threads 1 --out "$tmp/pref" 2>"$tmp/errp"
$mpirun -np 3 "$mpibin" run "$tmp/per.ini" --quiet --threads 1 --out "$tmp/p3" 2>"$tmp/errp3"
mig=$(sed -n 's/^mpi_migrations = //p' "$tmp/p3/run.ini" 2>/dev/null)
if [ -s "$tmp/pref/frames.csv" ] && cmp -s "$tmp/pref/frames.csv" "$tmp/p3/frames.csv" && [ "${mig:-0}" -gt 60 ]; then
  ok "a periodic cell over 3 ranks, the flow carrying particles across the seam: the one-process frames ($mig handed over)"
else
  nok "periodic over 3 ranks" "migrations ${mig:-none} $(cat "$tmp/errp" "$tmp/errp3" | head -4)"
fi
# a particle out of the domain on some rank: the one-process message, once,
# and the same partial frames and run.failed.ini
leak="--set model.wall_factor=0 --set model.A=3 --set output.checkpoint_every=0"
# shellcheck disable=SC2086
msg1=$("$bin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/f1" $leak 2>&1 >/dev/null)
# shellcheck disable=SC2086
msg3=$($mpirun -np 3 "$mpibin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/f3" $leak 2>&1 >/dev/null)
rc=$?
line=$(printf '%s\n' "$msg1" | grep 'left the fluid domain' | sed "s|$tmp/f1|DIR|")
copies=$(printf '%s\n' "$msg3" | sed "s|$tmp/f3|DIR|" | grep -cF "$line")
pat='^(wall_time_s|force_time_s|threads|neighbour_list_pairs|mpi_[a-z_]*) = |^; one run over MPI'
if [ $rc -ne 0 ] && [ -n "$line" ] && [ "$copies" -eq 1 ] && cmp -s "$tmp/f1/frames.partial.csv" "$tmp/f3/frames.partial.csv" \
   && [ "$(grep -Ev "$pat" "$tmp/f1/run.failed.ini")" = "$(grep -Ev "$pat" "$tmp/f3/run.failed.ini")" ] && [ ! -e "$tmp/f3/run.ini" ]; then
  ok "a particle that leaves the box on one of 3 ranks: the one-process message once, partial frames and run.failed.ini"
else
  nok "a failure over ranks" "rc $rc, $copies copies of '$line': $(printf '%s\n' "$msg3" | head -3)"
fi
# the MPI build started without mpirun where Open MPI's runtime (orted) is
# not on PATH: a clear message, not MPI_Init's abort
case $mpibin in /*) abs=$mpibin ;; *) abs=$(pwd)/$mpibin ;; esac
msg=$(env -i PATH="$tmp/nowhere" "$abs" run "$tmp/dc.ini" --quiet --out "$tmp/nompi" 2>&1)
rc=$?
case $msg in
  *"Open MPI's runtime is missing: no 'orted' on PATH (Debian package openmpi-bin)"*)
    if [ $rc -ne 0 ] && [ ! -e "$tmp/nompi" ]; then ok "the MPI build without Open MPI's runtime names it and its package"
    else nok "the MPI build without Open MPI's runtime" "rc $rc, output left"; fi ;;
  *) nok "the MPI build without Open MPI's runtime" "rc $rc: $(printf '%s\n' "$msg" | head -3)" ;;
esac
# a checkpoint outlives its rank count: killed on 2 ranks, resumed on 3;
# killed as one process, resumed on 2
lines=1200
kill_at() { # kill_at CMD... : runs it into $dir, stops it once frames.csv.part holds $frame frames
  rm -rf "$dir"
  "$@" >/dev/null 2>&1 &
  pid=$!
  while kill -0 $pid 2>/dev/null; do
    got=$( (wc -l <"$dir/frames.csv.part") 2>/dev/null || echo 0)
    [ "$got" -ge $((frame * lines)) ] && break
    sleep 0.01
  done
  # SIGKILL to every process writing into $dir (mpirun's ranks too: mpirun
  # forwards a signal too late to stop a short run)
  if kill -0 $pid 2>/dev/null && pkill -KILL -f -- "--out $dir"; then
    wait $pid 2>/dev/null; echo killed
  else wait $pid 2>/dev/null; echo finished; fi
}
dir="$tmp/r2" frame=14
k=$(kill_at $mpirun -np 2 "$mpibin" run "$tmp/dc.ini" --quiet --threads 1 --out "$dir")
if [ "$k" = killed ] && [ -s "$dir/checkpoint.bin" ] && [ ! -e "$dir/run.ini" ] \
   && $mpirun -np 3 "$mpibin" resume "$dir" --quiet --threads 1 2>"$tmp/errr" && why=$(same "$tmp/dref" "$dir") \
   && grep -q '^resumed_at_frame = ' "$dir/run.ini"; then
  ok "a run stopped on 2 ranks after frame $frame resumes on 3 from its checkpoint: the one-process bytes"
else
  nok "resume on another rank count" "$k ${why:-} $(cat "$tmp/errr" 2>/dev/null | head -3)"
fi
dir="$tmp/r1" frame=21
k=$(kill_at "$bin" run "$tmp/dc.ini" --quiet --threads 1 --out "$dir")
if [ "$k" = killed ] && [ -s "$dir/checkpoint.bin" ] \
   && $mpirun -np 2 "$mpibin" resume "$dir" --quiet --threads 1 2>"$tmp/errr" && why=$(same "$tmp/dref" "$dir"); then
  ok "a one-process run killed after frame $frame resumes on 2 ranks: the one-process bytes"
else
  nok "one process, resumed on 2 ranks" "$k ${why:-} $(cat "$tmp/errr" 2>/dev/null | head -3)"
fi
# what cannot be cut: a clear message, once, and no complete-looking output
refused() { # refused NAME MESSAGE RANKS ARGS...
  name=$1 want=$2 k=$3
  shift 3
  msg=$($mpirun -np "$k" "$mpibin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/no" "$@" 2>&1 >/dev/null)
  rc=$?
  copies=$(printf '%s\n' "$msg" | grep -c "$want")
  if [ $rc -ne 0 ] && [ "$copies" -eq 1 ] && [ ! -e "$tmp/no/run.ini" ] && [ ! -e "$tmp/no/frames.csv" ]; then ok "$name"
  else nok "$name" "rc $rc, $copies copies: $msg"; fi
}
refused "3 ranks on a box 2 cm wide (2 slabs of the interaction's reach fit) are refused, once" \
  "holds at most 2 slabs one interaction reach" 3 --set particles.count=4 --set domain.xmax=2
# the other kinds: the whole state on every rank, the drift shared by slabs
same_kinds=yes why=""
for item in erk:2 cvode-bdf:3 lie:2 em:3; do
  kind=${item%:*} k=${item#*:}
  set -- --set solver.kind=$kind --set time.duration=1 --set output.checkpoint_every=0 --set output.vtk=no
  case $kind in erk|cvode-bdf) set -- "$@" --set solver.step=0 --set model.A=0 --set model.B=0 ;; esac
  "$bin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/s_$kind" "$@" 2>"$tmp/errs"
  $mpirun -np "$k" "$mpibin" run "$tmp/dc.ini" --quiet --threads 1 --out "$tmp/m_$kind" "$@" 2>"$tmp/errm"
  if [ ! -s "$tmp/s_$kind/frames.csv" ] || ! cmp -s "$tmp/s_$kind/frames.csv" "$tmp/m_$kind/frames.csv" \
     || ! cmp -s "$tmp/s_$kind/observables.ini" "$tmp/m_$kind/observables.ini" \
     || ! grep -q '^mpi_cut = shared drift$' "$tmp/m_$kind/run.ini"; then
    same_kinds=no why="$why $kind on $k ranks: $(cat "$tmp/errs" "$tmp/errm" | head -2)"
  fi
done
if [ $same_kinds = yes ]; then
  ok "erk and lie over 2 ranks, cvode-bdf and em over 3 (the drift shared by slabs): the one-process frames"
else
  nok "the other kinds over ranks" "$why"
fi
