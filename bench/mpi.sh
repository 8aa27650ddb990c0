#!/bin/sh
# bench/mpi.sh — fits and sweeps over MPI ranks (issue 12), written to
# bench/mpi.md (through a temporary file and mv): the channel case's fit
# (the paper's 5 x 7 grid, 8 replicas, against its synthetic histogram) and
# a 12-point sweep of it, each as one single-threaded process
# (bin/ellipflow --threads 1) and over 2 ranks of one thread
# (mpirun -np 2 bin/ellipflow-mpi --threads 1), in turn, twice, the faster
# kept; the outputs compared byte for byte.  `make bench` runs it after
# `make mpi`.
set -eu
cd "$(dirname "$0")/.."
bin=${BENCH_BIN:-bin/ellipflow}
mpibin=${BENCH_MPI_BIN:-bin/ellipflow-mpi}
out=${BENCH_MPI_OUT:-bench/mpi.md}
case=cases/channel/channel.ini
[ -x "$bin" ] && [ -x "$mpibin" ] || { echo "bench/mpi.sh: $bin or $mpibin not found; run 'make build mpi'" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cores=$(getconf _NPROCESSORS_ONLN) # (nproc would read OMP_NUM_THREADS, set below)
load0=$(cut -d' ' -f1-3 /proc/loadavg)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
mpirun="mpirun --oversubscribe --bind-to none -np 2"
ref=$(sed -n 's/^reference *= *//p' "$case" | head -n 1)
secs() { /usr/bin/time -f %e -o "$tmp/t" "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }; cat "$tmp/t"; }
best() { awk -v a="$1" -v b="$2" 'BEGIN { print (a < b ? a : b) }'; }
grid="--set-grid model.B=0.25,0.5,0.75,1 --set-grid flow.velocity_scale=0.8,1,1.2 --set time.duration=60"
f1=9e9 f2=9e9 s1=9e9 s2=9e9
for rep in 1 2; do
  echo "bench/mpi: fit, one process then 2 ranks (round $rep)" >&2
  f1=$(best "$f1" "$(secs "$bin" fit "$case" --quiet --threads 1 --out "$tmp/f1")")
  f2=$(best "$f2" "$(secs $mpirun "$mpibin" fit "$case" --quiet --threads 1 --out "$tmp/f2")")
  echo "bench/mpi: sweep, one process then 2 ranks (round $rep)" >&2
  rm -rf "$tmp/s1" "$tmp/s2"
  # shellcheck disable=SC2086
  s1=$(best "$s1" "$(secs "$bin" sweep "$case" $grid --quiet --threads 1 --out "$tmp/s1")")
  # shellcheck disable=SC2086
  s2=$(best "$s2" "$(secs $mpirun "$mpibin" sweep "$case" $grid --quiet --threads 1 --out "$tmp/s2")")
done
grep -v '^mpi_ranks = ' "$tmp/f1/fit.ini" >"$tmp/a"; grep -v '^mpi_ranks = ' "$tmp/f2/fit.ini" >"$tmp/b"
fsame=no; cmp -s "$tmp/f1/fit.csv" "$tmp/f2/fit.csv" && cmp -s "$tmp/a" "$tmp/b" && fsame=yes
ssame=no; cmp -s "$tmp/s1/sweep.csv" "$tmp/s2/sweep.csv" && ssame=yes
{
  echo "# Fits and sweeps over MPI ranks ($(date -u +%Y-%m-%d), $cores cores, \`sh bench/mpi.sh\`)"
  echo
  echo "Load average (1, 5, 15 min) before: $load0; after: $(cut -d' ' -f1-3 /proc/loadavg). Other work on the"
  echo "machine slows the 2 ranks more than the one process (it takes a core from them)."
  echo
  echo "cases/channel/channel.ini against its reference ($ref): the fit of the paper's 5 x 7 grid with 8"
  echo "replicas; a sweep of 12 points (B x velocity_scale, 60 s runs). One process on one thread against"
  echo "2 MPI ranks of one thread each (Open MPI $(mpirun --version 2>/dev/null | head -n 1 | awk '{print $NF}')), in turn, the faster of two."
  echo
  echo "| work | one process (s) | 2 ranks (s) | speed-up | outputs the same bytes |"
  echo "| --- | ---: | ---: | ---: | --- |"
  awk -v a="$f1" -v b="$f2" -v s="$fsame" 'BEGIN { printf "| fit | %.2f | %.2f | %.2f | %s (fit.ini but mpi_ranks) |\n", a, b, a / b, s }'
  awk -v a="$s1" -v b="$s2" -v s="$ssame" 'BEGIN { printf "| sweep, 12 points | %.2f | %.2f | %.2f | %s (sweep.csv) |\n", a, b, a / b, s }'
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "bench/mpi: wrote $out" >&2
