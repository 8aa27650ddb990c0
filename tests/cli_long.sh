#!/bin/sh
# The long tier (make test-long): the fit's calibration, measured over 24
# independent seed pairs on tests/data/fit_calib.ini at the truth
# (gammabar, B) = (0.6, 0.5).  Each pair: a reference pooled from 10 runs of
# the case (its '# runs = 10' line says so) on seeds no fit uses, and a fit
# on its own seed.  Checks, per parameter:
#   - coverage: the refined estimate within 2 of its standard errors of the
#     truth in at least 20 of 24 fits.  A calibrated 2-s.e. interval holds
#     the truth with probability 0.9545, so a correct fit fails this with
#     probability P(X <= 19 | 24, 0.9545) = 0.4 % (binomial);
#   - scale: the mean reported s.e. within 0.6 .. 1.6 times the spread (s.d.)
#     of the estimates across the 24 fits, so that an s.e. too large also
#     fails.  The spread is known to 1/sqrt(2 x 23) = 15 %: a calibrated s.e.
#     leaves the band with probability about 0.6 % (mostly below 0.6);
#   - claims: how often "determined" was claimed while the interval missed
#     the truth is printed (it must be rare: at most 1 of 24).
# Then small grids (issue 13), 12 references each, the same case: on a
# 3 x 3 grid the refinement block is the whole grid, so nothing may be
# claimed determined and each axis must say why; on a 5 x 5 grid the
# claims made must hold the truth within 2 s.e. as often as a calibrated
# interval does (0.9545: the count held must not be below what that
# gives with probability 0.005), and each estimate's interval must hold
# the truth in at least 9 of 12 fits (P(X <= 8 | 12, 0.9545) = 0.15 %).
# TAP, like tests/cli.sh.
set -u
plan=10 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

case=tests/data/fit_calib.ini
res="$tmp/res.csv"
: >"$res"
runs_ok=1
for k in $(seq 1 24); do
  for r in $(seq 1 10); do
    "$bin" run "$case" --quiet --out "$tmp/ref$k/$r" --set particles.seed=$((70000 + 100 * k + r)) >/dev/null 2>&1 \
      || runs_ok=0
  done
  { echo "# runs = 10"; echo "bin_lo_deg,bin_hi_deg,count"
    cat "$tmp/ref$k"/*/histogram.csv | awk -F, '$1 ~ /^[0-9]/ { c[$1] += $3; hi[$1] = $2 }
      END { for (b = 0; b < 180; b += 10) print b "," hi[b] "," c[b] }'; } >"$tmp/ref$k.csv"
  "$bin" fit "$case" --quiet --reference "$tmp/ref$k.csv" --out "$tmp/fit$k" --set particles.seed=$((900 + k)) \
    >/dev/null 2>&1 || runs_ok=0
  awk -F' *= *' '{ v[$1] = $2 } END { print v["refined_gammabar"], v["refined_gammabar_se"], v["refined_B"],
                   v["refined_B_se"], v["refined_gammabar_determined"], v["refined_B_determined"] }' \
    "$tmp/fit$k/fit.ini" >>"$res" 2>/dev/null || runs_ok=0
  rm -rf "$tmp/ref$k"
done
if [ $runs_ok = 1 ] && [ "$(wc -l <"$res")" -eq 24 ]; then ok "24 references and fits ran"; else nok "calibration runs" "$(cat "$res")"; fi

# stats COLUMN TRUTH: covered count, mean s.e., spread, wrong "determined"
stats() {
  awk -v c="$1" -v t="$2" '{ e = $c; s = $(c + 1); d = $(c == 1 ? 5 : 6); n++; m += e; m2 += e * e; ms += s
                             hit = (e - t) ^ 2 < 4 * s * s; cov += hit; wrong += (d == "yes" && !hit) }
         END { mean = m / n; sd = sqrt((m2 - n * mean * mean) / (n - 1))
               printf "%d %.4g %.4g %.4g %d\n", cov, ms / n, sd, mean, wrong }' "$res"
}
for p in "gammabar 1 0.6" "B 3 0.5"; do
  set -- $p
  st=$(stats "$2" "$3")
  set -- "$1" $st
  name=$1 cov=$2 se=$3 sd=$4 mean=$5 wrong=$6
  msg="$name: $cov of 24 within 2 s.e. of the truth; mean s.e. $se, spread $sd (mean estimate $mean); determined wrongly $wrong"
  if [ "$cov" -ge 20 ]; then ok "$msg"; else nok "$name coverage" "$msg"; fi
  if awk -v a="$se" -v b="$sd" 'BEGIN { exit !(a >= 0.6 * b && a <= 1.6 * b) }'; then ok "$name: s.e. / spread = $se / $sd in [0.6, 1.6]"; else nok "$name s.e. scale" "$msg"; fi
done
w=$(awk '($5 == "yes" && ($1 - 0.6) ^ 2 >= 4 * $2 * $2) || ($6 == "yes" && ($3 - 0.5) ^ 2 >= 4 * $4 * $4) { n++ } END { print n + 0 }' "$res")
if [ "$w" -le 1 ]; then ok "\"determined\" claimed with an interval that misses the truth in $w of 24 fits"; else nok "wrong determined claims: $w" "$(cat "$res")"; fi

# ---- small grids ----------------------------------------------------------
small="$tmp/small.csv"
: >"$small"
runs_ok=1
for k in $(seq 1 12); do
  for r in $(seq 1 10); do
    "$bin" run "$case" --quiet --out "$tmp/sref$k/$r" --set particles.seed=$((80000 + 100 * k + r)) >/dev/null 2>&1 \
      || runs_ok=0
  done
  { echo "# runs = 10"; echo "bin_lo_deg,bin_hi_deg,count"
    cat "$tmp/sref$k"/*/histogram.csv | awk -F, '$1 ~ /^[0-9]/ { c[$1] += $3; hi[$1] = $2 }
      END { for (b = 0; b < 180; b += 10) print b "," hi[b] "," c[b] }'; } >"$tmp/sref$k.csv"
  for g in 3 5; do
    if [ $g = 3 ]; then sg="0.3, 0.6, 1.2" sb="0.2, 0.5, 0.8"; else sg="0.4, 0.5, 0.6, 0.7, 0.8" sb="0.3, 0.4, 0.5, 0.6, 0.7"; fi
    "$bin" fit "$case" --quiet --reference "$tmp/sref$k.csv" --out "$tmp/sfit$g-$k" --set particles.seed=$((950 + k)) \
      --set "fit.gammabar=$sg" --set "fit.B=$sb" >/dev/null 2>&1 || runs_ok=0
    # grid, estimate, s.e., determined and whether a reason is given, for each axis
    awk -F' *= *' -v g=$g '{ v[$1] = $2 } END { print g, v["refined_gammabar"], v["refined_gammabar_se"],
          v["refined_gammabar_determined"], (v["refined_gammabar_why"] != ""), v["refined_B"], v["refined_B_se"],
          v["refined_B_determined"], (v["refined_B_why"] != "") }' "$tmp/sfit$g-$k/fit.ini" >>"$small" 2>/dev/null \
      || runs_ok=0
  done
  rm -rf "$tmp/sref$k"
