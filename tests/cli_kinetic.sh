#!/bin/sh
# `ellipflow kinetic` (space = none): the steady orientation density of the
# reduced model in simple shear is the exact one (kinetic.ini's exact_l1)
# and its histogram is the particle model's within the particles' sampling
# error, in the regime where the reduction holds (gammabar = 50, B = 10,
# free particles); a flow that is not linear, bad [kinetic] keys and a
# case without rotational noise are refused with a message.  space = grid:
# in a periodic channel in shear the grid's histogram is space = none's to
# its angle cells' error; the paper's channel reaches its steady state with
# the mass kept to 1e-12, every output complete and consistent (the
# histogram's and the density's shares add to 1, ParaView's image has the
# grid's cells), and the frames' average runs; bad grid keys are refused
# and leave no output; limited faces and the lag keep the mass, and are
# refused where they do not apply.  With the mean field: the same bytes on 1 and 3
# threads, and the steady state by continuation is the path's where it is
# stable, while an unstable one it finds is left for the path.  TAP, like
# tests/cli.sh.
set -u
plan=24 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

awk 'BEGIN { srand(5); print "x,y,vx,vy,theta,omega"
             for (i = 0; i < 400; i++) printf "%d,%d,0,0,%.6f,0\n", (i % 20) * 2, int(i / 20) * 2 - 19, rand() * 3.14159265 }' \
    >"$tmp/init.csv"
cat >"$tmp/kin.ini" <<INI
[particles]
count = 400
initial = $tmp/init.csv
seed = 3
[model]
gammabar = 50
B = 10
gamma = 50
A = 0
eps0 = 0
[flow]
kind = shear
rate = 1.3
[time]
warmup = 20
duration = 100
fps = 10
[solver]
kind = baoab
step = 0.001
[output]
vtk = no
INI

key() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
"$bin" kinetic "$tmp/kin.ini" --quiet --out "$tmp/k" 2>"$tmp/err"
l1=$(key "$tmp/k/kinetic.ini" exact_l1)
sum=$(awk -F, 'NR > 1 { s += $3 } END { printf "%.15f", s }' "$tmp/k/kinetic_histogram.csv" 2>/dev/null)
# the reduced model of gammabar = 50, B = 10: Gamma = 100, drift factor 1/2,
# D_r = B^2 / (2 Gamma^2) = 0.005 (in shear the histogram barely depends on
# the drift's magnitude: a tumbling particle's density goes as 1/|v|)
if [ "$(key "$tmp/k/kinetic.ini" steady)" = yes ] && awk -v e="${l1:-1}" -v s="${sum:-0}" \
     -v g="$(key "$tmp/k/kinetic.ini" Gamma)" -v f="$(key "$tmp/k/kinetic.ini" drift_factor)" \
     -v d="$(key "$tmp/k/kinetic.ini" D_r)" \
     'BEGIN { exit !(e < 1e-10 && s > 1 - 1e-12 && s < 1 + 1e-12 && g == 100 && f == 0.5 && d > 0.005 - 1e-15 && d < 0.005 + 1e-15) }'; then
  ok "simple shear: Gamma 100, drift factor 1/2, D_r 0.005; the steady density is the exact one (exact_l1 $l1), its 18 shares add to 1"
else
  nok "kinetic steady state" "$(cat "$tmp/err") exact_l1 $l1, sum $sum"
fi

