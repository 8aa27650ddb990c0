#!/bin/sh
# The channel's flow field from OpenFOAM: mesh, solve, time-average, sample,
# and write cases/channel/flow.vtk (the grid file the C flow reader loads).
#
# The case next to this script is the lab channel of the paper in 2D: the
# domain [0,29] x [0,5] cm minus the divider [2.5,26.5] x [2.25,2.75] cm, a
# uniform jet into the domain through the slot x = 29, y in [3.7,4.0], free
# outflow at x = 29, y in [0,2.25], no slip elsewhere, water, laminar
# pimpleFoam. The jet is unsteady, so U is averaged over [T0, T1] (UMean).
# UMean is sampled (cellPoint) on the regular grid x = 0..29, y = 0..5 cm,
# step 0.05 cm; wall nodes get exactly 0, nodes strictly inside the divider
# are marked solid. See cases/channel/README.md for the mesh study.
#
# Usage (from anywhere; `make flow` runs it with no arguments):
#   sh cases/channel/cfd/run.sh [CELLS_PER_CM]     run and write the field
#   sh cases/channel/cfd/run.sh --stats FILE.vtk    fluxes, max speed of a field
#   sh cases/channel/cfd/run.sh --compare REF.vtk OTHER.vtk
#                                                   rms difference of two fields
#   sh cases/channel/cfd/run.sh --export DIR        resample the latest time of
#                                                   a scratch case into DIR/flow.vtk
# Environment (all optional):
#   CFD_RES  cells per cm (default 17: 38,318 cells in 2D; 9 gives 10,972,
#            13 gives 22,386); the argument wins
#   CFD_T0   start of the averaging window in s (default 40: the spin-up)
#   CFD_T1   end time in s (default 60)
#   CFD_DIM  2 (default) or 3: the 3D case of the paper (see the README;
#            a day or more of CPU time)
#   CFD_OUT  output file (default cases/channel/flow.vtk)
# Scratch: out/cfd/<dim>d-n<res>-t<T0>-<T1>/ under the repository root (the
# OpenFOAM case, logs, time directories); it is wiped at the start of a run.
# Runs serially on one core; the default run takes about 1.5 hours. Needs the
# Debian package openfoam (v1912): scripts/deps.sh cfd installs it when run
# as root.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)

# --- The sampling grid and its node classes, shared by every awk below. ----
# Grid: NX x NY nodes, spacing H cm, origin (0,0). Index ranges come from the
# geometry in cm (divider 2.5..26.5 x 2.25..2.75, slot y 3.7..4.0, outlet
# y 0..2.25 on x = 29). Classes: "solid" strictly inside the divider; "wall"
# on a no-slip wall (u = 0 exactly, including the ends of the slot and of
# the outlet, which are wall corners); "inlet"/"outlet" interior nodes of
# those patches; "fluid" everywhere else.
grid_awk='
function grid_setup() {
    NX = 581; NY = 101; H = 0.05
    IA = idx(2.5); IB = idx(26.5); JA = idx(2.25); JB = idx(2.75)
    JIN0 = idx(3.7); JIN1 = idx(4.0); JOUT1 = idx(2.25); IMAX = NX - 1
    JMAX = NY - 1
}
function idx(c) { return int(c / H + 0.5) }
function kind(i, j) {
    if (i > IA && i < IB && j > JA && j < JB) return "solid"
    if (i == IMAX && j > JIN0 && j < JIN1) return "inlet"
    if (i == IMAX && j > 0 && j < JOUT1) return "outlet"
    if (i == 0 || i == IMAX || j == 0 || j == JMAX) return "wall"
    if (i >= IA && i <= IB && j >= JA && j <= JB) return "wall"
    return "fluid"
}
'

