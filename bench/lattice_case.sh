# bench/lattice_case.sh — sourced by bench/scale.sh and bench/decomp.sh:
# mkcase N STEPS ASPECT FILE writes the lattice case (bench/lattice.awk:
# area fraction PHI, l = L, d = D, seed SEED) in a walled box ASPECT times
# wider than high, shear 1.3 1/s, baoab at STEP for STEPS steps, B = 0.5,
# pairwise coupling at eps0 = 0.1, one frame at the start and one at the end.
# The caller sets L, D, PHI, STEP and SEED.
mkcase() {
  n=$1 steps=$2 aspect=$3 ini=$4
  box=$(awk -v n="$n" -v l=$L -v d=$D -v phi=$PHI -v aspect="$aspect" -v seed=$SEED \
            -v csv="$ini.csv" -f bench/lattice.awk)
  # shellcheck disable=SC2086 # "xmin xmax ymin ymax nx ny"
  set -- $box
  dur=$(awk -v s="$steps" -v h=$STEP 'BEGIN { printf "%.10g", s * h }')
  cat >"$ini" <<EOF
[particles]
initial = $(basename "$ini").csv
length = $L
width = $D
seed = $SEED
[model]
B = 0.5
eps0 = 0.1
coupling = pairwise
[flow]
kind = shear
rate = 1.3
[domain]
kind = box
xmin = $1
xmax = $2
ymin = $3
ymax = $4
[time]
warmup = 0
duration = $dur
fps = $(awk -v t="$dur" 'BEGIN { printf "%.17g", 1 / t }')
[solver]
kind = baoab
step = $STEP
[output]
vtk = no
EOF
}

