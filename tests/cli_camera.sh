#!/bin/sh
# The camera commands end to end: the paper's channel run filmed by the
# synthetic camera (40 px/cm, blur 1 px, noise 6 grey levels on 200, a 20 %
# illumination gradient), detected, tracked and measured against the run;
# the same film as a video and as TIFF frames; touching particles; a film
# as the reference of analyze and fit; every bad input of the issue.
# TAP, as tests/cli.sh.
set -u
plan=32 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

here=$(cd "$(dirname "$0")/.." && pwd)
val() { sed -n "s/^$1 = //p" "$2" | head -n 1; }
# at_least / at_most VALUE LIMIT: awk compares decimals
at_least() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && a + 0 >= b + 0) }'; }
at_most() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a != "" && a + 0 <= b + 0) }'; }

cat >"$tmp/cam.ini" <<'INI'
[camera]
scale = 40
t0 = 5
fps = 25
blur = 1
[render]
noise = 6
illumination = 0.2
INI

"$bin" run "$here/cases/channel/channel.ini" --quiet --out "$tmp/chan"
if "$bin" render "$tmp/chan" --camera "$tmp/cam.ini" --out "$tmp/film" >"$tmp/render.txt" 2>&1 \
   && [ "$(ls "$tmp/film/frames" | wc -l)" -eq 251 ] && [ -s "$tmp/film/mask.png" ] && [ -s "$tmp/film/render.ini" ] \
   && grep -q '1160 x 200 px (a particle 19.6 x 10.0 px)' "$tmp/render.txt"; then
  ok "render films the channel's 251 frames at 1160 x 200 px, a particle 19.6 x 10 px, with its mask and records"
else nok "render" "$(cat "$tmp/render.txt")"; fi

# a second render, at 1 frame/s (every 25th record): its frame 0 (t = 5 s) is the first film's
# frame 0 byte for byte (one noise stream a frame number, whatever else is filmed); its frame 5
# is t = 10 s, not the first film's frame 5 (t = 5.2 s)
sed 's/^fps = 25/fps = 1/' "$tmp/cam.ini" >"$tmp/cam_1fps.ini"
"$bin" render "$tmp/chan" --camera "$tmp/cam_1fps.ini" --out "$tmp/film2" --quiet
if [ "$(ls "$tmp/film2/frames" | wc -l)" -eq 11 ] && cmp -s "$tmp/film/frames/frame_00000.png" "$tmp/film2/frames/frame_00000.png" \
   && ! cmp -s "$tmp/film/frames/frame_00005.png" "$tmp/film2/frames/frame_00005.png"; then
  ok "render is deterministic: the same seed and frame give the same bytes"
else nok "render determinism" "$(ls "$tmp/film2/frames" | head -3)"; fi
rm -rf "$tmp/film2"

"$bin" detect "$tmp/film/frames" --camera "$tmp/film/camera.ini" --case "$here/cases/channel/channel.ini" \
  --out "$tmp/det" >"$tmp/detect.txt" 2>&1
"$bin" track "$tmp/det/detections.csv" --out "$tmp/det" --quiet
"$bin" film-check "$tmp/chan" --detections "$tmp/det/detections.csv" --tracks "$tmp/det/tracks.csv" >"$tmp/check.ini" 2>&1
c="$tmp/check.ini"
if [ "$(head -n 1 "$tmp/det/detections.csv")" = "frame,t,x,y,theta,major,minor,area_px,flag" ]; then
  ok "detections.csv has the columns frame,t,x,y,theta,major,minor,area_px,flag"
else nok "detections header" "$(head -n 2 "$tmp/det/detections.csv")"; fi
# the background is the film's median, not one of its frames: every frame has its particles (a
# frame taken for the background would have none), and the noise is the sensor's 6 / 200
frames_seen=$(awk -F, 'NR > 1 && $9 == "ok" { f[$1] = 1 } END { for (k in f) n++; print n + 0 }' "$tmp/det/detections.csv")
noise=$(val noise_sigma "$tmp/det/detect.ini")
if [ "$frames_seen" -eq 251 ] && at_least "$noise" 0.025 && at_most "$noise" 0.033; then
  ok "the median background: ok particles in all 251 frames, noise sigma $noise (the sensor's 6 / 200 = 0.03)"
