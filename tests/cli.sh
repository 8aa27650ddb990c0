#!/bin/sh
# Command-line tests: provoked input errors (message names file, line, key;
# non-zero exit; no complete-looking output), a run's outputs, determinism.
# TAP (tests/tap.sh): the plan "1..N" first, then "ok N - name" / "not ok N
# - name"; the exit status is the number of failures.
set -u
plan=73 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

base="$tmp/base.ini"
cat >"$base" <<'INI'
[particles]
count = 6
seed = 7
[domain]
kind = box
xmin = 0
xmax = 3.1
ymin = 0
ymax = 2.3
[time]
duration = 0.4
fps = 10
INI

# expect_error NAME EXPECTED-SUBSTRING ARGS...: fails with that message,
# exit code != 0, and leaves no frames.csv / run.ini in its --out dir

with() { f="$tmp/case_$n.ini"; cat "$base" >"$f"; printf '%s\n' "$@" >>"$f"; echo "$f"; }

expect_error "unknown section names file and line" "case_$n.ini:14: unknown section [bogus]" run "$(with '[bogus]' 'x = 1')"
expect_error "unknown key names line and key" "case_$n.ini:14: unknown key 'gama' in [model]" run "$(with '[model]' 'gama = 1')"
expect_error "malformed number" "[model] gamma = '0.1x': expected a number >= 0" run "$(with '[model]' 'gamma = 0.1x')"
expect_error "negative mass out of range" "[particles] mass = '-1': expected a number > 0" run "$base" --set particles.mass=-1
expect_error "width not below length" "width d = 0.5 must be smaller than length l = 0.49" run "$base" --set particles.width=0.5
expect_error "fps <= 0" "[time] fps = '0': expected a number > 0" run "$base" --set time.fps=0
expect_error "fractional frame count" "is not a whole number of frames" run "$base" --set time.duration=0.33
grep -v xmax "$base" >"$tmp/noxmax.ini"
expect_error "box without bounds" "[domain] kind = box needs xmax" run "$tmp/noxmax.ini"
expect_error "duplicate key" "is set twice (first on line 3)" run "$(with '[particles]' 'seed = 9')"
expect_error "unknown solver kind" "expected one of cvode-bdf" run "$base" --set solver.kind=rk4
expect_error "unknown ERK table" "not an ARKODE ERK table" run "$base" --set solver.table=ARKODE_FOO
expect_error "noise needs a stochastic solver" "need a stochastic solver kind" run "$base" --set model.B=0.5
expect_error "bad --set syntax" "expected section.key=value" run "$base" --set gamma=1
expect_error "missing case file" "cannot open case file" run "$tmp/nope.ini"
expect_error "crowded random placement" "cannot place particle" run "$base" --set particles.count=400
printf 'x,y,vx,vy,theta\n1,1,0,0,0\n' >"$tmp/bad_header.csv"
expect_error "initial CSV header" "bad_header.csv:1: expected the header x,y,vx,vy,theta,omega" run "$base" --set "particles.initial=$tmp/bad_header.csv"
printf 'x,y,vx,vy,theta,omega\n1,1,0,0,0,0\n1,abc,0,0,0,0\n' >"$tmp/bad_row.csv"
expect_error "initial CSV bad row" "bad_row.csv:3: column 2 (y)" run "$base" --set "particles.initial=$tmp/bad_row.csv"
printf 'x,y,vx,vy,theta,omega\n1,1,0,0\n' >"$tmp/short_row.csv"
expect_error "initial CSV short row" "short_row.csv:2: the row has 4 of 6 columns" run "$base" --set "particles.initial=$tmp/short_row.csv"
expect_error "a malformed section header is named, not the keys after it" "case_$n.ini:13: cannot parse this line" run "$(with '[model' 'gamma = 1')"
expect_error "missing flow file names the key and the resolved path" "case_$n.ini:14: [flow] file: $tmp/nosuch.vtk: cannot open flow grid" run "$(with '[flow]' 'file = nosuch.vtk' 'kind = grid')"
printf 'x,y,vx,vy,theta,omega\n9,1,0,0,0,0\n' >"$tmp/outside.csv"
expect_error "initial CSV outside domain" "outside.csv:2: particle at (9, 1) lies outside" run "$base" --set "particles.initial=$tmp/outside.csv"

# a particle that leaves the domain: message names it, partial output only
printf 'x,y,vx,vy,theta,omega\n1.5,1.1,0,0,0,0\n' >"$tmp/one.csv"
out="$tmp/escape"
msg=$("$bin" run "$base" --quiet --out "$out" --set "particles.initial=$tmp/one.csv" --set particles.count=1 \
      --set flow.kind=uniform --set flow.ux=60 --set model.gamma=5 --set model.wall_factor=0 --set time.duration=1 2>&1)
rc=$?
case $msg in
  *"particle 0 left the fluid domain at t = "*) if [ $rc -ne 0 ] && [ -e "$out/frames.partial.csv" ] && [ ! -e "$out/frames.csv" ] \
       && [ -e "$out/run.failed.ini" ] && [ ! -e "$out/run.ini" ]; then ok "escaping particle stops the run with partial output"; \
       else nok "escaping particle: outputs" "rc=$rc $(ls "$out")"; fi ;;
  *) nok "escaping particle: message" "$msg" ;;
