#!/bin/sh
# Frames in HDF5 ([output] format = hdf5): frames.h5 holds the values of
# frames.csv (read back by h5dump, an independent reader) as exact doubles,
# the case's parameters as attributes, the image counts of a periodic
# domain; the same run writes the same bytes on 1 and 2 threads and after
# SIGKILL and resume; analyze reads it to the csv run's observables;
# particles.xmf indexes every frame; a failed run leaves frames.partial.h5;
# a cut file and an unknown format are refused with a message.  TAP, like
# tests/cli.sh.
set -u
plan=13 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

# 2500 particles: above the size where the loops run on threads
cat >"$tmp/h5.ini" <<'INI'
[particles]
count = 2500
seed = 5
[model]
A = 0.3
B = 0.5
coupling = pairwise
eps0 = 1
[flow]
kind = shear
rate = 0.05
[domain]
kind = box
xmin = 0
xmax = 80
ymin = 0
ymax = 50
[time]
duration = 2
fps = 10
[solver]
kind = baoab
step = 0.002
[output]
vtk = no
format = hdf5
INI
np=2500

"$bin" run "$tmp/h5.ini" --quiet --threads 1 --out "$tmp/a" >/dev/null 2>"$tmp/err"
"$bin" run "$tmp/h5.ini" --quiet --threads 1 --set output.format=csv --out "$tmp/c" >/dev/null 2>>"$tmp/err"
if [ -f "$tmp/a/frames.h5" ] && [ ! -e "$tmp/a/frames.csv" ] && [ -f "$tmp/c/frames.csv" ]; then
  ok "format = hdf5 writes frames.h5 and no frames.csv"
else
  nok "hdf5 run" "$(cat "$tmp/err"; ls "$tmp/a")"
fi

# h5values FILE NAME: the values of FILE's /NAME as h5dump reads them, one a
# line (row-major; floating point to 17 digits)
h5values() {
  h5dump -y -w 0 -m %.17g -d "/$2" -o "$tmp/h5values.txt" "$1" >/dev/null 2>&1 || return 1
  tr ',' '\n' <"$tmp/h5values.txt" | tr -d ' ' | grep -v '^$'
}
# column COL of frames.csv against h5dump's /NAME (row-major: frame, id)
col_matches() { # NAME COL
  h5values "$tmp/a/frames.h5" "$1" >"$tmp/$1.col" || { echo "h5dump /$1 failed"; return 1; }
  tail -n +2 "$tmp/c/frames.csv" | cut -d, -f"$2" | paste -d' ' - "$tmp/$1.col" |
    awk -v name="$1" '{ d = $1 - $2; if (d < 0) d = -d; s = $2 < 0 ? -$2 : $2;
                        if (NF != 2 || d > 1e-11 * (s > 1 ? s : 1)) { print name, NR, $0; bad = 1; exit } }
                      END { if (NR != '"$(( 21 * np ))"') { print name ": " NR " values"; bad = 1 } exit bad }'
}
why=""
for nc in t:1 x:3 y:4 vx:5 vy:6 theta:7 omega:8; do
  if [ "${nc%:*}" = t ]; then # one time a frame in frames.h5, one a row in frames.csv
    h5values "$tmp/a/frames.h5" t >"$tmp/t.col"
    [ "$(cut -d, -f1 "$tmp/c/frames.csv" | tail -n +2 | uniq | awk '{ printf "%.9f\n", $1 }')" = \
      "$(awk '{ printf "%.9f\n", $1 }' "$tmp/t.col")" ] || { why="/t"; break; }
  else
    why=$(col_matches "${nc%:*}" "${nc#*:}") || break
  fi
done
if [ -z "$why" ]; then ok "every t, x, y, vx, vy, theta, omega of frames.h5 (h5dump) is frames.csv's to 12 digits"
else nok "frames.h5 against frames.csv" "$why"; fi

