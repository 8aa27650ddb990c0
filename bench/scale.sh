#!/bin/sh
# bench/scale.sh — production scale (issue 11): threads, the pair loop's
# cost per particle-step from N = 1,000 up, walls that hold at large N, the
# gridded flow's cost against an analytic flow, memory per particle.
# Writes bench/scale.md (through a temporary file and mv).  `make bench`
# runs it after building; by hand: `make && sh bench/scale.sh`.
#
# Settings (environment):
#   SCALE_PLAN    "N:steps ..." of the throughput table (default below)
#   SCALE_WALLS   "N ..." boxes run 60 s for the walls table (default 10000)
#   SCALE_CHANNEL seconds of the channel runs (default 300: long enough that
#                 reading and preparing the grid is a small part)
#   SCALE_FORMATS N of the output table (default 100000)
#   SCALE_ERK     "N:steps ..." of the ERK table (default 10000:512 100000:64)
#   SCALE_BIN     the program (default bin/ellipflow)
#   SCALE_OUT     the results file (default bench/scale.md)
#
# The workload: the lattice of bench/run.sh (area fraction 0.3, l = 0.49,
# d = 0.25) in a walled box 8 times wider than high under shear 1.3 1/s,
# baoab at 2^-10 s, rotational noise B = 0.5, pairwise coupling with
# eps0 = 0.1 g cm^2/s^2: the pair strength the mean-field benchmark of
# bench/run.sh has at N = 10,000 (1000 / N), here the same at every N, so
# that the dynamics, and the work per particle, do not change with N.
# Each size runs at 1 and at 2 threads, one process at a time, in turn
# (1, 2, 1, 2: the faster of each pair is kept), so the ratio of the two is
# measured within one stretch of the machine's load.
#
# The output table: the N = 1e5 lattice, 64 steps, a frame every 8 (9
# frames), with frames.csv, frames.h5 uncompressed and at deflate level 1,
# one thread, twice each in turn, the faster kept; the bytes a particle
# takes in a frame, and the wall time.
#
# The ERK table: the lattice at N = 1e4 and 1e5, the default ERK table
# (Dormand-Prince, 7 stages) at the fixed step 2^-10 s, no noise, 1 and 2
# threads in turn, twice, the faster kept; with build/bench/nvec's timings
# of the vector operations an ERK step spends its time in.
#
# The walls table: a square box, 60 s, mean-field at the paper's
# eps0 = 1000 against pairwise at eps0 = 40 (the channel case's 1000 / 25 a
# pair), both cores, the shear rate set so that the flow runs into the side
# walls at 36.8 cm/s at every N (1.3 1/s at N = 1e4).
set -eu

cd "$(dirname "$0")/.."
bin=${SCALE_BIN:-bin/ellipflow}
out=${SCALE_OUT:-bench/scale.md}
plan=${SCALE_PLAN:-"1000:8192 10000:2048 100000:512 1000000:256"}
walls=${SCALE_WALLS:-"10000"}
chan=${SCALE_CHANNEL:-300}
formats_n=${SCALE_FORMATS:-100000}
erkplan=${SCALE_ERK:-"10000:512 100000:64"}
nvec=${SCALE_NVEC:-build/bench/nvec}
L=0.49 D=0.25 PHI=0.3 STEP=0.0009765625 SEED=20261215

