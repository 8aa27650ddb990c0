#!/bin/sh
# `ellipflow kinetic` (space = none): the steady orientation density of the
# reduced model in simple shear is the exact one (kinetic.ini's exact_l1)
# and its histogram is the particle model's within the particles' sampling
# error, in the regime where the reduction holds (gammabar = 50, B = 10,
# free particles); a flow that is not linear, bad [kinetic] keys and a
# case without rotational noise are refused with a message.  TAP, like
# tests/cli.sh.
set -u
plan=7 # the number of tests below: add a test, raise it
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