# Read a flow.vtk into ux[n], uy[n], sol[n] (n = i + NX j) and print nothing.
read_vtk_awk='
FNR == 1 { part = 0; n = 0; f++ }
/^DIMENSIONS/ { if ($2 != NX || $3 != NY) { print FILENAME ": not a " NX " x " NY " grid" > "/dev/stderr"; exit 1 } }
/^VECTORS/ { part = 1; n = 0; next }
/^LOOKUP_TABLE/ { part = 2; n = 0; next }
part == 1 && NF == 3 { ux[f, n] = $1; uy[f, n] = $2; n++ }
part == 2 && NF == 1 { sol[f, n] = $1; n++ }
'

# --stats FILE: fluxes per unit depth through sections (trapezoid rule on the
# grid, cm^2/s), max speed, rms speed over the non-solid nodes.
stats() {
    awk "$grid_awk$read_vtk_awk"'
    BEGIN { grid_setup() }
    function sp(n) { return sqrt(ux[1, n]^2 + uy[1, n]^2) }
    function flux(i, j0, j1,   j, s, w) {   # integral of ux dy along x = i H
        s = 0
        for (j = j0; j <= j1; j++) { w = (j == j0 || j == j1) ? 0.5 : 1; s += w * ux[1, i + NX * j] }
        return s * H
    }
    END {
        m = 0; s2 = 0; c = 0; h2 = 0; hc = 0
        for (n = 0; n < NX * NY; n++) {
            if (sol[1, n]) continue
            v = sp(n); s2 += v * v; c++
            i = n % NX; j = int(n / NX)
            if (i >= IA && i <= IB) { h2 += v * v; hc++ }
            if (v > m) { m = v; mi = i; mj = j }
        }
        ic = idx(14.5)
        # The right end x in [26.5, 29] joins the two channels, so the loop
        # flux is not the inflow: lower channel = outlet + riser.
        jm = idx(2.5); r = 0
        for (i = IB; i <= IMAX; i++) r += ((i == IB || i == IMAX) ? 0.5 : 1) * uy[1, i + NX * jm]
        printf "flux (cm^2/s, trapezoid rule on the grid; inflow 7.36):\n"
        printf "  upper channel x = 14.5, y 2.75..5  %9.4f\n", flux(ic, JB, JMAX)
        printf "  lower channel x = 14.5, y 0..2.25  %9.4f\n", flux(ic, 0, JA)
        printf "  upper channel x = %4g, y 2.75..5  %9.4f\n", (IA + 10) * H, flux(IA + 10, JB, JMAX)
        printf "  lower channel x = %4g, y 0..2.25  %9.4f\n", (IB - 10) * H, flux(IB - 10, 0, JA)
        printf "  outlet x = 29, y 0..2.25           %9.4f\n", flux(IMAX, 0, JOUT1)
        printf "  riser y = 2.5, x 26.5..29 (up)     %9.4f\n", r * H
        printf "max speed %.4f cm/s at (%g, %g) cm\n", m, mi * H, mj * H
        printf "rms speed %.4f cm/s (all fluid nodes), %.4f cm/s (x in [2.5, 26.5])\n", sqrt(s2 / c), sqrt(h2 / hc)
    }' "$1"
}

# --compare REF OTHER: rms of the speed difference and of the vector
# difference, relative to the rms speed of REF, over all non-solid nodes and
# over the detection region x in [2.5, 26.5]; the two max speeds.
compare() {
    awk "$grid_awk$read_vtk_awk"'
    BEGIN { grid_setup() }
    END {
        if (f != 2) { print "compare needs two files" > "/dev/stderr"; exit 1 }
        for (n = 0; n < NX * NY; n++) {
            if (sol[1, n] != sol[2, n]) { print "solid masks differ" > "/dev/stderr"; exit 1 }
            if (sol[1, n]) continue
            a = sqrt(ux[1, n]^2 + uy[1, n]^2); b = sqrt(ux[2, n]^2 + uy[2, n]^2)
            dv = (ux[1, n] - ux[2, n])^2 + (uy[1, n] - uy[2, n])^2
            r[0] += a * a; ds[0] += (a - b)^2; dd[0] += dv
            i = n % NX
            if (i >= IA && i <= IB) { r[1] += a * a; ds[1] += (a - b)^2; dd[1] += dv }
            if (a > ma) ma = a
            if (b > mb) mb = b
        }
        printf "rms speed difference / rms speed: %.3f (all fluid), %.3f (x in [2.5, 26.5])\n", sqrt(ds[0] / r[0]), sqrt(ds[1] / r[1])
        printf "rms vector difference / rms speed: %.3f (all fluid), %.3f (x in [2.5, 26.5])\n", sqrt(dd[0] / r[0]), sqrt(dd[1] / r[1])
        printf "max speed %.4f (ref) vs %.4f cm/s\n", ma, mb
    }' "$1" "$2"
}

