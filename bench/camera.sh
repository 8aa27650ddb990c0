#!/bin/sh
# bench/camera.sh — the camera pipeline's speed and accuracy, written to
# bench/camera.md (through a temporary file and mv).  `make bench` runs it
# after bench/run.sh; it can be run by hand after `make`.
#   - speed: detect on the paper's channel filmed at 40 px/cm (251 frames of
#     1160 x 200 px, the whole command: decoding, median background,
#     threshold, detection, writing), best of 3; track on 1e5 synthetic
#     detections (1000 frames of 100 particles), best of 3;
#   - accuracy: the same run filmed at 10, 20, 40 and 80 px/cm, blur 0, 1
#     and 2 px, without noise and with 6 grey levels (20 % illumination
#     gradient throughout), measured by film-check against frames.csv; the
#     figure docs/figures/camera_accuracy.png (CAMERA_FIG).
# Settings: CAMERA_BIN (default bin/ellipflow), CAMERA_OUT (bench/camera.md).
set -eu
cd "$(dirname "$0")/.."
bin=${CAMERA_BIN:-bin/ellipflow}
out=${CAMERA_OUT:-bench/camera.md}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

best() { # best of 3 wall times of a command, seconds
  b=""
  for k in 1 2 3; do
    t0=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    t1=$(date +%s.%N)
    b=$(awk -v a="$t0" -v c="$t1" -v b="$b" 'BEGIN { t = c - a; print (b == "" || t < b) ? t : b }')
  done
  echo "$b"
}
cam() { # scale blur noise -> camera file
  printf '[camera]\nscale = %s\nt0 = 5\nfps = 25\nblur = %s\n[render]\nnoise = %s\nillumination = 0.2\n' "$1" "$2" "$3" >"$tmp/cam.ini"
}

"$bin" run cases/channel/channel.ini --quiet --out "$tmp/chan"
cam 40 1 6
"$bin" render "$tmp/chan" --camera "$tmp/cam.ini" --out "$tmp/film" --quiet
td=$(best "$bin" detect "$tmp/film/frames" --camera "$tmp/film/camera.ini" --out "$tmp/det")
# 1e5 detections: 100 particles on a lattice drifting at 1 to 2 cm/s, turning, 1000 frames at 25 fps
awk 'BEGIN { print "frame,t,x,y,theta,major,minor,area_px,flag"
             for (f = 0; f < 1000; f++) for (p = 0; p < 100; p++) {
               t = f / 25; x = (p % 10) * 3 + (1 + (p % 7) / 7) * t; y = int(p / 10) * 1.5 + 0.2 * sin(t + p)
               th = 0.3 * p + 0.8 * t; th -= 3.14159265358979 * int(th / 3.14159265358979)
               printf "%d,%.10g,%.8g,%.8g,%.8g,0.49,0.25,140,ok\n", f, t, x, y, th } }' >"$tmp/many.csv"
tt=$(best "$bin" track "$tmp/many.csv" --out "$tmp/trk")
"$bin" track "$tmp/many.csv" --out "$tmp/trk" --quiet
ntr=$(sed -n 's/^tracks = //p' "$tmp/trk/tracks.ini")

