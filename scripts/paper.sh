#!/bin/sh
# The paper's experiment from one command (make run): the channel case, its
# observables against the shipped synthetic reference, the (gammabar, B) fit
# on the paper's grid, the figures, and a short summary.  Outputs in out/channel/.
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
t1=$(date +%s)
get() { awk -F' *= *' -v k="$1" '$1 == k {print $2; exit}' "$out/fit.ini"; }
echo
echo "== summary (reference: SYNTHETIC, made by the model at gammabar = 0.36, B = 0.5)"
echo "  best grid point   gammabar = $(get best_gammabar), B = $(get best_B): pooled e = $(get best_e_pooled) +- $(get best_e_pooled_se), replica mean e = $(get best_e_mean) +- $(get best_e_sem)"
echo "  sigma             $(get best_sigma) (reference $(get reference_sigma)), e_sigma = $(get best_e_sigma)"
echo "  consistent        $(get consistent_points) of 35 grid points within 2 s.e. of the best: gammabar in [$(get consistent_gammabar)], B in [$(get consistent_B)]"
if [ -n "$(get refined_gammabar)" ]; then
  echo "  refined           gammabar = $(get refined_gammabar) +- $(get refined_gammabar_se) (determined: $(get refined_gammabar_determined)), B = $(get refined_B) +- $(get refined_B_se) (determined: $(get refined_B_determined))"
fi
echo "  (docs/paper.md: in this flow the histogram pins B down far better than gammabar)"
echo "  the paper         gammabar = 0.36, B = 0.5, sigma = 0.987 against 0.997, e_sigma = 0.01"
echo "  figures           $out/{flow,snapshots,histogram,fit,residence}.png"
echo "  time              $((t1 - t0)) s"
