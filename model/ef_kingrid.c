/* ef_kingrid — see ef_kingrid.h.
 *
 * A direction's faces are stored along its lines: a line is a run of fluid
 * cells next to each other along x (or y), face m of a line between its
 * cells m and m + 1, and in a cyclic line (a whole periodic row, or a run
 * across the seam) face n - 1 back from the last to the first.  A cell's
 * row A f along a line is
 *
 *   (A f)_m = (al_{m-1} f_{m-1} - (be_{m-1} + al_m) f_m + be_m f_{m+1}) / h,
 *
 * al, be >= 0 the face's Scharfetter-Gummel coefficients.  Every cell lies
 * on exactly one line of each direction, so threads split the lines and
 * never write the same cell.  The angle direction is one cyclic line per
 * cell, its coefficients the cell's own (grad u differs between cells). */
#include "ef_kingrid.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_linalg.h>

#include "ef_par.h"
#include "ef_potential.h"

/* the banded x, y factor's storage limit, doubles (1 GiB) */
#define BAND_MAX ((size_t)1 << 27)

typedef struct lines {
    size_t n;         /* lines */
    size_t *start;    /* n + 1 offsets into cell, al, be */
    unsigned char *cyclic;
    size_t *cell;     /* the fluid cells of each line, in order */
    double *al, *be;  /* face m of a line (cyclic: also the closing face); with a
                       * potential one set per angle, angle k's at k fa */
    double *vel;      /* the flow's drift a_t u across each face, cm/s */
    double *ex;       /* limited: each face's diffusion to take back (velocity units), laid out as al */
    size_t fa;        /* 0: one set for every angle; else the faces' count */
    double h;         /* cm */
} lines;

struct ef_kingrid {
    int nx, ny, nth, threads;
    double box[4], dx, dy, dth, period[2];
    double D_t, D_r, mu_t, mu_r; /* diffusions; mobilities (drift per force, per torque) */
    int potential;     /* 1 once ef_kingrid_set_potential gave one */
    size_t ncell, maxlen;
    double *cx, *cy;   /* fluid cell centres */
    size_t *place;     /* fluid cell -> i + j nx */
    lines dir[2];      /* x, y */
    double *tal, *tbe; /* angle faces: [c nth + k] between angle cells k and k + 1 (mod nth) */
    double *tvel;      /* the angle faces' drift a_r g, rad/s */
    int limited;       /* the faces' fluxes limited toward second order */
    double *tex;       /* limited: the angle faces' diffusion to take back, rad/s */
    double *work;      /* per thread: 4 maxlen, the line solves' factors */
    /* the preconditioner's x, y factor I - s (A_x + A_y) over the whole
     * grid (solid cells as identity rows), y fastest: bandwidth ny; GSL's
     * banded LU.  NULL where it would not fit BAND_MAX: then line solves */
    size_t nband, bw;
    size_t *gidx;         /* fluid cell -> band index: i ny + j (y fastest), or j nx + i */
    int nlu;              /* factors: 1, or one per angle once a potential makes x, y transport depend on it */
    gsl_matrix **AB;
    gsl_vector_uint **piv;
    double band_s;        /* the s factored, NAN: none */
    double *bwork;        /* nband x nth: the banded solve's right-hand sides */
};

/* B(z) = z / (e^z - 1), B(0) = 1; both coefficients of a face */
static double bern(double z) { return fabs(z) < 1e-12 ? 1.0 - 0.5 * z : z / expm1(z); }

static void sg(double a, double D, double h, double *al, double *be)
{
    if (D > 0) {
        const double pe = a * h / D;
        *al = D / h * bern(-pe), *be = D / h * bern(pe);
    } else { /* the upwind limit */
        *al = fmax(a, 0.0), *be = fmax(-a, 0.0);
    }
}

/* The diffusion a face's flow drift vel adds beyond D/h (velocity
 * units), capped by the face's own (al, be) beyond D/h: what the limiter
 * may take back.  A potential's drift adds none, so its exponential
 * fitting stays. */
static double excess(double al, double be, double vel, double D, double h)
{
    double fa, fb;
    sg(vel, D, h, &fa, &fb);
    const double d0 = D > 0 ? D / h : 0;
    return fmax(0.0, fmin(0.5 * (fa + fb), 0.5 * (al + be)) - d0);
}

/* van Leer's limited difference: the harmonic mean of the face's
 * difference d and the upwind cell's du where they agree in sign, else 0
 * (phi(r) d, phi(r) = (r + |r|) / (1 + |r|), r = du / d) */
static double vanleer(double d, double du)
{
    const double p = d * du;
    return p > 0 ? 2.0 * p / (d + du) : 0.0;
}

/* The limited correction of face a|b, to add to its flux al f_a - be f_b
 * (indices into f; am the cell before a, bp the one after b, SIZE_MAX
 * where a wall is): e phi(r) (f_b - f_a), upwind by the face's drift. */
static double correction(double al, double be, double e, const double *f, size_t am, size_t a, size_t b, size_t bp)
{
    if (!(e > 0)) return 0;
    if (al >= be) return am == SIZE_MAX ? 0 : e * vanleer(f[b] - f[a], f[a] - f[am]);
    return bp == SIZE_MAX ? 0 : e * vanleer(f[b] - f[a], f[bp] - f[b]);
}

static void lines_free(lines *l)
{
    free(l->start), free(l->cyclic), free(l->cell), free(l->al), free(l->be), free(l->vel), free(l->ex);
}

/* The lines of direction d (0: x, 1: y) over the fluid map (grid index ->
 * cell, SIZE_MAX for solid), and their faces' flow drifts. */
