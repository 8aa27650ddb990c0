#!/bin/sh
# The motion fit end to end on a small sheared box (tests/data/fit_box.ini, 30 s runs):
# a reference of 10 runs at (gammabar, B) = (0.6, 0.5) pooled as films, the
# fit's best point and refined estimate against it, its files, threads, a
# translation axis, the simulated camera error, analyze's motion.csv, and
# every bad input.  TAP, as tests/cli.sh.
set -u
plan=17 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

here=$(cd "$(dirname "$0")/.." && pwd)
val() { sed -n "/^\[motion_fit\]/,\$s/^$1 = //p" "$2" | head -n 1; }
# the box of tests/data/fit_box.ini with 30 s runs; the reference's worth
# from its films' length (10 films of 30.2 s: 10.07 runs)
fitcase="$tmp/box.ini"
sed -e 's/^duration = 60$/duration = 30/' -e 's/^reference_runs = 10 .*$/reference_runs = 0\nrefine_replicas = 0/' \
  "$here/tests/data/fit_box.ini" >"$fitcase"

# the reference: 10 runs of the case on seeds no fit uses, as the films of
# one tracks file (film,t,track,x,y,theta)
echo "film,t,track,x,y,theta" >"$tmp/ref.csv"
s=0
while [ $s -lt 10 ]; do
  "$bin" run "$fitcase" --quiet --out "$tmp/r$s" --set particles.seed=$((31337 + s)) >/dev/null
  awk -F, -v f=$s 'NR > 1 {print f "," $1 "," $2 "," $3 "," $4 "," $7}' "$tmp/r$s/frames.csv" >>"$tmp/ref.csv"
  s=$((s + 1))
done

if "$bin" fit "$fitcase" --quiet --reference "$tmp/ref.csv" --out "$tmp/fit" >"$tmp/fit.txt" 2>&1; then
  f="$tmp/fit/fit.ini"
  if [ "$(val motion_fit "$f")" = yes ] && [ "$(val best_gammabar "$f")" = 0.6 ] && [ "$(val best_B "$f")" = 0.5 ] \
     && [ "$(val statistics "$f")" = 27 ] && [ "$(val reference_runs "$f")" = 10.07 ]; then
    ok "the motion fit's best point is the reference's (0.6, 0.5), from 27 statistics of 10 films (10.07 runs)"
  else nok "motion fit best point" "$(sed -n '/motion_fit/,$p' "$f")"; fi
  zg=$(val truth_z_gammabar "$f") zb=$(val truth_z_B "$f")
  if awk -v a="$zg" -v b="$zb" 'BEGIN { exit !(a != "" && b != "" && a * a < 4 && b * b < 4) }'; then
    ok "its refined gammabar and B lie within 2 bootstrap standard errors of the truth (z = $zg, $zb)"
  else nok "motion fit truth" "$(sed -n '/motion_fit/,$p' "$f")"; fi
  if [ "$(($(wc -l <"$tmp/fit/fit_motion.csv") - 1))" -eq 9 ] && head -1 "$tmp/fit/fit_motion.csv" | grep -q '^gammabar,B,D,z,consistent$' \
     && [ "$(($(wc -l <"$tmp/fit/motion_stats.csv") - 1))" -eq 27 ] && grep -q '^relaxation_g,relaxation,1,' "$tmp/fit/motion_stats.csv" \
     && grep -q '^refined_B_determined = no$' "$f" && grep -q '^refined_B_why = the grid has no value beyond' "$f"; then
    ok "fit_motion.csv has a row per point, motion_stats.csv one per statistic; a 3-value axis is never 'determined'"
  else nok "motion fit files" "$(head -3 "$tmp/fit/fit_motion.csv") $(grep refined_B "$f")"; fi
else
  nok "motion fit" "$(cat "$tmp/fit.txt")"; nok "motion fit truth" "no fit"; nok "motion fit files" "no fit"
fi

# threads: a 1 x 3 grid of 4 replicas and a second stage of 3 more at each, on 1 and on 3 threads,
# through a simulated camera (its noise from each replica's own stream)
small="--set fit.gammabar=0.6 --set fit.B=0.25,0.5,0.75 --set fit.replicas=4 --set fit.refine_replicas=3"
small="$small --set fit.angle_error=2 --set fit.position_error=0.005"
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet --threads 1 $small --reference "$tmp/ref.csv" --out "$tmp/t1" >/dev/null 2>&1
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet --threads 3 $small --reference "$tmp/ref.csv" --out "$tmp/t3" >/dev/null 2>&1
if [ -s "$tmp/t1/fit_motion.csv" ] && cmp -s "$tmp/t1/fit.ini" "$tmp/t3/fit.ini" && cmp -s "$tmp/t1/fit_motion.csv" "$tmp/t3/fit_motion.csv" \
   && cmp -s "$tmp/t1/motion_stats.csv" "$tmp/t3/motion_stats.csv" && grep -q '^second_stage_runs = 9$' "$tmp/t1/fit.ini"; then
  ok "the motion fit's files, its second stage's and its camera noise included (9 runs), do not depend on the number of threads (1 and 3)"
