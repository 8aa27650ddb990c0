#!/bin/sh
# Figures with gnuplot (PNG, pngcairo), from ellipflow's outputs.
#   scripts/figures.sh flow CASE.ini OUT.png            the flow: speed as colour, arrows, walls
#   scripts/figures.sh snapshots RUNDIR CASE.ini OUT.png ellipses at the start, 1/4, 3/4 and end of the record
#   scripts/figures.sh histogram RUNDIR [REF.csv] OUT.png  orientation histogram (beside the reference; REF_LABEL names it)
#   scripts/figures.sh fit FITDIR OUT.png                the fit's error over the grid, best point (and truth) marked
#   scripts/figures.sh motion-fit FITDIR OUT.png         the motion fit's D over a 2-axis grid, the refined point and its 2 s.e. ellipse
#   scripts/figures.sh motion-stats FITDIR OUT.png       each motion statistic: the reference against the best point's replicas
#   scripts/figures.sh film-se TABLE.csv OUT.png         s.e. and rms error against the films (docs/figures/fit_films.csv),
#                                                        with the law s.e. = c sqrt(1/films + 1/R) and the target
#   scripts/figures.sh residence RUNDIR OUT.png          the residence density over the domain (a kinetic
#                                                        run's folder: its kinetic_density.csv)
#   scripts/figures.sh profile RUNDIR OUT.png            order, speed and density against the distance from the wall
#   scripts/figures.sh detect FRAMES CAMERA.ini DETECTIONS.csv [TRACKS.csv] OUT.png
#                                                        the film's middle frame, its detections and track tails
# Maps keep x and y at one scale up to an aspect ratio of 6; a longer domain
# is drawn 6:1 with y stretched, and the title says by how much.  A periodic
# run's particles are drawn in the cell (x - image_x Lx).
# ELLIPFLOW names the program (default bin/ellipflow).
set -eu
prog=${ELLIPFLOW:-$(cd "$(dirname "$0")/.." && pwd)/bin/ellipflow}
command -v gnuplot >/dev/null || { echo "figures.sh: gnuplot is missing (scripts/deps.sh plot)" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# flow samples for a case: $tmp/dense.csv (image) and $tmp/arrows.csv; walls in $tmp/walls.dat
sample_flow() {
  "$prog" flow-info "$1" --sample "$tmp/dense.csv" --spacing "${2:-0.05}" >/dev/null
  "$prog" flow-info "$1" --sample "$tmp/arrows.csv" --spacing "${3:-0.5}" >/dev/null
  awk '/^# wall/ {print $3, $4, $5 - $3, $6 - $4}' "$tmp/dense.csv" >"$tmp/walls.dat"
  awk -F, 'NR > 1 && !/^#/ {print $1, $2, $3, $4, $5}' "$tmp/dense.csv" >"$tmp/dense.dat"
  awk -F, 'NR > 1 && !/^#/ {print $1, $2, $3, $4, $5}' "$tmp/arrows.csv" >"$tmp/arrows.dat"
  awk -F, 'NR > 1 && !/^#/ && $5 != "nan" && $5 > m {m = $5} END {print (m > 0 ? m : 1)}' "$tmp/arrows.csv" >"$tmp/umax"
}

# geometry FILE PANELS: from the x, y columns (1, 2) of FILE, the terminal
# size and the plot shape for PANELS maps stacked, as shell assignments:
# W, H (pixels), ratio (gnuplot's size ratio: -1 = one scale), note (title)
geometry() {
  awk -v panels="$2" 'NR == 1 {x0 = x1 = $1; y0 = y1 = $2}
      {if ($1 < x0) x0 = $1; if ($1 > x1) x1 = $1; if ($2 < y0) y0 = $2; if ($2 > y1) y1 = $2}
      END {a = (y1 > y0) ? (x1 - x0) / (y1 - y0) : 1; cap = 6
           if (a > cap) {ratio = 1 / cap; note = sprintf(" (y drawn %.3g times its x scale)", a / cap); a = cap}
           else {ratio = -1; note = ""}
           ph = 1400 / a + 130; if (ph < 300) ph = 300; if (ph > 1100) ph = 1100
           printf "W=1600 H=%d ratio=%s note=\"%s\"\n", panels * ph + 60, ratio, note}' "$1"
}

# write to OUT via a temporary name, so a failed plot leaves no PNG
finish() { mv -f "$tmp/out.png" "$1"; echo "wrote $1"; }

case ${1:-} in
flow)
  case=$2 out=$3
  sample_flow "$case"
  umax=$(cat "$tmp/umax")
  eval "$(geometry "$tmp/dense.dat" 1)"
  gnuplot <<EOP
