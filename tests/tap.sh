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
# same_run A B [SKIP]: every file of run folder A (vtk/ included) in B with
# the same bytes, and no other file; run.ini compared without the lines that
# measure the process or name its MPI ranks (and those matching SKIP).
# Prints the first file that differs.
same_run() {
  measured='^(wall_time_s|force_time_s|threads|neighbour_list_builds|neighbour_list_pairs|resumed_at_frame|mpi_[a-z_]*) = |^; one run over MPI|^; drift of its slab'
  for f in "$1"/* "$1"/vtk/*; do
    [ -f "$f" ] || continue
    b=${f#"$1"/}
    if [ "$b" = run.ini ]; then
      grep -Ev "$measured" "$f" | grep -Ev "${3:-^$}" >"$tmp/same_a.ini"
      grep -Ev "$measured" "$2/$b" 2>/dev/null | grep -Ev "${3:-^$}" >"$tmp/same_b.ini"
      cmp -s "$tmp/same_a.ini" "$tmp/same_b.ini" || { echo "$b: $(diff "$tmp/same_a.ini" "$tmp/same_b.ini" | head -3)"; return 1; }
    else
      cmp -s "$f" "$2/$b" || { echo "$b"; return 1; }
    fi
  done
  [ "$(ls "$1" | sort)" = "$(ls "$2" | sort)" ] || { echo "file lists: $(ls "$2" | tr '\n' ' ')"; return 1; }
  return 0
}