static int lines_build(ef_kingrid *g, int d, const size_t *map, int periodic, const ef_flow *flow, double a_t,
                       double lag_t, ef_err *err)
{
    lines *l = &g->dir[d];
    const int along = d ? g->ny : g->nx, across = d ? g->nx : g->ny;
    l->h = d ? g->dy : g->dx;
    /* at most one line per fluid cell */
    l->start = malloc((g->ncell + 1) * sizeof *l->start);
    l->cyclic = malloc((g->ncell + 1) * sizeof *l->cyclic);
    l->cell = malloc((g->ncell + 1) * sizeof *l->cell);
    l->al = malloc((g->ncell + 1) * sizeof *l->al);
    l->be = malloc((g->ncell + 1) * sizeof *l->be);
    l->vel = malloc((g->ncell + 1) * sizeof *l->vel);
    if (g->limited) l->ex = malloc((g->ncell + 1) * sizeof *l->ex);
    if (!l->start || !l->cyclic || !l->cell || !l->al || !l->be || !l->vel || (g->limited && !l->ex)) return ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic grid");
#define AT(p, q) (d ? map[(size_t)(p) * g->nx + (q)] : map[(size_t)(q) * g->nx + (p)])
    size_t nl = 0, nc = 0;
    for (int q = 0; q < across; q++) {
        int solid = -1; /* a solid cell of the line, where runs start */
        for (int p = 0; p < along && solid < 0; p++)
            if (AT(p, q) == SIZE_MAX) solid = p;
        if (solid < 0 && periodic) { /* the whole row, around the seam */
            l->start[nl] = nc, l->cyclic[nl++] = 1;
            for (int p = 0; p < along; p++) l->cell[nc++] = AT(p, q);
            continue;
        }
        /* runs between solid cells; across the seam only if periodic */
        const int first = periodic ? solid + 1 : 0, last = periodic ? solid + along : along;
        int open = 0;
        for (int pp = first; pp < last; pp++) {
            const int p = pp % along;
            if (!periodic && p == 0) open = 0;
            const size_t c = AT(p, q);
            if (c == SIZE_MAX) {
                open = 0;
                continue;
            }
            if (!open) l->start[nl] = nc, l->cyclic[nl++] = 0, open = 1;
            l->cell[nc++] = c;
        }
    }
#undef AT
    l->start[nl] = nc, l->n = nl;
    /* the faces: between cells m and m + 1 at the shared edge's centre */
    for (size_t r = 0; r < nl; r++) {
        const size_t o = l->start[r], n = l->start[r + 1] - o;
        if (n > g->maxlen) g->maxlen = n;
        for (size_t m = 0; m < n; m++) {
            l->al[o + m] = l->be[o + m] = l->vel[o + m] = 0;
            if (m == n - 1 && !l->cyclic[r]) continue;
            const size_t c = l->cell[o + m];
            double x = g->cx[c], y = g->cy[c];
            if (d) y += 0.5 * g->dy;
            else x += 0.5 * g->dx;
            if (x > g->box[1] - 0.25 * g->dx) x = g->box[0]; /* the seam: the flow repeats */
            if (y > g->box[3] - 0.25 * g->dy) y = g->box[2];
            ef_flow_sample s;
            ef_flow_eval(flow, x, y, &s);
            /* the lag: -lag_t (u . grad) u_d */
            l->vel[o + m] = a_t * s.u[d] - lag_t * (s.u[0] * s.J[d][0] + s.u[1] * s.J[d][1]);
        }
    }
    return 0;
}

/* a face's drift: the flow's vel, and with a potential phi its force's
 * (or torque's) mu (phi_a - phi_b) / h, from cell (or angle) a to b */
static double drift(double vel, double mu, const double *phi, size_t a, size_t b, double h)
{
    return phi ? vel - mu * (phi[b] - phi[a]) / h : vel;
}

/* Every face's Scharfetter-Gummel coefficients: its flow drift, plus, with
 * a potential phi (energy per particle at each cell and angle centre), the
 * drift of its force or torque, -mu dphi / h across the face.  With only
 * a potential the faces carry no flux exactly where f_b / f_a =
 * exp(-(phi_b - phi_a) mu / D): the discrete Boltzmann density, when
 * D_t / mu_t = D_r / mu_r = kT. */
static void coefficients(ef_kingrid *g, const double *phi)
{
    const size_t nt = (size_t)g->nth;
    for (int d = 0; d < 2; d++) {
        lines *l = &g->dir[d];
        const size_t sets = l->fa ? nt : 1;
        for (size_t r = 0; r < l->n; r++) {
            const size_t o = l->start[r], n = l->start[r + 1] - o, nf = l->cyclic[r] ? n : n - 1;
            for (size_t m = 0; m < nf; m++) {
                const size_t a = l->cell[o + m] * nt, b = l->cell[o + (m + 1) % n] * nt;
                for (size_t k = 0; k < sets; k++) {
                    const size_t i = k * l->fa + o + m;
                    sg(drift(l->vel[o + m], g->mu_t, phi, a + k, b + k, l->h), g->D_t, l->h, &l->al[i], &l->be[i]);
                    if (g->limited) l->ex[i] = excess(l->al[i], l->be[i], l->vel[o + m], g->D_t, l->h);
                }
            }
            if (!l->cyclic[r]) /* an open line's last slot: no face */
                for (size_t k = 0; k < sets; k++) {
                    l->al[k * l->fa + o + n - 1] = l->be[k * l->fa + o + n - 1] = 0;
                    if (g->limited) l->ex[k * l->fa + o + n - 1] = 0;
                }
        }
    }
    for (size_t c = 0; c < g->ncell; c++)
        for (size_t k = 0; k < nt; k++) {
            const size_t i = c * nt + k, j = c * nt + (k + 1) % nt;
            sg(drift(g->tvel[i], g->mu_r, phi, i, j, g->dth), g->D_r, g->dth, &g->tal[i], &g->tbe[i]);
            if (g->limited) g->tex[i] = excess(g->tal[i], g->tbe[i], g->tvel[i], g->D_r, g->dth);
        }
}

static void band_free(ef_kingrid *g)
{
    for (int k = 0; k < g->nlu; k++) {
        if (g->AB && g->AB[k]) gsl_matrix_free(g->AB[k]);
        if (g->piv && g->piv[k]) gsl_vector_uint_free(g->piv[k]);
    }
    free(g->AB), free(g->piv);
    g->AB = NULL, g->piv = NULL, g->nlu = 0, g->band_s = NAN;
}

/* nlu banded factors, or none (and 0) where they would pass BAND_MAX */
static int band_alloc(ef_kingrid *g, int nlu)
{
    band_free(g);
    if (!(g->nband > g->bw && g->nband * (3 * g->bw + 1) * (size_t)nlu <= BAND_MAX)) return 0;
    g->AB = calloc((size_t)nlu, sizeof *g->AB), g->piv = calloc((size_t)nlu, sizeof *g->piv);
    if (!g->AB || !g->piv) return -1;
    g->nlu = nlu;
    for (int k = 0; k < nlu; k++) {
        /* GSL's allocators call the error handler on failure: ours is off around them */
        gsl_error_handler_t *old = gsl_set_error_handler_off();
        g->AB[k] = gsl_matrix_alloc(g->nband, 3 * g->bw + 1);
        g->piv[k] = gsl_vector_uint_alloc(g->nband);
        gsl_set_error_handler(old);
        if (!g->AB[k] || !g->piv[k]) return -1;
    }
    return 0;
}

void ef_kingrid_free(ef_kingrid *g)
{
    if (!g) return;
    lines_free(&g->dir[0]), lines_free(&g->dir[1]);
    band_free(g);
    free(g->gidx), free(g->bwork);
    free(g->cx), free(g->cy), free(g->place), free(g->tal), free(g->tbe), free(g->tvel), free(g->tex), free(g->work), free(g);
}