set terminal pngcairo noenhanced size $W,$H font ",11"
set output "$tmp/out.png"
set size ratio $ratio
set xlabel "x (cm)"; set ylabel "y (cm)"
set autoscale xfixmin; set autoscale xfixmax; set autoscale yfixmin; set autoscale yfixmax
set cblabel "speed (cm/s)"
set palette defined (0 "white", 1 "#a6cee3", 2 "#1f78b4", 3 "#08306b")
set title "flow of $(basename "$case"): speed (colour), direction (arrows; the longest drawn, on a 0.5 cm grid, is $umax cm/s), walls (red)$note"
plot "$tmp/dense.dat" using 1:2:5 with image notitle, \
     "$tmp/arrows.dat" using 1:2:(0.45*\$3/$umax):(0.45*\$4/$umax) with vectors head size 0.08,20 lc rgb "#222222" notitle, \
     "$tmp/walls.dat" using 1:2:3:4 with vectors nohead lw 2 lc rgb "red" notitle
EOP
  finish "$out" ;;
snapshots)
  dir=$2 case=$3 out=$4
  sample_flow "$case" 0.1 0.6
  umax=$(cat "$tmp/umax")
  l=$(awk -F' *= *' '$1 == "length" {print $2; exit}' "$dir/run.ini")
  d=$(awk -F' *= *' '$1 == "width" {print $2; exit}' "$dir/run.ini")
  t0=$(awk -F, 'NR == 2 {print $1; exit}' "$dir/frames.csv")
  fps=$(awk -F' *= *' '$1 == "fps" {print $2; exit}' "$dir/run.ini")
  dur=$(awk -F' *= *' '$1 == "duration" {print $2; exit}' "$dir/run.ini")
  # the record's start, 1/4, 3/4 and end (the paper's 0, 2.5, 7.5, 10 s of its 10 s)
  times=$(awk -v d="$dur" 'BEGIN {printf "%g %g %g %g", 0, 0.25 * d, 0.75 * d, d}')
  # a periodic run: the cell's periods, to draw x - image_x Lx, y - image_y Ly
  Lx=$(awk -F' *= *' '$1 == "xmin" {a = $2} $1 == "xmax" {b = $2} END {print b - a}' "$dir/run.ini")
  Ly=$(awk -F' *= *' '$1 == "ymin" {a = $2} $1 == "ymax" {b = $2} END {print b - a}' "$dir/run.ini")
  for k in $times; do
    # the frame nearest to t0 + k (2.5 s is frame 62.5 at 25 fps: take the nearest)
    awk -F, -v t="$t0" -v k="$k" -v f="$fps" -v Lx="$Lx" -v Ly="$Ly" 'BEGIN {tk = t + int(k * f + 0.5) / f}
        NR > 1 && ($1 - tk)^2 < 0.25 / (f * f) {x = $3; y = $4; if (NF >= 10) {x -= $9 * Lx; y -= $10 * Ly}
                                                print x, y, $7 * 57.29577951308232}' "$dir/frames.csv" >"$tmp/snap_$k.dat"
  done
  eval "$(geometry "$tmp/dense.dat" 4)"
  gnuplot <<EOP
