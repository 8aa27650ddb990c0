#!/bin/sh
# Checkpoint and resume ([output] checkpoint_every, `ellipflow resume DIR`):
# a run killed with SIGKILL at several points and resumed writes the bytes
# of the uninterrupted run, for a stochastic kind (whose state is saved) and
# an adaptive SUNDIALS kind (restarted at every checkpoint, in both runs);
# checkpoints change nothing in a stochastic run; a completed, a failed, a
# checkpoint-less, a corrupt, a foreign and another version's checkpoint,
# and outputs that are not the checkpoint's, are refused with a message and
# leave the folder as it was.  TAP, like tests/cli.sh.
set -u
plan=14 # the number of tests below: add a test, raise it
. "$(dirname "$0")/tap.sh"

case_ini="$tmp/ck.ini"
cp tests/data/ck_box.ini "$case_ini"
lines_per_frame=1200

skip='^$' # run.ini lines same_run leaves out here, beyond the process's own
same() { same_run "$1" "$2" "$skip"; }

# kill_at CASE DIR FRAME: run CASE into DIR, SIGKILL it once frames.csv.part
# holds FRAME frames; prints "killed" or "finished" (the run got there first)
kill_at() {
  rm -rf "$2"
  "$bin" run "$1" --quiet --out "$2" >/dev/null 2>&1 &
  pid=$!
  want=$(($3 * lines_per_frame))
  while kill -0 $pid 2>/dev/null; do
    got=$( (wc -l <"$2/frames.csv.part") 2>/dev/null || echo 0)
    [ "$got" -ge "$want" ] && break
    sleep 0.01
  done
  if kill -9 $pid 2>/dev/null; then wait $pid 2>/dev/null; echo killed; else wait $pid 2>/dev/null; echo finished; fi
}

ref="$tmp/ref"
if "$bin" run "$case_ini" --quiet --out "$ref" >/dev/null 2>"$tmp/err" && [ ! -e "$ref/checkpoint.bin" ]; then
  ok "a run with checkpoints completes and removes its checkpoint"
else
  nok "checkpointed run" "$(cat "$tmp/err"; ls "$ref")"
fi
sed 's/^checkpoint_every = 4/checkpoint_every = 0/' "$case_ini" >"$tmp/nock.ini"
"$bin" run "$tmp/nock.ini" --quiet --out "$tmp/nock" >/dev/null 2>&1
skip='^(checkpoint_every|case) = '
if why=$(same "$ref" "$tmp/nock"); then ok "checkpoints change no byte of a baoab run (run.ini: but the key and the case path)"
else nok "checkpoints changed a baoab run" "$why"; fi
skip='^$'

# killed after the first checkpoint (frame 4), between two, and late;
# resumed on 1, 2 and 3 threads (the run itself had the default, all cores)
for at in 6:1 15:2 27:3; do
  frame=${at%:*} threads=${at#*:}
  k=$(kill_at "$case_ini" "$tmp/k$frame" $frame)
  if [ "$k" != killed ]; then nok "killed at frame $frame: the run finished first" "$k"; continue; fi
  if "$bin" resume "$tmp/k$frame" --quiet --threads $threads 2>"$tmp/err" && why=$(same "$ref" "$tmp/k$frame"); then
    ok "SIGKILL near frame $frame, resume on $threads threads: every output the uninterrupted bytes (from frame $(sed -n 's/^resumed_at_frame = //p' "$tmp/k$frame/run.ini"))"
  else
    nok "resume after a kill near frame $frame" "$(cat "$tmp/err") ${why:-}"
  fi
done

# an adaptive kind: restarted at checkpoints, in the uninterrupted run too
sed -e 's/^kind = baoab/kind = erk/' -e 's/^step = 0.002/step = 0/' -e 's/^A = 0.3/A = 0/' -e 's/^B = 0.5/B = 0/' \
    "$case_ini" >"$tmp/erk.ini"
"$bin" run "$tmp/erk.ini" --quiet --out "$tmp/erkref" >/dev/null 2>&1
k=$(kill_at "$tmp/erk.ini" "$tmp/erkk" 14)
if [ "$k" = killed ] && "$bin" resume "$tmp/erkk" --quiet 2>"$tmp/err" && why=$(same "$tmp/erkref" "$tmp/erkk"); then
  ok "erk (adaptive): SIGKILL and resume give the uninterrupted bytes"
else
  nok "erk resume" "$k $(cat "$tmp/err") ${why:-}"
fi

# refusals: each names the folder or file and leaves it as it was
refused() { # NAME MESSAGE DIR
  before=$(ls -l "$3" 2>/dev/null | md5sum)
  msg=$("$bin" resume "$3" 2>&1 >/dev/null)
  rc=$?
  after=$(ls -l "$3" 2>/dev/null | md5sum)
  case $msg in *"$2"*) ;; *) nok "$1: message" "rc $rc, got: $msg"; return ;; esac
  if [ $rc -eq 0 ] || [ "$before" != "$after" ]; then nok "$1: exit $rc or the folder changed"; return; fi
  ok "$1"
}
refused "resume of a completed run refused" "the run completed (run.ini is there): nothing to resume" "$ref"
sed -e 's/^rate = 0.05/rate = 4/' "$case_ini" >"$tmp/fail.ini" # the shear pushes particles through the walls
"$bin" run "$tmp/fail.ini" --quiet --out "$tmp/failed" >/dev/null 2>&1
refused "resume of a failed run refused" "the run failed (run.failed.ini says why)" "$tmp/failed"
k=$(kill_at "$case_ini" "$tmp/early" 1)
refused "a run killed before its first checkpoint: no checkpoint" "checkpoint.bin: cannot open it" "$tmp/early"

k=$(kill_at "$case_ini" "$tmp/bad" 9)
cp -r "$tmp/bad" "$tmp/bad2"; cp -r "$tmp/bad" "$tmp/bad3"; cp -r "$tmp/bad" "$tmp/bad4"
size=$(wc -c <"$tmp/bad/checkpoint.bin")
printf 'X' | dd of="$tmp/bad/checkpoint.bin" bs=1 seek=$((size / 2)) conv=notrunc 2>/dev/null
refused "a corrupt checkpoint (one byte changed) refused" "refused: corrupt (its checksum does not match)" "$tmp/bad"
printf 'x,y\n1,2\n' >"$tmp/bad2/checkpoint.bin"
refused "a file that is no checkpoint refused" "refused: not an ellipflow checkpoint" "$tmp/bad2"
printf '9.9.9' | dd of="$tmp/bad3/checkpoint.bin" bs=1 seek=31 conv=notrunc 2>/dev/null
refused "another version's checkpoint refused" "refused: written by ellipflow 9.9.9" "$tmp/bad3"
"$bin" run "$case_ini" --quiet --set particles.seed=12 --out "$tmp/other" >/dev/null 2>&1
cp "$tmp/other/frames.csv" "$tmp/bad4/frames.csv.part" # another run's frames
refused "frames of another run refused" "frames.csv.part: cannot resume from it: its bytes are not those the checkpoint saw" "$tmp/bad4"
expect_error "checkpoint_every < 0 refused" "[output] checkpoint_every = '-1'" run "$case_ini" --set output.checkpoint_every=-1
