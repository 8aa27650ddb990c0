# tap.sh — what the command-line test scripts share (sourced, after they set
# `plan`): the TAP plan line, a scratch directory removed on exit, ok/nok,
# expect_error, and an exit status that is the number of failures (or the script's own
# non-zero status if it died).  tests/run.sh checks that all of the plan ran.
echo "1..$plan"
bin=${1:-build/ellipflow}
tmp=$(mktemp -d)
n=0 failed=0
trap 'rc=$?; rm -rf "$tmp"; [ $rc -ne 0 ] && exit $rc; exit $failed' EXIT
ok() { n=$((n + 1)); echo "ok $n - $1"; }
nok() { n=$((n + 1)); failed=$((failed + 1)); echo "not ok $n - $1"; [ -n "${2:-}" ] && printf '    %s\n' "$2"; }
# expect_error NAME MESSAGE ARGS...: `ellipflow ARGS --out DIR` must exit
# non-zero with MESSAGE in its error, and leave no complete-looking output
expect_error() {
  name=$1 want=$2
  shift 2
  out="$tmp/out_$n"
  msg=$("$bin" "$@" --out "$out" 2>&1 >/dev/null)
  rc=$?
  if [ $rc -eq 0 ]; then nok "$name: exit 0" "$msg"; return; fi
  case $msg in *"$want"*) ;; *) nok "$name: message" "got: $msg"; return ;; esac
  if [ -e "$out/frames.csv" ] || [ -e "$out/frames.h5" ] || [ -e "$out/run.ini" ]; then nok "$name: left complete-looking output"; return; fi
  ok "$name"
}