set terminal pngcairo noenhanced size $W,$H font ",11"
set output "$tmp/out.png"
set multiplot layout 4,1 title "$(basename "$dir"): particles (blue, true size and angle), flow (green arrows), walls (red)$note"
set size ratio $ratio
unset key
set autoscale xfixmin; set autoscale xfixmax; set autoscale yfixmin; set autoscale yfixmax
# axes in x units: each ellipse keeps its true shape and angle when y is stretched
set style ellipse units xx
do for [k in "$times"] {
  set title sprintf("t = %s s into the recorded window (it starts at t = $t0 s)", k)
  plot "$tmp/arrows.dat" using 1:2:(0.5*\$3/$umax):(0.5*\$4/$umax) with vectors head size 0.06,20 lc rgb "#2ca25f", \
       "$tmp/walls.dat" using 1:2:3:4 with vectors nohead lw 2 lc rgb "red", \
       "$tmp/snap_".k.".dat" using 1:2:($l):($d):3 with ellipses fs solid 0.7 lc rgb "#08519c"
}
unset multiplot
EOP
  finish "$out" ;;
histogram)
  if [ $# -ge 4 ]; then dir=$2 ref=$3 out=$4; else dir=$2 ref="" out=$3; fi
  awk -F, 'NR > 1 {print $1 + 5, $4}' "$dir/histogram.csv" >"$tmp/run.dat"
  # the reference as ef_reference reads it: a frequency or count column
  # (18 bins), or a list of angles binned mod 180 degrees
  [ -z "$ref" ] || awk -F, '/^#/ || NF == 0 {next}
           !h {for (i = 1; i <= NF; i++) {g = $i; gsub(/ /, "", g)
                 if (g == "frequency") f = i; if (g == "count" && !f) c = i
                 if (g == "angle_deg") a = i; if (g == "angle_rad") r = i}; h = 1; next}
           a || r {t = a ? $a : $r * 57.29577951308232; t = t % 180; if (t < 0) t += 180
                   b[int(t / 10)]++; s++; next}
           {b[n++] = f ? $f : $c; s += b[n - 1]}
           END {for (i = 0; i < 18; i++) print 10 * i + 5, b[i] / s}' "$ref" >"$tmp/ref.dat"
  gnuplot <<EOP
set terminal pngcairo noenhanced size 1000,560 font ",11"
set output "$tmp/out.png"
set title "orientation theta mod 180 degrees, particles in the detection region"
set xlabel "theta (degrees)"; set ylabel "relative frequency"
set xrange [0:180]; set xtics 0,20,180
set yrange [0:*]
set offsets 0, 0, graph 0.15, 0
set key top center
set style fill solid 0.6 border -1
set boxwidth 4
$(if [ -n "$ref" ]; then
  echo "plot \"$tmp/run.dat\" using (\$1-2.2):2 with boxes lc rgb \"#3182bd\" title \"simulation ($(basename "$dir"))\", \\"
  echo "     \"$tmp/ref.dat\" using (\$1+2.2):2 with boxes lc rgb \"#e6550d\" title \"${REF_LABEL:-reference ($(basename "$ref"))}\""
else
  echo "plot \"$tmp/run.dat\" using 1:2:(8) with boxes lc rgb \"#3182bd\" title \"simulation ($(basename "$dir"))\""
fi)
EOP
  finish "$out" ;;
fit)
  dir=$2 out=$3
  awk -F, 'NR > 1 {if (!($1 in gi)) {gi[$1] = ng++; gv[ng-1] = $1}; if (!($2 in bi)) {bi[$2] = nb++; bv[nb-1] = $2}
           print gi[$1], bi[$2], $8, ($10 != "nan" && $10 < 2 ? 1 : 0)}
           END {for (i = 0; i < ng; i++) printf "%s\"%s\" %d", (i ? "," : ""), gv[i], i > "/dev/stderr"}' "$dir/fit.csv" >"$tmp/grid.dat" 2>"$tmp/gt"
  awk -F, 'NR > 1 && !($2 in s) {s[$2] = n++; printf "%s\"%s\" %d", (n > 1 ? "," : ""), $2, n - 1}' "$dir/fit.csv" >"$tmp/bt"
  bg=$(awk -F' *= *' '$1 == "best_gammabar" {print $2}' "$dir/fit.ini")
  bb=$(awk -F' *= *' '$1 == "best_B" {print $2}' "$dir/fit.ini")
  best=$(awk -F, -v g="$bg" -v b="$bb" 'NR > 1 {if (!($1 in gi)) gi[$1] = ng++; if (!($2 in bi)) bi[$2] = nb++; if ($1 == g && $2 == b) print gi[$1], bi[$2]}' "$dir/fit.csv")
  echo "$best" >"$tmp/best.dat"
  # [fit] truth (fit.ini's truth_gammabar, truth_B), placed between the grid
  # values it falls between (grid cells are drawn at their indices)
  tg=$(awk -F' *= *' '$1 == "truth_gammabar" {print $2}' "$dir/fit.ini")
  tb=$(awk -F' *= *' '$1 == "truth_B" {print $2}' "$dir/fit.ini")
  truth_title=""
  : >"$tmp/truth.dat"
  if [ -n "$tg" ] && [ -n "$tb" ]; then
    awk -F, -v g="$tg" -v b="$tb" 'function place(v, vals, n,   k) {
          if (v <= vals[0]) return (v == vals[0]) ? 0 : -0.45
          for (k = 1; k < n; k++) if (v <= vals[k]) return k - 1 + (v - vals[k - 1]) / (vals[k] - vals[k - 1])
          return n - 0.55 }
        NR > 1 {if (!($1 in gi)) {gi[$1] = ng; gv[ng++] = $1}; if (!($2 in bi)) {bi[$2] = nb; bv[nb++] = $2}}
        END {print place(g, gv, ng), place(b, bv, nb)}' "$dir/fit.csv" >"$tmp/truth.dat"
    truth_title="\\ngreen circle: the truth ([fit] truth), gammabar = $tg, B = $tb"
  fi
  gnuplot <<EOP
