/* ef_verify_periodic — see ef_verify_periodic.h. */
#include "ef_verify_periodic.h"

#include <math.h>
#include <string.h>

#include "ef_exact.h"
#include "ef_potential.h"
#include "ef_study.h"

/* max relative difference of two force sets (3 n numbers each) and energies */
static double differ(const double *a, const double *b, size_t n3, double Ua, double Ub)
{
    double scale = 0, d = 0;
    for (size_t k = 0; k < n3; k++) scale = fmax(scale, fabs(b[k]));
    for (size_t k = 0; k < n3; k++) d = fmax(d, fabs(a[k] - b[k]) / scale);
    return fmax(d, fabs(Ua - Ub) / fabs(Ub));
}

/* the forces on two particles at y across a seam and at y shifted by
 * (sx, sy): their relative difference; the pair must interact */
static double seam_vs_inside(ef_system *sys, const double y[12], double sx, double sy, int *touched)
{
    double a[6], b[6], z[12];
    memcpy(z, y, sizeof z);
    z[0] += sx, z[1] += sy, z[6] += sx, z[7] += sy;
    double Ua = ef_system_forces(sys, y, a), Ub = ef_system_forces(sys, z, b);
    if (!(Ub > 0)) *touched = 0;
    return differ(a, b, 6, Ua, Ub);
}

int ef_verify_periodic_pair(double *rel, ef_err *err)
{
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = ef_study_particle(0, 0, EF_ROT_INERTIAL);
    m.n = 2, m.eps0 = 0.37;
    const double Lx = 6.1, Ly = 4.3;
    const ef_domain_def box = { "periodic", 0, Lx, 0, Ly }, pch = { "periodic-channel", 0, Lx, 0, Ly };
    ef_flow *flow = ef_flow_create(&fd, err);
    ef_domain *db = flow ? ef_domain_create(&box, err) : NULL, *dc = db ? ef_domain_create(&pch, err) : NULL;
    ef_system *sb = dc ? ef_system_create(&m, flow, db, err) : NULL;
    ef_system *sc = sb ? ef_system_create(&m, flow, dc, err) : NULL;
    int rc = sc ? 0 : (err->code ? err->code : EF_ENOMEM), touched = 1;
    *rel = 0;
    if (!rc) {
        /* j reaches i across x = 0, across y = 0, and across the corner
         * (separation 0.27, 0.13: inside the support, angles not aligned) */
        const double across_x[12] = { 0.05, 2.0, 0, 0, 0.4, 0, Lx - 0.22, 2.13, 0, 0, 1.3, 0 };
        const double across_y[12] = { 3.0, 0.04, 0, 0, 0.4, 0, 3.13, Ly - 0.23, 0, 0, 1.3, 0 };
        const double corner[12] = { 0.05, 0.04, 0, 0, 0.4, 0, Lx - 0.22, Ly - 0.09, 0, 0, 1.3, 0 };
        *rel = fmax(*rel, seam_vs_inside(sb, across_x, 3.0, 0, &touched));
        *rel = fmax(*rel, seam_vs_inside(sb, across_y, 0, 2.0, &touched));
        *rel = fmax(*rel, seam_vs_inside(sb, corner, 3.0, 2.0, &touched));
        *rel = fmax(*rel, seam_vs_inside(sc, across_x, 3.0, 0, &touched));
        /* a particle on the bottom wall at the seam, its partner out of
         * reach: the wall's ghosts repeat every L / gaps, so shifting by a
         * whole number of ghost spacings changes nothing */
        const double *g;
        size_t ng = ef_system_ghosts(sc, &g);
        const double spacing = Lx / (double)(ng / 2);
        const double wall[12] = { 0.03, 0.11, 0, 0, 0.2, 0, 3.0, 2.0, 0, 0, 1.3, 0 };
        double a[6], b[6], z[12];
        memcpy(z, wall, sizeof z);
        z[0] += 12 * spacing;
        double Ua = ef_system_forces(sc, wall, a), Ub = ef_system_forces(sc, z, b);
        if (!(Ub > 0)) touched = 0;
        *rel = fmax(*rel, differ(a, b, 3, Ua, Ub));
        if (!touched) rc = ef_err_set(err, EF_EINPUT, "periodic pair study: a configuration does not interact");
    }
    ef_system_free(sc);
    ef_system_free(sb);
    ef_domain_free(dc);
    ef_domain_free(db);
    ef_flow_free(flow);
    return rc;
}

/* seam crossings between two states: changes of floor(x / L), floor(y / L) */
static int crossed(const double *a, const double *b, size_t n, const double *L)
{
    int c = 0;
    for (size_t i = 0; i < n; i++)
        for (int k = 0; k < 2; k++)
            if (L[k] > 0) c += (int)fabs(floor(b[6 * i + k] / L[k]) - floor(a[6 * i + k] / L[k]));
    return c;
}

/* pairs of y (n particles, periods L, cells from 0) in contact, and those
 * that meet across a seam: the separation of their positions wrapped into
 * the cell is not the nearest image's */