esac

# a particle that crosses the divider between two frames (back in the fluid
# by the next frame) is caught at the step it enters the divider: from
# y = 3.005 at 1 cm/s it reaches the divider's top, y = 2.75, at t = 0.255 s,
# half a step before step 26 (t = 0.26 s), so no rounding decides the step
printf 'x,y,vx,vy,theta,omega\n10,3.005,0,-1,0,0\n' >"$tmp/divider.csv"
msg=$("$bin" run cases/channel/channel.ini --quiet --out "$tmp/divider" --set "particles.initial=$tmp/divider.csv" \
      --set particles.count=1 --set flow.kind=uniform --set model.gamma=0 --set model.wall_factor=0 --set model.B=0 \
      --set time.warmup=0 --set time.duration=1 --set time.fps=1 --set solver.step=0.01 2>&1)
case $msg in
  *"particle 0 left the fluid domain at t = 0.26 s (step 26"*) ok "a particle crossing the divider between frames stops the run at that step" ;;
  *) nok "divider crossing" "$msg" ;;
esac

# a good run: outputs, header, frame count, run record, rerun from run.ini
out="$tmp/good"
if "$bin" run "$base" --quiet --out "$out" >/dev/null 2>&1; then
  rows=$(($(wc -l <"$out/frames.csv") - 1))
  head=$(head -1 "$out/frames.csv")
  if [ "$head" = "t,id,x,y,vx,vy,theta,omega" ] && [ "$rows" -eq 30 ]; then ok "frames.csv has the header and 5 frames x 6 particles"; else nok "frames.csv" "$head / $rows rows"; fi
  if grep -q '^status = complete' "$out/run.ini" && grep -q '^seed = 7' "$out/run.ini" && grep -q '^rhs_evals = ' "$out/run.ini"; then ok "run.ini records status, seed, solver statistics"; else nok "run.ini"; fi
  if [ "$(head -1 "$out/walls.csv")" = "x,y,theta" ] && [ -e "$out/particles.pvd" ] && [ -e "$out/vtk/frame_000004.vtp" ]; then ok "walls.csv and the VTK series are written"; else nok "walls/vtk"; fi
  last=$(tail -1 "$out/frames.csv" | cut -d, -f1)
  if [ "$last" = "0.4" ]; then ok "last frame at t = warmup + duration"; else nok "last frame time" "$last"; fi
  if "$bin" run "$out/run.ini" --quiet --out "$tmp/rerun" >/dev/null 2>&1 && cmp -s "$out/frames.csv" "$tmp/rerun/frames.csv"; then ok "rerunning run.ini reproduces frames.csv byte for byte"; else nok "rerun from run.ini"; fi
  absbin=$(cd "$(dirname "$bin")" && pwd)/$(basename "$bin")
  if (cd "$tmp" && "$absbin" run "$out/run.ini" --quiet >/dev/null 2>&1) && [ -e "$tmp/out/base/frames.csv" ]; then ok "a rerun of run.ini without --out writes to out/<the case's name>"; else nok "rerun output directory" "$(ls "$tmp/out" 2>&1)"; fi
else
  nok "good run failed"
fi

# determinism of the random placement: same seed same bytes, other seed differs
# (every run must succeed: a missing file would differ too)
"$bin" run "$base" --quiet --out "$tmp/s1" >/dev/null 2>&1 && r1=0 || r1=1
"$bin" run "$base" --quiet --out "$tmp/s2" >/dev/null 2>&1 && r2=0 || r2=1
"$bin" run "$base" --quiet --out "$tmp/s3" --set particles.seed=8 >/dev/null 2>&1 && r3=0 || r3=1
if [ $r1$r2$r3 = 000 ] && cmp -s "$tmp/s1/frames.csv" "$tmp/s2/frames.csv" && [ -s "$tmp/s3/frames.csv" ] \
   && ! cmp -s "$tmp/s1/frames.csv" "$tmp/s3/frames.csv"; then ok "same seed gives identical frames, another seed differs"; else nok "determinism" "runs $r1 $r2 $r3"; fi

# a key without effect gets a note; a rerun of run.ini (every key set, most to defaults) gets none
printf '[flow]\nkind = shear\nrate = 1\nux = 3\n[domain]\nkind = box\nxmin = 0\nxmax = 4\nymin = 0\nymax = 2\n[particles]\ncount = 3\n[time]\nduration = 0.2\n' >"$tmp/note.ini"
"$bin" run "$tmp/note.ini" --out "$tmp/note" 2>"$tmp/note.err" >/dev/null
"$bin" run "$tmp/note/run.ini" --out "$tmp/note2" 2>"$tmp/note2.err" >/dev/null
if grep -q "note.ini:4: \[flow\] ux has no effect with \[flow\] kind = shear" "$tmp/note.err" \
   && [ "$(grep -c 'has no effect' "$tmp/note2.err")" = 1 ] && grep -q 'ux' "$tmp/note2.err"; then
  ok "a key without effect gets a note naming file:line; a rerun of run.ini notes only that key"