set terminal pngcairo noenhanced size 900,700 font ",11"
set output "$tmp/out.png"
set title "relative L1 error e of the replicas' pooled orientation histogram\nbest (thick box): gammabar = $bg, B = $bb; thin boxes: consistent with it (less than 2 s.e. above)$truth_title"
unset key
set xlabel "gammabar (1/s)"; set ylabel "B"
set cblabel "e"
set xtics ($(cat "$tmp/gt")); set ytics ($(cat "$tmp/bt"))
set palette defined (0 "#ffffcc", 1 "#fd8d3c", 2 "#800026")
plot "$tmp/grid.dat" using 1:2:3 with image notitle, \
     "$tmp/grid.dat" using 1:2:(sprintf("%.3f", \$3)) with labels font ",9" notitle, \
     "$tmp/grid.dat" using 1:(\$4 > 0 ? \$2 : NaN):(0.46):(0.46) with boxxyerror fs empty lc rgb "#333333" lw 1 notitle, \
     "$tmp/best.dat" using 1:2:(0.46):(0.46) with boxxyerror fs empty lc rgb "blue" lw 4 notitle$( [ -s "$tmp/truth.dat" ] && printf ', \\\n     "%s" using 1:2 with points pt 6 ps 5 lw 3 lc rgb "#1a9850" notitle' "$tmp/truth.dat")
EOP
  finish "$out" ;;