done
if [ $runs_ok = 1 ] && [ "$(wc -l <"$small")" -eq 24 ]; then ok "12 references, each fitted on a 3 x 3 and a 5 x 5 grid"; else nok "small-grid runs" "$(cat "$small")"; fi
# per grid and axis: claims, claims that held the truth, intervals that held it
summary=$(awk '{ for (a = 0; a < 2; a++) { c = 2 + 4 * a; t = a ? 0.5 : 0.6; key = $1 "x" $1 (a ? " B" : " gammabar")
                   hit = ($c - t) ^ 2 < 4 * $(c + 1) * $(c + 1); n[key]++; cov[key] += hit
                   if ($(c + 2) == "yes") { cl[key]++; held[key] += hit } else why[key] += $(c + 3)
                   mean[key] += $c } }
       END { for (k in n) printf "%s: %d of %d intervals hold the truth (mean estimate %.3f), %d claimed determined, %d of them held, %d not claimed with a reason;\n",
                               k, cov[k], n[k], mean[k] / n[k], cl[k], held[k], why[k] }' "$small" | sort)
three=$(awk '$1 == 3 && ($4 == "yes" || $8 == "yes" || $5 != 1 || $9 != 1) { n++ } END { print n + 0 }' "$small")
if [ "$three" -eq 0 ]; then ok "3 x 3: no axis claimed determined in 12 fits, each says why ($(echo "$summary" | grep '^3x3' | tr '\n' ' '))"
else nok "3 x 3 claims" "$summary"; fi
# claims on 5 x 5 that held: at least the binomial 0.5 % quantile of the claims made
claims_ok=$(awk '$1 == 5 { for (a = 0; a < 2; a++) { c = 2 + 4 * a; t = a ? 0.5 : 0.6
                   if ($(c + 2) == "yes") { d++; h += ($c - t) ^ 2 < 4 * $(c + 1) * $(c + 1) } } }
       END { p = 0.9545; cdf = 0; for (x = 0; x <= h; x++) { b = 1; for (i = 0; i < x; i++) b *= (d - i) / (i + 1)
                                                              cdf += b * p ^ x * (1 - p) ^ (d - x) }
             print (d == 0 || cdf >= 0.005) ? "yes" : "no", d + 0, h + 0 }' "$small")
set -- $claims_ok
if [ "$1" = yes ]; then ok "5 x 5: $3 of $2 \"determined\" claims held the truth within 2 s.e. (as often as a calibrated interval does)"
else nok "5 x 5 claims: $3 of $2 held" "$summary"; fi
cov5=$(awk '$1 == 5 { g += ($2 - 0.6) ^ 2 < 4 * $3 * $3; b += ($6 - 0.5) ^ 2 < 4 * $7 * $7 } END { print (g >= 9 && b >= 9) ? "yes" : "no", g + 0, b + 0 }' "$small")
set -- $cov5
if [ "$1" = yes ]; then ok "5 x 5: the 2 s.e. interval holds the truth in $2 (gammabar) and $3 (B) of 12 fits"
else nok "5 x 5 coverage" "$summary"; fi
printf '%s\n' "$summary" | sed 's/^/# /'