ef_kingrid *ef_kingrid_create(const ef_kingrid_def *def, ef_err *err)
{
    double period[2];
    const int per = ef_domain_periods(def->dom, period);
    if (def->nx < 1 || def->ny < 1 || def->nth < 3 || ((per & EF_PERIODIC_X) && def->nx < 3)
        || ((per & EF_PERIODIC_Y) && def->ny < 3)) {
        ef_err_set(err, EF_EINPUT, "the kinetic grid needs at least 3 angle cells and 3 cells along a periodic "
                   "direction (got %d x %d cells, %d angles)", def->nx, def->ny, def->nth);
        return NULL;
    }
    if (!(def->D_t >= 0) || !(def->D_r >= 0) || !isfinite(def->a_t) || !isfinite(def->a_r)) {
        ef_err_set(err, EF_EINPUT, "the kinetic grid's drift factors must be finite and its diffusions >= 0 "
                   "(a_t %g, D_t %g, a_r %g, D_r %g)", def->a_t, def->D_t, def->a_r, def->D_r);
        return NULL;
    }
    ef_kingrid *g = calloc(1, sizeof *g);
    size_t *map = NULL;
    const size_t ngrid = (size_t)def->nx * (size_t)def->ny;
    if (!g || !(map = malloc(ngrid * sizeof *map))) goto nomem;
    g->nx = def->nx, g->ny = def->ny, g->nth = def->nth, g->threads = def->threads > 0 ? def->threads : 1;
    memcpy(g->box, def->box, sizeof g->box);
    g->dx = (def->box[1] - def->box[0]) / def->nx, g->dy = (def->box[3] - def->box[2]) / def->ny;
    g->dth = M_PI / def->nth;
    g->period[0] = (per & EF_PERIODIC_X) ? period[0] : 0, g->period[1] = (per & EF_PERIODIC_Y) ? period[1] : 0;
    g->D_t = def->D_t, g->D_r = def->D_r, g->mu_t = def->mu_t, g->mu_r = def->mu_r;
    g->limited = def->limited != 0;
    for (size_t q = 0; q < ngrid; q++) {
        const double x = def->box[0] + (q % def->nx + 0.5) * g->dx, y = def->box[2] + (q / def->nx + 0.5) * g->dy;
        map[q] = ef_domain_contains(def->dom, x, y) ? g->ncell++ : SIZE_MAX;
    }
    if (!g->ncell) {
        ef_err_set(err, EF_EINPUT, "the kinetic grid has no cell in the fluid (%d x %d cells over [%g, %g] x [%g, %g])",
                   def->nx, def->ny, def->box[0], def->box[1], def->box[2], def->box[3]);
        goto fail;
    }
    const size_t n = g->ncell * (size_t)g->nth;
    g->cx = malloc(g->ncell * sizeof *g->cx), g->cy = malloc(g->ncell * sizeof *g->cy);
    g->tal = malloc(n * sizeof *g->tal), g->tbe = malloc(n * sizeof *g->tbe), g->tvel = malloc(n * sizeof *g->tvel);
    g->place = malloc(g->ncell * sizeof *g->place);
    if (g->limited && !(g->tex = malloc(n * sizeof *g->tex))) goto nomem;
    if (!g->cx || !g->cy || !g->tal || !g->tbe || !g->tvel || !g->place) goto nomem;
    for (size_t q = 0; q < ngrid; q++)
        if (map[q] != SIZE_MAX)
            g->place[map[q]] = q, g->cx[map[q]] = def->box[0] + (q % def->nx + 0.5) * g->dx, g->cy[map[q]] = def->box[2] + (q / def->nx + 0.5) * g->dy;
    for (int d = 0; d < 2; d++)
        if (lines_build(g, d, map, per & (d ? EF_PERIODIC_Y : EF_PERIODIC_X), def->flow, def->a_t, def->lag_t, err))
            goto fail;
    /* the angle faces at (k + 1) dth, with the cell centre's gradient;
     * the lag's (u . grad) g by differences over the cell (its
     * neighbours' gradients where they are fluid: a piecewise-linear
     * flow's gradient jumps within a CFD cell) */
    for (size_t c = 0; c < g->ncell; c++) {
        ef_flow_sample s, sp[2][2];
        ef_flow_eval(def->flow, g->cx[c], g->cy[c], &s);
        double span[2] = { 0, 0 };
        if (def->lag_r != 0)
            for (int d = 0; d < 2; d++) {
                const double h = d ? g->dy : g->dx;
                for (int side = 0; side < 2; side++) {
                    const double x = g->cx[c] + (d ? 0 : (side ? h : -h)), y = g->cy[c] + (d ? (side ? h : -h) : 0);
                    const int in = ef_domain_contains(def->dom, x, y);
                    if (in) ef_flow_eval(def->flow, x, y, &sp[d][side]);
                    else sp[d][side] = s;
                    span[d] += in ? h : 0;
                }
            }
        const double J00 = s.J[0][0], J11 = s.J[1][1], e12 = 0.5 * (s.J[0][1] + s.J[1][0]);
        for (int k = 0; k < g->nth; k++) {
            const double th = (k + 1) * g->dth, cs = cos(th), sn = sin(th);
            const double gr = ef_flow_jeffery_rate(&s, def->lambda, cs, sn);
            double v = def->a_r * gr;
            if (def->lag_r != 0) {
                double ugrad = 0; /* (u . grad) g */
                for (int d = 0; d < 2; d++)
                    if (span[d] > 0)
                        ugrad += s.u[d] * (ef_flow_jeffery_rate(&sp[d][1], def->lambda, cs, sn)
                                           - ef_flow_jeffery_rate(&sp[d][0], def->lambda, cs, sn)) / span[d];
                const double dgdth = def->lambda * (-2 * e12 * (2 * sn * cs) + (J11 - J00) * (cs * cs - sn * sn));
                v -= def->lag_r * (def->a_t * ugrad + def->a_r * gr * dgdth);
            }
            g->tvel[c * g->nth + k] = v;
        }
    }
    coefficients(g, NULL);
    if ((size_t)g->nth > g->maxlen) g->maxlen = g->nth;
    const size_t nthr = (size_t)(g->threads < EF_PAR_MAX ? g->threads : EF_PAR_MAX);
    if (!(g->work = malloc(nthr * 4 * g->maxlen * sizeof *g->work))) goto nomem;
    /* y fastest (bandwidth ny) unless only x is periodic: then x fastest,
     * so that the seam's faces (nx - 1 apart) stay inside the band */
    const int xfast = (per & EF_PERIODIC_X) && !(per & EF_PERIODIC_Y);
    g->nband = ngrid, g->bw = (size_t)(xfast ? def->nx : def->ny), g->band_s = NAN;
    if (band_alloc(g, 1)) goto nomem;
    if (g->AB) {
        g->gidx = malloc(g->ncell * sizeof *g->gidx);
        g->bwork = malloc(g->nband * (size_t)(g->nth > 1 ? g->nth : 1) * sizeof *g->bwork);
        if (!g->gidx || !g->bwork) goto nomem;
        for (size_t q = 0; q < ngrid; q++)
            if (map[q] != SIZE_MAX) g->gidx[map[q]] = xfast ? q : (q % def->nx) * g->bw + q / def->nx;
    }
    free(map);
    return g;
nomem:
    ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic grid (%d x %d cells, %d angles)", def->nx, def->ny, def->nth);
fail:
    free(map);
    ef_kingrid_free(g);
    return NULL;
}