else
  nok "notes" "$(cat "$tmp/note.err" "$tmp/note2.err")"
fi

# analyze recomputes a run's observables from frames.csv, byte for byte, and
# refuses a frames.csv cut at a frame boundary or inside a line
"$bin" run cases/channel/channel.ini --quiet --out "$tmp/an" --set time.duration=2 --set output.vtk=no >/dev/null 2>&1
mkdir -p "$tmp/an2" "$tmp/an3" "$tmp/an4"
cp "$tmp/an/frames.csv" "$tmp/an/run.ini" "$tmp/an2/"
if "$bin" analyze "$tmp/an2" >/dev/null 2>&1 && cmp -s "$tmp/an/histogram.csv" "$tmp/an2/histogram.csv" \
   && cmp -s "$tmp/an/residence.csv" "$tmp/an2/residence.csv" && cmp -s "$tmp/an/regions.csv" "$tmp/an2/regions.csv"; then
  ok "analyze reproduces the run's histogram, residence and regions files byte for byte"
else
  nok "analyze reproduction"
fi
# the histogram recounted from frames.csv by awk, independently of the code:
# theta mod 180 degrees in 10-degree bins, particles in Omega_H (x in
# [2.5, 26.5], the divider [2.25, 2.75] in y excluded)
if awk -F, 'NR == FNR { if (FNR > 1) want[$1] = $3; next }
            FNR > 1 && $3 >= 2.5 && $3 <= 26.5 && !($4 >= 2.25 && $4 <= 2.75) {
              d = ($7 * 180 / 3.141592653589793) % 180; if (d < 0) d += 180; c[int(d / 10) * 10]++ }
            END { for (b = 0; b < 180; b += 10) if (c[b] + 0 != want[b] + 0) { print b, c[b], want[b]; bad = 1 }
                  exit bad }' "$tmp/an/histogram.csv" "$tmp/an/frames.csv" >"$tmp/recount.txt"; then
  ok "histogram.csv equals an awk recount of frames.csv over Omega_H"
else
  nok "histogram recount" "$(cat "$tmp/recount.txt")"
fi
cp "$tmp/an/run.ini" "$tmp/an3/"; head -n 251 "$tmp/an/frames.csv" >"$tmp/an3/frames.csv"   # 10 whole frames of 25
cp "$tmp/an/run.ini" "$tmp/an4/"; head -c 5000 "$tmp/an/frames.csv" >"$tmp/an4/frames.csv"
if ! "$bin" analyze "$tmp/an3" 2>"$tmp/an3.err" && grep -q "10 frames, but run.ini" "$tmp/an3.err" && [ ! -e "$tmp/an3/histogram.csv" ] \
   && ! "$bin" analyze "$tmp/an4" 2>"$tmp/an4.err" && grep -q "frames.csv:[0-9]*: the line has no newline" "$tmp/an4.err"; then
  ok "analyze refuses a frames.csv cut at a frame boundary or inside a line, and writes nothing"
else
  nok "analyze truncation" "$(cat "$tmp/an3.err" "$tmp/an4.err")"
fi

# params reproduces the paper's friction table as MODEL.md reads it
p=$("$bin" params "$base" 2>&1)
case $p in *"0.116     0.133     0.200     0.364"*) ok "params prints 0.116 0.133 0.200 0.364 for the paper's particle" ;; *) nok "params table" "$p" ;; esac

# params does not run, so a step that does not divide the frame interval is
# no error there; it names the stiffest contact's limit and says the step
# is above it.  [particles] density without mass gives a solid spheroid of
# full axes l, d: 0.8 x 0.1 cm at 1 g/cm^3 is (4/3) pi 0.4 0.05^2 = 0.0041888 g
p=$("$bin" params cases/channel/channel.ini --set solver.step=0.0071 2>&1)
case $p in *"baoab is stable there for h < 0.004674 s: the case's step 0.0071 s is ABOVE it"*)
  ok "params ignores the solver's frame rule and warns of a step above the stiffest contact's limit" ;;
  *) nok "params step" "$p" ;; esac
printf '[particles]\ncount = 3\nlength = 0.8\nwidth = 0.1\ndensity = 1\n[domain]\nkind = box\nxmin = 0\nxmax = 3\nymin = 0\nymax = 2\n[time]\nduration = 0.2\n[output]\nvtk = no\n' >"$tmp/dens.ini"
if "$bin" run "$tmp/dens.ini" --quiet --out "$tmp/dens" >/dev/null 2>&1 \
   && awk -F' *= *' '$1 == "mass" { m = $2 } $1 == "inertia" { i = $2 }
        END { e = 4 / 3 * 3.141592653589793 * 0.4 * 0.05 * 0.05; exit !(m - e < 1e-15 && e - m < 1e-15 && (i - e * (0.16 + 0.0025) / 5) ^ 2 < 1e-30) }' "$tmp/dens/run.ini"; then
  ok "density without mass gives a solid spheroid of full axes l, d (m = 0.0041888 g)"
