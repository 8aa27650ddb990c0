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
# TAP, like tests/cli.sh.
set -u
plan=6 # the number of tests below: add a test, raise it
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
