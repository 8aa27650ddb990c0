#!/bin/sh
# make fuzz: run each libFuzzer harness build-fuzz/fuzz_NAME for FUZZ_SECONDS
# (default 60) on its seed corpus tests/fuzz/corpus/NAME plus what earlier
# runs found (build-fuzz/corpus/NAME), then replay every regression input
# of tests/fuzz/regressions/NAME (inputs that once crashed: each must now
# run clean).  A crash, leak or sanitizer report fails the target; its input
# is kept as build-fuzz/crash-NAME-*.  Prints one line a target and exits 0
# only when every target ran clean.
#
#   FUZZ_SECONDS=600 sh scripts/fuzz.sh case initial grid_text grid_vtk reference
set -u
cd "$(dirname "$0")/.." || exit 1
secs=${FUZZ_SECONDS:-60}
failed=0
for t in "$@"; do
  bin=build-fuzz/fuzz_$t
  [ -x "$bin" ] || { echo "fuzz $t: $bin is missing (make fuzz builds it)"; failed=$((failed + 1)); continue; }
  mkdir -p "build-fuzz/corpus/$t"
  log=build-fuzz/fuzz_$t.log
  # -rss_limit_mb: a reader must not need more than 2 GB for any input;
  # -max_len 65536: grids and case files of realistic size
  if "$bin" -max_total_time="$secs" -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
       -artifact_prefix="build-fuzz/crash-$t-" "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    status="ok: ${runs:-?} inputs in ${secs} s, ${cov:-cov: ?}, corpus $(ls "build-fuzz/corpus/$t" | wc -l) files"
  else
    status="FAILED (see $log; the input is build-fuzz/crash-$t-*)"
    failed=$((failed + 1))
  fi
  if [ -d "tests/fuzz/regressions/$t" ] && [ -n "$(ls "tests/fuzz/regressions/$t")" ]; then
    if "$bin" "tests/fuzz/regressions/$t"/* >"$log.regressions" 2>&1; then
      status="$status; $(ls "tests/fuzz/regressions/$t" | wc -l) regression inputs clean"
    else
      status="$status; a REGRESSION input fails (see $log.regressions)"
      failed=$((failed + 1))
    fi
  fi
  echo "fuzz $t: $status"
done
echo "fuzz: $failed of $# targets failed"
[ "$failed" -eq 0 ]