else nok "motion fit threads" "$(diff "$tmp/t1/fit.ini" "$tmp/t3/fit.ini" | head -5)"; fi

# a translation axis: gamma alone (gammabar, B fixed); no histogram fit then
if "$bin" fit "$fitcase" --quiet --reference "$tmp/ref.csv" --out "$tmp/tg" --set fit.gammabar=0.6 --set fit.B=0.5 \
     --set fit.gamma=0.05,0.115,0.3 --set fit.replicas=4 --set fit.truth=0.6,0.5,0.115 >"$tmp/tg.txt" 2>&1 \
   && grep -q '^histogram_fit = no' "$tmp/tg/fit.ini" && [ "$(val best_gamma "$tmp/tg/fit.ini")" = 0.115 ] \
   && grep -q '^refined_gamma_se = ' "$tmp/tg/fit.ini" && [ ! -e "$tmp/tg/fit.csv" ]; then
  ok "[fit] gamma as the one axis: the motion fit alone, best at the reference's gamma = 0.115"
else nok "gamma axis" "$(cat "$tmp/tg.txt") $(cat "$tmp/tg/fit.ini" 2>/dev/null)"; fi

# the simulated camera: 5 degrees of angle error on the replicas adds 2 sd^2 / h^2 to the
# measured omega's variance (h = stride / fps = 0.4 s), compared at the same best point (gamma
# changes omega by 3 % between 0.1 and 0.115, so its grid has a far second value)
cam="--set fit.gammabar=0.6 --set fit.B=0.5 --set fit.gamma=0.115,0.3 --set fit.replicas=4 --set fit.truth=0.6,0.5,0.115"
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet $cam --reference "$tmp/ref.csv" --out "$tmp/c0" >/dev/null 2>&1
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet $cam --set fit.angle_error=5 --reference "$tmp/ref.csv" --out "$tmp/c5" >"$tmp/c5.txt" 2>&1
sd0=$(awk -F, '$1 == "omega_sd" { print $5 }' "$tmp/c0/motion_stats.csv" 2>/dev/null)
sd5=$(awk -F, '$1 == "omega_sd" { print $5 }' "$tmp/c5/motion_stats.csv" 2>/dev/null)
if [ -n "$sd0" ] && [ -n "$sd5" ] && grep -q '^camera_angle_error = 5$' "$tmp/c5/fit.ini" \
   && [ "$(val best_gamma "$tmp/c0/fit.ini")" = 0.115 ] && [ "$(val best_gamma "$tmp/c5/fit.ini")" = 0.115 ] \
   && awk -v a="$sd0" -v b="$sd5" 'BEGIN { e = 5 * atan2(0, -1) / 180; w = sqrt(a * a + 2 * e * e / 0.16); exit !(b > 0.99 * w && b < 1.01 * w) }'; then
  ok "[fit] angle_error = 5 degrees widens the replicas' measured omega by its exact share ($sd0 to $sd5 rad/s)"
else nok "camera error" "$sd0 $sd5 $(cat "$tmp/c5.txt")"; fi

# a film of that camera: the reference's angles with 5 degrees of Gaussian error (awk's seeded
# generator).  Fitted as if exact, no replica can match it (B pushed to the grid's top, D in the
# thousands for 27 statistics); with [fit] angle_error = 5 the truth comes back with D near 27
awk -F, -v OFS=, 'BEGIN { srand(5); pi = atan2(0, -1) } NR == 1 { print; next }
  { z = sqrt(-2 * log(1 - rand())) * cos(2 * pi * rand()); $6 += z * 5 * pi / 180; print }' "$tmp/ref.csv" >"$tmp/ref5.csv"
grid="--set fit.gammabar=0.3,0.6,1.2 --set fit.B=0.25,0.5,0.75 --set fit.replicas=4"
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet $grid --reference "$tmp/ref5.csv" --out "$tmp/e0" >/dev/null 2>&1
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet $grid --set fit.angle_error=5 --reference "$tmp/ref5.csv" --out "$tmp/e5" >/dev/null 2>&1
d0=$(val best_D "$tmp/e0/fit.ini" 2>/dev/null) d5=$(val best_D "$tmp/e5/fit.ini" 2>/dev/null)
if [ "$(val best_B "$tmp/e0/fit.ini")" = 0.75 ] && [ "$(val best_gammabar "$tmp/e5/fit.ini")" = 0.6 ] \
   && [ "$(val best_B "$tmp/e5/fit.ini")" = 0.5 ] && awk -v a="$d0" -v b="$d5" 'BEGIN { exit !(a > 1000 && b < 60) }'; then
  ok "a film with 5 degrees of angle error: read as exact, best B = 0.75 at D = $d0; with [fit] angle_error = 5, (0.6, 0.5) at D = $d5"