else
  nok "density mass" "$(grep 'mass\|inertia' "$tmp/dens/run.ini")"
fi

# periodic domains: a periodic channel (walls at y = 0 and 3, periodic in
# x over 8 cm) in Poiseuille flow; frames.csv keeps the unwrapped x (the
# distance travelled) and adds image counts, x - image_x 8 in [0, 8); the
# particles near the centre line travel more than a period in 10 s;
# analyze gives the run's own observables back
cat >"$tmp/per.ini" <<'INI'
[particles]
count = 20
length = 0.8
width = 0.1
seed = 3
[model]
B = 0.8
[flow]
kind = poiseuille
umax = 2
y0 = 0
height = 3
[domain]
kind = periodic-channel
xmin = 0
xmax = 8
ymin = 0
ymax = 3
[solver]
kind = baoab
step = auto
[time]
duration = 10
fps = 10
[output]
vtk = no
INI
if "$bin" run "$tmp/per.ini" --quiet --out "$tmp/per" >/dev/null 2>"$tmp/err" \
   && [ "$(head -1 "$tmp/per/frames.csv")" = "t,id,x,y,vx,vy,theta,omega,image_x,image_y" ] \
   && awk -F, 'NR > 1 { w = $3 - 8 * $9; if (w < 0 || w >= 8 || $10 != 0 || $4 <= 0 || $4 >= 3) bad = 1; if ($9 > m) m = $9 }
               END { exit !(!bad && m >= 1) }' "$tmp/per/frames.csv"; then
  ok "a periodic channel runs: unwrapped x with image counts, x - image_x L in the cell, particles crossing"
else
  nok "periodic channel run" "$(cat "$tmp/err"; head -3 "$tmp/per/frames.csv")"
fi
mkdir -p "$tmp/per2"
cp "$tmp/per/frames.csv" "$tmp/per/run.ini" "$tmp/per2/"
if "$bin" analyze "$tmp/per2" >/dev/null 2>&1 && cmp -s "$tmp/per/histogram.csv" "$tmp/per2/histogram.csv" \
   && cmp -s "$tmp/per/regions.csv" "$tmp/per2/regions.csv" && cmp -s "$tmp/per/residence.csv" "$tmp/per2/residence.csv"; then
  ok "analyze of a periodic run wraps the unwrapped positions as the run did"
else
  nok "periodic analyze"
fi
# the profile across the channel: the fibres align with the walls there
# (order <cos 2(theta - wall)> above 0.7 in the first band with samples)
# and not on the centre line (below 0.5 in the last band), the densities
# weigh the samples by the bands' areas (8 cm x 0.2 cm x 2 walls = 3.2 cm^2)
if awk -F, 'NR == 1 { ok = ($0 == "dist_lo,dist_hi,area,samples,density,speed_mean,speed_sd,order_wall,sigma") }
            NR > 1 { n++; if (NR == 2 && ($3 - 3.2)^2 > 1e-12) ok = 0; if ($4 > 0 && !first) first = $8; last = $8 }
            END { exit !(ok && n == 8 && first > 0.7 && last < 0.5) }' "$tmp/per/profile.csv"; then
  ok "profile.csv: order 0.7+ at the wall, below 0.5 on the centre line of the periodic channel"
else
  nok "profile" "$(cat "$tmp/per/profile.csv")"
fi
# the figures: the profile's, and maps that keep one scale up to 6:1 and
# stretch y beyond (a 200 x 3 cm channel is drawn 1600 x 423 px, a 4 x 4
# box 1600 x 1160): the PNG's IHDR width and height
png_size() { od -An -j16 -N8 -tu1 "$1" | awk '{ print $1 * 16777216 + $2 * 65536 + $3 * 256 + $4 "x" $5 * 16777216 + $6 * 65536 + $7 * 256 + $8 }'; }
printf '[flow]\nkind = poiseuille\numax = 2\ny0 = 0\nheight = 3\n[domain]\nkind = periodic-channel\nxmin = 0\nxmax = 200\nymin = 0\nymax = 3\n' >"$tmp/long.ini"
printf '[flow]\nkind = shear\nrate = 1\n[domain]\nkind = box\nxmin = 0\nxmax = 4\nymin = 0\nymax = 4\n' >"$tmp/square.ini"
if ELLIPFLOW="$bin" sh scripts/figures.sh profile "$tmp/per" "$tmp/profile.png" >/dev/null 2>"$tmp/err" \
   && ELLIPFLOW="$bin" sh scripts/figures.sh flow "$tmp/long.ini" "$tmp/long.png" >/dev/null 2>>"$tmp/err" \
   && ELLIPFLOW="$bin" sh scripts/figures.sh flow "$tmp/square.ini" "$tmp/square.png" >/dev/null 2>>"$tmp/err" \
   && [ "$(png_size "$tmp/profile.png")" = 1000x1000 ] && [ "$(png_size "$tmp/long.png")" = 1600x423 ] \
   && [ "$(png_size "$tmp/square.png")" = 1600x1160 ]; then
  ok "figures: the profile, and maps sized by the domain's aspect ratio (200 x 3 cm: 1600 x 423 px)"