size_t ef_kingrid_cells(const ef_kingrid *g) { return g->ncell; }
size_t ef_kingrid_size(const ef_kingrid *g) { return g->ncell * (size_t)g->nth; }
double ef_kingrid_volume(const ef_kingrid *g) { return g->dx * g->dy * g->dth; }
int ef_kingrid_angles(const ef_kingrid *g) { return g->nth; }

void ef_kingrid_centre(const ef_kingrid *g, size_t c, double *x, double *y) { *x = g->cx[c], *y = g->cy[c]; }

void ef_kingrid_layout(const ef_kingrid *g, int *nx, int *ny, double *dx, double *dy, double period[2])
{
    *nx = g->nx, *ny = g->ny, *dx = g->dx, *dy = g->dy, period[0] = g->period[0], period[1] = g->period[1];
}

size_t ef_kingrid_place(const ef_kingrid *g, size_t c) { return g->place[c]; }

void ef_kingrid_uniform(const ef_kingrid *g, double *f)
{
    const double v = 1.0 / ((double)g->ncell * g->dx * g->dy * M_PI);
    for (size_t i = 0; i < ef_kingrid_size(g); i++) f[i] = v;
}

/* Neumaier's compensated sum: a plain one of 470,000 equal numbers is off
 * by 1e-11 of itself, which would pass for a mass error */
double ef_kingrid_mass(const ef_kingrid *g, const double *f)
{
    double m = 0, comp = 0;
    for (size_t i = 0; i < ef_kingrid_size(g); i++) {
        const double t = m + f[i];
        comp += fabs(m) >= fabs(f[i]) ? (m - t) + f[i] : (f[i] - t) + m;
        m = t;
    }
    return (m + comp) * ef_kingrid_volume(g);
}

/* ---- the operator ---------------------------------------------------------- */

/* the coefficients of cell c's angle face k (between angle cells k and
 * k + 1): the stored ones, or with phi those of the potential phi */
static void theta_face(const ef_kingrid *g, const double *phi, size_t c, int k, double *al, double *be, double *e)
{
    const size_t i = c * (size_t)g->nth + (size_t)k;
    if (!phi) {
        *al = g->tal[i], *be = g->tbe[i], *e = g->limited ? g->tex[i] : 0;
        return;
    }
    sg(drift(g->tvel[i], g->mu_r, phi, i, c * (size_t)g->nth + (size_t)((k + 1) % g->nth), g->dth), g->D_r, g->dth,
       al, be);
    *e = g->limited ? excess(*al, *be, g->tvel[i], g->D_r, g->dth) : 0;
}

/* the angle part of cells [c0, c1): written (phi as theta_face's) */
static void theta_range(const ef_kingrid *g, const double *phi, const double *f, double *df, int k_, size_t c0,
                        size_t c1)
{
    (void)k_;
    const int nt = g->nth;
    const double ih = 1.0 / g->dth;
    for (size_t c = c0; c < c1; c++) {
        const double *fc = f + c * nt;
        double *dc = df + c * nt, al, be, e;
        /* face k's flux, from angle cell k to k + 1 (cyclic: nt >= 3) */
#define THETA_FLUX(k)                                                                                                   \
    (theta_face(g, phi, c, (k), &al, &be, &e),                                                                         \
     al * fc[(k)] - be * fc[((k) + 1) % nt]                                                                            \
         + correction(al, be, e, fc, (size_t)(((k) + nt - 1) % nt), (size_t)(k), (size_t)(((k) + 1) % nt),             \
                      (size_t)(((k) + 2) % nt)))
        double in = THETA_FLUX(nt - 1); /* the flux into angle cell 0 */
        for (int k = 0; k < nt; k++) {
            const double out = THETA_FLUX(k);
            dc[k] = (in - out) * ih;
            in = out;
        }
#undef THETA_FLUX
    }
}

/* direction d's part of lines [r0, r1): added.  phi NULL: the stored
 * coefficients; else those of the potential phi, computed face by face */
static void line_range(const ef_kingrid *g, int d, const double *phi, const double *f, double *df, int k_, size_t r0,
                       size_t r1)
{
    (void)k_;
    const lines *l = &g->dir[d];
    const int nt = g->nth;
    const double ih = 1.0 / l->h;
    for (size_t r = r0; r < r1; r++) {
        const size_t o = l->start[r], n = l->start[r + 1] - o, nf = l->cyclic[r] ? n : n - 1;
        for (size_t m = 0; m < nf; m++) {
            const size_t a = l->cell[o + m] * nt, b = l->cell[o + (m + 1) % n] * nt;
            /* limited: the cells before a and after b on the line, SIZE_MAX at a wall */
            size_t am = SIZE_MAX, bp = SIZE_MAX;
            if (g->limited) {
                if (m > 0 || l->cyclic[r]) am = l->cell[o + (m + n - 1) % n] * nt;
                if (m + 2 < n || l->cyclic[r]) bp = l->cell[o + (m + 2) % n] * nt;
            }
#define LIMITED(al, be, e, k) (g->limited ? correction((al), (be), (e), f, am == SIZE_MAX ? am : am + (k), a + (k), \
                                                       b + (k), bp == SIZE_MAX ? bp : bp + (k)) * ih : 0.0)
            if (phi) {
                for (int k = 0; k < nt; k++) {
                    double al, be;
                    sg(drift(l->vel[o + m], g->mu_t, phi, a + k, b + k, l->h), g->D_t, l->h, &al, &be);
                    const double e = g->limited ? excess(al, be, l->vel[o + m], g->D_t, l->h) : 0;
                    const double F = al * ih * f[a + k] - be * ih * f[b + k] + LIMITED(al, be, e, k);
                    df[a + k] -= F;
                    df[b + k] += F;
                }
            } else if (!l->fa) {
                const double al = l->al[o + m] * ih, be = l->be[o + m] * ih, e = g->limited ? l->ex[o + m] : 0;
                for (int k = 0; k < nt; k++) {
                    const double F = al * f[a + k] - be * f[b + k] + LIMITED(al, be, e, k);
                    df[a + k] -= F;
                    df[b + k] += F;
                }
            } else {
                const double *al = l->al + o + m, *be = l->be + o + m, *ex = g->limited ? l->ex + o + m : NULL;
                for (int k = 0; k < nt; k++) {
                    const double F = al[k * l->fa] * ih * f[a + k] - be[k * l->fa] * ih * f[b + k]
                                     + LIMITED(al[k * l->fa], be[k * l->fa], ex[k * l->fa], k);
                    df[a + k] -= F;
                    df[b + k] += F;
                }
            }
#undef LIMITED
        }
    }
}

