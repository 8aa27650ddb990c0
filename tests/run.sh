#!/bin/sh
# Run the test suite for each build directory given (default: build):
# every cmocka binary (TAP output) and the command-line tests.  Ends with
# one line "N passed, N failed"; exits non-zero if anything failed.
set -u
cd "$(dirname "$0")/.." || exit 1
[ $# -eq 0 ] && set -- build
pass=0
fail=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
for b in "$@"; do
  for t in "$b"/tests/test_*; do
    [ -x "$t" ] || continue
    name="$b/$(basename "$t")"
    if [ "${VALGRIND:-0}" = 1 ]; then
      runner="valgrind -q --error-exitcode=99 --leak-check=full"
    else
      runner=""
    fi
    CMOCKA_MESSAGE_OUTPUT=TAP $runner "$t" >"$log" 2>&1
    rc=$?
    p=$(grep -c '^ok ' "$log")
    f=$(grep -c '^not ok ' "$log")
    if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
    pass=$((pass + p))
    fail=$((fail + f))
    if [ "$f" -ne 0 ]; then echo "FAILED: $name"; cat "$log"; else echo "$name: $p passed"; fi
  done
  out=$(sh tests/cli.sh "$b/ellipflow" 2>&1)
  p=$(printf '%s\n' "$out" | grep -c '^ok ')
  f=$(printf '%s\n' "$out" | grep -c '^not ok ')
  pass=$((pass + p))
  fail=$((fail + f))
  if [ "$f" -ne 0 ]; then printf '%s\n' "$out" | grep -A3 '^not ok'; fi
  echo "$b/cli: $p passed, $f failed"
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
