#!/bin/sh
# `ellipflow sweep`: every combination of the --set-grid values is a whole
# run in its own folder, summed up in sweep.csv (the grid's order, each
# point's observables); a point that fails is recorded with its reason and
# the others go on; the same bytes on 1 and 3 threads; run again, a sweep
# skips the points already done and resumes a killed one to the same
# sweep.csv; bad grids are refused before anything runs.  TAP, like
# tests/cli.sh.
set -u
plan=7 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

case_ini=tests/data/fit_box.ini
# eps0 = 0: no wall holds the particles, the run fails
grid="--set time.duration=20 --set-grid model.eps0=1000,0 --set-grid model.B=0.25,0.5,1"
# shellcheck disable=SC2086
"$bin" sweep "$case_ini" $grid --threads 1 --quiet --out "$tmp/s1" 2>"$tmp/err"
rc=$?
rows=$(($(wc -l <"$tmp/s1/sweep.csv" 2>/dev/null || echo 1) - 1))
head=$(head -1 "$tmp/s1/sweep.csv" 2>/dev/null)
if [ $rc -eq 0 ] && [ "$rows" = 6 ] && case $head in "point,model.eps0,model.B,status,frames,samples,sigma,"*",reason") true ;; *) false ;; esac \
   && [ "$(cut -d, -f2,3 "$tmp/s1/sweep.csv" | tail -n +2 | tr '\n' ' ')" = "1000,0.25 1000,0.5 1000,1 0,0.25 0,0.5 0,1 " ] \
   && [ -f "$tmp/s1/point_0002/run.ini" ] && [ -f "$tmp/s1/point_0002/frames.csv" ]; then
  ok "6 points in the grid's order (the last key fastest), each a whole run in point_NNNN"
else
  nok "sweep layout" "rc $rc, $rows rows: $head $(cat "$tmp/err")"
fi
if [ "$(awk -F, 'NR > 1 && $2 == 1000 && $4 == "complete" && $7 > 0' "$tmp/s1/sweep.csv" | wc -l)" = 3 ] \
   && [ "$(awk -F, 'NR > 1 && $2 == 0 && $4 == "failed"' "$tmp/s1/sweep.csv" | wc -l)" = 3 ] \
   && grep -q 'left the fluid domain' "$tmp/s1/sweep.csv" && grep -q '^failed = 3$' "$tmp/s1/sweep.ini"; then
  ok "the points without walls fail and are recorded with their reason; the others complete with their observables"
else
  nok "sweep failures" "$(cat "$tmp/s1/sweep.csv")"
fi

# shellcheck disable=SC2086
"$bin" sweep "$case_ini" $grid --threads 3 --quiet --out "$tmp/s3" 2>/dev/null
same=yes
cmp -s "$tmp/s1/sweep.csv" "$tmp/s3/sweep.csv" || same=no
for p in 0 1 2; do cmp -s "$tmp/s1/point_000$p/frames.csv" "$tmp/s3/point_000$p/frames.csv" || same=no; done
if [ $same = yes ]; then ok "sweep.csv and the points' frames: the same bytes on 1 and 3 threads"
else nok "sweep threads" "$(diff "$tmp/s1/sweep.csv" "$tmp/s3/sweep.csv" | head -4)"; fi

# resume: point 1 as a killed sweep leaves it (no run.ini), point 0 done
rm -f "$tmp/s3/point_0001/run.ini" "$tmp/s3/sweep.csv" "$tmp/s3/sweep.ini"
touch -d '2000-01-01' "$tmp/s3/point_0000/run.ini"
# shellcheck disable=SC2086
"$bin" sweep "$case_ini" $grid --threads 3 --quiet --out "$tmp/s3" 2>/dev/null
if cmp -s "$tmp/s1/sweep.csv" "$tmp/s3/sweep.csv" && [ -f "$tmp/s3/point_0001/run.ini" ] \
   && [ -n "$(find "$tmp/s3/point_0000/run.ini" ! -newermt '2001-01-01')" ]; then
  ok "run again, the sweep skips the points done (point 0 untouched) and reruns the unfinished one: the same sweep.csv"
else
  nok "sweep resume" "$(diff "$tmp/s1/sweep.csv" "$tmp/s3/sweep.csv" | head -4)"
fi

# the same folder with other values: refused, the earlier results kept
before=$(cat "$tmp/s3/sweep.csv")
msg=$("$bin" sweep "$case_ini" --set time.duration=20 --set-grid model.eps0=1000,0 --set-grid model.B=2,3,4 --quiet \
      --out "$tmp/s3" 2>&1 >/dev/null)
rc=$?
case $msg in
  *"point_0000 holds a finished run of other parameters"*)
    if [ $rc -ne 0 ] && [ "$(cat "$tmp/s3/sweep.csv")" = "$before" ] && grep -q '^B = 0.25$' "$tmp/s3/point_0000/run.ini"; then
      ok "a sweep into a folder of other parameters is refused before it runs, the folder as it was"
    else nok "sweep of other parameters" "rc $rc; $(ls "$tmp/s3")"; fi ;;
  *) nok "sweep of other parameters: message" "rc $rc: $msg" ;;
esac

expect_error "an unknown --set-grid key is refused before anything runs" "--set-grid model.Bogus (value 1 of 2)" \
  sweep "$case_ini" --set-grid model.Bogus=1,2
expect_error "a --set-grid value out of range is refused, naming it" "--set-grid model.B (value 2 of 2)" \
  sweep "$case_ini" --set-grid model.B=0.5,-1
