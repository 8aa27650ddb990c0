#!/bin/sh
# bench/decomp.sh — one run cut into slabs over MPI ranks (issue 12,
# solvers/ef_decomp), written to bench/decomp.md (through a temporary file
# and mv).  `make bench` runs it after `make mpi`.
#
# The workload is bench/scale.sh's: the lattice at area fraction 0.3 in a
# walled box 8 times wider than high, shear 1.3 1/s, baoab at 2^-10 s,
# B = 0.5, pairwise coupling (eps0 = 0.1 a pair, so the work per particle
# does not change with N).  Each size runs as one single-threaded process
# (bin/ellipflow --threads 1) and over K ranks of one thread
# (mpirun -np K bin/ellipflow-mpi --threads 1), three times, the fastest
# kept, at two lengths (DECOMP_SHORT and DECOMP_LONG steps): the time a
# step takes is the difference over the extra steps, so the set-up (reading
# the initial CSV, every rank) and the output (rank 0) cancel; the wall
# time of the long run is reported too.  Strong scaling: N = 1e5 on 1 and 2
# ranks.  Weak scaling: N = 5e4 a rank, 1 and 2 ranks.  Memory: each
# rank's peak resident size (GNU time around each rank).
#
# Settings (environment): DECOMP_SHORT (8), DECOMP_LONG (512), DECOMP_N
# (100000), DECOMP_BIN, DECOMP_MPI_BIN, DECOMP_OUT (bench/decomp.md).
set -eu
cd "$(dirname "$0")/.."
bin=${DECOMP_BIN:-bin/ellipflow}
mpibin=${DECOMP_MPI_BIN:-bin/ellipflow-mpi}
out=${DECOMP_OUT:-bench/decomp.md}
short=${DECOMP_SHORT:-8} long=${DECOMP_LONG:-512} big=${DECOMP_N:-100000}
L=0.49 D=0.25 PHI=0.3 STEP=0.0009765625 SEED=20261215
[ -x "$bin" ] && [ -x "$mpibin" ] || { echo "bench/decomp.sh: $bin or $mpibin not found; run 'make build mpi'" >&2; exit 1; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ellipflow-decomp.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
cores=$(getconf _NPROCESSORS_ONLN)
load0=$(cut -d' ' -f1-3 /proc/loadavg)
key() { sed -n "s/^$2 = //p" "$1" | head -n 1; }

# mkcase N STEPS ASPECT INI: bench/scale.sh's lattice case
. bench/lattice_case.sh

# each rank under GNU time: its peak RSS into DIR.rss.RANK
cat >"$tmp/wrap.sh" <<'EOF'
#!/bin/sh
d=$1; shift
exec /usr/bin/time -f %M -o "$d.rss.${OMPI_COMM_WORLD_RANK:-0}" "$@"
EOF
# runk K INI DIR: the run over K ranks (K = 0: one process, the serial
# build); prints "wall_s peak_rss_kB_max"
runk() {
  k=$1 ini=$2 d=$3
  rm -rf "$d" "$d".rss.*
  if [ "$k" -eq 0 ]; then sh "$tmp/wrap.sh" "$d" "$bin" run "$ini" --threads 1 --quiet --out "$d" 2>"$d.err"
  else mpirun --oversubscribe --bind-to none -np "$k" sh "$tmp/wrap.sh" "$d" "$mpibin" run "$ini" --threads 1 --quiet \
         --out "$d" 2>"$d.err"; fi || { cat "$d.err" >&2; exit 1; }
  echo "$(key "$d/run.ini" wall_time_s) $(cat "$d".rss.* | sort -n | tail -n 1)"
}
best() { awk -v a="$1" -v b="$2" 'BEGIN { print (a < b ? a : b) }'; }

# measure N K: "wall_long step_s rss_kB same" (same: frames.csv the one-process bytes)
measure() {
  n=$1 k=$2
  [ -f "$tmp/s$n.ini" ] || { mkcase "$n" "$short" 8 "$tmp/s$n.ini"; mkcase "$n" "$long" 8 "$tmp/l$n.ini"; }
  ws=9e9 wl=9e9 rss=0
  for rep in 1 2 3; do
    set -- $(runk "$k" "$tmp/s$n.ini" "$tmp/rs$n.$k"); ws=$(best "$ws" "$1")
    set -- $(runk "$k" "$tmp/l$n.ini" "$tmp/rl$n.$k"); wl=$(best "$wl" "$1"); rss=$2
  done
  same=no
  [ ! -f "$tmp/rl$n.0/frames.csv" ] || ! cmp -s "$tmp/rl$n.0/frames.csv" "$tmp/rl$n.$k/frames.csv" || same=yes
  [ "$k" -eq 0 ] && same=-
  echo "$wl $(awk -v a="$ws" -v b="$wl" -v m=$((long - short)) 'BEGIN { printf "%.6g", (b - a) / m }') $rss $same"
}

# twin N: two one-process runs at once (what this machine gives two
# independent processes, with no MPI between them); "step_s" of the slower
twin() {
  n=$1 ws=9e9 wl=9e9
  for rep in 1 2 3; do
    for len in s l; do
      runk 0 "$tmp/$len$n.ini" "$tmp/t$len$n.a" >"$tmp/twin.a" & runk 0 "$tmp/$len$n.ini" "$tmp/t$len$n.b" >"$tmp/twin.b"
      wait
      w=$(cat "$tmp/twin.a" "$tmp/twin.b" | awk '$1 > m { m = $1 } END { print m }')
      if [ $len = s ]; then ws=$(best "$ws" "$w"); else wl=$(best "$wl" "$w"); fi
    done
  done
  awk -v a="$ws" -v b="$wl" -v m=$((long - short)) 'BEGIN { printf "%.6g", (b - a) / m }'
}

half=$((big / 2))
echo "bench/decomp: N = $big, one process" >&2; s0=$(measure "$big" 0)
echo "bench/decomp: N = $big, 2 ranks" >&2; s2=$(measure "$big" 2)
echo "bench/decomp: N = $half, one process" >&2; h0=$(measure "$half" 0)
echo "bench/decomp: N = $half, 1 rank" >&2; h1=$(measure "$half" 1)
echo "bench/decomp: N = $half, two one-process runs at once" >&2; tw=$(twin "$half")
{
  echo "# One run over MPI ranks ($(date -u +%Y-%m-%d), $cores cores, \`sh bench/decomp.sh\`)"
  echo
  echo "ellipflow at commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown). Load average (1, 5, 15 min) before: $load0;"
  echo "after: $(cut -d' ' -f1-3 /proc/loadavg). The ranks share this machine's $cores cores with whatever else runs."
  echo
  echo "bench/scale.sh's lattice (area fraction 0.3, a walled box 8 times wider than high, shear 1.3 1/s,"
  echo "baoab at 2^-10 s, B = 0.5, pairwise coupling). One single-threaded process of the serial build"
  echo "against K MPI ranks of one thread (Open MPI $(mpirun --version 2>/dev/null | head -n 1 | awk '{print $NF}')), the fastest of three."
  echo "A step's time is the difference between a $long- and an $short-step run over the $((long - short)) extra steps"
  echo "(set-up and output cancel); wall is the $long-step run's wall_time_s. Peak RSS: the largest rank's."
  echo
  echo "| N | ranks | wall (s) | a step (ms) | particle-steps/s | peak RSS a rank (MB) | particles a rank per GB | frames.csv the one-process bytes |"
  echo "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |"
  for row in "$big 1 $s0" "$big 2 $s2" "$half 1 $h0" "$half 1 $h1"; do
    # shellcheck disable=SC2086
    set -- $row
    awk -v n="$1" -v k="$2" -v w="$3" -v st="$4" -v rss="$5" -v same="$6" 'BEGIN {
      printf "| %d | %s | %.2f | %.2f | %.3g | %.1f | %.3g | %s |\n", n, (same == "-" ? "1 (serial build)" : k), w,
             1e3 * st, n / st, rss / 1024, (n / k) / (rss / 1048576), same }'
  done
  echo
  set -- $s0; a=$2; set -- $s2; b=$2
  set -- $h0; c=$2; set -- $h1; hw=$2
  awk -v a="$a" -v b="$b" -v c="$c" -v d="$hw" -v t="$tw" -v big="$big" -v half="$half" 'BEGIN {
    printf "Strong scaling, N = %d: a step on 2 ranks is %.2f x faster than on one process.\n", big, a / b
    printf "Weak scaling, %d particles a rank: a step on 2 ranks (N = %d) takes %.2f x the one-rank step (N = %d, mpirun -np 1), %.2f x the serial build'"'"'s.\n", half, big, b / d, half, b / c
    printf "The machine'"'"'s own weak scaling: two independent one-process runs of N = %d at once, the slower'"'"'s step %.2f ms, %.2f x one run alone; the 2 ranks'"'"' step is %.2f x that.\n", half, 1e3 * t, t / c, b / t }'
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "bench/decomp: wrote $out" >&2