static void count_contacts(const ef_model *m, const double *y, const double *L, int *all, int *seam)
{
    ef_bp_shape sh = ef_bp_shape_make(m->l, m->d);
    for (size_t i = 0; i < m->n; i++)
        for (size_t j = i + 1; j < m->n; j++) {
            const double *a = y + 6 * i, *b = y + 6 * j;
            double dx = (b[0] - L[0] * floor(b[0] / L[0])) - (a[0] - L[0] * floor(a[0] / L[0]));
            double dy = (b[1] - L[1] * floor(b[1] / L[1])) - (a[1] - L[1] * floor(a[1] / L[1]));
            double mx = ef_domain_min_image(dx, L[0]), my = ef_domain_min_image(dy, L[1]);
            ef_pair p;
            if (!ef_bp_pair(&sh, 1.0, mx, my, cos(a[4]), sin(a[4]), cos(b[4]), sin(b[4]), &p)) continue;
            (*all)++;
            if (mx != dx || my != dy) (*seam)++;
        }
}

int ef_verify_periodic_momentum(double *dp, double *dE, int *crossings, int *contacts, int *seam_contacts,
                                ef_err *err)
{
    enum { N = 12 };
    const double L[2] = { 2.3, 2.2 }; /* three cutoffs: 2.08 cm */
    const ef_domain_def dom = { "periodic", 0, L[0], 0, L[1] };
    ef_flow_def fd = { .kind = "uniform" };
    ef_model m = ef_study_particle(0, 0, EF_ROT_INERTIAL);
    m.n = N, m.I = 0.0473, m.eps0 = 0.37;
    /* a 4 x 3 lattice, jittered, with velocities of net momentum (0.9, 0.4) x m */
    double y0[6 * N];
    for (int i = 0; i < N; i++) {
        double *p = y0 + 6 * i;
        p[0] = 0.3 + 0.55 * (i % 4) + 0.07 * sin(1.7 * i);
        p[1] = 0.35 + 0.7 * (i / 4) + 0.06 * cos(2.3 * i);
        p[2] = 0.9 + 0.5 * sin(0.9 * i + 0.2);
        p[3] = 0.4 + 0.5 * cos(1.3 * i + 0.5);
        p[4] = 0.8 * i, p[5] = 0.3 * sin(i);
    }
    ef_solver_def sd = ef_study_erk(1e-10);
    sd.atol = 1e-12;
    ef_study s;
    int rc = ef_study_open(&s, &fd, &dom, &m, &sd, y0, err);
    if (rc) return rc;
    double p0[2], p[2], Lang, prev[6 * N];
    double E0 = ef_system_energy(s.sys, s.y), pscale = 0, escale = 0;
    ef_system_momentum(s.sys, s.y, p0, &Lang);
    for (int i = 0; i < N; i++) {
        pscale += m.m * hypot(y0[6 * i + 2], y0[6 * i + 3]);
        escale += 0.5 * m.m * (y0[6 * i + 2] * y0[6 * i + 2] + y0[6 * i + 3] * y0[6 * i + 3]);
    }
    memcpy(prev, s.y, sizeof prev);
    *dp = *dE = 0, *crossings = 0, *contacts = 0, *seam_contacts = 0;
    for (int k = 1; k <= 40 && !rc; k++) {
        if ((rc = ef_study_advance(&s, 0.1 * k, err))) break;
        count_contacts(&m, s.y, L, contacts, seam_contacts);
        ef_system_momentum(s.sys, s.y, p, &Lang);
        *dp = fmax(*dp, hypot(p[0] - p0[0], p[1] - p0[1]) / pscale);
        *dE = fmax(*dE, fabs(ef_system_energy(s.sys, s.y) - E0) / escale);
        *crossings += crossed(prev, s.y, N, L);
        memcpy(prev, s.y, sizeof prev);
    }
    ef_study_close(&s);
    return rc;
}

int ef_verify_periodic_jeffery(double *theta_err, double *x_err, int *crossings, ef_err *err)
{
    const double G = 1.3, r = 1.96, Lx = 2.2, th0 = 0.3, x0 = 1.9, yc = 1.5;
    const ef_domain_def dom = { "periodic-channel", 0, Lx, -3, 3 };
    ef_flow_def fd = { .kind = "shear", .rate = G };
    ef_model m = ef_study_particle(0.7, 0, EF_ROT_JEFFERY);
    m.l = r * EF_STUDY_D;
    m.wall_factor = 0; /* the walls stay far; their ghosts need not push */
    ef_solver_def sd = ef_study_erk(1e-10);
    /* moving with the flow from the start, it keeps the flow's speed */
    double y0[6] = { x0, yc, G * yc, 0, th0, 0 };
    ef_study s;
    int rc = ef_study_open(&s, &fd, &dom, &m, &sd, y0, err);
    if (rc) return rc;
    const double T = 3 * M_PI * (r * r + 1) / (G * r), L[2] = { Lx, 0 };
    double prev[6];
    memcpy(prev, s.y, sizeof prev);
    *theta_err = *x_err = 0, *crossings = 0;
    for (int k = 1; k <= 300 && !rc; k++) {
        double t = T * k / 300;
        if ((rc = ef_study_advance(&s, t, err))) break;
        *theta_err = fmax(*theta_err, fabs(s.y[4] - ef_exact_jeffery_theta(G, r, th0, t)));
        *x_err = fmax(*x_err, fabs(s.y[0] - (x0 + G * yc * t)));
        *crossings += crossed(prev, s.y, 1, L);
        memcpy(prev, s.y, sizeof prev);
    }
    ef_study_close(&s);
    return rc;
}