# the particles: two ensembles of 400 free particles over 100 s
"$bin" run "$tmp/kin.ini" --quiet --threads 1 --out "$tmp/p1" >/dev/null 2>"$tmp/err"
"$bin" run "$tmp/kin.ini" --quiet --threads 1 --set particles.seed=4 --out "$tmp/p2" >/dev/null 2>>"$tmp/err"
dist() { paste -d, "$1" "$2" | awk -F, -v a="$3" -v b="$4" 'NR > 1 { d = $a - $b; s += d < 0 ? -d : d } END { printf "%.5f", s }'; }
kp1=$(dist "$tmp/k/kinetic_histogram.csv" "$tmp/p1/histogram.csv" 3 7)
kp2=$(dist "$tmp/k/kinetic_histogram.csv" "$tmp/p2/histogram.csv" 3 7)
pp=$(dist "$tmp/p1/histogram.csv" "$tmp/p2/histogram.csv" 4 8)
if awk -v a="$kp1" -v b="$kp2" -v s="$pp" 'BEGIN { exit !(s > 0 && a < 1.5 * s && b < 1.5 * s) }'; then
  ok "the particle histograms lie within their own spread of the kinetic one (L1 $kp1 and $kp2; between the two ensembles $pp)"
else
  nok "kinetic vs particles" "$(cat "$tmp/err") L1 kinetic-particles $kp1 $kp2, particles-particles $pp"
fi

expect_error "a flow that is not linear is refused for space = none" "[kinetic] space = none needs a linear flow" \
  kinetic "$tmp/kin.ini" --set flow.kind=poiseuille --set flow.umax=1 --set flow.height=2
expect_error "[kinetic] modes = 1 is refused" "[kinetic] modes" kinetic "$tmp/kin.ini" --set kinetic.modes=1
expect_error "[kinetic] space = channel (not built) is refused with the spaces there are" "none" \
  kinetic "$tmp/kin.ini" --set kinetic.space=channel
expect_error "no rotational noise: no steady density, refused" "there is no steady density" \
  kinetic "$tmp/kin.ini" --set model.B=0
expect_error "a density the modes cannot resolve (no diffusion, 32 modes) is refused, not written" "the density goes negative" \
  kinetic "$tmp/kin.ini" --set flow.kind=extension --set flow.rate=1 --set model.B=0 --set kinetic.t_end=5 --set kinetic.modes=32

# ---- space = grid ----------------------------------------------------------
cat >"$tmp/pch.ini" <<INI
[particles]
count = 1
length = 0.49
width = 0.25
[model]
gammabar = 50
B = 10
gamma = 50
A = 0
[flow]
kind = shear
rate = 1.3
[domain]
kind = periodic-channel
xmin = 0
xmax = 3
ymin = 0
ymax = 3
[kinetic]
space = grid
dx = 1
angles = 144
INI
"$bin" kinetic "$tmp/pch.ini" --quiet --out "$tmp/g" 2>"$tmp/err"
"$bin" kinetic "$tmp/pch.ini" --quiet --set kinetic.space=none --out "$tmp/n" 2>>"$tmp/err"
gn=$(dist "$tmp/g/kinetic_histogram.csv" "$tmp/n/kinetic_histogram.csv" 3 6)
# test_kingrid: the angle cells' L1 error in this shear is 1.7e-3 at 144 angles
if [ "$(key "$tmp/g/kinetic.ini" steady)" = yes ] && awk -v d="${gn:-1}" 'BEGIN { exit !(d < 2e-3) }'; then
  ok "a periodic channel in shear: the grid's steady histogram is the homogeneous one's (L1 $gn at 144 angles)"
else
  nok "grid vs none in shear" "$(cat "$tmp/err") L1 $gn"
fi

ch="$(dirname "$0")/../cases/channel/channel.ini"
fast="--set model.gammabar=50 --set model.B=10 --set model.gamma=50 --set model.A=10 --set kinetic.space=grid --set kinetic.dx=0.25 --set kinetic.angles=18 --set kinetic.rtol=1e-6 --set kinetic.atol=1e-10"
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --quiet --out "$tmp/c" 2>"$tmp/err"
ci="$tmp/c/kinetic.ini"
hs=$(awk -F, 'NR > 1 { s += $3 } END { printf "%.15f", s }' "$tmp/c/kinetic_histogram.csv" 2>/dev/null)
ds=$(awk -F, 'NR > 1 { s += $6 } END { printf "%.15f", s }' "$tmp/c/kinetic_density.csv" 2>/dev/null)
if [ "$(key "$ci" steady)" = yes ] && awk -v m="$(key "$ci" mass_error)" -v r="$(key "$ci" moving_rate)" -v h="${hs:-0}"      -v d="${ds:-0}" -v lo="$(key "$ci" min_density)" -v md="$(key "$ci" mass_detection)"      'BEGIN { exit !(m < 1e-12 && r < 1e-8 && h > 1 - 1e-9 && h < 1 + 1e-9 && d > 1 - 1e-9 && d < 1 + 1e-9 && lo >= -1e-12 && md > 0 && md < 0.5) }'; then
  ok "the channel's steady state: mass error $(key "$ci" mass_error), $(key "$ci" moving_rate) of the mass moving per second, shares adding to 1, $(key "$ci" mass_detection) of it in Omega_H (the closed outlet's corner holds the rest: docs/kinetic.md)"