else
  nok "figures" "$(cat "$tmp/err"; png_size "$tmp/long.png"; png_size "$tmp/square.png")"
fi
printf '# no rows\nfilms,references,gammabar_se,gammabar_rms,B_se,B_rms\n' >"$tmp/nofilms.csv"
if sh scripts/figures.sh film-se docs/figures/fit_films.csv "$tmp/films.png" >/dev/null 2>"$tmp/err" \
   && [ "$(png_size "$tmp/films.png")" = 1200x520 ] \
   && ! sh scripts/figures.sh film-se "$tmp/nofilms.csv" "$tmp/nofilms.png" >/dev/null 2>>"$tmp/err" \
   && grep -q "nofilms.csv has no rows" "$tmp/err" && [ ! -e "$tmp/nofilms.png" ]; then
  ok "figures: docs/fit.md's film-count plot is drawn from its table; a table without rows is refused, no PNG left"
else
  nok "figures film-se" "$(cat "$tmp/err")"
fi
expect_error "a flow that does not repeat over the period is refused (shear across a periodic y)" \
  "kind = shear does not repeat along y over the periodic domain's period, y in [0, 3] cm: between the period's two ends u differs by 100 %" \
  run "$tmp/per.ini" --set domain.kind=periodic --set flow.kind=shear --set flow.rate=1
expect_error "a period below three cutoffs is refused" "the period in x, 3 cm, must be at least three cutoffs of the potential (3 x 1.131 = 3.394 cm for l = 0.8 cm)" \
  run "$tmp/per.ini" --set domain.xmax=3
# a gridded flow on a periodic channel: a text grid of the same Poiseuille
# profile (x-independent) is periodic and runs; one whose speed grows along
# x is refused with the mismatch
awk 'BEGIN { for (j = 0; j <= 12; j++) for (i = 0; i <= 32; i++) { y = j * 0.25; s = y / 3; print i * 0.25, y, 8 * s * (1 - s), 0 } }' >"$tmp/pgrid.txt"
awk 'BEGIN { for (j = 0; j <= 12; j++) for (i = 0; i <= 32; i++) { x = i * 0.25; y = j * 0.25; s = y / 3; print x, y, 8 * s * (1 - s) * (1 + 0.1 * x), 0 } }' >"$tmp/npgrid.txt"
if "$bin" run "$tmp/per.ini" --quiet --out "$tmp/pergrid" --set flow.kind=grid --set "flow.file=$tmp/pgrid.txt" \
     --set time.duration=2 >/dev/null 2>"$tmp/err"; then
  ok "a periodic grid flow runs on a periodic channel"
else
  nok "periodic grid" "$(cat "$tmp/err")"
fi
# a grid flow that varies along the periodic x, u_x = 1 + 0.5 cos(2 pi x/8):
# the flow is evaluated at the position in the cell, so a particle with
# strong drag (gamma = 20 1/s: it lags u by about u u'/gamma = 0.02 cm/s)
# moves at u(x) through two seams (x unwrapped; the formula is periodic)
awk 'BEGIN { for (j = 0; j <= 12; j++) for (i = 0; i <= 32; i++) { x = i * 0.25; print x, j * 0.25, 1 + 0.5 * cos(2 * 3.141592653589793 * x / 8), 0 } }' >"$tmp/cosgrid.txt"
printf 'x,y,vx,vy,theta,omega\n1,1.5,1.5,0,0,0\n' >"$tmp/one_per.csv"
if "$bin" run "$tmp/per.ini" --quiet --out "$tmp/cosrun" --set flow.kind=grid --set "flow.file=$tmp/cosgrid.txt" \
     --set "particles.initial=$tmp/one_per.csv" --set particles.count=1 --set model.B=0 --set solver.kind=erk \
     --set solver.step=0 --set model.gamma=20 --set time.warmup=1 --set time.duration=20 >/dev/null 2>"$tmp/err" \
   && awk -F, 'NR > 1 { u = 1 + 0.5 * cos(2 * 3.141592653589793 * $3 / 8); d = $5 - u; if (d < 0) d = -d; if (d > m) m = d; if ($9 > im) im = $9 }
               END { exit !(m < 0.05 && im >= 2) }' "$tmp/cosrun/frames.csv"; then
  ok "a periodic grid flow varying along x carries a particle at u(x) through two seams"
else
  nok "periodic grid along x" "$(cat "$tmp/err"; tail -3 "$tmp/cosrun/frames.csv")"
fi
expect_error "a grid flow that does not repeat along the periodic x is refused" \
  "kind = grid does not repeat along x over the periodic-channel domain's period, x in [0, 8] cm: between the period's two ends u differs by 44.4 %" \
  run "$tmp/per.ini" --set flow.kind=grid --set "flow.file=$tmp/npgrid.txt"