motion-fit)
  dir=$2 out=$3
  ini="$dir/fit.ini" csv="$dir/fit_motion.csv"
  mv_() { sed -n "/^\[motion_fit\]/,\$s/^$1 = //p" "$ini" | head -n 1; }
  [ "$(head -1 "$csv" | awk -F, '{print NF}')" = 5 ] || { echo "figures.sh: motion-fit draws 2-axis grids only ($csv)" >&2; exit 1; }
  xa=$(head -1 "$csv" | cut -d, -f1) ya=$(head -1 "$csv" | cut -d, -f2)
  # grid cells at their indices (the axes need not be uniform); values placed between them
  awk -F, 'NR > 1 {if (!($1 in gi)) {gi[$1] = ng + 0; gv[ng++] = $1}; if (!($2 in bi)) {bi[$2] = nb + 0; bv[nb++] = $2}
           print gi[$1], bi[$2], log($3) / log(10), $5}
           END {for (i = 0; i < ng; i++) printf "%s\"%s\" %d", (i ? "," : ""), gv[i], i > "/dev/stderr"}' "$csv" >"$tmp/grid.dat" 2>"$tmp/xt"
  awk -F, 'NR > 1 && !($2 in s) {s[$2] = n++; printf "%s\"%s\" %d", (n > 1 ? "," : ""), $2, n - 1}' "$csv" >"$tmp/yt"
  place() { # FILE of "x y" pairs in parameter units -> grid indices
    awk -v csv="$csv" 'function at(v, vals, n,   k) {
          if (v <= vals[0]) return (v - vals[0]) / (vals[1] - vals[0])
          for (k = 1; k < n; k++) if (v <= vals[k]) return k - 1 + (v - vals[k - 1]) / (vals[k] - vals[k - 1])
          return n - 1 + (v - vals[n - 1]) / (vals[n - 1] - vals[n - 2]) }
        BEGIN {FS = ","; while ((getline line < csv) > 0) { if (++r == 1) continue; split(line, f, ",")
               if (!(f[1] in gi)) {gi[f[1]] = ng + 0; gv[ng++] = f[1]}; if (!(f[2] in bi)) {bi[f[2]] = nb + 0; bv[nb++] = f[2]} }
               FS = " "}
        {print at($1, gv, ng), at($2, bv, nb)}' "$1"
  }
  echo "$(mv_ "best_$xa") $(mv_ "best_$ya")" >"$tmp/best.p" && place "$tmp/best.p" >"$tmp/best.dat"
  hx=$(mv_ "refined_$xa") hy=$(mv_ "refined_$ya") sx=$(mv_ "refined_${xa}_se") sy=$(mv_ "refined_${ya}_se")
  rho=$(mv_ "correlation_${xa}_${ya}")
  : >"$tmp/hat.dat"; : >"$tmp/ell.dat"; : >"$tmp/truth.dat"
  note=""
  if [ -n "$hx" ] && [ -n "$sx" ] && [ -n "$sy" ]; then
    echo "$hx $hy" >"$tmp/hat.p" && place "$tmp/hat.p" >"$tmp/hat.dat"
    awk -v x="$hx" -v y="$hy" -v sx="$sx" -v sy="$sy" -v r="${rho:-0}" 'BEGIN {for (k = 0; k <= 72; k++) {t = k * 3.14159265 / 36
          print x + 2 * sx * cos(t), y + 2 * sy * (r * cos(t) + sqrt(1 - r * r) * sin(t))}}' >"$tmp/ell.p"
    place "$tmp/ell.p" >"$tmp/ell.dat"
    note="\nred: refined $xa = $hx +- $sx, $ya = $hy +- $sy (2 s.e. ellipse, correlation ${rho:-n/a})"
  fi
  tx=$(mv_ "truth_$xa") ty=$(mv_ "truth_$ya")
  if [ -n "$tx" ] && [ -n "$ty" ]; then
    echo "$tx $ty" >"$tmp/truth.p" && place "$tmp/truth.p" >"$tmp/truth.dat"
    note="$note\ngreen circle: the truth ([fit] truth), $xa = $tx, $ya = $ty"
  fi
  gnuplot <<EOP