else
  nok "the channel's steady state" "$(cat "$tmp/err") $(grep -E 'mass_error|moving_rate|min_density' "$ci" 2>/dev/null) hist $hs density $ds"
fi

# the same bytes on 1 and 3 threads (each angle's banded solve, each
# line's, and the state vector's sums in a fixed order)
for t in 1 3; do
  # shellcheck disable=SC2086
  "$bin" kinetic "$ch" $fast --threads $t --quiet --out "$tmp/th$t" 2>>"$tmp/err"
  grep -v '^wall_time_s\|^lu_seconds' "$tmp/th$t/kinetic.ini" >"$tmp/th$t/ini" 2>/dev/null
done
why=""
for f in kinetic_histogram.csv kinetic_orientation.csv kinetic_density.csv kinetic_density.vtk ini; do
  cmp -s "$tmp/th1/$f" "$tmp/th3/$f" || why="$why $f"
done
if [ -z "$why" ] && [ -s "$tmp/th1/kinetic_density.csv" ]; then
  ok "space = grid writes the same bytes on 1 and 3 threads"
else
  nok "threads" "$(cat "$tmp/err") differ:$why"
fi

# ParaView's image: 116 x 20 cells, four arrays of them
if grep -q '^DIMENSIONS 117 21 1$' "$tmp/c/kinetic_density.vtk" 2>/dev/null && grep -q '^CELL_DATA 2320$' "$tmp/c/kinetic_density.vtk" \
   && [ "$(grep -c -E '^(SCALARS|VECTORS) ' "$tmp/c/kinetic_density.vtk")" = 4 ] \
   && [ "$(awk '/^SCALARS density/ { on = 1; getline; next } /^SCALARS fluid/ { on = 0 } on' "$tmp/c/kinetic_density.vtk" | wc -l)" = 2320 ]; then
  ok "kinetic_density.vtk: a 116 x 20 image with density, fluid, order and director on every cell"
else
  nok "kinetic_density.vtk" "$(head -8 "$tmp/c/kinetic_density.vtk" 2>&1)"
fi

# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --set kinetic.frames=yes --quiet --out "$tmp/cf" 2>"$tmp/err"
if [ "$(key "$tmp/cf/kinetic.ini" frames_averaged)" = 251 ] && awk -v m="$(key "$tmp/cf/kinetic.ini" mass_error)" 'BEGIN { exit !(m < 1e-12) }'; then
  ok "frames = yes: the density averaged over the case's 251 frames, mass error $(key "$tmp/cf/kinetic.ini" mass_error)"
else
  nok "frames = yes" "$(cat "$tmp/err") $(grep -E 'frames|mass_error' "$tmp/cf/kinetic.ini" 2>/dev/null)"
fi