# --quiet: nothing on stdout or stderr for every command that succeeds, a
# run's note (a key without effect) and warning (a step above the limit)
# included; the files are still written
q=""
for cmd in "params $tmp/per.ini" "flow-info $tmp/per.ini --sample $tmp/q.csv" "analyze $tmp/per2" "verify perrin" \
           "run $tmp/per.ini --out $tmp/qrun --set flow.rate=2 --set solver.step=0.005 --set time.duration=1"; do
  # shellcheck disable=SC2086
  o=$("$bin" $cmd --quiet 2>&1) || o="$o (exit $?)"
  [ -z "$o" ] || q="$q [$cmd: $o]"
done
if [ -z "$q" ] && [ -s "$tmp/q.csv" ] && [ -e "$tmp/qrun/run.ini" ]; then ok "--quiet silences every command, notes and warnings included"; else nok "--quiet" "$q"; fi

# help and version
if "$bin" --version | grep -q '^ellipflow ' && "$bin" run --help | grep -q 'wall_factor'; then ok "--version and run --help"; else nok "--version/--help"; fi
if "$bin" frobnicate >/dev/null 2>&1; then nok "unknown command exits 0"; else ok "unknown command exits non-zero"; fi

# the channel with rotational noise B = 0.5 (the paper's fit) for 60 s of
# model time, every stochastic kind that the stiff walls allow at h = 0.01
for kind in lie strang baoab; do
  out="$tmp/channel_$kind"
  if "$bin" run "$base" --quiet --out "$out" --set domain.kind=channel --set particles.count=25 \
       --set model.B=0.5 --set solver.kind=$kind --set solver.step=0.01 --set time.duration=60 \
       --set time.fps=1 --set output.vtk=no >/dev/null 2>"$tmp/err"; then
    ok "channel with B = 0.5 runs 60 s with $kind and no particle leaves"
  else
    nok "channel 60 s with $kind" "$(cat "$tmp/err")"
  fi
done

# a short fit recovers the point its synthetic reference was made at
fitcase=tests/data/fit_box.ini
if "$bin" run "$fitcase" --quiet --out "$tmp/fitref" --set particles.seed=31337 --set time.duration=600 >/dev/null 2>&1 \
   && "$bin" fit "$fitcase" --quiet --reference "$tmp/fitref/histogram.csv" --out "$tmp/fit" >"$tmp/fit.txt" 2>&1; then
  head=$(head -1 "$tmp/fit/fit.csv")
  rows=$(($(wc -l <"$tmp/fit/fit.csv") - 1))
  case $head in "gammabar,B,replicas,e_mean,e_sem,sigma,e_sigma,"*",z_best") hok=1 ;; *) hok=0 ;; esac
  if [ $hok = 1 ] && [ "$rows" -eq 9 ]; then ok "fit.csv has its header and one row per grid point"; else nok "fit.csv" "$head / $rows"; fi
  if grep -q '^best_gammabar = 0.6$' "$tmp/fit/fit.ini" && grep -q '^best_B = 0.5$' "$tmp/fit/fit.ini" \
     && grep -q '^truth_gammabar = 0.6$' "$tmp/fit/fit.ini" && grep -q '^truth_z_B = ' "$tmp/fit/fit.ini"; then
    ok "the fit recovers (gammabar, B) = (0.6, 0.5) from its synthetic reference; fit.ini sets it against [fit] truth"
  else nok "fit recovery" "$(cat "$tmp/fit.txt")"; fi
  if awk -F, 'NR > 1 && $1 == 0.6 && $2 == 0.5 && $10 == 0 { t = 1 } NR > 1 && $2 == 2.5 && !($10 > 2) { bad = 1 }
             END { exit !(t && !bad) }' "$tmp/fit/fit.csv" \
     && grep -q '^consistent_points = ' "$tmp/fit/fit.ini"; then
    ok "the fit's paired comparison keeps the true point and rules out B = 2.5 (z_best > 2)"
  else
    nok "fit consistency set" "$(cat "$tmp/fit/fit.csv")"
  fi
  # (whether its refined estimate and standard error cover the truth is a
  # statistical property, measured over 24 seed pairs in tests/cli_long.sh)
  # threads: a 1 x 3 grid of 4 replicas (12 runs, shared unevenly), on 1 and on 3 threads
  small="--set fit.gammabar=0.6 --set fit.B=0.25,0.5,0.75 --set fit.replicas=4"
  # shellcheck disable=SC2086
  "$bin" fit "$fitcase" --quiet --threads 1 $small --reference "$tmp/fitref/histogram.csv" --out "$tmp/fit1" >/dev/null 2>&1
  # shellcheck disable=SC2086
  "$bin" fit "$fitcase" --quiet --threads 3 $small --reference "$tmp/fitref/histogram.csv" --out "$tmp/fit3" >/dev/null 2>&1
  if [ -s "$tmp/fit1/fit.csv" ] && cmp -s "$tmp/fit1/fit.csv" "$tmp/fit3/fit.csv" && cmp -s "$tmp/fit1/fit.ini" "$tmp/fit3/fit.ini"; then
    ok "fit.csv and fit.ini do not depend on the number of threads (1 and 3)"
  else nok "fit thread independence" "$(diff "$tmp/fit1/fit.ini" "$tmp/fit3/fit.ini" | head -5)"; fi