{
  echo "# Camera pipeline benchmarks"
  echo
  echo "Written by \`make bench\` (bench/camera.sh) on $(date -u '+%Y-%m-%d %H:%M UTC'); rerun it rather than edit."
  echo "ellipflow at commit $(git rev-parse --short HEAD 2>/dev/null || echo unknown); one core, $(nproc) on the machine."
  echo
  echo "## Speed"
  echo
  echo "| command | work | best of 3 | rate |"
  echo "|---|---|---|---|"
  awk -v t="$td" 'BEGIN { printf "| detect | 251 frames of 1160 x 200 px (PNG, 8 bit) | %.3f s | %.0f frames/s |\n", t, 251 / t }'
  awk -v t="$tt" -v n="$ntr" 'BEGIN { printf "| track | 100,000 detections, 1000 frames (%s tracks made, 100 expected) | %.3f s | %.2g detections/s |\n", n, t, 1e5 / t }'
  echo
  echo "detect is the whole command: decoding every frame, the median of 25 of them, Otsu's threshold, the"
  echo "detection and writing detections.csv; PNG decoding (libpng, zlib) is about a third of it."
  echo
  echo "## Accuracy against resolution, blur and noise"
  echo
  echo "The paper's channel case (25 particles, l = 0.49, d = 0.25 cm, 251 frames) filmed by \`render\` with a"
  echo "20 % illumination gradient, detected with \`--case\`, and measured by \`film-check\` against frames.csv."
  echo "Semi-axes in px: l/2 x scale. Errors are RMS over the isolated particles found."
  echo
  echo "| px/cm | semi-axis px | blur px | noise | found | false ok | angle error deg | centre error cm | centre error px |"
  echo "|---|---|---|---|---|---|---|---|---|"
  for s in 10 20 40 80; do
    for b in 0 1 2; do
      for nz in 0 6; do
        cam "$s" "$b" "$nz"
        "$bin" render "$tmp/chan" --camera "$tmp/cam.ini" --out "$tmp/f" --quiet
        if "$bin" detect "$tmp/f/frames" --camera "$tmp/f/camera.ini" --case cases/channel/channel.ini --out "$tmp/f" --quiet 2>/dev/null; then
          "$bin" film-check "$tmp/chan" --detections "$tmp/f/detections.csv" >"$tmp/c.ini"
          awk -F' = ' -v s="$s" -v b="$b" -v nz="$nz" -v dat="$tmp/acc_b${b}_n${nz}.dat" '{ v[$1] = $2 }
            END { printf "| %s | %.2f | %s | %s | %.4f | %.4f | %.4f | %.6f | %.3f |\n", s, 0.245 * s, b, nz,
                    v["found_fraction"], v["ok_false_fraction"], v["theta_rms_deg"], v["centre_rms_cm"], v["centre_rms_cm"] * s
                  printf "%.2f %s %.5f %s\n", 0.245 * s, v["theta_rms_deg"], v["centre_rms_cm"] * s, v["found_fraction"] >>dat }' "$tmp/c.ini"
        else
          echo "| $s | | $b | $nz | detect failed | | | | |"
        fi
      done
    done
  done
  echo
  echo "Without noise the angle error is the pixel grid's: it falls as about (semi-axis px)^-1.5 to ^-2.4"
  echo "from 10 to 80 px/cm. With noise, the moments' noise dominates from 40 px/cm down. At 10 px/cm a"
  echo "particle is 4.9 x 2.5 px and a blur of 1 to 2 px smears it into its neighbours: such films are"
  echo "beyond what the moment method (or any other) can measure to a degree."
} >"$tmp/camera.md"
mv "$tmp/camera.md" "$out"
# the figure: angle and centre errors against the semi-axis in px (log-log), a -1.5 slope for scale
fig=${CAMERA_FIG:-docs/figures/camera_accuracy.png}
if command -v gnuplot >/dev/null; then
  plots="" cplots=""
  for b in 0 1 2; do for nz in 0 6; do
    f="$tmp/acc_b${b}_n${nz}.dat"; [ -s "$f" ] || continue
    style=$([ "$nz" = 0 ] && echo "dt 2" || echo "dt 1")
    plots="$plots${plots:+, }\"$f\" using 1:2 with linespoints pt 7 lw 2 $style lc $((b + 1)) title \"blur $b px, noise $nz\""
    cplots="$cplots${cplots:+, }\"$f\" using 1:3 with linespoints pt 7 lw 2 $style lc $((b + 1)) title \"blur $b px, noise $nz\""
  done; done
  gnuplot <<EOP
set terminal pngcairo noenhanced size 1200,520 font ",11"
set output "$tmp/acc.png"
set multiplot layout 1,2 title "the channel filmed at 10, 20, 40, 80 px/cm, 20 % illumination gradient (bench/camera.sh)"
set logscale xy; set grid
set xlabel "particle semi-axis l/2 (px)"
set key bottom left
set ylabel "angle error, RMS (degrees)"
plot $plots, 0.76 * (x / 2.45) ** -1.5 with lines lc rgb "gray" dt 3 title "slope -1.5"
set ylabel "centre error, RMS (px)"
plot $cplots
unset multiplot
EOP
  mv "$tmp/acc.png" "$fig"
  echo "bench: wrote $fig" >&2
fi
echo "bench: wrote $out" >&2
