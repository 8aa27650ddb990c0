# lattice.awk — an initial state for the benchmark: N ellipses on a jittered
# rectangular lattice that fills a box at a given area fraction.
#
#   awk -v n=N -v l=L -v d=D -v phi=PHI -v aspect=W/H -v seed=S -v csv=FILE \
#       -f bench/lattice.awk
#
# Writes FILE (header x,y,vx,vy,theta,omega, the format of [particles]
# initial) and prints "xmin xmax ymin ymax nx ny" on stdout.
#
# One particle's area is pi l d / 4 (the ellipse with full axes l and d), so
# the box area is N pi l d / (4 phi) exactly.  Lattice cells have the
# particle's aspect ratio (ax / ay = l / d, long axes along x): at phi = 0.3
# a particle then overlaps the support of U (q < 1) of its four diagonal
# neighbours only.  The last row may be partly empty.  Jitter (10 % of a
# cell), angles (+-0.1 rad) and speeds (+-0.02 cm/s, rad/s) are small and
# uniform; awk's rand() seeded with `seed` makes the file reproducible for a
# given awk.  Plain POSIX awk (mawk, gawk, busybox): no python needed.

function uni(a) { return a * (2 * rand() - 1) }

BEGIN {
    if (n < 1 || l <= 0 || d <= 0 || phi <= 0 || aspect <= 0 || csv == "") {
        print "lattice.awk: need -v n, l, d, phi, aspect, seed, csv" > "/dev/stderr"
        exit 2
    }
    srand(seed)
    pi = atan2(0, -1)
    cell = pi * l * d / 4 / phi           # box area per particle, cm^2
    ax0 = sqrt(cell * l / d)
    ay0 = sqrt(cell * d / l)
    # W / H = nx ax / (ny ay) = aspect with nx ny ~ n
    ny = int(sqrt(n * ax0 / (aspect * ay0)) + 0.5)
    if (ny < 1) ny = 1
    nx = int((n + ny - 1) / ny)
    s = sqrt(n / (nx * ny))               # shrink so nx ny cells hold area n * cell
    ax = s * ax0
    ay = s * ay0
    W = nx * ax
    H = ny * ay
    print "x,y,vx,vy,theta,omega" > csv
    for (k = 0; k < n; k++) {
        i = k % nx
        j = int(k / nx)
        x = -W / 2 + (i + 0.5) * ax + uni(0.1 * ax)
        y = -H / 2 + (j + 0.5) * ay + uni(0.1 * ay)
        printf "%.9g,%.9g,%.6g,%.6g,%.6g,%.6g\n", x, y, uni(0.02), uni(0.02), uni(0.1), uni(0.02) > csv
    }
    close(csv)
    printf "%.17g %.17g %.17g %.17g %d %d\n", -W / 2, W / 2, -H / 2, H / 2, nx, ny
}