else
  nok "fit run" "$(cat "$tmp/fit.txt")"
fi
expect_error "[fit] truth takes a value per axis" "fit.truth: expected 2 values, one per [fit] axis (gammabar, B), got 1" run "$base" --set fit.truth=0.5
expect_error "fit without a reference" "fit needs a reference" fit "$fitcase"
expect_error "fit with a deterministic solver" "must be stochastic" fit "$fitcase" --reference "$tmp/fitref/histogram.csv" --set solver.kind=erk --set model.B=0

# flow-info on an exact field: plane Poiseuille, flux (2/3) umax height
cat >"$tmp/pois.ini" <<'INI'
[flow]
kind = poiseuille
umax = 2.3
y0 = 0
height = 1.7
[domain]
kind = box
xmin = 0
xmax = 3.1
ymin = 0
ymax = 1.7
INI
fi=$("$bin" flow-info "$tmp/pois.ini" 2>&1)
flux=$(printf '%s\n' "$fi" | awk '/x = 1.55/ {print $NF}')
if awk -v f="$flux" 'BEGIN { exit !(f - 2.0 / 3 * 2.3 * 1.7 < 1e-6 && 2.0 / 3 * 2.3 * 1.7 - f < 1e-6) }' \
   && printf '%s\n' "$fi" | grep -q 'divergence          max 0 1/s' \
   && printf '%s\n' "$fi" | grep -q 'largest speed       2.3 cm/s'; then
  ok "flow-info: Poiseuille flux (2/3) umax h, zero divergence, umax"
else
  nok "flow-info Poiseuille" "$fi"
fi

# a grid that does not cover the fluid domain is refused (u = 0 beyond it):
# the channel's file read in units ten times too small names both extents
# and the length_scale that matches; outside = zero says no flow there is
# meant; flow-info prints the grid's extent
expect_error "a grid smaller than the domain is refused with both extents and the matching length_scale" \
  "the grid covers x in [0, 2.9], y in [0, 0.5] cm, but the fluid domain (channel) spans x in [0, 29], y in [0, 5] cm, where the flow would be zero; [flow] length_scale = 0.1 cm per file unit (the domain is 10 times the grid's size: length_scale = 1 would match" \
  run cases/channel/channel.ini --set flow.length_scale=0.1
if "$bin" run cases/channel/channel.ini --quiet --out "$tmp/outside" --set flow.length_scale=0.1 --set flow.outside=zero \
     --set time.warmup=0 --set time.duration=0.04 --set output.vtk=no >/dev/null 2>"$tmp/err" \
   && grep -q '^status = complete' "$tmp/outside/run.ini"; then
  ok "[flow] outside = zero runs a case whose domain reaches beyond the grid"
else
  nok "outside = zero" "$(cat "$tmp/err")"
fi
fi=$("$bin" flow-info cases/channel/channel.ini 2>&1)
case $fi in *"grid extent         x in [0, 29], y in [0, 5] cm (no flow beyond)"*) ok "flow-info prints the grid's extent" ;;
  *) nok "flow-info extent" "$fi" ;; esac

# step = auto: 0.8 of the stiffest contact's stability limit, rounded to
# divide the frame interval; run.ini records it.  On the channel the
# stiffest contact is a particle against a wall, omega_c = 428 rad/s, and
# baoab's limit 2 / omega_c = 0.00467 s: the step is 0.04 / 11 s
"$bin" run cases/channel/channel.ini --quiet --out "$tmp/auto" --set time.duration=0.2 --set output.vtk=no >/dev/null 2>&1
if grep -q '^step = auto$' "$tmp/auto/run.ini" && grep -q '^contact = a particle against a wall$' "$tmp/auto/run.ini" \
   && awk -F' *= *' '$1 == "step_used" { s = $2 } $1 == "step_limit" { l = $2 } $1 == "contact_omega" { w = $2 }
        END { exit !(s == 0.04 / 11 && l > 0.00466 && l < 0.00468 && w > 427 && w < 429) }' "$tmp/auto/run.ini"; then
  ok "step = auto on the channel takes 0.04/11 s below baoab's limit 2/omega_c = 0.00467 s (a particle against a wall)"
else
  nok "step = auto" "$(grep 'step\|contact' "$tmp/auto/run.ini")"
fi
msg=$("$bin" run cases/channel/channel.ini --out "$tmp/auto8" --set solver.step=0.008 --set time.duration=0.04 \
      --set output.vtk=no 2>&1 >/dev/null)
case $msg in
  *"solver.step = 0.008 s is above baoab's stability limit 0.004674 s"*"a particle against a wall, omega = 427.9 rad/s"*)
    ok "a fixed step above the stability limit gets a warning naming the limit and the contact" ;;
  *) nok "step warning" "$msg" ;;
