# tap.sh — what the command-line test scripts share (sourced, after they set
# `plan`): the TAP plan line, a scratch directory removed on exit, ok/nok,
# and an exit status that is the number of failures (or the script's own
# non-zero status if it died).  tests/run.sh checks that all of the plan ran.
echo "1..$plan"
bin=${1:-build/ellipflow}
tmp=$(mktemp -d)
n=0 failed=0
trap 'rc=$?; rm -rf "$tmp"; [ $rc -ne 0 ] && exit $rc; exit $failed' EXIT
ok() { n=$((n + 1)); echo "ok $n - $1"; }
nok() { n=$((n + 1)); failed=$((failed + 1)); echo "not ok $n - $1"; [ -n "${2:-}" ] && printf '    %s\n' "$2"; }