set terminal pngcairo noenhanced size 900,720 font ",11"
set output "$tmp/out.png"
set title "motion fit: D = -2 log synthetic likelihood (log10 colour), thin boxes: consistent with the best (blue)$note"
unset key
set xlabel "$xa"; set ylabel "$ya"
set cblabel "log10 D"
set xtics ($(cat "$tmp/xt")); set ytics ($(cat "$tmp/yt"))
set xrange [-0.5:$(awk '{print $1}' "$tmp/grid.dat" | sort -n | tail -1).5]
set yrange [-0.5:$(awk '{print $2}' "$tmp/grid.dat" | sort -n | tail -1).5]
set palette defined (0 "#ffffcc", 1 "#fd8d3c", 2 "#800026")
plot "$tmp/grid.dat" using 1:2:3 with image notitle, \
     "$tmp/grid.dat" using 1:2:(sprintf("%.0f", 10**\$3)) with labels font ",9" notitle, \
     "$tmp/grid.dat" using 1:(\$4 > 0 ? \$2 : NaN):(0.46):(0.46) with boxxyerror fs empty lc rgb "#333333" lw 1 notitle, \
     "$tmp/best.dat" using 1:2:(0.46):(0.46) with boxxyerror fs empty lc rgb "blue" lw 4 notitle$( [ -s "$tmp/ell.dat" ] && printf ', \\\n     "%s" using 1:2 with lines lw 2 lc rgb "red" notitle, "%s" using 1:2 with points pt 7 ps 1.5 lc rgb "red" notitle' "$tmp/ell.dat" "$tmp/hat.dat")$( [ -s "$tmp/truth.dat" ] && printf ', \\\n     "%s" using 1:2 with points pt 6 ps 5 lw 3 lc rgb "#1a9850" notitle' "$tmp/truth.dat")
EOP
  finish "$out" ;;
motion-stats)
  dir=$2 out=$3
  fams="histogram omega omega_acf orientation relaxation slip slip_acf translation"
  {
    echo 'set terminal pngcairo noenhanced size 1400,800 font ",10"'
    echo "set output \"$tmp/out.png\""
    echo 'set multiplot layout 2,4 title "motion statistics: the reference (orange) against the best grid point (blue: replica mean +- s.d. of one run)"'
    echo 'set key off'
    echo 'set xtics rotate by 30 right font ",8"'
    for f in $fams; do
      awk -F, -v f="$f" 'NR > 1 && $2 == f {n++; print n, $4, $5, $6}' "$dir/motion_stats.csv" >"$tmp/$f.dat"
      [ -s "$tmp/$f.dat" ] || continue
      tics=$(awk -F, -v f="$f" 'NR > 1 && $2 == f {n++; printf "%s\"%s\" %d", (n > 1 ? "," : ""), $1, n}' "$dir/motion_stats.csv")
      echo "set title \"$f\""
      echo "set xrange [0.5:$(wc -l <"$tmp/$f.dat").5]"
      echo "set xtics ($tics)"
      echo "plot \"$tmp/$f.dat\" using (\$1-0.1):3:4 with yerrorbars pt 7 lc rgb \"#3182bd\", \"$tmp/$f.dat\" using (\$1+0.1):2 with points pt 9 ps 1.5 lc rgb \"#e6550d\""
    done
    echo 'unset multiplot'
  } >"$tmp/ms.gp"
  gnuplot "$tmp/ms.gp"
  finish "$out" ;;
residence)
  dir=$2 out=$3
  src=$dir/residence.csv what="share of particle-frames whose centre is in each 0.25 cm cell"
  if [ ! -e "$src" ] && [ -e "$dir/kinetic_density.csv" ]; then
    src=$dir/kinetic_density.csv what="the kinetic model: share of the mass in each 0.25 cm cell"
  fi
  awk -F, 'NR > 1 {print ($1 + $2) / 2, ($3 + $4) / 2, $6}' "$src" >"$tmp/res.dat"
  if [ -e "$dir/walls.csv" ]; then awk -F, 'NR > 1 {print $1, $2}' "$dir/walls.csv" >"$tmp/ghosts.dat"; else echo "nan nan" >"$tmp/ghosts.dat"; fi
  eval "$(geometry "$tmp/res.dat" 1)"
  gnuplot <<EOP