# --- export_field PROV: sample UMean of the latest time of the case in the
# current directory at the grid nodes that are neither wall nor solid, and
# write ./flow.vtk (cm, cm/s) with PROV as its provenance line.
export_field() {
prov=$1
# Metres, mid-plane z = 1.25 cm. Inlet and outlet nodes lie on the boundary
# x = 29 cm: they are moved 1e-6 m inside so that the point search finds
# their cell; the shift is under 1/1000 of a cell, so cellPoint gives the
# boundary value.
awk "$grid_awk"'
BEGIN {
    grid_setup()
    print "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object sampleGrid;\n}"
    print "functions\n{\n    grid\n    {\n        type sets;\n        libs (\"libsampling.so\");"
    print "        setFormat raw;\n        interpolationScheme cellPoint;\n        fields (UMean);"
    print "        sets\n        (\n            grid\n            {\n                type cloud;\n                axis xyz;\n                points\n                ("
    for (j = 0; j < NY; j++) for (i = 0; i < NX; i++) {
        k = kind(i, j)
        if (k == "wall" || k == "solid") continue
        x = i * H / 100; if (i == IMAX) x -= 1e-6
        printf "                    (%.9g %.9g 0.0125)\n", x, j * H / 100
    }
    print "                );\n            }\n        );\n    }\n}"
}' > system/sampleGrid
postProcess -dict system/sampleGrid -latestTime -fields '(UMean)' > log.sample 2>&1 ||
    { echo "run.sh: postProcess failed, see $(pwd)/log.sample" >&2; exit 1; }
raw=$(find postProcessing/grid -name 'grid_UMean*' | head -n 1)
[ -n "$raw" ] && [ -s "$raw" ] || { echo "run.sh: postProcess wrote no samples, see $(pwd)/log.sample" >&2; exit 1; }

awk -v prov="$prov" "$grid_awk"'
BEGIN { grid_setup() }
/^#/ || NF < 5 { next }
{   # x y z Ux Uy [Uz] in m and m/s; the node index from the rounded position
    i = int($1 * 100 / H + 0.5); j = int($2 * 100 / H + 0.5); n = i + NX * j
    if (kind(i, j) == "wall" || kind(i, j) == "solid" || (n in vx)) { bad = 1; exit }
    vx[n] = $4 * 100; vy[n] = $5 * 100
}
END {
    if (bad) { print "run.sh: unexpected sample point " $1 " " $2 > "/dev/stderr"; exit 1 }
    print "# vtk DataFile Version 3.0"
    print "ellipflow flow grid: " prov
    print "ASCII\nDATASET STRUCTURED_POINTS"
    printf "DIMENSIONS %d %d 1\nORIGIN 0 0 0\nSPACING %g %g 1\nPOINT_DATA %d\n", NX, NY, H, H, NX * NY
    print "VECTORS velocity double"
    miss = 0
    for (j = 0; j < NY; j++) for (i = 0; i < NX; i++) {
        n = i + NX * j; k = kind(i, j)
        if (k == "wall" || k == "solid") { print "0 0 0"; continue }
        if (!(n in vx)) { miss++; print "0 0 0"; continue }
        printf "%.7g %.7g 0\n", vx[n], vy[n]
    }
    print "SCALARS solid int 1\nLOOKUP_TABLE default"
    for (j = 0; j < NY; j++) for (i = 0; i < NX; i++) print (kind(i, j) == "solid") ? 1 : 0
    if (miss) { print "run.sh: " miss " fluid nodes were not sampled" > "/dev/stderr"; exit 1 }
}' "$raw" > flow.vtk
}