esac
expect_error "step = auto refused for a deterministic kind" "only the stochastic kinds" run "$base" --set solver.step=auto

out="$tmp/stale"
"$bin" run "$base" --quiet --out "$out" >/dev/null 2>&1
"$bin" run "$base" --quiet --out "$out" --set model.gamma=-1 >/dev/null 2>&1
rc=$?
if [ $rc -eq 2 ] && [ ! -e "$out/frames.csv" ] && [ ! -e "$out/run.ini" ]; then ok "a refused rerun leaves no earlier complete-looking result"; else nok "stale result after a refused rerun" "rc=$rc $(ls "$out")"; fi

# the committed CFD field conserves mass: the left end is closed, so the upper
# and lower channel fluxes balance (1 %); the right end joins the channels,
# so lower = outlet + riser (3 %); the outlet carries the 7.36 cm^2/s inflow
# (5 %: the grid flux at an opening reads low, its end nodes are corners)
fi=$("$bin" flow-info cases/channel/channel.ini 2>&1)
up=$(printf '%s\n' "$fi" | awk '/x = 14.5 .*upper channel/ {print $(NF-2)}')
lo=$(printf '%s\n' "$fi" | awk '/x = 14.5 .*lower channel/ {print $(NF-2)}')
out=$(printf '%s\n' "$fi" | awk '/ outlet$/ {print $(NF-1)}')
ris=$(printf '%s\n' "$fi" | awk '/riser \(up\)$/ {print $(NF-2)}')
if awk -v u="$up" -v l="$lo" -v o="$out" -v r="$ris" 'function abs(a) { return a < 0 ? -a : a }
       BEGIN { exit !(u < 0 && l > 0 && abs(u + l) < 0.01 * l && abs(l - o - r) < 0.03 * l \
                      && abs(o - 7.36) < 0.05 * 7.36) }'; then
  ok "channel field conserves mass: upper $up = -lower $lo, lower = outlet $out + riser $ris, outlet ~ inflow 7.36"
else
  nok "channel field fluxes" "$fi"
fi
if "$bin" run cases/channel/channel.ini --quiet --out "$tmp/ch60" --set time.duration=60 --set output.vtk=no >/dev/null 2>"$tmp/err"; then
  ok "the channel case (CFD flow, B = 0.5, baoab, step = auto) runs 60 s with no particle leaving"
else
  nok "channel case 60 s" "$(cat "$tmp/err")"
fi

# threads change no byte: a run of 2500 particles (above every loop's
# threshold for threads: pairs, lists, flow, noise) with both noises and
# pairwise coupling, on 1, 2 and 3 threads; run.ini differs only in its
# timings and thread count
thr="$tmp/threads.ini"
cat >"$thr" <<'INI'
[particles]
count = 2500
seed = 11
[model]
A = 0.3
B = 0.5
coupling = pairwise
[flow]
kind = shear
rate = 1.3
[domain]
kind = box
xmin = 0
xmax = 75
ymin = 0
ymax = 50
[time]
duration = 0.2
fps = 10
[solver]
kind = baoab
step = 0.002
[output]
vtk = no
INI
# and the adaptive erk kind (its vector operations on the threads too:
# the norms that choose its steps added in fixed blocks)
sed -e 's/^kind = baoab/kind = erk/' -e 's/^step = 0.002/step = 0/' -e 's/^A = 0.3/A = 0/' -e 's/^B = 0.5/B = 0/' \
    "$thr" >"$tmp/threads_erk.ini"
for kind in baoab erk; do
  ini=$thr; [ $kind = erk ] && ini=$tmp/threads_erk.ini
  trc=""
  for t in 1 2 3; do
    "$bin" run "$ini" --quiet --threads $t --out "$tmp/thr$t" >/dev/null 2>"$tmp/thr$t.err"; trc="$trc$?"
  done
  same=yes
  for t in 2 3; do
    for f in "$tmp"/thr1/*; do
      b=$(basename "$f")
      if [ "$b" = run.ini ]; then
        grep -Ev '^(wall_time_s|force_time_s|threads) = ' "$f" >"$tmp/a.ini"
        grep -Ev '^(wall_time_s|force_time_s|threads) = ' "$tmp/thr$t/$b" >"$tmp/b.ini"
        cmp -s "$tmp/a.ini" "$tmp/b.ini" || same="no ($b, $t threads)"
      else
        cmp -s "$f" "$tmp/thr$t/$b" || same="no ($b, $t threads)"
      fi
    done
  done
  if [ "$trc" = 000 ] && [ "$same" = yes ] && grep -q '^threads = 3$' "$tmp/thr3/run.ini" \
     && [ "$(wc -l <"$tmp/thr1/frames.csv")" -gt 7000 ]; then
    ok "2500 particles, $kind, on 1, 2 and 3 threads: every output the same bytes"
  else
    nok "threads change $kind outputs" "rc $trc, same: $same; $(cat "$tmp"/thr*.err)"
  fi
done
expect_error "--threads 0 refused" "--threads '0': expected a whole number >= 1" run "$base" --threads 0