void ef_kingrid_apply_in(const ef_kingrid *g, const double *phi, const double *f, double *df)
{
    EF_PAR_RANGES(g->threads, g->ncell, theta_range, g, phi, f, df);
    for (int d = 0; d < 2; d++) EF_PAR_RANGES(g->threads, g->dir[d].n, line_range, g, d, phi, f, df);
}

int ef_kingrid_limited(const ef_kingrid *g) { return g->limited; }

void ef_kingrid_apply(const ef_kingrid *g, int part, const double *f, double *df)
{
    if (part == EF_KG_ALL || part == EF_KG_THETA) EF_PAR_RANGES(g->threads, g->ncell, theta_range, g, NULL, f, df);
    else memset(df, 0, ef_kingrid_size(g) * sizeof *df);
    for (int d = 0; d < 2; d++)
        if (part == EF_KG_ALL || part == d) EF_PAR_RANGES(g->threads, g->dir[d].n, line_range, g, d, NULL, f, df);
}

/* ---- the potential ---------------------------------------------------------- */

int ef_kingrid_set_potential(ef_kingrid *g, const double *phi, ef_err *err)
{
    const size_t nt = (size_t)g->nth;
    const int want = phi != NULL;
    int rc = 0;
    if (want && !g->potential) {
        /* room for a set per angle in both directions first (a larger
         * realloc keeps the old set), then the stride: all or nothing */
        for (int d = 0; d < 2 && !rc; d++) {
            lines *l = &g->dir[d];
            const size_t nf = l->start[l->n];
            double *al = realloc(l->al, (nf + 1) * nt * sizeof *al);
            if (al) l->al = al;
            double *be = realloc(l->be, (nf + 1) * nt * sizeof *be);
            if (be) l->be = be;
            double *ex = l->ex;
            if (g->limited && (ex = realloc(l->ex, (nf + 1) * nt * sizeof *ex))) l->ex = ex;
            if (!al || !be || (g->limited && !ex)) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic grid's potential");
        }
        if (rc) return rc; /* the grid as it was: one set, no potential */
        for (int d = 0; d < 2; d++) g->dir[d].fa = g->dir[d].start[g->dir[d].n];
    } else if (!want && g->potential) {
        for (int d = 0; d < 2; d++) g->dir[d].fa = 0; /* the first set serves */
    }
    if (want != g->potential) {
        g->potential = want;
        /* a grid with a band (gidx) gets one factor per angle, or none past
         * the limit (then line solves), and its one back without the
         * potential; out of memory: none (line solves) and the error */
        if (g->gidx && band_alloc(g, want ? g->nth : 1) < 0) {
            band_free(g);
            rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic preconditioner");
        }
    }
    coefficients(g, phi);
    g->band_s = NAN;
    return rc;
}

int ef_kingrid_add_ghosts(const ef_kingrid *g, double l, double d, double eps, const double *ghosts, size_t nghost,
                          double kT, int sub, double *phi)
{
    const ef_bp_shape sh = ef_bp_shape_make(l, d);
    const int m = sub > 1 && kT > 0 ? (sub < 8 ? sub : 8) : 1, nt = g->nth; /* v[] holds 8^3 */
    /* a ghost can reach a cell's sub-points from the cutoff plus half a cell */
    const double cut = ef_bp_cutoff(l) + (m > 1 ? 0.5 * fmax(g->dx, g->dy) : 0.0);
    size_t *near = malloc((nghost + 1) * sizeof *near);
    double *gcs = malloc((2 * nghost + 1) * sizeof *gcs); /* each ghost's cos, sin */
    if (!near || !gcs) {
        free(near), free(gcs);
        return -1;
    }
    for (size_t j = 0; j < nghost; j++) gcs[2 * j] = cos(ghosts[3 * j + 2]), gcs[2 * j + 1] = sin(ghosts[3 * j + 2]);
    for (size_t c = 0; c < g->ncell; c++) {
        size_t nn = 0;
        for (size_t j = 0; j < nghost; j++) {
            const double dx = ef_domain_min_image(ghosts[3 * j] - g->cx[c], g->period[0]);
            const double dy = ef_domain_min_image(ghosts[3 * j + 1] - g->cy[c], g->period[1]);
            if (fabs(dx) < cut && fabs(dy) < cut) near[nn++] = j;
        }
        if (!nn) continue;
        for (int k = 0; k < nt; k++) {
            /* phi at m x m x m points of the cell and angle cell (m = 1: the
             * centres); their Boltzmann weights' mean by a shifted sum */
            double v[512], least = INFINITY;
            int np = 0;
            for (int a = 0; a < m; a++)
                for (int b = 0; b < m; b++)
                    for (int t = 0; t < m; t++) {
                        const double x = g->cx[c] + ((a + 0.5) / m - 0.5) * g->dx;
                        const double y = g->cy[c] + ((b + 0.5) / m - 0.5) * g->dy;
                        const double th = (k + (t + 0.5) / m) * g->dth, ci = cos(th), si = sin(th);
                        double u = 0;
                        for (size_t r = 0; r < nn; r++) {
                            const double *q = ghosts + 3 * near[r], *qcs = gcs + 2 * near[r];
                            ef_pair p;
                            if (ef_bp_pair(&sh, eps, ef_domain_min_image(q[0] - x, g->period[0]),
                                           ef_domain_min_image(q[1] - y, g->period[1]), ci, si, qcs[0], qcs[1], &p))
                                u += p.U;
                        }
                        v[np++] = u, least = fmin(least, u);
                    }
            if (m == 1) {
                phi[c * nt + k] += v[0];
                continue;
            }
            double w = 0;
            for (int i = 0; i < np; i++) w += exp(-(v[i] - least) / kT);
            phi[c * nt + k] += least - kT * log(w / np);
        }
    }
    free(near), free(gcs);
    return 0;
}

/* ---- the preconditioner ---------------------------------------------------- */

/* Factor M = I - s A along one line of n cells with faces al, be (A's
 * rows as above, r = s / h): the forward sweep's multipliers cp, the
 * inverse pivots inv and the sub-diagonal sub of the tridiagonal rows.
 *
 * A cyclic line couples its last cell to its first.  M's columns add to 1
 * (A's to 0), so sum z = sum r: that equation replaces M's last row.
 * With zeta = z_{n-1}, rows 0 .. n-2 are tridiagonal in z_0 .. z_{n-2}
 * (T, a column-dominant M-matrix), z = T^-1 r + zeta q with
 * q = -T^-1 (M[0][n-1] e_0 + M[n-2][n-1] e_{n-2}) >= 0, and the sum gives
 * zeta = (sum r - sum T^-1 r) / (1 + sum q), a denominator >= 1.  (The
 * textbook Sherman-Morrison way divides by a difference that vanishes as
 * s grows, and lost 7 digits at s = 100 in tests/test_kingrid.c.)  Returns
 * the rows the sweep covers: n, or n - 1 for a cyclic line, whose
 * 1 + sum q goes into *den. */