set terminal pngcairo noenhanced size $W,$H font ",11"
set output "$tmp/out.png"
set size ratio $ratio
set autoscale xfixmin; set autoscale xfixmax; set autoscale yfixmin; set autoscale yfixmax
set title "residence density: $what$note"
set xlabel "x (cm)"; set ylabel "y (cm)"
set palette defined (0 "white", 1 "#bdbdbd", 2 "#525252", 3 "black")
plot "$tmp/res.dat" using 1:2:3 with image notitle, \
     "$tmp/ghosts.dat" using 1:2 with points pt 7 ps 0.3 lc rgb "red" notitle
EOP
  finish "$out" ;;
profile)
  dir=$2 out=$3
  [ -s "$dir/profile.csv" ] || { echo "figures.sh: $dir/profile.csv is missing (a domain without walls has none)" >&2; exit 1; }
  l=$(awk -F' *= *' '$1 == "length" {print $2; exit}' "$dir/run.ini")
  awk -F, 'NR > 1 && $4 > 0 {print ($1 + $2) / 2, $8, $6, $7, $5, $4}' "$dir/profile.csv" >"$tmp/prof.dat"
  gnuplot <<EOP
set terminal pngcairo noenhanced size 1000,1000 font ",11"
set output "$tmp/out.png"
set multiplot layout 3,1 title "$(basename "$dir"): across the flow, in bands of distance from the nearest wall (particle length l = $l cm)"
unset key
set xrange [0:*]
set grid
set ylabel "order <cos 2(theta - wall)>"
set yrange [-1:1]
set title "alignment with the nearest wall (1: along it, 0: no preference, -1: across it)"
plot "$tmp/prof.dat" using 1:2 with linespoints pt 7 lw 2 lc rgb "#08519c"
set yrange [0:*]
set ylabel "speed (cm/s)"
set title "particle speed, mean and one standard deviation"
plot "$tmp/prof.dat" using 1:3:4 with yerrorbars pt 7 lc rgb "#2ca25f", "" using 1:3 with lines lw 2 lc rgb "#2ca25f"
set ylabel "density / uniform"
set xlabel "distance of the centre from the nearest wall (cm)"
set title "density: the band's share of the samples over its share of the area (1: uniform)"
plot "$tmp/prof.dat" using 1:5 with linespoints pt 7 lw 2 lc rgb "#e6550d", 1 with lines dt 2 lc rgb "black"
unset multiplot
EOP
  finish "$out" ;;
detect)
  frames=$2 camera=$3 det=$4
  if [ $# -ge 6 ]; then tracks=$5 out=$6; else tracks="" out=$5; fi
  n=$(ls "$frames" | grep -ci '\.png$' || true)
  [ "$n" -gt 0 ] || { echo "figures.sh: $frames holds no PNG frames" >&2; exit 1; }
  k=$((n / 2))
  png=$(ls "$frames" | grep -i '\.png$' | sort -V | sed -n "$((k + 1))p")
  key() { awk -F' *= *' -v k="$1" '$1 == k {print $2; exit}' "$camera"; }
  sc=$(key scale) x0=$(key x0) y0=$(key y0)
  # the frame's number: the k-th frame of the folder; its detections by column frame
  awk -F, -v f="$k" 'NR > 1 && $2 != "" && $1 == f {col = ($9 == "ok") ? 1 : ($9 == "merged") ? 2 : 3
        print $3, $4, $6, $7, $5 * 57.29577951308232, col}' "$det" >"$tmp/ell.dat"
  t=$(awk -F, -v f="$k" 'NR > 1 && $1 == f {print $2; exit}' "$det")
  : >"$tmp/tails.dat"
  [ -z "$tracks" ] || awk -F, -v t="$t" 'NR == 1 {for (i = 1; i <= NF; i++) c[$i] = i; next}
        {tt = $c["t"]} tt <= t + 1e-9 && tt >= t - 0.4 {if ($c["track"] != k && NR > 2) print ""; k = $c["track"]; print $c["x"], $c["y"]}' \
        "$tracks" >"$tmp/tails.dat"
  # the frame's size from its PNG header (IHDR: width, height big-endian at byte 16)
  set -- $(od -An -tu1 -j16 -N8 "$frames/$png")
  pw=$(( ($1 << 24) + ($2 << 16) + ($3 << 8) + $4 )) ph=$(( ($5 << 24) + ($6 << 16) + ($7 << 8) + $8 ))
  gnuplot <<EOP