else nok "background" "frames with detections: $frames_seen, noise $noise"; fi
if at_least "$(val found_fraction "$c")" 0.99 && at_least "$(val isolated "$c")" 5000; then
  ok "isolated particles found: $(val found "$c") of $(val isolated "$c") (at least 99 %)"
else nok "found" "$(cat "$c")"; fi
if at_most "$(val ok_false_fraction "$c")" 0.005; then
  ok "false ok detections: $(val ok_false "$c") of $(val ok "$c") (at most 0.5 %)"
else nok "false ok" "$(cat "$c")"; fi
if at_most "$(val theta_rms_deg "$c")" 0.5; then ok "orientation error RMS $(val theta_rms_deg "$c") degrees (at most 0.5)"
else nok "orientation error" "$(cat "$c")"; fi
if at_most "$(val centre_rms_cm "$c")" 0.003; then ok "centre error RMS $(val centre_rms_cm "$c") cm (at most 0.003 cm, 0.12 px)"
else nok "centre error" "$(cat "$c")"; fi
# Identity switches, not the fraction of points on their particle, are what a tracker gets wrong:
# a swap in mid-film puts half of two tracks on the other particle.  At most one swapped pair:
# a collision hidden by a merged blob in which both particles turn and bounce can swap them for
# any linker that predicts from the frames before it.
sw=$(val identity_switches "$c")
if [ -n "$sw" ] && [ "$sw" -le 2 ] && at_least "$(val right_particle_fraction "$c")" 0.95 \
   && at_least "$(val theta_continuous_fraction "$c")" 0.95 && at_least "$(val mean_track_fraction_of_film "$c")" 0.5; then
  ok "tracks: $sw identity switches, $(val right_particle_fraction "$c") of points on their particle, theta continuous on $(val theta_continuous_fraction "$c"), tracks $(val mean_track_fraction_of_film "$c") of the film on average"
else nok "tracks" "$(cat "$c")"; fi
# theta continuous in the file itself: no jump of pi/2 or more between a track's points
jumps=$(awk -F, 'NR > 1 { if (NR > 2 && $2 == k && (($5 - th) ^ 2) >= 2.4674) j++; k = $2; th = $5 } END { print j + 0 }' "$tmp/det/tracks.csv")
if [ "$jumps" -eq 0 ]; then ok "tracks.csv: theta never jumps by pi/2 or more along a track"; else nok "theta jumps: $jumps"; fi

# the loop closed: the film as a reference, against the simulation's own histogram
"$bin" analyze "$tmp/chan" --reference "$tmp/det/detections.csv" >"$tmp/an.txt" 2>&1
e=$(sed -n 's/.*(camera detections): e = \([0-9.]*\).*/\1/p' "$tmp/an.txt")
# the film's angles differ from the truth's by 0.24 degrees RMS: samples that close to a
# 10-degree bin edge change bins, which alone makes e 0.0096 on average at this data
# volume (3902 samples), 0.012 in one film of ten (the truth's angles with Gaussian
# errors of 0.24 degrees, 200 draws; docs/camera.md); beyond 0.015 the pipeline is wrong
if at_most "$e" 0.015; then ok "analyze takes detections.csv: the film's histogram against frames.csv, e = $e"
else nok "film histogram" "$(cat "$tmp/an.txt")"; fi
"$bin" analyze "$tmp/chan" --reference "$tmp/det/tracks.csv" >"$tmp/an2.txt" 2>&1
e2=$(sed -n 's/.*(camera tracks): e = \([0-9.]*\).*/\1/p' "$tmp/an2.txt")
if [ "$e2" = "$e" ]; then ok "tracks.csv as a reference gives the detections' histogram (e = $e2)"
else nok "tracks reference" "$(cat "$tmp/an2.txt")"; fi