case "${1:-}" in
    --stats) [ $# -eq 2 ] || { echo "usage: $0 --stats FILE.vtk" >&2; exit 2; }
             stats "$2"; exit 0 ;;
    --compare) [ $# -eq 3 ] || { echo "usage: $0 --compare REF.vtk OTHER.vtk" >&2; exit 2; }
             compare "$2" "$3"; exit 0 ;;
    --export) [ $# -eq 2 ] || { echo "usage: $0 --export SCRATCH_CASE_DIR" >&2; exit 2; }
             # Resample a finished or extended (restarted) scratch case.
             export WM_PROJECT_DIR=/usr/share/openfoam
             cd "$2"
             cells=$(sed -n 's/.*nCells:\([0-9]*\).*/\1/p' constant/polyMesh/owner)
             ts=$(foamDictionary -entry functions/UMean/timeStart -value system/controlDict)
             te=$(foamDictionary -entry endTime -value system/controlDict)
             ui=$(foamDictionary -entry boundaryField/inlet/value -value 0/U | awk '{ gsub(/[()]/, " "); print -$2 }')
             mesh=$(sed -n 's/.*run\.sh[: (]*\([23]D\), \([0-9]*\) cells per cm.*/\1, CELLS cells (\2\/cm)/p' system/blockMeshDict)
             mesh=$(echo "$mesh" | sed "s/CELLS/$cells/")
             export_field "OpenFOAM v1912 pimpleFoam laminar $mesh, inlet $ui m/s (66.24 l/h), UMean over t = $ts-$te s, cellPoint at z = 1.25 cm; run.sh --export $(basename "$2")"
             stats flow.vtk
             echo "run.sh: wrote $(pwd)/flow.vtk"; exit 0 ;;
    -h|--help) sed -n '2,/^set -eu/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
esac

