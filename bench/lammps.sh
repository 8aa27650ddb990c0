#!/bin/sh
# bench/lammps.sh — one-core throughput of ellipflow's baoab against LAMMPS's
# 2D Gay-Berne Langevin ellipses (Debian's lammps, ASPHERE package), side by
# side in one run (issue 11), written to bench/lammps.md (through a
# temporary file and mv).  `make bench` runs it; scripts/deps.sh bench
# installs lammps.
#
# The two systems are matched in what a step costs, not in physics: N
# particles of aspect 2 at area fraction 0.3, one thread, a Langevin
# thermostat on translation and rotation, and the same neighbours a
# particle: ellipflow's lists reach 1.2 sqrt(2) l (cutoff sqrt(2) l plus a
# skin of a fifth), so LAMMPS gets the cutoff sqrt(2) x 2 sigma = 2.83 sigma
# (the long axis is 2 sigma) and a skin of 0.57 sigma.  ellipflow runs
# bench/scale.sh's lattice (baoab at 2^-10 s, B = 0.5, pairwise eps0 = 0.1);
# a step's time is the difference between a LONG- and a SHORT-step run.
# LAMMPS reports its own loop time over LONG steps after 200 to settle.
# Each side runs four times in turn, both on core 0, then both on core 1,
# and so on (taskset): the fastest of each is kept.
#
# Settings (environment): LAMMPS_N (10000), LAMMPS_SHORT (64),
# LAMMPS_LONG (2048), LAMMPS_BIN (bin/ellipflow), LAMMPS_LMP (lmp),
# LAMMPS_OUT (bench/lammps.md).
set -eu
cd "$(dirname "$0")/.."
bin=${LAMMPS_BIN:-bin/ellipflow} lmp=${LAMMPS_LMP:-lmp} out=${LAMMPS_OUT:-bench/lammps.md}
n=${LAMMPS_N:-10000} short=${LAMMPS_SHORT:-64} long=${LAMMPS_LONG:-2048}
L=0.49 D=0.25 PHI=0.3 STEP=0.0009765625 SEED=20261215
[ -x "$bin" ] || { echo "bench/lammps.sh: $bin not found; run 'make'" >&2; exit 1; }
command -v "$lmp" >/dev/null || { echo "bench/lammps.sh: no '$lmp' (Debian: lammps; scripts/deps.sh bench)" >&2; exit 1; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ellipflow-lammps.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
export OMP_NUM_THREADS=1
key() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
best() { awk -v a="$1" -v b="$2" 'BEGIN { print (a < b ? a : b) }'; }
. bench/lattice_case.sh
mkcase "$n" "$short" 8 "$tmp/s.ini"
mkcase "$n" "$long" 8 "$tmp/l.ini"

side=$(awk -v n="$n" 'BEGIN { printf "%d", sqrt(n) + 0.5 }')
# area fraction 0.3 of ellipses of axes 2 x 1 sigma: 0.3 / (pi / 4 x 2) a sigma^2
cat >"$tmp/in.gb" <<LMP
units lj
dimension 2
atom_style ellipsoid
lattice sq $(awk 'BEGIN { printf "%.6f", 0.3 / (3.14159265358979 / 2) }')
region box block 0 $side 0 $side -0.5 0.5
create_box 1 box
create_atoms 1 box
set type 1 mass 1.0
set type 1 shape 2 1 1
set group all quat/random 18238
pair_style gayberne 1.0 3.0 1.0 2.83
pair_coeff 1 1 1.0 1.0 1 1 1 1 1 1
neighbor 0.57 bin
velocity all create 1.0 87287 loop geom
fix 1 all nve/asphere
fix 2 all langevin 1.0 1.0 1.0 48279 angmom 3.0
fix 3 all enforce2d
timestep 0.002
thermo 1000
run 200
run $long
LMP

ws=9e9 wl=9e9 lt=9e9
for rep in 1 2 3 4; do
  # both codes on the same core in a pass, the cores in turn (this host's two cores have differed by half)
  pin="taskset -c $(( (rep - 1) % $(nproc) ))"
  $pin "$bin" run "$tmp/s.ini" --threads 1 --quiet --out "$tmp/rs"
  ws=$(best "$ws" "$(key "$tmp/rs/run.ini" wall_time_s)")
  $pin "$bin" run "$tmp/l.ini" --threads 1 --quiet --out "$tmp/rl"
  wl=$(best "$wl" "$(key "$tmp/rl/run.ini" wall_time_s)")
  (cd "$tmp" && $pin "$lmp" -in in.gb -log none -screen screen.txt >/dev/null 2>&1) || { tail -n 5 "$tmp/screen.txt" >&2; exit 1; }
  t=$(awk '/^Loop time of/ { t = $4 } END { print t }' "$tmp/screen.txt")
  lt=$(best "$lt" "$t")
  neigh=$(awk '/^Ave neighs\/atom/ { v = $NF } END { print v }' "$tmp/screen.txt")
done
{
  echo "# ellipflow against LAMMPS, one core ($(date -u +%Y-%m-%d), \`sh bench/lammps.sh\`)"
  echo
  echo "ellipflow at commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); $("$lmp" -h 2>/dev/null | sed -n 's/^Large-scale Atomic\/Molecular Massively Parallel Simulator - *//p' | head -n 1)."
  echo "Load average (1, 5, 15 min) at the end: $(cut -d' ' -f1-3 /proc/loadavg). N = $n, one thread each, the fastest of four runs, two on each core."
  echo "ellipflow: baoab on bench/scale.sh's lattice (area fraction 0.3, l/d = 1.96, pairwise); LAMMPS: Gay-Berne"
  echo "ellipses of axes 2 x 1 sigma at area fraction 0.3, nve/asphere + langevin (angmom), enforce2d, cutoff 2.83 sigma"
  echo "and skin 0.57 sigma, the same neighbour reach as ellipflow's lists in units of the long axis."
  echo
  echo "| code | a step (ms) | particle-steps/s | neighbours a particle (half list) |"
  echo "| --- | ---: | ---: | ---: |"
  awk -v ws="$ws" -v wl="$wl" -v lt="$lt" -v m=$((long - short)) -v long="$long" -v n="$n" -v ng="$neigh" 'BEGIN {
    e = (wl - ws) / m; l = lt / long
    printf "| ellipflow baoab | %.3f | %.3g | (lists of reach 1.2 sqrt(2) l) |\n", 1e3 * e, n / e
    printf "| LAMMPS gayberne | %.3f | %.3g | %s |\n", 1e3 * l, n / l, ng
    printf "\nellipflow makes %.1f x the particle-steps of LAMMPS a second.\n", l / e }'
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "bench/lammps.sh: wrote $out" >&2