static size_t factor(size_t n, const double *al, const double *be, double r, int cyclic, double *cp, double *inv,
                     double *sub, double *q, double *den)
{
    const size_t rows = cyclic ? n - 1 : n;
    double prev_c = 0;
    for (size_t m = 0; m < rows; m++) {
        const double diag = 1 + r * ((m < n - 1 || cyclic ? al[m] : 0) + (m > 0 ? be[m - 1] : cyclic ? be[n - 1] : 0));
        const double sup = m + 1 < rows ? -r * be[m] : 0;
        sub[m] = m > 0 ? -r * al[m - 1] : 0;
        inv[m] = 1.0 / (diag - sub[m] * prev_c);
        cp[m] = prev_c = sup * inv[m];
    }
    if (!cyclic) return rows;
    /* q = T^-1 (r al_{n-1} e_0 + r be_{n-2} e_{n-2}) */
    for (size_t m = 0; m < rows; m++)
        q[m] = ((m == 0 ? r * al[n - 1] : 0) + (m == rows - 1 ? r * be[n - 2] : 0) - (m > 0 ? sub[m] * q[m - 1] : 0)) * inv[m];
    for (size_t m = rows - 1; m-- > 0;) q[m] -= cp[m] * q[m + 1];
    double sq = 0;
    for (size_t m = 0; m < rows; m++) sq += q[m];
    *den = 1 + sq;
    return rows;
}

static void theta_solve(const ef_kingrid *g, double s, double *z, int k_, size_t c0, size_t c1)
{
    const size_t L = g->maxlen, nt = (size_t)g->nth;
    double *cp = g->work + 4 * L * (size_t)k_, *inv = cp + L, *sub = inv + L, *q = sub + L;
    for (size_t c = c0; c < c1; c++) {
        double den, *x = z + c * nt, sum = 0, sa = 0;
        const size_t rows = factor(nt, g->tal + c * nt, g->tbe + c * nt, s / g->dth, 1, cp, inv, sub, q, &den);
        for (size_t m = 0; m < nt; m++) sum += x[m];
        x[0] *= inv[0];
        for (size_t m = 1; m < rows; m++) x[m] = (x[m] - sub[m] * x[m - 1]) * inv[m];
        for (size_t m = rows - 1; m-- > 0;) x[m] -= cp[m] * x[m + 1];
        for (size_t m = 0; m < rows; m++) sa += x[m];
        const double zeta = (sum - sa) / den;
        for (size_t m = 0; m < rows; m++) x[m] += zeta * q[m];
        x[nt - 1] = zeta;
    }
}

/* Angles [k0, k1) of one line, factored as cp, inv, sub, q, den: the
 * forward and back sweeps; a cyclic line's sums per angle go through its
 * last cell (overwritten), as factor() explains. */
static void sweep(double *z, const size_t *cell, size_t n, size_t rows, int cyc, size_t nt, size_t k0, size_t k1,
                  const double *cp, const double *inv, const double *sub, const double *q, double den)
{
    double *last = z + cell[n - 1] * nt;
    if (cyc) /* the last cell holds the line's sum of r, per angle */
        for (size_t m = 0; m < rows; m++) {
            const double *x = z + cell[m] * nt;
            for (size_t k = k0; k < k1; k++) last[k] += x[k];
        }
    double *x0 = z + cell[0] * nt;
    for (size_t k = k0; k < k1; k++) x0[k] *= inv[0];
    for (size_t m = 1; m < rows; m++) {
        double *x = z + cell[m] * nt;
        const double *xp = z + cell[m - 1] * nt;
        for (size_t k = k0; k < k1; k++) x[k] = (x[k] - sub[m] * xp[k]) * inv[m];
    }
    for (size_t m = rows - 1; m-- > 0;) {
        double *x = z + cell[m] * nt;
        const double *xn = z + cell[m + 1] * nt;
        for (size_t k = k0; k < k1; k++) x[k] -= cp[m] * xn[k];
    }
    if (!cyc) return;
    /* zeta = (sum r - sum T^-1 r) / den, into the last cell */
    for (size_t m = 0; m < rows; m++) {
        const double *x = z + cell[m] * nt;
        for (size_t k = k0; k < k1; k++) last[k] -= x[k];
    }
    for (size_t k = k0; k < k1; k++) last[k] /= den;
    for (size_t m = 0; m < rows; m++) {
        double *x = z + cell[m] * nt;
        for (size_t k = k0; k < k1; k++) x[k] += last[k] * q[m];
    }
}

/* Lines [r0, r1) of direction d: without a potential every angle of a line
 * at once, one factorisation serving them all (the coefficients do not
 * depend on the angle); with one, a factorisation per angle. */
static void line_solve(const ef_kingrid *g, int d, double s, double *z, int k_, size_t r0, size_t r1)
{
    const lines *l = &g->dir[d];
    const size_t L = g->maxlen, nt = (size_t)g->nth;
    double *cp = g->work + 4 * L * (size_t)k_, *inv = cp + L, *sub = inv + L, *q = sub + L;
    for (size_t r = r0; r < r1; r++) {
        const size_t o = l->start[r], n = l->start[r + 1] - o;
        const int cyc = l->cyclic[r];
        for (size_t k = 0; k < (l->fa ? nt : 1); k++) {
            double den = 1;
            const size_t rows = factor(n, l->al + k * l->fa + o, l->be + k * l->fa + o, s / l->h, cyc, cp, inv, sub, q, &den);
            sweep(z, l->cell + o, n, rows, cyc, nt, l->fa ? k : 0, l->fa ? k + 1 : nt, cp, inv, sub, q, den);
        }
    }
}

/* ---- the banded x, y factor -------------------------------------------------- */