# the average of two frames is the mean of the two states: frames at
# t = 1 and 1.04 s against the runs to t_end = 1 and 1.04 (CVODE's
# interpolant against its own stops: their tolerance apart)
two="--set time.warmup=1 --set time.duration=0.04 --set time.fps=25"
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast $two --set kinetic.frames=yes --quiet --out "$tmp/f2" 2>"$tmp/err"
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --set kinetic.t_end=1 --quiet --out "$tmp/t1" 2>>"$tmp/err"
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --set kinetic.t_end=1.04 --quiet --out "$tmp/t2" 2>>"$tmp/err"
fm=$(paste -d, "$tmp/f2/kinetic_histogram.csv" "$tmp/t1/kinetic_histogram.csv" "$tmp/t2/kinetic_histogram.csv" 2>/dev/null \
     | awk -F, 'NR > 1 { d = $3 - ($6 + $9) / 2; s += d < 0 ? -d : d; w += ($6 - $9 < 0 ? $9 - $6 : $6 - $9) } END { printf "%.3g %.3g", s, w }')
if [ "$(key "$tmp/f2/kinetic.ini" frames_averaged)" = 2 ] && echo "$fm" | awk '{ exit !($1 < 1e-5 && $2 > 100 * $1) }'; then
  ok "two frames average to the mean of the states at t = 1 and 1.04 s (L1 $(echo "$fm" | cut -d' ' -f1); the two states differ by $(echo "$fm" | cut -d' ' -f2))"
else
  nok "frames' average" "$(cat "$tmp/err") L1 and spread: $fm"
fi

# a bad cell size after a good run: refused, and the earlier result gone
# shellcheck disable=SC2086
if ! "$bin" kinetic "$ch" $fast --set kinetic.dx=0.3 --quiet --out "$tmp/c" 2>"$tmp/err" \
   && grep -q "kinetic.*dx.*does not divide the domain's width" "$tmp/err" && [ ! -e "$tmp/c/kinetic.ini" ] \
   && [ ! -e "$tmp/c/kinetic_density.csv" ]; then
  ok "dx = 0.3 (not dividing 29 cm) is refused naming the key, and the folder's earlier result is removed"
else
  nok "bad dx" "$(cat "$tmp/err"); $(ls "$tmp/c")"
fi
expect_error "frames = yes with space = none is refused" "frames = yes averages over the case's frames in space" \
  kinetic "$tmp/kin.ini" --set kinetic.frames=yes

# limited faces and the lag, over the first second (t1 above: sg, no lag):
# the mass kept, the lags a_t^2 / Gamma_t and a_r / Gamma recorded, and
# the histogram moved: the limiter takes back sg's numerical diffusion in
# angle, 0.057 in L1 at 18 angles (the lag alone: 0.003)
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --set kinetic.t_end=1 --set kinetic.flux=limited --set kinetic.lag=yes --quiet \
  --out "$tmp/lim" 2>"$tmp/err"
lim=$(paste -d, "$tmp/lim/kinetic_histogram.csv" "$tmp/t1/kinetic_histogram.csv" 2>/dev/null \
      | awk -F, 'NR > 1 { d = $3 - $6; s += d < 0 ? -d : d } END { printf "%.3g", s }')
if awk -v m="$(key "$tmp/lim/kinetic.ini" mass_error)" -v lt="$(key "$tmp/lim/kinetic.ini" lag_t)" \
       -v lr="$(key "$tmp/lim/kinetic.ini" lag_r)" -v d="${lim:-0}" \
       'BEGIN { exit !(m != "" && m < 1e-12 && lt == 0.0025 && lr == 0.005 && d > 0.01 && d < 0.2) }'; then
  ok "flux = limited, lag = yes: mass error $(key "$tmp/lim/kinetic.ini" mass_error), lag_t 0.0025 s, lag_r 0.005 s; the histogram at t = 1 s moves by $lim in L1"
else
  nok "limited and lag" "$(cat "$tmp/err") L1 $lim; $(grep -E 'mass_error|lag_' "$tmp/lim/kinetic.ini" 2>/dev/null)"
fi
# shellcheck disable=SC2086
expect_error "flux = limited to the steady state is refused naming the key" "flux = limited is for the density in space over time" \
  kinetic "$ch" $fast --set kinetic.flux=limited
expect_error "lag = yes with space = none is refused" "lag = yes is the lag behind a flow that varies in space" \
  kinetic "$tmp/kin.ini" --set kinetic.lag=yes