# two films pooled: tracks per film, a film column first
cp "$tmp/det/detections.csv" "$tmp/second.csv"
"$bin" track "$tmp/det/detections.csv" "$tmp/second.csv" --out "$tmp/two" --quiet
films=$(awk -F, 'NR > 1 { f[$1]++ } END { for (k in f) n++; print n + 0 }' "$tmp/two/tracks.csv")
if [ "$(head -n 1 "$tmp/two/tracks.csv")" = "film,t,track,x,y,theta" ] && [ "$films" -eq 2 ] \
   && [ "$(sed -n 's/^tracks = //p' "$tmp/two/tracks.ini")" -eq 50 ]; then
  ok "two films pooled: tracks.csv leads with a film column, 25 tracks in each"
else nok "pooled films" "$(head -n 2 "$tmp/two/tracks.csv"; cat "$tmp/two/tracks.ini")"; fi

# the film's first 30 frames as PNG frames, as a video (lossless FFV1) and as 16-bit TIFF frames:
# the same detections from each
mkdir -p "$tmp/sub"
for f in $(ls "$tmp/film/frames" | head -n 30); do cp "$tmp/film/frames/$f" "$tmp/sub/"; done
"$bin" detect "$tmp/sub" --camera "$tmp/film/camera.ini" --case "$here/cases/channel/channel.ini" --out "$tmp/dets" --quiet
ffmpeg -loglevel error -y -framerate 25 -i "$tmp/sub/frame_%05d.png" -c:v ffv1 "$tmp/film.mkv"
"$bin" detect "$tmp/film.mkv" --camera "$tmp/film/camera.ini" --case "$here/cases/channel/channel.ini" --out "$tmp/detv" --quiet
if [ -s "$tmp/dets/detections.csv" ] && cmp -s "$tmp/detv/detections.csv" "$tmp/dets/detections.csv"; then
  ok "a video of the film (FFV1) gives the frames' detections, byte for byte"
else nok "video detections differ" "$(diff "$tmp/detv/detections.csv" "$tmp/dets/detections.csv" | head -5)"; fi
mkdir -p "$tmp/tif"
ffmpeg -loglevel error -y -i "$tmp/sub/frame_%05d.png" -pix_fmt gray16le "$tmp/tif/f_%03d.tif"
"$bin" detect "$tmp/tif" --camera "$tmp/film/camera.ini" --case "$here/cases/channel/channel.ini" --out "$tmp/dett" --quiet 2>"$tmp/dett.err"
# 16 bit: the levels x 257, the same relative signal: the same particles, to rounding
same=$(awk -F, 'NR == FNR { if (FNR > 1) a[FNR] = $0; next } FNR > 1 { split(a[FNR], p, ",")
         if (p[1] == $1 && p[9] == $9 && (p[3] - $3) ^ 2 + (p[4] - $4) ^ 2 < 1e-8 && (p[5] - $5) ^ 2 < 1e-6) n++ }
       END { print n + 0 }' "$tmp/dets/detections.csv" "$tmp/dett/detections.csv" 2>/dev/null)
rows=$(($(wc -l <"$tmp/dets/detections.csv") - 1))
if [ "$same" -eq "$rows" ] && [ "$rows" -gt 600 ]; then ok "16-bit TIFF frames: the same $rows detections, to 1e-4 cm and 1e-3 rad"
else nok "TIFF frames: $same of $rows detections agree" "$(cat "$tmp/dett.err")"; fi