int ef_kingrid_factor(ef_kingrid *g, double s, ef_err *err)
{
    if (!g->AB || s == g->band_s) return 0;
    const size_t lb = g->bw, ub = g->bw, diag = lb + ub;
    for (int lu = 0; lu < g->nlu; lu++) {
        gsl_matrix *AB = g->AB[lu];
        gsl_matrix_set_zero(AB);
        /* GSL's band storage: row col holds column col of M, M(row, col) at
         * AB(col, lb + ub + row - col) */
#define M_ADD(row, col, v) (*gsl_matrix_ptr(AB, (col), diag + (row) - (col)) += (v))
        for (size_t q = 0; q < g->nband; q++) M_ADD(q, q, 1.0);
        for (int d = 0; d < 2; d++) {
            const lines *l = &g->dir[d];
            const double r = s / l->h, *al_ = l->al + (size_t)lu * l->fa, *be_ = l->be + (size_t)lu * l->fa;
            for (size_t k = 0; k < l->n; k++) {
                const size_t o = l->start[k], n = l->start[k + 1] - o, nf = l->cyclic[k] ? n : n - 1;
                for (size_t m = 0; m < nf; m++) {
                    const size_t a = g->gidx[l->cell[o + m]], b = g->gidx[l->cell[o + (m + 1) % n]];
                    if ((a > b ? a - b : b - a) > g->bw) continue; /* a seam outside the band: left to GMRES */
                    const double al = r * al_[o + m], be = r * be_[o + m];
                    M_ADD(a, a, al), M_ADD(b, a, -al), M_ADD(a, b, -be), M_ADD(b, b, be);
                }
            }
        }
#undef M_ADD
        gsl_error_handler_t *old = gsl_set_error_handler_off();
        const int st = gsl_linalg_LU_band_decomp(g->nband, lb, ub, AB, g->piv[lu]);
        gsl_set_error_handler(old);
        if (st) {
            g->band_s = NAN;
            return ef_err_set(err, EF_ESOLVER, "the kinetic preconditioner's banded LU failed (GSL error %d: %s)", st,
                              gsl_strerror(st));
        }
    }
    g->band_s = s;
    return 0;
}

/* Angles [a0, a1) of X (nband rows of nth): P M_xy = L U applied as GSL's
 * gsl_linalg_LU_band_svx does (its row swaps and multipliers, then U's
 * column-oriented back substitution; U(i, j) = AB(j, lb + ub + i - j)), but
 * to every angle in one pass over the factor.  One angle at a time read
 * the 17.5 MB factor 36 times per solve on the channel's 0.1 cm grid, and
 * GSL has no banded solve for many right-hand sides. */
static void band_svx(const ef_kingrid *g, const gsl_matrix *AB, const gsl_vector_uint *piv, double *X, size_t a0,
                     size_t a1)
{
    const size_t N = g->nband, nt = (size_t)g->nth, lb = g->bw, K = 2 * g->bw, tda = AB->tda;
    const double *ab = AB->data;
    for (size_t j = 0; j + 1 < N; j++) {
        const size_t pj = piv->data[j], lm = lb < N - j - 1 ? lb : N - j - 1;
        double *xj = X + j * nt;
        if (pj != j) {
            double *xp = X + pj * nt;
            for (size_t k = a0; k < a1; k++) {
                const double t = xj[k];
                xj[k] = xp[k], xp[k] = t;
            }
        }
        const double *l = ab + j * tda + K + 1;
        for (size_t m = 0; m < lm; m++) {
            double *xm = X + (j + 1 + m) * nt;
            const double lv = l[m];
            if (lv != 0)
                for (size_t k = a0; k < a1; k++) xm[k] -= lv * xj[k];
        }
    }
    for (size_t j = N; j-- > 0;) {
        const double *u = ab + j * tda; /* U(i, j) = u[K + i - j] */
        double *xj = X + j * nt;
        const double inv = 1.0 / u[K];
        for (size_t k = a0; k < a1; k++) xj[k] *= inv;
        for (size_t i = j > K ? j - K : 0; i < j; i++) {
            const double uv = u[K + i - j];
            if (uv == 0) continue;
            double *xi = X + i * nt;
            for (size_t k = a0; k < a1; k++) xi[k] -= uv * xj[k];
        }
    }
}

/* angles [a0, a1): through the one factor together, or each through its own */
static void band_solve(const ef_kingrid *g, double *X, int k_, size_t a0, size_t a1)
{
    (void)k_;
    if (g->nlu == 1) band_svx(g, g->AB[0], g->piv[0], X, a0, a1);
    else
        for (size_t k = a0; k < a1; k++) band_svx(g, g->AB[k], g->piv[k], X, k, k + 1);
}

int ef_kingrid_steady_density(ef_kingrid *g, double *f, double *change, ef_err *err)
{
    *change = INFINITY;
    if (!g->AB || g->potential) return 0; /* a potential couples rho to the angles */
    /* inverse iteration on M = I - s A_xy: the steady density is M's
     * eigenvector of eigenvalue 1, every other is 1 - s lambda, |.| >= 1 + s
     * |Re lambda|; with s = 1e9 / (the fastest rate) one solve takes the
     * rest down by 1e9 times their rate over the fastest */
    double R = fmax(ef_kingrid_rate(g, EF_KG_X), ef_kingrid_rate(g, EF_KG_Y));
    if (!(R > 0)) return 0; /* nothing moves in space: every density is steady */
    int rc = ef_kingrid_factor(g, 1e9 / R, err);
    if (rc) return rc;
    double *w = g->bwork;
    for (size_t q = 0; q < g->nband; q++) w[q] = 0;
    for (size_t c = 0; c < g->ncell; c++) w[g->gidx[c]] = 1.0;
    gsl_vector_view v = gsl_vector_view_array(w, g->nband);
    double *prev = malloc(g->ncell * sizeof *prev);
    if (!prev) return ef_err_set(err, EF_ENOMEM, "out of memory");
    for (int it = 0; it < 4; it++) {
        for (size_t c = 0; c < g->ncell; c++) prev[c] = w[g->gidx[c]];
        gsl_linalg_LU_band_svx(g->bw, g->bw, g->AB[0], g->piv[0], &v.vector);
        double m = 0, d = 0;
        for (size_t c = 0; c < g->ncell; c++) m += w[g->gidx[c]];
        for (size_t c = 0; c < g->ncell; c++) w[g->gidx[c]] *= (double)g->ncell / m, d += fabs(w[g->gidx[c]] - prev[c]);
        *change = d / (double)g->ncell;
        if (!isfinite(m) || !(m > 0)) {
            free(prev);
            return ef_err_set(err, EF_ESOLVER, "the steady spatial density's inverse iteration failed (mass %g)", m);
        }
    }
    free(prev);
    /* per angle: the density over pi, the unit mass */
    const double scale = 1.0 / ((double)g->ncell * g->dx * g->dy * M_PI);
    for (size_t c = 0; c < g->ncell; c++) {
        double v0 = w[g->gidx[c]];
        if (v0 < 0) v0 = 0; /* rounding at the edge of an empty region */
        for (int k = 0; k < g->nth; k++) f[c * g->nth + k] = v0 * scale;
    }
    return 0;
}