attr() { h5dump -a "/$1" "$tmp/a/frames.h5" 2>/dev/null | tr -s ' \n' ' '; }
case "$(attr model.B) | $(attr solver.kind) | $(attr particles) | $(attr case)" in
  *"H5T_IEEE_F64LE"*"(0): 0.5 "*"|"*'"baoab"'*"|"*"(0): 2500 "*"|"*"[particles] count = 2500"*) ok "the case's parameters are attributes: model.B = 0.5 (a double), solver.kind, particles, the case text" ;;
  *) nok "attributes" "$(attr model.B) $(attr solver.kind)" ;;
esac

"$bin" run "$tmp/h5.ini" --quiet --threads 2 --out "$tmp/b" >/dev/null 2>&1
if cmp -s "$tmp/a/frames.h5" "$tmp/b/frames.h5"; then ok "frames.h5: the same bytes on 1 and 2 threads"
else nok "frames.h5 on 2 threads differs" "$(cmp "$tmp/a/frames.h5" "$tmp/b/frames.h5")"; fi

"$bin" analyze "$tmp/a" --quiet 2>"$tmp/err" && "$bin" analyze "$tmp/c" --quiet 2>>"$tmp/err"
why=""
for f in histogram.csv residence.csv regions.csv observables.ini; do cmp -s "$tmp/a/$f" "$tmp/c/$f" || why="$why $f"; done
if [ -z "$why" ] && [ -s "$tmp/a/histogram.csv" ]; then ok "analyze reads frames.h5 to the observables it reads from frames.csv"
else nok "analyze of frames.h5" "$(cat "$tmp/err") differ:$why"; fi

grids=$(grep -c '<Grid Name="frame_' "$tmp/a/particles.xmf")
slabs=$(grep -c 'frames.h5:/theta' "$tmp/a/particles.xmf")
# frame k reads row k of every array (x, y, z from x, vx, vy, theta, omega) of the 21 x 2500 arrays
rows=yes
k=0
while [ $k -lt 21 ]; do
  [ "$(grep -c "Format=\"XML\">$k 0 1 1 1 2500<" "$tmp/a/particles.xmf")" = 7 ] || rows="no (frame $k)"
  k=$((k + 1))
done
[ "$(grep -c 'Dimensions="21 2500" NumberType="Float" Precision="8" Format="HDF"' "$tmp/a/particles.xmf")" = 147 ] || rows="no (Dimensions)"
if [ "$grids" = 21 ] && [ "$slabs" = 21 ] && [ "$rows" = yes ] && grep -q 'CollectionType="Temporal"' "$tmp/a/particles.xmf"; then
  ok "particles.xmf: a temporal collection of the 21 frames, frame k on row k of frames.h5's 21 x 2500 arrays"
else
  nok "particles.xmf" "grids $grids, theta slabs $slabs, rows $rows"
fi

# SIGKILL just after the 1st and the 12th checkpoint, resume: the
# uninterrupted bytes.  The kills follow the run's progress, not a clock:
# checkpoint.bin holds the frame times and the flushed frames so far, so it
# grows by 3 x 8 + 8 bytes a checkpoint (every 3 frames)
sed 's/^format = hdf5/format = hdf5\ncheckpoint_every = 3/' "$tmp/h5.ini" >"$tmp/ck.ini"
sed -i 's/^duration = 2/duration = 12/' "$tmp/ck.ini"
"$bin" run "$tmp/ck.ini" --quiet --threads 1 --out "$tmp/ref" >/dev/null 2>&1
for at in 1 12; do
  rm -rf "$tmp/k"
  "$bin" run "$tmp/ck.ini" --quiet --threads 1 --out "$tmp/k" >/dev/null 2>&1 &
  pid=$!
  first=""
  while kill -0 $pid 2>/dev/null; do
    size=$( (wc -c <"$tmp/k/checkpoint.bin") 2>/dev/null || echo 0)
    [ -z "$first" ] && [ "$size" -gt 0 ] && first=$size
    [ -n "$first" ] && [ "$size" -ge $((first + (at - 1) * 32)) ] && break
    sleep 0.01
  done
  if ! kill -9 $pid 2>/dev/null; then wait $pid; nok "kill after checkpoint $at: the run finished first"; continue; fi
  wait $pid 2>/dev/null
  if "$bin" resume "$tmp/k" --quiet --threads 2 2>"$tmp/err" && cmp -s "$tmp/ref/frames.h5" "$tmp/k/frames.h5"; then
    ok "SIGKILL after checkpoint $at, resume on 2 threads: frames.h5 has the uninterrupted bytes (from frame $(sed -n 's/^resumed_at_frame = //p' "$tmp/k/run.ini"))"
  else
    nok "hdf5 resume after checkpoint $at" "$(cat "$tmp/err"; ls "$tmp/k")"
  fi