else nok "noisy film" "e0: $(val best_B "$tmp/e0/fit.ini") $d0; e5: $(val best_gammabar "$tmp/e5/fit.ini") $(val best_B "$tmp/e5/fit.ini") $d5"; fi

# [fit] regions: each region's statistics their own set; the box's lower half and its walls
# layer beside the whole (a walls row is the same statistic over fewer samples)
# shellcheck disable=SC2086
"$bin" fit "$fitcase" --quiet $cam --set fit.regions=detection,lower,walls --reference "$tmp/ref.csv" --out "$tmp/rg" >"$tmp/rg.txt" 2>&1
if [ "$(val regions "$tmp/rg/fit.ini")" = "detection, lower, walls" ] && [ "$(($(wc -l <"$tmp/rg/motion_stats.csv") - 1))" -eq 81 ] \
   && grep -q '^lower.omega_sd,omega,1,' "$tmp/rg/motion_stats.csv" && grep -q '^walls.slip_along_sd,slip,1,' "$tmp/rg/motion_stats.csv" \
   && [ "$(val statistics "$tmp/rg/fit.ini")" -gt 54 ]; then
  ok "[fit] regions = detection, lower, walls: 81 statistics in motion_stats.csv, $(val statistics "$tmp/rg/fit.ini") of them used"
else nok "regions" "$(cat "$tmp/rg.txt") $(head -3 "$tmp/rg/motion_stats.csv" 2>&1)"; fi

# analyze: the motion statistics of a run as a camera sees them
if "$bin" analyze "$tmp/r0" >/dev/null 2>&1 && [ "$(($(wc -l <"$tmp/r0/motion.csv") - 1))" -eq 27 ] \
   && head -1 "$tmp/r0/motion.csv" | grep -q '^statistic,family,value$'; then
  ok "analyze writes motion.csv: 27 statistics"
else nok "analyze motion.csv" "$(head -3 "$tmp/r0/motion.csv" 2>&1)"; fi

# bad input
expect_error "gamma fitted against a histogram" "needs the motion statistics of a tracks reference" \
  fit "$fitcase" --reference "$tmp/r0/histogram.csv" --set fit.gamma=0.1,0.2 --set fit.truth=0.6,0.5,0.1
expect_error "an unknown region" "fit.regions: unknown region 'middle' (expected some of detection, upper, lower, walls)" \
  fit "$fitcase" --reference "$tmp/ref.csv" --set fit.regions=upper,middle
expect_error "the walls region of a domain without walls" "fit.regions: walls needs a domain with walls, and [domain] kind = periodic has none" \
  fit "$here/cases/mean_field/mean_field.ini" --reference "$tmp/ref.csv" --set fit.regions=walls --set fit.gammabar=0.3,0.6
expect_error "an unknown observable" "fit.observables: unknown observable 'spin'" \
  fit "$fitcase" --reference "$tmp/ref.csv" --set fit.observables=omega,spin
expect_error "[fit] truth with too few values" "expected 3 values, one per [fit] axis (gammabar, B, gamma), got 2" \
  fit "$fitcase" --reference "$tmp/ref.csv" --set fit.gamma=0.1,0.2 --set fit.truth=0.6,0.5
{ cat "$tmp/ref.csv"; echo "far,2,0,100,100,0"; echo "far,2.2,0,100.1,100,0.1"; } >"$tmp/far.csv"
expect_error "a film outside the detection region" "film 11 (in order of appearance) has no track point in the detection region" \
  fit "$fitcase" --reference "$tmp/far.csv"
awk -F, 'NR == 1 || $1 == 0 { print }' "$tmp/ref.csv" | awk -F, 'BEGIN { OFS = "," } NR > 1 { $2 = $2 * 1.5 } { print }' >"$tmp/slow.csv"
expect_error "a film whose frame interval the case cannot sample" "the film's frame interval 0.3 s is not a whole multiple" \
  fit "$fitcase" --reference "$tmp/slow.csv"
{ cat "$tmp/ref.csv"; echo "0,2,99,1,1,0"; } >"$tmp/lone.csv"
expect_error "a track with one point" "lone.csv:$(($(wc -l <"$tmp/ref.csv") + 1)): track 99 has one point" \
  fit "$fitcase" --reference "$tmp/lone.csv"