res=${1:-${CFD_RES:-17}}
t0=${CFD_T0:-40}
t1=${CFD_T1:-60}
dim=${CFD_DIM:-2}
out=${CFD_OUT:-$root/cases/channel/flow.vtk}
case "$out" in /*) ;; *) out="$(pwd)/$out" ;; esac    # run.sh cds into the scratch case
case "$res" in ''|*[!0-9]*) echo "run.sh: cells per cm must be a positive integer, got '$res'" >&2; exit 2 ;; esac
[ "$res" -ge 2 ] || { echo "run.sh: cells per cm must be at least 2" >&2; exit 2; }
case "$dim" in 2|3) ;; *) echo "run.sh: CFD_DIM must be 2 or 3, got '$dim'" >&2; exit 2 ;; esac
awk -v a="$t0" -v b="$t1" 'BEGIN { exit !(a + 0 >= 0 && b + 0 > a + 0) }' ||
    { echo "run.sh: need 0 <= CFD_T0 < CFD_T1, got $t0, $t1" >&2; exit 2; }

sh "$root/scripts/deps.sh" cfd
export WM_PROJECT_DIR=/usr/share/openfoam

# Inlet velocity (m/s) for the paper's 66.24 l/h = 1.84e-5 m^3/s: in 2D per
# unit depth of the 2.5 cm deep channel over the 3 mm slot; in 3D over the
# 3 mm x 3 mm opening.
if [ "$dim" = 3 ]; then uin=2.044444; else uin=0.2453333; fi

tag="${dim}d-n${res}-t${t0}-${t1}"
work="$root/out/cfd/$tag"
rm -rf "$work"
mkdir -p "$work"
cp -R "$here/0" "$here/constant" "$here/system" "$work/"
cd "$work"

# --- blockMeshDict: 14 blocks (3 x 5 minus the divider) per z layer. --------
# Block corners at x in {0, 2.5, 26.5, 29}, y in {0, 2.25, 2.75, 3.7, 4.0, 5},
# z in {0, 2.5} (2D, one cell, empty) or {0, 1.1, 1.4, 2.25, 2.5} (3D: the
# inlet opening z 1.1..1.4 and the outlet z 0..2.25), in cm. Each block edge
# gets round(length * res) cells (at least 2), so cells are about 1/res cm
# and uniform: the slot gets 3 cells at res 9, 4 at res 13, 5 at res 17.
awk -v res="$res" -v dim="$dim" '
function count(len,   n) { n = int(len * res + 0.5); return n < 2 ? 2 : n }
function vid(i, j, k) { return (i - 1) + nx * ((j - 1) + ny * (k - 1)) }
function solid(i, j) { return i == 2 && j == 2 }
function fluid(i, j, k) { return i >= 1 && i < nx && j >= 1 && j < ny && k >= 1 && k < nz && !solid(i, j) }
function face(p, a, b, c, d) { F[p] = F[p] sprintf("            (%d %d %d %d)\n", C[a], C[b], C[c], C[d]) }
function patch(p, type) {
    if (F[p] == "") return
    printf "    %s\n    {\n        type %s;\n        faces\n        (\n%s        );\n    }\n", p, type, F[p]
}
BEGIN {
    nx = split("0 2.5 26.5 29", X, " ")
    ny = split("0 2.25 2.75 3.7 4.0 5", Y, " ")
    nz = dim == 3 ? split("0 1.1 1.4 2.25 2.5", Z, " ") : split("0 2.5", Z, " ")
    print "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class dictionary;\n    object blockMeshDict;\n}"
    printf "// Generated by cases/channel/cfd/run.sh (%dD, %d cells per cm), which\n", dim, res
    print "// rewrites it in its scratch copy for the chosen resolution: edit the"
    print "// generator there, not this file."
    print "scale 0.01;    // vertices in cm\n\nvertices\n("
    for (k = 1; k <= nz; k++) for (j = 1; j <= ny; j++) for (i = 1; i <= nx; i++)
        printf "    (%s %s %s)    // %d\n", X[i], Y[j], Z[k], vid(i, j, k)
    print ");\n\nblocks\n("
    for (k = 1; k < nz; k++) for (j = 1; j < ny; j++) for (i = 1; i < nx; i++) {
        if (!fluid(i, j, k)) continue
        C[0] = vid(i, j, k); C[1] = vid(i + 1, j, k); C[2] = vid(i + 1, j + 1, k); C[3] = vid(i, j + 1, k)
        C[4] = vid(i, j, k + 1); C[5] = vid(i + 1, j, k + 1); C[6] = vid(i + 1, j + 1, k + 1); C[7] = vid(i, j + 1, k + 1)
        printf "    hex (%d %d %d %d %d %d %d %d) (%d %d %d) simpleGrading (1 1 1)\n", \
            C[0], C[1], C[2], C[3], C[4], C[5], C[6], C[7], \
            count(X[i + 1] - X[i]), count(Y[j + 1] - Y[j]), dim == 3 ? count(Z[k + 1] - Z[k]) : 1
        # Boundary faces, outward normals (OpenFOAM hex face order).
        if (!fluid(i - 1, j, k)) face("walls", 0, 4, 7, 3)
        if (!fluid(i + 1, j, k)) {
            if (i == nx - 1 && j == 4 && (dim == 2 || k == 2)) p = "inlet"
            else if (i == nx - 1 && j == 1 && (dim == 2 || k <= 3)) p = "outlet"
            else p = "walls"
            face(p, 1, 2, 6, 5)
        }
        if (!fluid(i, j - 1, k)) face("walls", 0, 1, 5, 4)
        if (!fluid(i, j + 1, k)) face("walls", 3, 7, 6, 2)
        zp = dim == 3 ? "walls" : "frontAndBack"
        if (!fluid(i, j, k - 1)) face(zp, 0, 3, 2, 1)
        if (!fluid(i, j, k + 1)) face(zp, 4, 5, 6, 7)
    }
    print ");\n\nedges\n(\n);\n\nboundary\n("
    patch("inlet", "patch"); patch("outlet", "patch"); patch("walls", "wall"); patch("frontAndBack", "empty")
    print ");\n\nmergePatchPairs\n(\n);"
}' > system/blockMeshDict

foamDictionary -precision 10 -entry endTime -set "$t1" system/controlDict > /dev/null
foamDictionary -precision 10 -entry writeInterval -set "$t1" system/controlDict > /dev/null
foamDictionary -precision 10 -entry functions/UMean/timeStart -set "$t0" system/controlDict > /dev/null
foamDictionary -precision 10 -entry boundaryField/inlet/value -set "uniform (-$uin 0 0)" 0/U > /dev/null

blockMesh > log.blockMesh 2>&1 || { echo "run.sh: blockMesh failed, see $work/log.blockMesh" >&2; exit 1; }
checkMesh > log.checkMesh 2>&1 || { echo "run.sh: checkMesh failed, see $work/log.checkMesh" >&2; exit 1; }
grep -q "Mesh OK" log.checkMesh || { echo "run.sh: checkMesh reports problems, see $work/log.checkMesh" >&2; exit 1; }
cells=$(awk '$1 == "cells:" { print $2; exit }' log.checkMesh)
echo "run.sh: ${dim}D mesh, $cells cells ($res per cm); pimpleFoam to t = $t1 s, averaging from $t0 s"
echo "run.sh: log in $work/log.pimpleFoam"
pimpleFoam > log.pimpleFoam 2>&1 || { echo "run.sh: pimpleFoam failed, see $work/log.pimpleFoam" >&2; exit 1; }
cpu=$(awk '/^ExecutionTime/ { t = $3 } END { print t }' log.pimpleFoam)
steps=$(grep -c '^Time = ' log.pimpleFoam)
echo "run.sh: pimpleFoam done, $steps time steps, $cpu s CPU"

# Spin-up check. The jet needs a while to attach to the top wall and drive
# the counter-clockwise circulation, and how long is not predictable: about
# 20, 15 and 35 s on the 10,972, 22,386 and 38,318 cell meshes. The
# lower-channel probe (x = 14.5, y = 1.125 cm) must flow to +x with means in
# the two halves of the averaging window within 15% of each other; otherwise
# the average holds the start-up, and flow.vtk is not replaced.
spin=$(tr -d '()' < postProcessing/probes/0/U | awk -v a="$t0" -v b="$t1" '
    !/^#/ && NF >= 10 && $1 > a { if ($1 <= (a + b) / 2) { s1 += $5; n1++ } else { s2 += $5; n2++ } }
    END {
        m1 = n1 ? 100 * s1 / n1 : 0; m2 = n2 ? 100 * s2 / n2 : 0
        d = m1 > m2 ? m1 - m2 : m2 - m1; big = m1 > m2 ? m1 : m2
        printf "%s %.3f %.3f\n", (m1 > 0 && m2 > 0 && d <= 0.15 * big) ? "ok" : "bad", m1, m2
    }')
set -- $spin
echo "run.sh: lower-channel probe mean ux $2 and $3 cm/s in the two halves of the window"

# --- Sample, write the grid file (cm, cm/s), install it atomically. ---------
prov="OpenFOAM v1912 pimpleFoam laminar ${dim}D, $cells cells ($res/cm), inlet $uin m/s (66.24 l/h), UMean over t = $t0-$t1 s, cellPoint at z = 1.25 cm"
export_field "$prov"
stats flow.vtk
if [ "$1" != ok ]; then
    echo "run.sh: the flow was still spinning up in [$t0, $t1] s: $out left as it was." >&2
    echo "run.sh: rerun with a later CFD_T0 (and CFD_T1); this run's field is $work/flow.vtk" >&2
    exit 1
fi
tmp="$out.$$.part"
trap 'rm -f "$tmp"' EXIT
mkdir -p "$(dirname "$out")"
cp flow.vtk "$tmp"
mv "$tmp" "$out"
trap - EXIT
echo "run.sh: wrote $out"