# touching particles are flagged merged, never measured as one
cat >"$tmp/pair.ini" <<'INI'
[particles]
count = 2
initial = pair.csv
[model]
gamma = 0
gammabar = 0
eps0 = 0
[domain]
kind = box
xmin = 0
xmax = 8
ymin = 0
ymax = 2
[time]
duration = 0.4
fps = 25
INI
printf 'x,y,vx,vy,theta,omega\n1,1,10,0,0,0\n1.49,1,10,0,0,0\n' >"$tmp/pair.csv"
"$bin" run "$tmp/pair.ini" --quiet --out "$tmp/pair"
printf '[camera]\nscale = 40\nblur = 1\n' >"$tmp/cam0.ini"
"$bin" render "$tmp/pair" --camera "$tmp/cam0.ini" --out "$tmp/pairfilm" --quiet
"$bin" detect "$tmp/pairfilm/frames" --camera "$tmp/pairfilm/camera.ini" --case "$tmp/pair.ini" --out "$tmp/pairdet" --quiet
flags=$(awk -F, 'NR > 1 { n[$9]++ } END { printf "%d %d", n["merged"], n["ok"] }' "$tmp/pairdet/detections.csv")
if [ "$flags" = "11 0" ]; then ok "two touching particles: merged in all 11 frames, never ok"
else nok "touching pair: merged, ok = $flags"; fi

# exposure: a particle moving at 10 cm/s along its long axis for 0.01 s is smeared by 4 px (at
# 40 px/cm), a box of variance 4^2 / 12 px^2 added along the axis: the measured length grows
# from 19.6 px to 4 sqrt(19.6^2 / 16 + 16 / 12) = 20.13 px (0.5033 cm); a ring of 3 px holds the
# smeared ends (the default, 1 px at blur 0, cuts them: 0.5002 cm)
printf 'x,y,vx,vy,theta,omega\n2,1,10,0,0,0\n' >"$tmp/one.csv"
"$bin" run "$tmp/pair.ini" --quiet --out "$tmp/one" --set "particles.initial=$tmp/one.csv" --set particles.count=1
printf '[camera]\nscale = 40\n[detect]\nmargin = 3\n[render]\nexposure = 0.01\n' >"$tmp/camexp.ini"
"$bin" render "$tmp/one" --camera "$tmp/camexp.ini" --out "$tmp/onefilm" --quiet
"$bin" detect "$tmp/onefilm/frames" --camera "$tmp/onefilm/camera.ini" --case "$tmp/pair.ini" --out "$tmp/onedet" --quiet
L=$(awk -F, 'NR > 1 && $9 == "ok" { s += $6; n++ } END { if (n) printf "%.5f", s / n }' "$tmp/onedet/detections.csv")
if awk -v L="$L" 'BEGIN { exit !(L != "" && L > 0.5003 && L < 0.5063) }'; then
  ok "exposure 0.01 s at 10 cm/s: the particle measures $L cm long (box smear predicts 0.5033; still 0.49)"
else nok "motion blur: length $L cm, expected 0.5033"; fi

# and a particle turning at 100 rad/s over the same 0.01 s (1 rad): its covariance averages over
# the turn, lambda_1 = (A + B) / 2 + (A - B) / 2 sin(1) / 1 with A, B = (19.6 px)^2 / 16, (10 px)^2 / 16:
# it measures 4 sqrt(lambda_1) = 19.02 px (0.4755 cm) long, not 0.49
# (it turns in place, so the median would hold it: the background is a shot of the empty box,
# the same camera with the particles' contrast 1e-9)
printf 'x,y,vx,vy,theta,omega\n4,1,0,0,0,100\n' >"$tmp/spin.csv"
"$bin" run "$tmp/pair.ini" --quiet --out "$tmp/spin" --set "particles.initial=$tmp/spin.csv" --set particles.count=1
printf '[camera]\nscale = 40\n[render]\ncontrast = 1e-9\n' >"$tmp/camempty.ini"
"$bin" render "$tmp/spin" --camera "$tmp/camempty.ini" --out "$tmp/empty" --quiet
"$bin" render "$tmp/spin" --camera "$tmp/camexp.ini" --out "$tmp/spinfilm" --quiet
sed "s|^background = .*|background = $tmp/empty/frames/frame_00000.png|" "$tmp/spinfilm/camera.ini" >"$tmp/spinfilm/camspin.ini"
"$bin" detect "$tmp/spinfilm/frames" --camera "$tmp/spinfilm/camspin.ini" --case "$tmp/pair.ini" --out "$tmp/spindet" --quiet
Ls=$(awk -F, 'NR > 1 && $9 == "ok" { s += $6; n++ } END { if (n) printf "%.5f", s / n }' "$tmp/spindet/detections.csv")
if awk -v L="$Ls" 'BEGIN { exit !(L != "" && L > 0.4725 && L < 0.4785) }'; then
  ok "exposure 0.01 s at 100 rad/s: the particle measures $Ls cm long (the turn's average predicts 0.4755)"