double ef_kingrid_rate(const ef_kingrid *g, int part)
{
    double most = 0;
    if (part == EF_KG_THETA) {
        for (size_t c = 0; c < g->ncell; c++)
            for (int k = 0; k < g->nth; k++) {
                const size_t i = c * g->nth + k, j = c * g->nth + (k + g->nth - 1) % g->nth;
                most = fmax(most, (g->tal[i] + g->tbe[j]) / g->dth);
            }
        return most;
    }
    const lines *l = &g->dir[part];
    for (size_t k = 0; k < (l->fa ? (size_t)g->nth : 1); k++) {
        const double *al = l->al + k * l->fa, *be = l->be + k * l->fa;
        for (size_t r = 0; r < l->n; r++) {
            const size_t o = l->start[r], n = l->start[r + 1] - o;
            for (size_t m = 0; m < n; m++) {
                const double out = m < n - 1 || l->cyclic[r] ? al[o + m] : 0;
                const double back = m > 0 ? be[o + m - 1] : l->cyclic[r] ? be[o + n - 1] : 0;
                most = fmax(most, (out + back) / l->h);
            }
        }
    }
    return most;
}

void ef_kingrid_solve(const ef_kingrid *g, int part, double s, double *z)
{
    if (part == EF_KG_THETA) EF_PAR_RANGES(g->threads, g->ncell, theta_solve, g, s, z);
    else EF_PAR_RANGES(g->threads, g->dir[part].n, line_solve, g, part, s, z);
}

void ef_kingrid_precond(const ef_kingrid *g, double s, const double *r, double *z)
{
    if (z != r) memcpy(z, r, ef_kingrid_size(g) * sizeof *z);
    ef_kingrid_solve(g, EF_KG_THETA, s, z);
    if (g->AB && s == g->band_s) {
        double *X = g->bwork;
        const size_t nt = (size_t)g->nth;
        memset(X, 0, g->nband * nt * sizeof *X);
        for (size_t c = 0; c < g->ncell; c++) memcpy(X + g->gidx[c] * nt, z + c * nt, nt * sizeof *z);
        EF_PAR_RANGES(g->threads, nt, band_solve, g, X);
        for (size_t c = 0; c < g->ncell; c++) memcpy(z + c * nt, X + g->gidx[c] * nt, nt * sizeof *z);
        return;
    }
    ef_kingrid_solve(g, EF_KG_X, s, z);
    ef_kingrid_solve(g, EF_KG_Y, s, z);
}

size_t ef_kingrid_triplets_max(const ef_kingrid *g)
{
    const size_t n = ef_kingrid_size(g);
    return 4 * (n + (g->dir[0].start[g->dir[0].n] + g->dir[1].start[g->dir[1].n]) * (size_t)g->nth);
}

/* a face from unknown a to unknown b carries al f_a - be f_b over h: out
 * of a, into b */
#define FACE(a, b, al, be, ih)                                                                                      \
    do {                                                                                                           \
        row[e] = (int64_t)(a), col[e] = (int64_t)(a), val[e++] = -(al) * (ih);                                     \
        row[e] = (int64_t)(b), col[e] = (int64_t)(a), val[e++] = (al) * (ih);                                      \
        row[e] = (int64_t)(a), col[e] = (int64_t)(b), val[e++] = (be) * (ih);                                      \
        row[e] = (int64_t)(b), col[e] = (int64_t)(b), val[e++] = -(be) * (ih);                                     \
    } while (0)

size_t ef_kingrid_triplets(const ef_kingrid *g, int64_t *row, int64_t *col, double *val)
{
    const size_t nt = (size_t)g->nth;
    size_t e = 0;
    for (size_t c = 0; c < g->ncell; c++)
        for (size_t k = 0; k < nt; k++) {
            const size_t i = c * nt + k, j = c * nt + (k + 1) % nt;
            FACE(i, j, g->tal[i], g->tbe[i], 1.0 / g->dth);
        }
    for (int d = 0; d < 2; d++) {
        const lines *l = &g->dir[d];
        const double ih = 1.0 / l->h;
        for (size_t r = 0; r < l->n; r++) {
            const size_t o = l->start[r], n = l->start[r + 1] - o, nf = l->cyclic[r] ? n : n - 1;
            for (size_t m = 0; m < nf; m++) {
                const size_t a = l->cell[o + m] * nt, b = l->cell[o + (m + 1) % n] * nt;
                for (size_t k = 0; k < nt; k++) {
                    const size_t f = (l->fa ? k * l->fa : 0) + o + m;
                    FACE(a + k, b + k, l->al[f], l->be[f], ih);
                }
            }
        }
    }
    return e;
}
#undef FACE

static size_t root(size_t *up, size_t a)
{
    while (up[a] != a) a = up[a] = up[up[a]]; /* path halving */
    return a;
}

int ef_kingrid_pieces(const ef_kingrid *g)
{
    size_t *up = malloc(g->ncell * sizeof *up);
    if (!up) return -1;
    for (size_t c = 0; c < g->ncell; c++) up[c] = c;
    int pieces = (int)g->ncell;
    for (int d = 0; d < 2; d++) {
        const lines *l = &g->dir[d];
        for (size_t r = 0; r < l->n; r++) /* a line's cells are one piece */
            for (size_t m = l->start[r] + 1; m < l->start[r + 1]; m++) {
                const size_t a = root(up, l->cell[m - 1]), b = root(up, l->cell[m]);
                if (a != b) up[a] = b, pieces--;
            }
    }
    free(up);
    return pieces;
}

int ef_kingrid_banded(const ef_kingrid *g) { return g->AB != NULL; }

/* ---- what the density shows ------------------------------------------------ */

void ef_kingrid_moments(const ef_kingrid *g, const double *f, double *rho, double *c2, double *s2)
{
    const int nt = g->nth;
    for (size_t c = 0; c < g->ncell; c++) {
        double m = 0, mc = 0, ms = 0;
        for (int k = 0; k < nt; k++) {
            const double lo = 2 * k * g->dth, hi = 2 * (k + 1) * g->dth, v = f[c * nt + k];
            m += v * g->dth;
            mc += v * 0.5 * (sin(hi) - sin(lo)); /* int cos 2 theta over the cell */
            ms += v * 0.5 * (cos(lo) - cos(hi));
        }
        if (rho) rho[c] = m;
        if (c2) c2[c] = m > 0 ? mc / m : 0;
        if (s2) s2[c] = m > 0 ? ms / m : 0;
    }
}

double ef_kingrid_histogram(const ef_kingrid *g, const double *f, const unsigned char *in_region, int nbins,
                            double *freq)
{
    const int nt = g->nth;
    double total = 0;
    for (int b = 0; b < nbins; b++) freq[b] = 0;
    for (int k = 0; k < nt; k++) {
        double m = 0;
        for (size_t c = 0; c < g->ncell; c++)
            if (!in_region || in_region[c]) m += f[c * nt + k];
        m *= ef_kingrid_volume(g);
        total += m;
        const double lo = k * g->dth, hi = (k + 1) * g->dth;
        for (int b = 0; b < nbins; b++) {
            const double ov = fmin(hi, M_PI * (b + 1) / nbins) - fmax(lo, M_PI * b / nbins);
            if (ov > 0) freq[b] += m * ov / g->dth;
        }
    }
    if (total > 0)
        for (int b = 0; b < nbins; b++) freq[b] /= total;
    return total;
}