[ -x "$bin" ] || { echo "bench/scale.sh: $bin not found; run 'make' first" >&2; exit 1; }
tmp=$(mktemp -d "${TMPDIR:-/tmp}/ellipflow-scale.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
key() { sed -n "s/^$2 = //p" "$1" | head -n 1; }
runkey() { sed -n "/^\[run\]/,\$ s/^$2 = //p" "$1" | head -n 1; } # a key of run.ini's [run] section

# mkcase N STEPS ASPECT FILE: the lattice case (duration STEPS x 2^-10 s)
. bench/lattice_case.sh

# runone INI THREADS DIR: run, "wall force_s rss_kB status force_evals listed_pairs" on stdout
# (listed_pairs: run.ini's neighbour_list_pairs, the lists' pairs and particle-ghost pairs at the end)
# (PIN: a taskset prefix, or empty)
runone() {
  if $PIN /usr/bin/time -f '%M' -o "$3.mem" "$bin" run "$1" --threads "$2" --quiet --out "$3" 2>"$3.err"; then st=ok
  else st=failed; fi
  if [ -f "$3/run.ini" ]; then
    c=$(runkey "$3/run.ini" neighbour_list_pairs | cut -d' ' -f1)
    echo "$(key "$3/run.ini" wall_time_s) $(key "$3/run.ini" force_time_s) $(tail -n 1 "$3.mem") $st $(key "$3/run.ini" force_evals) ${c:-0}"
  else echo "- - $(tail -n 1 "$3.mem") $st - -"; fi
}

: >"$tmp/thr"
for item in $plan; do
  n=${item%%:*} steps=${item#*:}
  echo "bench/scale: N = $n, $steps steps, 1 and 2 threads" >&2
  short=$((steps / 8)); [ "$short" -ge 4 ] || short=4
  mkcase "$n" "$short" 8 "$tmp/s$n.ini" # (mkcase sets n and steps: the short one first)
  mkcase "$n" "${item#*:}" 8 "$tmp/c$n.ini"
  for rep in 1 2; do
    for t in 1 2; do
      # one thread: on core 0, then on core 1 (the host's two cores can differ by half: the faster counts)
      PIN=""; [ "$t" = 1 ] && PIN="taskset -c $(( (rep - 1) % $(nproc) ))"
      set -- $(runone "$tmp/c$n.ini" $t "$tmp/r$n.$t.$rep")
      long="$1 $2 $3 $4 $5 $6"
      set -- $(runone "$tmp/s$n.ini" $t "$tmp/q$n.$t.$rep")
      echo "$n $steps $t $rep $long $short $1 $4" >>"$tmp/thr"
    done
  done
done

: >"$tmp/fmt"
echo "bench/scale: output formats, N = $formats_n, 9 frames" >&2
mkcase "$formats_n" 64 8 "$tmp/f.ini"
sed -i 's/^fps = .*/fps = 128/' "$tmp/f.ini"
for rep in 1 2; do
  for f in csv:0 hdf5:0 hdf5:1; do
    fmt=${f%:*} lv=${f#*:}
    d="$tmp/f$fmt$lv.$rep"
    if "$bin" run "$tmp/f.ini" --threads 1 --quiet --out "$d" --set output.format=$fmt \
         --set output.compression=$lv 2>"$d.err"; then
      file=$d/frames.csv; [ "$fmt" = hdf5 ] && file=$d/frames.h5
      echo "$fmt $lv $(key "$d/run.ini" wall_time_s) $(wc -c <"$file") $(runkey "$d/run.ini" frames)" >>"$tmp/fmt"
    else
      echo "$fmt $lv failed" >>"$tmp/fmt"
    fi
  done
done

: >"$tmp/erk"
for item in $erkplan; do
  n=${item%%:*} steps=${item#*:}
  echo "bench/scale: erk, N = $n, $steps steps, 1 and 2 threads" >&2
  mkcase "$n" "$steps" 8 "$tmp/e$n.ini"
  sed -i -e 's/^kind = baoab/kind = erk/' -e 's/^B = 0.5/B = 0/' "$tmp/e$n.ini"
  for rep in 1 2; do
    for t in 1 2; do
      set -- $(runone "$tmp/e$n.ini" $t "$tmp/e$n.$t.$rep")
      echo "$n $steps $t $rep $1 $2 $3 $4" >>"$tmp/erk"
    done
  done
done
if [ -x "$nvec" ]; then "$nvec" >"$tmp/nvec" 2>&1 || echo "FAILED: $(tail -n 1 "$tmp/nvec")" >"$tmp/nvec"
else echo "($nvec not built: make bench builds it)" >"$tmp/nvec"; fi

: >"$tmp/walls"
for n in $walls; do
  mkcase "$n" 61440 1 "$tmp/w$n.ini"
  # the shear at the side walls as in the N = 1e4 box (1.3 1/s x 28.3 cm =
  # 36.8 cm/s): a bounded potential holds against a drag up to a limit, and
  # shear into a closed box's walls grows with the box (docs/model.md)
  rate=$(awk -F' = ' '$1 == "ymax" { printf "%.6g", 36.8 / $2 }' "$tmp/w$n.ini")
  # mean-field at the paper's eps0 = 1000 (each pair 1000 / N), pairwise at 40 a pair
  for c in mean-field:1000 pairwise:40; do
    coupling=${c%%:*} eps=${c#*:}
    echo "bench/scale: walls, N = $n square box, $coupling, shear $rate 1/s, 60 s" >&2
    if "$bin" run "$tmp/w$n.ini" --quiet --out "$tmp/w$n$coupling" --set model.coupling=$coupling \
         --set model.eps0=$eps --set flow.rate="$rate" 2>"$tmp/w$n$coupling.err"; then
      echo "$n $rate $coupling $eps completed $(key "$tmp/w$n$coupling/run.ini" wall_time_s)" >>"$tmp/walls"
    else
      why=$(grep -o 'particle [0-9]* left the fluid domain at t = [0-9.e+-]* s' "$tmp/w$n$coupling.err" | head -n 1)
      echo "$n $rate $coupling $eps failed ${why:-$(head -n 1 "$tmp/w$n$coupling.err")}" >>"$tmp/walls"
    fi
  done
done

echo "bench/scale: the channel, gridded and analytic flow, $chan s each, in turn" >&2
# Plane Poiseuille across the channel's height (umax 3 cm/s, y in [0, 5]),
# analytic and sampled on the CFD grid's 581 x 101 nodes (0.05 cm): the
# same flow, so the same paths (to the interpolation's error) and the same
# pair work; the difference is the cost of the gridded flow alone.  The
# channel's own CFD grid runs beside them for its absolute time.
awk 'BEGIN { print "# x y ux uy: plane Poiseuille, umax 3 cm/s across y in [0, 5]"
             for (j = 0; j <= 100; j++) for (i = 0; i <= 580; i++) { x = 0.05 * i; y = 0.05 * j
               printf "%.10g %.10g %.17g 0\n", x, y, 4 * 3 * y * (5 - y) / 25 } }' >"$tmp/poiseuille.txt"
: >"$tmp/flow"
for rep in 1 2 3; do
  set -- cases/channel/channel.ini --quiet --threads 1 --set time.duration=$chan --set output.vtk=no
  "$bin" run "$@" --out "$tmp/fa" --set flow.kind=poiseuille --set flow.umax=3 --set flow.y0=0 \
    --set flow.height=5 2>/dev/null && a=$(key "$tmp/fa/run.ini" wall_time_s) || a=-
  "$bin" run "$@" --out "$tmp/fg" --set flow.kind=grid --set "flow.file=$tmp/poiseuille.txt" 2>/dev/null \
    && g=$(key "$tmp/fg/run.ini" wall_time_s) || g=-
  "$bin" run "$@" --out "$tmp/fc" 2>/dev/null && c=$(key "$tmp/fc/run.ini" wall_time_s) || c=-
  echo "$g $a $c" >>"$tmp/flow"
done

{
  echo "# Production scale"
  echo
  echo "Written by \`make bench\` (bench/scale.sh) on $(date -u '+%Y-%m-%d %H:%M') UTC; rerun it rather than edit."
  echo "ellipflow at commit $(git rev-parse --short HEAD 2>/dev/null || echo '?'), $(nproc) cores, load average"
  echo "$(cut -d' ' -f1-3 /proc/loadavg) at the end."
  echo
  echo "## Threads and the cost per particle-step"
  echo
  echo "baoab, B = 0.5, pairwise coupling (eps0 = 0.1 a pair, as the mean-field benchmark at N = 10,000),"
  echo "the lattice at area fraction 0.3 in a walled box"
  echo "8 times wider than high, shear 1.3 1/s, step 2^-10 s. A step's time is the difference of the"
  echo "wall_time_s of a run of the table's steps and of one an eighth as long (at least 4 steps), over"
  echo "the difference in steps: reading the case, the set-up and the frames cancel (the set-up column"
  echo "is what they take, one thread). The faster of two pairs of runs at each thread count, in turn;"
  echo "one thread runs on core 0, then on core 1 (taskset): this host's two cores have differed by half."
  echo "A force evaluation per listed pair: the long run's force_time_s over its force evaluations and"
  echo "the pairs and particle-ghost pairs in its neighbour lists at the end (run.ini's"
  echo "neighbour_list_pairs): the lists' rebuilds, the orientations and the pair loop, a pair."
  echo
  echo "| N | steps | a step, 1 thread (ms) | particle-steps/s, 1 thread | a step, 2 threads (ms) | particle-steps/s, 2 threads | speed-up | cost per particle-step vs N = first, 1 thread | a force evaluation per listed pair, 1 thread (ns) | set-up and two frames, 1 thread (s) | peak RSS per particle, 2 threads (bytes) |"
  echo "| ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"
  awk '{ key = $1 " " $3
         if ($8 != "ok" || $13 != "ok") { bad[key] = 1; next }
         st = ($5 - $12) / ($2 - $11)
         if (!(key in w) || st < w[key]) { w[key] = st; su[key] = $12 - $11 * st; pc[key] = $10 > 0 ? 1e9 * $6 / $9 / $10 : 0 }
         if ($3 == 2) rss[$1] = $7
         steps[$1] = $2; if (!($1 in seen)) { seen[$1] = 1; order[++k] = $1 } }
       END { for (i = 1; i <= k; i++) { n = order[i]; a = w[n " 1"]; b = w[n " 2"]
               if (a == "" || b == "" || a <= 0 || b <= 0) { printf "| %d | %d | FAILED | | | | | | | | |\n", n, steps[n]; continue }
               c = a / n; if (i == 1) c0 = c
               printf "| %d | %d | %.3f | %.3g | %.3f | %.3g | %.2f | %.2f | %.0f | %.2f | %.0f |\n", n, steps[n], 1e3 * a,
                      n / a, 1e3 * b, n / b, a / b, c / c0, pc[n " 1"], su[n " 1"], rss[n] * 1024 / n } }' "$tmp/thr"
  echo
  echo "## Frames on the disk"
  echo
  echo "The lattice at N = $formats_n, 64 steps, a frame every 8 (9 frames), one thread; the faster of two"
  echo "runs of each. Bytes a particle takes in a frame (t, id, x, y, vx, vy, theta, omega), and what 250"
  echo "frames of 10^6 particles would take."
  echo
  echo "| frames file | wall (s) | bytes per particle-frame | 250 frames of 1e6 particles (GB) |"
  echo "| --- | ---: | ---: | ---: |"
  awk -v n="$formats_n" '$3 == "failed" { bad[$1 " " $2] = 1; next }
       { k = $1 " " $2; if (!(k in w) || $3 < w[k]) w[k] = $3; b[k] = $4; fr[k] = $5; if (!(k in s)) { s[k] = 1; o[++m] = k } }
       END { for (i = 1; i <= m; i++) { k = o[i]; split(k, p, " ")
               name = p[1] == "csv" ? "frames.csv (12 digits)" : sprintf("frames.h5, deflate %d (doubles)", p[2])
               bpf = b[k] / (n * fr[k])
               printf "| %s | %.2f | %.1f | %.1f |\n", name, w[k], bpf, bpf * 2.5e8 / 1e9 } }' "$tmp/fmt"
  echo
  echo "## The ERK path"
  echo
  echo "The lattice (no noise) integrated by erk, Dormand-Prince 7(4)5 at the fixed step 2^-10 s; the faster of"
  echo "two runs at each thread count, in turn. The adaptive and BDF kinds run on the same vector."
  echo
  echo "| N | steps | wall, 1 thread (s) | wall, 2 threads (s) | speed-up | force share of the wall, 1 thread |"
  echo "| ---: | ---: | ---: | ---: | ---: | ---: |"
  awk '$8 != "ok" { bad[$1] = 1; next }
       { k = $1 " " $3; if (!(k in w) || $5 < w[k]) { w[k] = $5; f[k] = $6 } st[$1] = $2; if (!($1 in s)) { s[$1] = 1; o[++m] = $1 } }
       END { for (i = 1; i <= m; i++) { n = o[i]; a = w[n " 1"]; b = w[n " 2"]
               if (a == "" || b == "") { printf "| %d | %d | FAILED | | | |\n", n, st[n]; continue }
               printf "| %d | %d | %.2f | %.2f | %.2f | %.2f |\n", n, st[n], a, b, a / b, f[n " 1"] / a } }' "$tmp/erk"
  echo
  echo "The vector operations of an ERK step (build/bench/nvec; least of 5 repetitions). SUNDIALS's OpenMP"
  echo "vector adds its norms with an OpenMP reduction whose grouping follows the thread count, so an"
  echo "adaptive run's steps, and its bytes, would change with it; ef_nvec adds in fixed blocks of 4096."
  echo "Debian's libsundials 6.4.1 is built without optimisation: perf annotate of N_VWSqrSumLocal_Serial"
  echo "shows each product stored to the stack and loaded back, about 7 ns an entry; ef_nvec, built -O2 here,"
  echo "is what makes its one-thread rows faster."
  echo
  cat "$tmp/nvec"
  echo
  echo "## Walls at large N"
  echo
  echo "The same lattice in a square box (aspect 1), 60 s, both cores. mean-field is the paper's coupling at"
  echo "the paper's eps0 = 1000 (each contact, walls included, 1000 / N), pairwise gives every pair eps0 = 40"
  echo "(the channel case's 1000 / 25) whatever N. The shear rate puts 36.8 cm/s into the side walls at every N"
  echo "(1.3 1/s in the N = 1e4 box); docs/model.md says why the box's own size must not set it."
  echo
  echo "| N | shear (1/s) | coupling | eps0 | result |"
  echo "| ---: | ---: | --- | ---: | --- |"
  awk '{ n = $1; g = $2; c = $3; e = $4; st = $5; $1 = $2 = $3 = $4 = $5 = ""; sub(/^ +/, "")
         if (st == "completed") printf "| %d | %s | %s | %s | every particle inside for 60 s (%.0f s wall) |\n", n, g, c, e, $1
         else printf "| %d | %s | %s | %s | failed: %s |\n", n, g, c, e, $0 }' "$tmp/walls"
  echo
  echo "## The gridded flow"
  echo
  echo "cases/channel/channel.ini for $chan s on one thread: plane Poiseuille (umax 3 cm/s across y in [0, 5])"
  echo "as the analytic kind and sampled on a grid of the CFD grid's size (581 x 101 nodes, 0.05 cm), the"
  echo "same flow, so the same paths and pair work; and the case's own CFD grid. In turn, three times;"
  echo "medians of wall_time_s."
  echo
  awk '{ g[NR] = $1; a[NR] = $2; c[NR] = $3 } END {
         for (i = 1; i <= NR; i++) for (j = i + 1; j <= NR; j++) {
           if (g[j] < g[i]) { t = g[i]; g[i] = g[j]; g[j] = t }
           if (a[j] < a[i]) { t = a[i]; a[i] = a[j]; a[j] = t }
           if (c[j] < c[i]) { t = c[i]; c[i] = c[j]; c[j] = t } }
         m = int((NR + 1) / 2)
         printf "Poiseuille on the grid: %.3f s, analytic: %.3f s, grid / analytic = %.2f; the CFD grid: %.3f s\n",
                g[m], a[m], g[m] / a[m], c[m] }' "$tmp/flow"
} >"$out.tmp"
mv "$out.tmp" "$out"
echo "bench/scale: wrote $out" >&2