# ---- interactions ----------------------------------------------------------
# walls: the particle model's own ghosts (as many as a particle run's
# walls.csv lists), at eps0 wall_factor / N each, and the temperatures
# D / mobility equal to the particles' m <v^2> = m A^2 / (2 Gamma_t) and
# I <omega^2> = I B^2 / (2 Gamma): the force's drift is F / (m Gamma_t)
# shellcheck disable=SC2086
"$bin" kinetic "$ch" $fast --set kinetic.interactions=walls --set kinetic.t_end=0.5 --quiet --out "$tmp/w" 2>"$tmp/err"
"$bin" run "$ch" --set model.gammabar=50 --set model.B=10 --set model.gamma=50 --set model.A=10 --set time.warmup=0 \
    --set time.duration=0.04 --quiet --out "$tmp/wr" >/dev/null 2>>"$tmp/err"
wi="$tmp/w/kinetic.ini"
ng=$(($(wc -l <"$tmp/wr/walls.csv" 2>/dev/null || echo 1) - 1))
if [ "$(key "$wi" ghosts)" = "$ng" ] && awk -v e="$(key "$wi" ghost_eps)" -v kt="$(key "$wi" kT_t)" -v kr="$(key "$wi" kT_r)" \
     -v m="$(key "$wi" mass_error)" -v lo="$(key "$wi" min_density)" \
     'BEGIN { exit !(e == 1000 * 10 / 25 && kt > 0.97 * 100 / 200 * (1 - 1e-6) && kt < 0.97 * 100 / 200 * (1 + 1e-6) \
                     && kr > 0.25 * 100 / 200 * (1 - 1e-6) && kr < 0.25 * 100 / 200 * (1 + 1e-6) && m < 1e-12 && lo > -1e-12) }'; then
  ok "interactions = walls: the particle model's $ng ghosts at eps0 wall_factor / N = $(key "$wi" ghost_eps), kT_t = m A^2 / (2 Gamma_t) = $(key "$wi" kT_t), kT_r = I B^2 / (2 Gamma) = $(key "$wi" kT_r); mass error $(key "$wi" mass_error)"
else
  nok "interactions = walls" "$(cat "$tmp/err") ghosts $(key "$wi" ghosts) vs walls.csv $ng; $(grep -E 'ghost_eps|kT_|mass_error|min_density' "$wi" 2>/dev/null)"
fi

# the mean field (FFTs per angle pair, the nonlinear solve) on 1 and 3
# threads: the same bytes; the mass kept
mf="$(dirname "$0")/../cases/mean_field/mean_field.ini"
# a coarse grid and a strong field (eps0 10 times the case's): 0.2 s a solve
strong="--set model.eps0=5000 --set kinetic.dx=0.4 --set kinetic.angles=18 --set kinetic.t_end=3"
for t in 1 3; do
  # shellcheck disable=SC2086
  "$bin" kinetic "$mf" $strong --threads $t --quiet \
      --out "$tmp/mf$t" 2>>"$tmp/err"
  grep -v '^wall_time_s\|^lu_seconds' "$tmp/mf$t/kinetic.ini" >"$tmp/mf$t/ini" 2>/dev/null
done
why=""
for f in kinetic_histogram.csv kinetic_density.csv kinetic_density.vtk ini; do
  cmp -s "$tmp/mf1/$f" "$tmp/mf3/$f" || why="$why $f"
done
if [ -z "$why" ] && [ -s "$tmp/mf1/kinetic_density.csv" ] && awk -v m="$(key "$tmp/mf1/kinetic.ini" mass_error)" 'BEGIN { exit !(m < 1e-12) }'; then
  ok "interactions = yes (Kolmogorov flow, periodic): the same bytes on 1 and 3 threads, mass error $(key "$tmp/mf1/kinetic.ini" mass_error)"
else
  nok "interactions = yes" "$(cat "$tmp/err") differ:$why; $(grep mass_error "$tmp/mf1/kinetic.ini" 2>/dev/null)"