done

# a periodic channel: the image counts are frames.csv's
cat >"$tmp/per.ini" <<'INI'
[particles]
count = 30
seed = 3
[model]
gamma = 5
A = 0.3
B = 0.5
[flow]
kind = uniform
ux = 3
[domain]
kind = periodic
xmin = 0
xmax = 4
ymin = 0
ymax = 4
[time]
duration = 3
fps = 5
[solver]
kind = baoab
step = 0.002
[output]
vtk = no
format = hdf5
INI
"$bin" run "$tmp/per.ini" --quiet --out "$tmp/p" >/dev/null 2>"$tmp/err"
"$bin" run "$tmp/per.ini" --quiet --set output.format=csv --out "$tmp/pc" >/dev/null 2>>"$tmp/err"
got=$(h5values "$tmp/p/frames.h5" image_x | tr '\n' ' ')
want=$(tail -n +2 "$tmp/pc/frames.csv" | cut -d, -f9 | tr '\n' ' ')
max=$(echo "$want" | tr ' ' '\n' | sort -n | tail -1)
if [ -n "$got" ] && [ "$got" = "$want" ] && [ "$max" -ge 2 ]; then ok "periodic domain: /image_x is frames.csv's image_x (up to $max images)"
else nok "periodic image counts" "$(cat "$tmp/err") max $max"; fi

# a run that fails: frames.partial.h5, no frames.h5
sed -e 's/^rate = 0.05/rate = 4/' -e 's/^xmax = 80/xmax = 40/' "$tmp/h5.ini" >"$tmp/fail.ini"
"$bin" run "$tmp/fail.ini" --quiet --out "$tmp/f" >/dev/null 2>"$tmp/err"
rc=$?
if [ $rc -ne 0 ] && [ -f "$tmp/f/frames.partial.h5" ] && [ ! -e "$tmp/f/frames.h5" ] && [ -f "$tmp/f/run.failed.ini" ] \
   && grep -q "frames.partial.h5" "$tmp/err"; then
  ok "a failed run leaves frames.partial.h5 and run.failed.ini, never frames.h5"
else
  nok "failed hdf5 run" "rc $rc: $(cat "$tmp/err"; ls "$tmp/f")"
fi

# a failure while closing (particles.xmf cannot be written: a folder of
# that name): the run is failed, never complete-looking
mkdir -p "$tmp/late/particles.xmf"
"$bin" run "$tmp/h5.ini" --quiet --out "$tmp/late" >/dev/null 2>"$tmp/err"
rc=$?
if [ $rc -ne 0 ] && [ ! -e "$tmp/late/run.ini" ] && [ ! -e "$tmp/late/frames.h5" ] && [ -f "$tmp/late/frames.partial.h5" ] \
   && grep -q '^status = failed' "$tmp/late/run.failed.ini" && grep -q 'particles.xmf' "$tmp/err"; then
  ok "a failure while closing the outputs leaves frames.partial.h5 and run.failed.ini, never run.ini"
else
  nok "late failure" "rc $rc: $(cat "$tmp/err"; ls "$tmp/late")"
fi

# a cut file: analyze names it
head -c 20000 "$tmp/a/frames.h5" >"$tmp/cut.h5" && mv "$tmp/cut.h5" "$tmp/a/frames.h5"
msg=$("$bin" analyze "$tmp/a" --quiet 2>&1 >/dev/null)
case $msg in *"frames.h5"*) ok "a cut frames.h5: analyze refuses it and names it" ;; *) nok "cut frames.h5" "$msg" ;; esac
expect_error "an unknown [output] format is refused with the names allowed" "[output] format" run "$tmp/h5.ini" --set output.format=parquet
