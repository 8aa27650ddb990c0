#!/bin/sh
# The paper's experiment from one command (make run): the channel case, its
# observables against the shipped synthetic reference, the (gammabar, B) fit
# on the paper's grid, the film of the run, the motion fit against 8
# synthetic films, the figures, and a short summary.  Outputs in out/channel/.
set -eu
prog=${ELLIPFLOW:-bin/ellipflow}
case=cases/channel/channel.ini
ref=cases/channel/reference_synthetic.csv
out=out/channel
t0=$(date +%s)
mkdir -p "$out"
echo "== the channel case ($case)"
"$prog" run "$case" --out "$out"
"$prog" analyze "$out" --reference "$ref" | tee "$out/analyze.txt"
echo "== the fit on the paper's grid against $ref"
"$prog" fit "$case" --out "$out" | tee "$out/fit.txt"
echo "== figures"
sh scripts/figures.sh flow "$case" "$out/flow.png"
sh scripts/figures.sh snapshots "$out" "$case" "$out/snapshots.png"
sh scripts/figures.sh histogram "$out" "$ref" "$out/histogram.png"
sh scripts/figures.sh fit "$out" "$out/fit.png"
sh scripts/figures.sh residence "$out" "$out/residence.png"
echo "== the channel filmed by the synthetic camera, detected, tracked (docs/camera.md)"
film=$out/film
"$prog" render "$out" --camera cases/channel/camera.ini --out "$film"
"$prog" detect "$film/frames" --camera "$film/camera.ini" --case "$case" --out "$film"
"$prog" track "$film/detections.csv" --out "$film"
"$prog" film-check "$out" --detections "$film/detections.csv" --tracks "$film/tracks.csv" >"$film/film-check.ini"
e_film=$("$prog" analyze "$out" --reference "$film/detections.csv" | sed -n 's/.*(camera detections): e = \([0-9.]*\).*/\1/p')
REF_LABEL="the film (render, detect: ok particles in Omega_H), e = $e_film" \
  sh scripts/figures.sh histogram "$out" "$film/histogram.csv" "$out/film_histogram.png"
sh scripts/figures.sh detect "$film/frames" "$film/camera.ini" "$film/detections.csv" "$film/tracks.csv" "$out/film_detect.png"
echo "== the motion fit (docs/fit.md): 8 synthetic films at (0.36, 0.5), the grid extended past gammabar = 0.36"
sh scripts/make_films.sh 8 "$out/reference_films.csv"
mgrid="--set fit.gammabar=0.2,0.24,0.28,0.32,0.36,0.4,0.44 --set fit.truth=0.36,0.5"
# shellcheck disable=SC2086
"$prog" fit "$case" --reference "$out/reference_films.csv" --out "$out/motion_fit" $mgrid | tee "$out/motion_fit.txt"
sh scripts/figures.sh motion-fit "$out/motion_fit" "$out/motion_fit.png"
sh scripts/figures.sh motion-stats "$out/motion_fit" "$out/motion_stats.png"
"$prog" analyze "$out" --reference "$ref" --quiet # the run's own observables again, as above
t1=$(date +%s)
get() { awk -F' *= *' -v k="$1" '$1 == k {print $2; exit}' "$out/fit.ini"; }
echo
echo "== summary (reference: SYNTHETIC, made by the model at gammabar = 0.36, B = 0.5)"
num() { awk -v x="$1" 'BEGIN { printf "%.4g", x }'; }
echo "  best grid point   gammabar = $(get best_gammabar), B = $(get best_B): pooled e = $(num "$(get best_e_pooled)") +- $(num "$(get best_e_pooled_se)"), replica mean e = $(num "$(get best_e_mean)") +- $(num "$(get best_e_sem)")"
echo "  sigma             $(num "$(get best_sigma)") (reference $(num "$(get reference_sigma)")), e_sigma = $(num "$(get best_e_sigma)")"
echo "  consistent        $(get consistent_points) of 35 grid points within 2 s.e. of the best: gammabar in $(get consistent_gammabar), B in $(get consistent_B)"
if [ -n "$(get refined_gammabar)" ]; then
  echo "  refined           gammabar = $(num "$(get refined_gammabar)") +- $(num "$(get refined_gammabar_se)") (determined: $(get refined_gammabar_determined)), B = $(num "$(get refined_B)") +- $(num "$(get refined_B_se)") (determined: $(get refined_B_determined))"
fi
echo "  (the reference is 8 runs of the model: with it, the data leave gammabar open and bound B;"
echo "   docs/paper.md, 'The fit', shows what more data recover)"
echo "  the paper         gammabar = 0.36, B = 0.5, sigma = 0.987 against 0.997, e_sigma = 0.01"
mget() { sed -n "/^\[motion_fit\]/,\$s/^$1 = //p" "$out/motion_fit/fit.ini" | head -n 1; }
echo "  motion fit        8 films (the reference's runs, read as a camera would): gammabar = $(num "$(mget refined_gammabar)") +- $(num "$(mget refined_gammabar_se)") (determined: $(mget refined_gammabar_determined)),"
echo "                    B = $(num "$(mget refined_B)") +- $(num "$(mget refined_B_se)") (determined: $(mget refined_B_determined)); best grid point $(mget best_gammabar), $(mget best_B), $(mget consistent_points) of 49 consistent"
fc() { awk -F' *= *' -v k="$1" '$1 == k {print $2; exit}' "$film/film-check.ini"; }
echo "  the film          $(fc found) of $(fc isolated) isolated particles found, angle error $(num "$(fc theta_rms_deg)") deg RMS, centre $(num "$(fc centre_rms_cm)") cm;"
echo "                    tracks on the right particle $(fc right_particle_fraction); the film's histogram against the run's: e = $e_film"
echo "  figures           $out/{flow,snapshots,histogram,fit,residence,film_histogram,film_detect,motion_fit,motion_stats}.png"
echo "  time              $((t1 - t0)) s"