else nok "motion blur of a turn: length $Ls cm, expected 0.4755"; fi

# fit takes a film: a 1 x 2 grid on a small case against its own film
cat >"$tmp/fitcase.ini" <<'INI'
[particles]
count = 10
seed = 3
[model]
B = 0.5
[flow]
kind = shear
rate = 0.5
[domain]
kind = box
xmin = 0
xmax = 8
ymin = 0
ymax = 4
[time]
duration = 2
fps = 25
[solver]
kind = baoab
step = 0.004
[fit]
gammabar = 0.36
B = 0.25, 0.5
replicas = 2
INI
"$bin" run "$tmp/fitcase.ini" --quiet --out "$tmp/fitrun"
printf '[camera]\nscale = 40\nblur = 1\n[render]\nnoise = 6\n' >"$tmp/cam1.ini"
"$bin" render "$tmp/fitrun" --camera "$tmp/cam1.ini" --out "$tmp/fitfilm" --quiet
"$bin" detect "$tmp/fitfilm/frames" --camera "$tmp/fitfilm/camera.ini" --out "$tmp/fitdet" --quiet
if "$bin" fit "$tmp/fitcase.ini" --reference "$tmp/fitdet/detections.csv" --out "$tmp/fitout" --quiet 2>"$tmp/fit.err" \
   && [ -s "$tmp/fitout/fit.csv" ]; then ok "fit takes a film's detections.csv as its reference"
else nok "fit with detections" "$(cat "$tmp/fit.err")"; fi

# bad input: a clear error naming the file, non-zero exit, no detections.csv left behind
# expect NAME WANT ARGS...: the command fails with WANT in its message and leaves no result in $tmp/bad
expect() {
  name=$1 want=$2
  shift 2
  rm -rf "$tmp/bad"
  msg=$("$bin" "$@" --out "$tmp/bad" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -eq 0 ]; then nok "$name: exit 0" "$msg"; return; fi
  case $msg in *"$want"*) ;; *) nok "$name: message" "got: $msg"; return ;; esac
  if [ -e "$tmp/bad/detections.csv" ] || [ -e "$tmp/bad/tracks.csv" ] || [ -e "$tmp/bad/frames" ]; then
    nok "$name: left a complete-looking result"; return
  fi
  ok "$name"
}
mk() { rm -rf "$tmp/$1"; mkdir -p "$tmp/$1"; for k in 0 1 2 3; do cp "$tmp/pairfilm/frames/frame_0000$k.png" "$tmp/$1/"; done; }
mk corrupt
head -c 300 "$tmp/pairfilm/frames/frame_00004.png" >"$tmp/corrupt/frame_00004.png"
expect "a truncated PNG names the frame" "corrupt/frame_00004.png: not a readable PNG" detect "$tmp/corrupt" --camera "$tmp/cam0.ini"
mk sizes
cp "$tmp/film/frames/frame_00000.png" "$tmp/sizes/frame_00009.png"
expect "frames of different sizes name the frame and both sizes" "sizes/frame_00009.png: a 1160 x 200 frame, but the film's first frame (frame_00000.png) is 320 x 80" \
  detect "$tmp/sizes" --camera "$tmp/cam0.ini"