set terminal pngcairo noenhanced size $((pw + 160 > 1600 ? 1600 : pw + 160)),$(( (ph * ((pw + 160 > 1600 ? 1600 : pw + 160) - 160) / pw) + 120 )) font ",10"
set output "$tmp/out.png"
set title "$(basename "$frames")/$png (t = $t s): detections (green ok, orange merged, red edge or small), track tails over 0.4 s"
set size ratio -1
set xrange [$x0:$x0 + $pw / $sc]; set yrange [$y0:$y0 + $ph / $sc]
set xlabel "x (cm)"; set ylabel "y (cm)"
unset key
set palette defined (1 "#31a354", 2 "#fd8d3c", 3 "#de2d26")
set cbrange [1:3]; unset colorbox
plot "$frames/$png" binary filetype=png dx=1.0/$sc dy=1.0/$sc origin=($x0 + 0.5/$sc, $y0 + 0.5/$sc) with rgbimage, \
     "$tmp/tails.dat" using 1:2 with lines lw 1.5 lc rgb "#2171b5", \
     "$tmp/ell.dat" using 1:2:3:4:5:6 with ellipses lw 1.5 lc palette
EOP
  finish "$out" ;;
film-se)
  table=$2 out=$3
  awk -F, '!/^#/ && $1 != "films" {print $1, $3, $4, $5, $6}' "$table" >"$tmp/se.dat"
  [ -s "$tmp/se.dat" ] || { echo "figures.sh: $table has no rows (films,references,gammabar_se,gammabar_rms,B_se,B_rms)" >&2; exit 1; }
  gnuplot <<EOP
set terminal pngcairo noenhanced size 1200,520 font ",11"
set output "$tmp/out.png"
set multiplot layout 1,2 title "The motion fit's s.e. against the number of 10 s films (channel, 8 + 24 replicas)"
set logscale xy
set xrange [0.8:20]; set xtics (1, 2, 4, 8, 16)
set xlabel "films"; set ylabel "standard error"
set key top right
set title "gammabar (truth 0.36)"
plot "$tmp/se.dat" using 1:2 with linespoints pt 7 lw 2 lc rgb "#2171b5" title "mean bootstrap s.e.", \
     "" using 1:3 with points pt 6 ps 1.5 lc rgb "#2171b5" title "rms error", \
     0.044 * sqrt(1 / x + 1 / 8.0) with lines dt 2 lc rgb "black" title "0.044 sqrt(1/films + 1/8)", \
     0.02 with lines lc rgb "#de2d26" title "target 0.02"
set title "B (truth 0.5)"
plot "$tmp/se.dat" using 1:4 with linespoints pt 7 lw 2 lc rgb "#31a354" title "mean bootstrap s.e.", \
     "" using 1:5 with points pt 6 ps 1.5 lc rgb "#31a354" title "rms error", \
     0.20 * sqrt(1 / x + 1 / 32.0) with lines dt 2 lc rgb "black" title "0.20 sqrt(1/films + 1/32)", \
     0.125 with lines lc rgb "#de2d26" title "target 0.125"
unset multiplot
EOP
  finish "$out" ;;
*)
  sed -n '2,16p' "$0" >&2
  exit 2 ;;
esac