fi
# and it changes the density: the mean field against none
# shellcheck disable=SC2086
"$bin" kinetic "$mf" $strong --set kinetic.interactions=no \
    --quiet --out "$tmp/mf0" 2>>"$tmp/err"
dm=$(dist "$tmp/mf1/kinetic_histogram.csv" "$tmp/mf0/kinetic_histogram.csv" 3 6)
if awk -v d="${dm:-0}" 'BEGIN { exit !(d > 0.03) }'; then
  ok "the mean field moves the orientation histogram (L1 $dm from interactions = no)"
else
  nok "the mean field's effect" "$(cat "$tmp/err") L1 $dm"
fi
# the steady state with the mean field: the continuation (steady_solver =
# lu) reaches the path's steady state where it is stable (0.5 cm, 12
# angles); where it finds an unstable one (0.4 cm: perturbed, the state
# leaves it), its stability test sends the solve down CVODE's path, which
# ends in a stable one
distg() { paste -d, "$1" "$2" | awk -F, -v a="$3" -v b="$4" 'NR > 1 { d = $a - $b; s += d < 0 ? -d : d } END { printf "%.3g", s }'; }
for run in "0.5 lu" "0.5 path" "0.4 lu"; do
  # shellcheck disable=SC2086
  set -- $run
  "$bin" kinetic "$mf" --set model.eps0=5000 --set kinetic.dx="$1" --set kinetic.angles=12 \
      --set kinetic.steady_solver="$2" --quiet --out "$tmp/st_$1_$2" 2>>"$tmp/err"
done
si="$tmp/st_0.5_lu/kinetic.ini"
dl=$(distg "$tmp/st_0.5_lu/kinetic_histogram.csv" "$tmp/st_0.5_path/kinetic_histogram.csv" 3 6)
dd=$(distg "$tmp/st_0.5_lu/kinetic_density.csv" "$tmp/st_0.5_path/kinetic_density.csv" 6 12)
if [ -s "$tmp/st_0.5_path/kinetic_density.csv" ] && [ "$(key "$si" steps)" = 0 ] && [ "$(key "$si" continuation_steps)" -gt 0 ] 2>/dev/null \
   && awk -v h="${dl:-1}" -v d="${dd:-1}" -v g="$(key "$si" stability_growth)" -v m="$(key "$si" mass_error)" \
          -v lo="$(key "$si" min_density)" 'BEGIN { exit !(h < 1e-9 && d < 1e-9 && g < 1 && m < 1e-12 && lo >= 0) }'; then
  ok "the mean field's steady state by continuation ($(key "$si" continuation_steps) steps, no CVODE step): the path's to $dl (histogram) and $dd (density) in L1, stable (growth $(key "$si" stability_growth) < 1), mass error $(key "$si" mass_error)"
else
  nok "the continuation's steady state" "$(cat "$tmp/err") L1 $dl $dd; $(grep -E '^steps|continuation|stability|mass_error|min_density' "$si" 2>/dev/null)"
fi
ui="$tmp/st_0.4_lu/kinetic.ini"
if [ "$(key "$ui" steps)" -gt 0 ] 2>/dev/null \
   && awk -v c="$(key "$ui" continuation_growth)" -v g="$(key "$ui" stability_growth)" -v r="$(key "$ui" moving_rate)" \
          'BEGIN { exit !(c > 1.1 && g < 1 && r < 1e-10) }'; then
  ok "an unstable steady state found by continuation (growth $(key "$ui" continuation_growth) > 1) is left for CVODE's path, which ends in a stable one (growth $(key "$ui" stability_growth), moving rate $(key "$ui" moving_rate) /s)"
else
  nok "the stability test" "$(cat "$tmp/err") $(grep -E '^steps|continuation|stability|moving_rate' "$ui" 2>/dev/null)"
fi
expect_error "interactions with space = none are refused" "interactions = walls needs space = grid" \
  kinetic "$tmp/kin.ini" --set kinetic.interactions=walls