rm -rf "$tmp/one"; mkdir -p "$tmp/one"; cp "$tmp/pairfilm/frames/frame_00000.png" "$tmp/one/"
expect "a 1-frame film" "a 1-frame film: the median background needs 3 frames or more" detect "$tmp/one" --camera "$tmp/cam0.ini"
rm -rf "$tmp/empty"; mkdir -p "$tmp/empty"
expect "an empty folder" "empty: the folder holds no frames" detect "$tmp/empty" --camera "$tmp/cam0.ini"
# noise, but the same bytes every run (from /dev/urandom, one run in many was probed as a
# stream FFmpeg cannot decode, a different message)
awk 'BEGIN { srand(7); for (i = 0; i < 5000; i++) printf "%c", 1 + int(rand() * 255) }' >"$tmp/noise.mkv"
expect "a video that does not decode" "noise.mkv: neither a folder of frames nor a video FFmpeg can read" detect "$tmp/noise.mkv" --camera "$tmp/cam0.ini"
# FFmpeg is opened when a video is read: a broken or missing library is named
avutil=$(grep -ao 'libavutil[.]so[.][0-9]*' "$bin" | head -n 1) # the soname it was built against
mkdir -p "$tmp/nolib" && echo "not a library" >"$tmp/nolib/$avutil"
llp_set=${LD_LIBRARY_PATH+yes} llp=${LD_LIBRARY_PATH-}
export LD_LIBRARY_PATH="$tmp/nolib${llp:+:$llp}"
expect "a video without FFmpeg's libraries names the library and its package" \
  "film.mkv: reading a video needs FFmpeg's $avutil (Debian package $(echo "$avutil" | sed 's/[.]so[.]//'))" \
  detect "$tmp/film.mkv" --camera "$tmp/film/camera.ini" --case "$here/cases/channel/channel.ini"
if [ -n "$llp_set" ]; then LD_LIBRARY_PATH=$llp; else unset LD_LIBRARY_PATH; fi
cp "$tmp/film/mask.png" "$tmp/bigmask.png"
printf '[camera]\nscale = 40\nmask = bigmask.png\n' >"$tmp/cammask.ini"
expect "a mask of another size" "bigmask.png: the mask is 1160 x 200 px, the frames 320 x 80" detect "$tmp/pairfilm/frames" --camera "$tmp/cammask.ini"
printf '[camera]\nscale = 20\n' >"$tmp/camsmall.ini"
expect "a frame that does not cover the case's domain" "the frame covers x 0..16, y 0..4 cm" \
  detect "$tmp/pairfilm/frames" --camera "$tmp/camsmall.ini" --case "$here/cases/channel/channel.ini"
printf 'frame,t,x,y\n0,0,1,1\n' >"$tmp/cols.csv"
expect "detections.csv with missing columns" "cols.csv:1: the header lacks the column(s) theta, flag" track "$tmp/cols.csv"
printf 'frame,t,x,y,theta,major,minor,area_px,flag\n0,0,1,1,0,0.5,0.25,100,ok\n1,0.04,1,1,0,0.5,0.25,100,ok\n2,0.09,1,1,0,0.5,0.25,100,ok\n' >"$tmp/times.csv"
expect "times that are not frame times" "times.csv:4: t = 0.09 is not frame 2's time" track "$tmp/times.csv"
printf '[camera]\nscale = 40\nparticles = grey\n' >"$tmp/badcam.ini"
expect "a bad camera key names file, line and key" "badcam.ini:3: [camera] particles = 'grey': expected dark or bright" \
  detect "$tmp/pairfilm/frames" --camera "$tmp/badcam.ini"
printf '[camera]\nscale = 40\nt0 = 0.013\n' >"$tmp/camt0.ini"
expect "render: no frame on the camera's times" "no frame falls on the camera's times t0 + k / fps" render "$tmp/pair" --camera "$tmp/camt0.ini"

# --help lists every camera key
help=$("$bin" detect --help)
missing=""
for k in scale x0 y0 fps t0 particles mask background blur threshold min_area margin merged width height level contrast \
         noise illumination exposure bits seed; do
  printf '%s\n' "$help" | grep -q "^  $k " || missing="$missing $k"
done
if [ -z "$missing" ]; then ok "detect --help lists every camera key"; else nok "--help lacks:$missing"; fi
