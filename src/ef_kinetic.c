/* ef_kinetic — see ef_kinetic.h.  The reduced model (docs/kinetic.md):
 * Gamma = gammabar + B^2 / 2, the drift (gammabar / Gamma) g(theta, grad u),
 * the diffusion B^2 / (2 Gamma^2); in space also Gamma_t = gamma + A^2 / 2,
 * the drift (gamma / Gamma_t) u and the diffusion A^2 / (2 Gamma_t^2). */
#include "ef_kinetic.h"

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_clock.h"
#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_kin.h"
#include "ef_kinconv.h"
#include "ef_kingrid.h"
#include "ef_kinsolve.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_potential.h"
#include "ef_shape.h"

enum { NBINS = EF_NBINS, NORIENT = 360, NEXACT = 4096 };

/* ---- the outputs: NAME.part each, renamed when all are complete ------------ */

/* every file either space writes: a stale one from the other must go too */
static const char *const all_files[] = { "kinetic_histogram.csv", "kinetic_orientation.csv", "kinetic_density.csv",
                                         "kinetic_density.vtk", "kinetic.ini" };
enum { NALL = sizeof all_files / sizeof all_files[0] };

typedef struct outset {
    const char *dir;
    int n;
    const char *const *names; /* kinetic.ini last: its presence says the rest is complete */
    FILE *fp[NALL];
} outset;

static void unlink_all(const char *dir)
{
    char p[EF_PATH_MAX + 64];
    for (int k = 0; k < NALL; k++) {
        snprintf(p, sizeof p, "%s/%s.part", dir, all_files[k]);
        unlink(p);
        snprintf(p, sizeof p, "%s/%s", dir, all_files[k]);
        unlink(p); /* an earlier result must not pass for this one */
    }
}

static int outset_open(outset *o, ef_err *err)
{
    char p[EF_PATH_MAX + 64];
    for (int k = 0; k < o->n; k++) {
        snprintf(p, sizeof p, "%s/%s.part", o->dir, o->names[k]);
        if (!(o->fp[k] = fopen(p, "w"))) return ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
    }
    return 0;
}

/* close every file; if rc is 0 and all were written, rename them into place */
static int outset_close(outset *o, int rc, ef_err *err)
{
    for (int k = 0; k < o->n; k++)
        if (o->fp[k] && (ferror(o->fp[k]) | fclose(o->fp[k])) && !rc)
            rc = ef_err_set(err, EF_EIO, "%s/%s.part: write error", o->dir, o->names[k]);
    char p[EF_PATH_MAX + 64], q[EF_PATH_MAX + 64];
    for (int k = 0; k < o->n && !rc; k++) {
        snprintf(p, sizeof p, "%s/%s.part", o->dir, o->names[k]);
        snprintf(q, sizeof q, "%s/%s", o->dir, o->names[k]);
        if (rename(p, q) != 0) rc = ef_err_set(err, EF_EIO, "%s: cannot rename: %s", p, strerror(errno));
    }
    if (rc) unlink_all(o->dir);
    return rc;
}

/* ---- the reduced model ------------------------------------------------------ */

typedef struct reduced {
    double Gam, a_r, D_r;   /* rotation */
    double Gam_t, a_t, D_t; /* translation (space = grid) */
    double lambda;
} reduced;

static int reduce(ef_case *c, reduced *r, ef_err *err)
{
    int rc = ef_case_resolve_model(c, err);
    if (rc) return rc;
    if (strcmp(c->rotation, "inertial"))
        return ef_err_set(err, EF_EINPUT, "[model] rotation = %s: the kinetic model reduces the inertial rotation "
                          "(rotation = inertial)", c->rotation);
    r->Gam = c->gammabar + 0.5 * c->B * c->B;
    if (!(r->Gam > 0))
        return ef_err_set(err, EF_EINPUT, "[model] gammabar = B = 0: the rotation does not relax, and the reduced "
                          "model has no drift or diffusion");
    r->a_r = c->gammabar / r->Gam, r->D_r = c->B * c->B / (2 * r->Gam * r->Gam);
    r->Gam_t = c->gamma + 0.5 * c->A * c->A;
    r->a_t = r->Gam_t > 0 ? c->gamma / r->Gam_t : 0;
    r->D_t = r->Gam_t > 0 ? c->A * c->A / (2 * r->Gam_t * r->Gam_t) : 0;
    r->lambda = ef_shape_lambda(c->length, c->width);
    if (!strcmp(c->kin_space, "grid") && !(r->Gam_t > 0))
        return ef_err_set(err, EF_EINPUT, "[model] gamma = A = 0: the translation does not relax, and space = grid "
                          "has no drift or diffusion in x, y");
    if (strcmp(c->kin_interactions, "no") && strcmp(c->kin_space, "grid"))
        return ef_err_set(err, EF_EINPUT, "[kinetic] interactions = %s needs space = grid: the walls and the pairs' "
                          "mean field act in x, y (space = %s)", c->kin_interactions, c->kin_space);
    if (c->kin_frames && strcmp(c->kin_space, "grid"))
        return ef_err_set(err, EF_EINPUT, "[kinetic] frames = yes averages over the case's frames in space: it needs "
                          "space = grid (space = %s)", c->kin_space);
    if (!strcmp(c->kin_flux, "limited") && (strcmp(c->kin_space, "grid") || (c->kin_t_end == 0 && !c->kin_frames)))
        return ef_err_set(err, EF_EINPUT, "[kinetic] flux = limited is for the density in space over time: it needs "
                          "space = grid and t_end > 0 or frames = yes (space = %s, t_end = %g, frames = %s); the "
                          "steady solvers take the operator as linear", c->kin_space, c->kin_t_end,
                          c->kin_frames ? "yes" : "no");
    if (c->kin_lag && strcmp(c->kin_space, "grid"))
        return ef_err_set(err, EF_EINPUT, "[kinetic] lag = yes is the lag behind a flow that varies in space: it "
                          "needs space = grid (space = %s)", c->kin_space);
    if (!(r->D_r > 0) && c->kin_t_end == 0 && !c->kin_frames)
        return ef_err_set(err, EF_EINPUT, "[model] B = 0 gives no rotational diffusion: there is no steady density "
                          "(set [kinetic] t_end > 0 for the transient)");
    return 0;
}

/* kinetic_histogram.csv: histogram.csv's 18 bins */
static void write_histogram(FILE *f, const double freq[NBINS])
{
    fputs("bin_lo_deg,bin_hi_deg,frequency\n", f);
    for (int b = 0; b < NBINS; b++) fprintf(f, "%d,%d,%.12g\n", 10 * b, 10 * (b + 1), freq[b]);
}

/* the case and the reduced model, opening kinetic.ini's [result] */
static void ini_head(FILE *o, const ef_case *c, const reduced *r)
{
    fputs("; ellipflow kinetic record: the case (rerun with 'ellipflow kinetic kinetic.ini'), then the result\n\n", o);
    ef_case_write(c, o);
    fprintf(o, "\n[result]\n; the reduced model: theta' = (gammabar / Gamma) g + sqrt(2 D_r) dW\n"
               "Gamma = %.17g\ndrift_factor = %.17g\nD_r = %.17g\nlambda = %.17g\n",
            r->Gam, r->a_r, r->D_r, r->lambda);
}

static void ini_stats(FILE *o, const ef_kinsolve_stats *st, const char *prec, double t0)
{
    fprintf(o, "; CVODE BDF, SPGMR with %s\nsteps = %ld\nrhs_evals = %ld\nlin_iters = %ld\n"
               "prec_evals = %ld\nprec_solves = %ld\nerr_test_fails = %ld\nconv_fails = %ld\n"
               "; the steady solve: Newton steps with SPGMR (from the start with steady_solver = lu, else from where CVODE left it)\nnewton_steps = %ld\n"
               "gmres_iters = %ld\nwall_time_s = %.3f\n",
            prec, st->steps, st->rhs_evals, st->lin_iters, st->prec_evals, st->prec_solves, st->err_fails,
            st->conv_fails, st->newton_steps, st->gmres_iters, ef_clock_s() - t0);
    if (st->ptc_steps)
        fprintf(o, "; with the mean field, before Newton: pseudo-transient continuation, implicit Euler steps of one "
                   "Newton step each on the same LU; the growth of its steady state (below; above 1 it was unstable, "
                   "and CVODE's path was taken from the start)\ncontinuation_steps = %ld\ncontinuation_growth = %.6f\n",
                st->ptc_steps, st->ptc_mu);
    if (st->stability_tau > 0)
        fprintf(o, "; the steady state's stability: the growth per step of the linearised implicit Euler at "
                   "stability_tau (s) over zero-sum perturbations, below 1 if stable\nstability_tau = %g\n"
                   "stability_growth = %.6f\n",
                st->stability_tau, st->stability_mu);
    if (st->lu_factors || st->lu_failed)
        fprintf(o, "; steady_solver = lu: Newton's preconditioner, the sparse LU of I - s A (UMFPACK, %s ordering)%s\n"
                   "lu_factorisations = %d\nlu_seconds = %.3f\nlu_factor_mb = %.1f\n",
                st->lu_ordering ? st->lu_ordering : "no", st->lu_failed ? "; its memory was not there: the path was taken" : "",
                st->lu_factors, st->lu_seconds, st->lu_bytes / 1048576.0);
}

/* ---- space = none: the Fourier series --------------------------------------- */

/* the flow's gradient, which space = none needs the same everywhere */
static int linear_gradient(const ef_case *c, double J[2][2], ef_err *err)
{
    ef_flow *flow = ef_case_flow(c, err);
    if (!flow) return err->code;
    const double at[3][2] = { { 0, 0 }, { 1.3, 0.1 }, { -0.4, 2.7 } };
    ef_flow_sample s[3];
    for (int p = 0; p < 3; p++) ef_flow_eval(flow, at[p][0], at[p][1], &s[p]);
    ef_flow_free(flow);
    double scale = 0;
    for (int i = 0; i < 2; i++)
        for (int j = 0; j < 2; j++) scale = fmax(scale, fabs(s[0].J[i][j])), J[i][j] = s[0].J[i][j];
    for (int p = 1; p < 3; p++)
        for (int i = 0; i < 2; i++)
            for (int j = 0; j < 2; j++)
                if (fabs(s[p].J[i][j] - J[i][j]) > 1e-12 * fmax(scale, 1e-300))
                    return ef_err_set(err, EF_EINPUT, "[kinetic] space = none needs a linear flow (the same gradient "
                                      "everywhere): [flow] kind = %s has du_%d/dx_%d = %g at (0, 0) and %g at "
                                      "(%g, %g)", c->flow_kind, i + 1, j + 1, J[i][j], s[p].J[i][j], at[p][0], at[p][1]);
    return 0;
}

static const char *const none_files[] = { "kinetic_histogram.csv", "kinetic_orientation.csv", "kinetic.ini" };

static int kinetic_none(ef_case *c, const reduced *r, const char *dir, int quiet, double t0, ef_err *err)
{
    double J[2][2];
    int rc = linear_gradient(c, J, err);
    if (rc) return rc;
    ef_kinsolve_def def = { { c->kin_modes, ef_kin_jeffery_drift((const double(*)[2])J, r->lambda, r->a_r), r->D_r },
                            c->kin_t_end, c->kin_t_max, c->kin_steady_tol, c->kin_rtol, c->kin_atol };
    const int M = c->kin_modes;
    double *coef = malloc(2 * (size_t)M * sizeof *coef), *th = malloc(NEXACT * sizeof *th),
           *ex = malloc(NEXACT * sizeof *ex);
    if (!coef || !th || !ex) rc = ef_err_set(err, EF_ENOMEM, "out of memory for %d modes", M);
    ef_kinsolve_stats st;
    if (!rc) rc = ef_kinsolve(&def, coef, &st, err);
    if (!rc && c->kin_t_end == 0 && !st.steady)
        rc = ef_err_set(err, EF_ESOLVER, "no steady state by [kinetic] t_max = %g s (still %.3g from it; steady_tol "
                        "= %g): raise t_max", c->kin_t_max, st.residual, c->kin_steady_tol);
    /* a Fourier series is not bound to stay positive: a density that dips
     * below zero has more structure than the modes resolve */
    const double least = rc ? 0 : ef_kin_min_density(M, coef, NEXACT);
    if (!rc && !(least > -1e-6 / M_PI))
        rc = ef_err_set(err, EF_ESOLVER, "the density goes negative (%.3g at its least, 1/pi = 0.318 is uniform): "
                        "[kinetic] modes = %d do not resolve it%s", least, M,
                        r->D_r > 0 ? "; raise modes" : " ([model] B = 0: no diffusion smooths it; raise modes or B)");
    /* the exact steady density, for the record */
    double exact_l1 = NAN;
    if (!rc && st.steady && r->D_r > 0) {
        for (int j = 0; j < NEXACT; j++) th[j] = M_PI * j / NEXACT;
        ef_err qerr = { 0 };
        if (!ef_kin_steady_exact(&def.op.v, r->D_r, NEXACT, th, ex, &qerr)) {
            exact_l1 = 0;
            for (int j = 0; j < NEXACT; j++) exact_l1 += fabs(ef_kin_density(M, coef, th[j]) - ex[j]) * M_PI / NEXACT;
        }
    }
    outset o = { dir, 3, none_files, { 0 } };
    if (!rc) rc = outset_open(&o, err);
    if (!rc) {
        double freq[NBINS];
        ef_kin_histogram(M, coef, NBINS, freq);
        write_histogram(o.fp[0], freq);
        fputs("theta_deg,density\n", o.fp[1]);
        for (int j = 0; j < NORIENT; j++) fprintf(o.fp[1], "%g,%.12g\n", 0.5 * j, ef_kin_density(M, coef, M_PI * j / NORIENT));
        FILE *f = o.fp[2];
        ini_head(f, c, r);
        fprintf(f, "; the drift (gammabar / Gamma) g = a0 + ac cos 2 theta + as sin 2 theta, rad/s\n"
                   "drift_a0 = %.17g\ndrift_ac = %.17g\ndrift_as = %.17g\n",
                def.op.v.a0, def.op.v.ac, def.op.v.as);
        fprintf(f, "t = %.17g\nsteady = %s\ndistance_to_steady = %.3g\n", st.t, st.steady ? "yes" : "no", st.residual);
        fprintf(f, "; mode 0 (the mass) is not an unknown: conserved exactly, by construction\nmass_error = 0\n"
                   "min_density = %.6g\n", least);
        if (isfinite(exact_l1)) fprintf(f, "; the L1 distance from the exact steady density (quadrature of its flux)\nexact_l1 = %.3g\n", exact_l1);
        ini_stats(f, &st, "the per-mode preconditioner", t0);
    }
    rc = outset_close(&o, rc, err);
    if (!rc && !quiet)
        printf("%s: kinetic, %d modes, %s at t = %.4g s (%ld steps), exact_l1 %.2g; wrote %s/\n", c->name, M,
               st.steady ? "steady" : "stopped", st.t, st.steps, exact_l1, dir);
    free(coef), free(th), free(ex);
    return rc;
}

/* ---- space = grid: finite volumes in x, y, theta ---------------------------- */

static const char *const grid_files[] = { "kinetic_histogram.csv", "kinetic_orientation.csv", "kinetic_density.csv",
                                          "kinetic_density.vtk", "kinetic.ini" };

/* cells of [kinetic] dx along a length L that it must divide */
static int cells_along(const ef_case *c, double L, const char *what, int *n, ef_err *err)
{
    const double q = L / c->kin_dx;
    *n = (int)nearbyint(q);
    if (*n < 1 || fabs(q - *n) > 1e-9 * q || q > 1e6) {
        char where[EF_PATH_MAX + 64];
        return ef_err_set(err, EF_EINPUT, "%s = %g cm does not divide the domain's %s, %g cm (%.6g cells): choose a "
                          "cell size that does", ef_case_where(c, "kinetic", "dx", where, sizeof where), c->kin_dx,
                          what, L, q);
    }
    return 0;
}

/* the mass of each EF_RESIDENCE_CELL square over the box (rows of x, y
 * from the box's corner), a kinetic cell split by its overlap */
static void residence(const ef_kingrid *g, const double *rho, double dx, double dy, const double box[4], int rx,
                      int ry, double *res)
{
    const double h = EF_RESIDENCE_CELL;
    for (int i = 0; i < rx * ry; i++) res[i] = 0;
    for (size_t c = 0; c < ef_kingrid_cells(g); c++) {
        double cx, cy;
        ef_kingrid_centre(g, c, &cx, &cy);
        const double x0 = cx - 0.5 * dx - box[0], x1 = x0 + dx, y0 = cy - 0.5 * dy - box[2], y1 = y0 + dy;
        for (int i = (int)floor(x0 / h); i < rx && i * h < x1; i++) {
            const double ox = fmin(x1, (i + 1) * h) - fmax(x0, i * h);
            if (i < 0 || ox <= 0) continue;
            for (int j = (int)floor(y0 / h); j < ry && j * h < y1; j++) {
                const double oy = fmin(y1, (j + 1) * h) - fmax(y0, j * h);
                if (j >= 0 && oy > 0) res[(size_t)i * ry + j] += rho[c] * ox * oy;
            }
        }
    }
}

/* ParaView's legacy image: the density (0 in the walls), the fluid mask,
 * the order S = |<e^{2 i theta}>| and the director S (cos phi, sin phi),
 * phi = arg <e^{2 i theta}> / 2, per cell */
static void write_vtk(FILE *f, const ef_kingrid *g, int nx, int ny, const double box[4], const double *rho,
                      const double *c2, const double *s2, size_t *grid_cell)
{
    const double dx = (box[1] - box[0]) / nx, dy = (box[3] - box[2]) / ny;
    const size_t nc = (size_t)nx * ny;
    for (size_t q = 0; q < nc; q++) grid_cell[q] = SIZE_MAX;
    for (size_t c = 0; c < ef_kingrid_cells(g); c++) {
        double cx, cy;
        ef_kingrid_centre(g, c, &cx, &cy);
        const size_t i = (size_t)((cx - box[0]) / dx), j = (size_t)((cy - box[2]) / dy);
        grid_cell[j * nx + i] = c;
    }
    fprintf(f, "# vtk DataFile Version 3.0\nellipflow kinetic density\nASCII\nDATASET STRUCTURED_POINTS\n"
               "DIMENSIONS %d %d 1\nORIGIN %.17g %.17g 0\nSPACING %.17g %.17g 1\nCELL_DATA %zu\n",
            nx + 1, ny + 1, box[0], box[2], dx, dy, nc);
    fputs("SCALARS density double 1\nLOOKUP_TABLE default\n", f);
    for (size_t q = 0; q < nc; q++) fprintf(f, "%.9g\n", grid_cell[q] == SIZE_MAX ? 0.0 : rho[grid_cell[q]]);
    fputs("SCALARS fluid int 1\nLOOKUP_TABLE default\n", f);
    for (size_t q = 0; q < nc; q++) fprintf(f, "%d\n", grid_cell[q] != SIZE_MAX);
    fputs("SCALARS order double 1\nLOOKUP_TABLE default\n", f);
    for (size_t q = 0; q < nc; q++)
        fprintf(f, "%.9g\n", grid_cell[q] == SIZE_MAX ? 0.0 : hypot(c2[grid_cell[q]], s2[grid_cell[q]]));
    fputs("VECTORS director double\n", f);
    for (size_t q = 0; q < nc; q++) {
        const size_t c = grid_cell[q];
        const double S = c == SIZE_MAX ? 0 : hypot(c2[c], s2[c]), phi = c == SIZE_MAX ? 0 : 0.5 * atan2(s2[c], c2[c]);
        fprintf(f, "%.9g %.9g 0\n", S * cos(phi), S * sin(phi));
    }
}

/* the density summed over the frames, each 1 / nframes */
typedef struct frames_avg {
    double *sum;
    size_t n;
    int nframes;
} frames_avg;

static void frames_add(void *ctx, int j, const double *f)
{
    (void)j;
    frames_avg *a = ctx;
    for (size_t i = 0; i < a->n; i++) a->sum[i] += f[i] / a->nframes;
}

/* interactions = walls: the ghosts' potential, what the particle model's
 * walls are (MODEL.md, "Walls"), with the case's coupling: eps0
 * wall_factor / N per ghost for the mean field, eps0 wall_factor
 * pairwise; per cell its free energy over 4^3 points of the cell and
 * angle cell at kT_t (ef_kingrid_add_ghosts) */
enum { WALL_SUB = 4 };

typedef struct walls {
    size_t nghost;
    double kT;        /* kT_t, the cells' free energy's temperature */
    double eps, most; /* a ghost's strength; the potential's largest value */
    double *phi;      /* the potential at every unknown */
} walls;

static int wall_potential(const ef_case *c, double nc, const ef_domain *dom, ef_kingrid *g, walls *w, ef_err *err)
{
    const size_t n = ef_kingrid_size(g);
    w->nghost = ef_domain_ghosts(dom, ef_domain_ghost_spacing(c->length), NULL);
    w->eps = c->eps0 * c->wall_factor / nc;
    double *gh = malloc((3 * w->nghost + 1) * sizeof *gh), *phi = w->phi = calloc(n, sizeof *phi);
    int rc = 0;
    if (!gh || !phi) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the walls' potential");
    if (!rc) {
        ef_domain_ghosts(dom, ef_domain_ghost_spacing(c->length), gh);
        if (ef_kingrid_add_ghosts(g, c->length, c->width, w->eps, gh, w->nghost, w->kT, WALL_SUB, phi))
            rc = ef_err_set(err, EF_ENOMEM, "out of memory for the walls' potential");
        for (size_t i = 0; i < n && !rc; i++) w->most = fmax(w->most, phi[i]);
        if (!rc) rc = ef_kingrid_set_potential(g, phi, err);
    }
    free(gh);
    return rc;
}

/* the mean field's kernel: U averaged over 4 x 4 points of each cell (a
 * uniform density's potential within 1e-3 of the exact one at 0.4 cm,
 * tests/test_kingrid.c; centre values are 15 % off) */
enum { KERNEL_SUB = 4 };

/* the potential of interactions = yes at f: the walls' plus the pairs' */
typedef struct mean_field {
    const double *walls;
    ef_kinconv *cv;
    double scale; /* (N - 1) / Nc */
    size_t n;
} mean_field;

static void mean_field_phi(void *ctx, const double *f, double *phi)
{
    const mean_field *m = ctx;
    ef_kinconv_apply(m->cv, f, phi);
    for (size_t i = 0; i < m->n; i++) phi[i] = m->walls[i] + m->scale * phi[i];
}

/* The particle model's start (ef_init_random): uniform over the positions
 * and angles where a particle overlaps no ghost.  A cell's share of them
 * is its weight exp(-phi / kT_t), phi its free energy: where a ghost
 * overlaps, the potential is thousands of kT_t.  Unit mass. */
static void start_clear_of_walls(const ef_kingrid *g, const double *phi, double kT, double *f)
{
    const size_t n = ef_kingrid_size(g);
    for (size_t i = 0; i < n; i++) f[i] = exp(-phi[i] / kT);
    const double m = ef_kingrid_mass(g, f);
    if (m > 0)
        for (size_t i = 0; i < n; i++) f[i] /= m;
    else /* nowhere clear of the walls: the uniform start */
        ef_kingrid_uniform(g, f);
}

static int kinetic_grid(ef_case *c, const reduced *r, const char *dir, int threads, int quiet, double t0, ef_err *err)
{
    ef_domain *dom = ef_case_domain(c, err);
    if (!dom) return err->code;
    double box[4];
    int nx = 0, ny = 0, rc = 0;
    if (!ef_domain_bounds(dom, box))
        rc = ef_err_set(err, EF_EINPUT, "[kinetic] space = grid needs a bounded domain: [domain] kind = %s is "
                        "unbounded (give walls or a periodic cell)", c->domain_kind);
    if (!rc) rc = cells_along(c, box[1] - box[0], "width", &nx, err);
    if (!rc) rc = cells_along(c, box[3] - box[2], "height", &ny, err);
    ef_flow *flow = rc ? NULL : ef_case_flow(c, err);
    if (!rc && !flow) rc = err->code;
    ef_kingrid *g = NULL;
    /* the forces' drifts: velocity relaxes at Gamma_t, so a force F drifts
     * at F / (m Gamma_t); a torque at T / (I Gamma) */
    const double mu_t = 1.0 / (c->mass * r->Gam_t), mu_r = 1.0 / (c->inertia * r->Gam);
    const int lag = c->kin_lag;
    if (!rc) {
        ef_kingrid_def gd = { dom, flow, { box[0], box[1], box[2], box[3] }, nx, ny, c->kin_angles,
                              r->a_t, r->D_t, r->a_r, r->D_r, r->lambda, threads, mu_t, mu_r,
                              !strcmp(c->kin_flux, "limited"), lag ? r->a_t * r->a_t / r->Gam_t : 0,
                              lag ? r->a_r / r->Gam : 0 };
        if (!(g = ef_kingrid_create(&gd, err))) rc = err->code;
    }
    walls wl = { 0 };
    wl.kT = r->D_t / mu_t;
    /* a pair within reach of one image only, as in the particle model */
    if (!rc && strcmp(c->kin_interactions, "no"))
        rc = ef_domain_check_periods(dom, ef_bp_cutoff(c->length), c->length, err);
    /* the N the interactions are divided by: the particle model's */
    ef_sim_def model;
    ef_case_sim_def(c, NULL, &model);
    const double ncoup = ef_model_coupling_n(&model.model);
    if (!rc && strcmp(c->kin_interactions, "no")) rc = wall_potential(c, ncoup, dom, g, &wl, err);
    /* interactions = yes: the pairs' mean field too, (N - 1) / Nc of the
     * potential of the unit mass (each particle feels the other N - 1) */
    mean_field mf = { wl.phi, NULL, 0, 0 };
    if (!rc && !strcmp(c->kin_interactions, "yes")) {
        ef_kinconv_def cd = { g, c->length, c->width, c->eps0, threads, KERNEL_SUB };
        mf.scale = (c->count - 1) / ncoup, mf.n = ef_kingrid_size(g);
        if (!(mf.cv = ef_kinconv_create(&cd, err))) rc = err->code;
    }
    const size_t n = g ? ef_kingrid_size(g) : 0, nc = g ? ef_kingrid_cells(g) : 0;
    const int nth = c->kin_angles;
    const double h = EF_RESIDENCE_CELL;
    const int rx = (int)ceil((box[1] - box[0]) / h - 1e-9), ry = (int)ceil((box[3] - box[2]) / h - 1e-9);
    double *f = NULL, *rho = NULL, *c2 = NULL, *s2 = NULL, *res = NULL;
    unsigned char *inH = NULL;
    size_t *gc = NULL;
    if (!rc && (!(f = malloc(n * sizeof *f)) || !(rho = malloc(nc * sizeof *rho)) || !(c2 = malloc(nc * sizeof *c2))
                || !(s2 = malloc(nc * sizeof *s2)) || !(inH = malloc(nc)) || !(res = malloc((size_t)rx * ry * sizeof *res))
                || !(gc = malloc((size_t)nx * ny * sizeof *gc))))
        rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic grid (%zu unknowns)", n);
    ef_kinsolve_stats st = { 0 };
    double m0 = 0, m1 = 0;
    double rho_change = NAN;
    int direct = 0;
    char why_path[160] = "";
    const int steady = c->kin_t_end == 0 && !c->kin_frames;
    /* frames = yes: the particle runs' frames, t = warmup + k / fps */
    const int nframes = c->kin_frames ? (int)nearbyint(c->duration * c->fps) + 1 : 0;
    double *frame_t = NULL;
    frames_avg avg = { NULL, n, nframes };
    if (!rc && nframes > 0) {
        if (!(frame_t = malloc((size_t)nframes * sizeof *frame_t)) || !(avg.sum = calloc(n, sizeof *avg.sum)))
            rc = ef_err_set(err, EF_ENOMEM, "out of memory for the frames' average");
        for (int j = 0; j < nframes && !rc; j++) frame_t[j] = c->warmup + j / c->fps;
    }
    if (!rc) {
        if (wl.phi) start_clear_of_walls(g, wl.phi, wl.kT, f);
        else ef_kingrid_uniform(g, f);
        /* to the steady state: the spatial density's own is exact first */
        if (steady) rc = ef_kingrid_steady_density(g, f, &rho_change, err);
        m0 = ef_kingrid_mass(g, f);
    }
    if (!rc) {
        /* the first look at the steady state: after the slowest crossing of a cell */
        double fastest = 0;
        for (int p = 0; p < 3; p++) fastest = fmax(fastest, ef_kingrid_rate(g, p));
        /* the sparse LU's steady state is the operator's one null vector:
         * with a diffusion of zero or the fluid in pieces there are more
         * (a steady state per piece, its mass where the start put it),
         * and -s (I - s A)^-1 would blow up the solves' rounding along
         * them: the path then */
        const int pieces = ef_kingrid_pieces(g); /* D_r > 0 is the reduction's check (reduce) */
        if (pieces < 0) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic grid's pieces");
        direct = steady && !strcmp(c->kin_steady_solver, "lu") && r->D_t > 0 && pieces == 1;
        if (steady && !strcmp(c->kin_steady_solver, "lu") && !direct)
            snprintf(why_path, sizeof why_path, "; steady_solver = lu needs one steady state: here %s, so CVODE's path was taken",
                     !(r->D_t > 0) ? "D_t = 0" : "the fluid is in pieces");
        ef_kinsolve_grid_def sd = { g, c->kin_frames ? 0 : c->kin_t_end, c->kin_t_max, fastest > 0 ? 10.0 / fastest : 1.0,
                                    c->kin_steady_tol, c->kin_rtol, c->kin_atol, threads,
                                    nframes, frame_t, frames_add, &avg, mf.cv ? mean_field_phi : NULL, &mf,
                                    direct };
        if (!rc) rc = ef_kinsolve_grid(&sd, f, &st, err);
    }
    if (!rc) m1 = ef_kingrid_mass(g, f);
    if (!rc && nframes > 0) memcpy(f, avg.sum, n * sizeof *f); /* the outputs show the frames' average */
    if (!rc && steady && !st.steady)
        rc = ef_err_set(err, EF_ESOLVER, "no steady state by [kinetic] t_max = %g s (still %.3g of the mass moving per "
                        "second): raise t_max", c->kin_t_max, st.residual);
    if (!rc && steady && st.unstable)
        rc = ef_err_set(err, EF_ESOLVER, "the steady state found is unstable (a perturbation grows %.3g times a %g s "
                        "implicit Euler step): the density need not settle; follow it in time instead ([kinetic] t_end "
                        "or frames = yes)", st.stability_mu, st.stability_tau);
    double least = 0, most = 0;
    if (!rc) {
        least = most = f[0];
        for (size_t i = 0; i < n; i++) least = fmin(least, f[i]), most = fmax(most, f[i]);
        /* the semi-discrete system keeps f >= 0; BDF's steps and the
         * Newton finish may undershoot by their tolerance, no more */
        if (!(least > -1e-6 * most))
            rc = ef_err_set(err, EF_ESOLVER, "the density goes negative (%.3g at its least, %.3g at its most): "
                            "tighten [kinetic] rtol (%g)", least, most, c->kin_rtol);
    }
    outset o = { dir, 5, grid_files, { 0 } };
    if (!rc) rc = outset_open(&o, err);
    if (!rc) {
        ef_kingrid_moments(g, f, rho, c2, s2);
        double mH = 0;
        for (size_t k = 0; k < nc; k++) {
            double cx, cy;
            ef_kingrid_centre(g, k, &cx, &cy);
            inH[k] = (unsigned char)ef_domain_in_detection(dom, cx, cy);
        }
        double freq[NBINS], *fo = malloc((size_t)nth * sizeof *fo);
        if (!fo) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        else {
            mH = ef_kingrid_histogram(g, f, inH, NBINS, freq);
            write_histogram(o.fp[0], freq);
            ef_kingrid_histogram(g, f, inH, nth, fo);
            fputs("theta_deg,density\n", o.fp[1]);
            for (int k = 0; k < nth; k++) fprintf(o.fp[1], "%.12g,%.12g\n", 180.0 * (k + 0.5) / nth, fo[k] * nth / M_PI);
            free(fo);
        }
        const double dx = (box[1] - box[0]) / nx, dy = (box[3] - box[2]) / ny;
        residence(g, rho, dx, dy, box, rx, ry, res);
        fputs("x_lo,x_hi,y_lo,y_hi,density,fraction\n", o.fp[2]);
        for (int i = 0; i < rx; i++)
            for (int j = 0; j < ry; j++) {
                const double m = res[(size_t)i * ry + j];
                fprintf(o.fp[2], "%.6g,%.6g,%.6g,%.6g,%.9g,%.9g\n", box[0] + i * h, box[0] + (i + 1) * h,
                        box[2] + j * h, box[2] + (j + 1) * h, m / (h * h), m / m1);
            }
        write_vtk(o.fp[3], g, nx, ny, box, rho, c2, s2, gc);
        FILE *ini = o.fp[4];
        ini_head(ini, c, r);
        fprintf(ini, "; and x' = (gamma / Gamma_t) u + sqrt(2 D_t) dW, Gamma_t = gamma + A^2 / 2\n"
                     "Gamma_t = %.17g\ndrift_factor_t = %.17g\nD_t = %.17g\n", r->Gam_t, r->a_t, r->D_t);
        if (lag)
            fprintf(ini, "; lag = yes: the drifts lag the flow by lag_t (u . grad) u and lag_r (a_t (u . grad) g + "
                         "drift_factor g dg/dtheta)\nlag_t = %.17g\nlag_r = %.17g\n", r->a_t * r->a_t / r->Gam_t,
                    r->a_r / r->Gam);
        if (wl.nghost)
            fprintf(ini, "; interactions = walls: the ghosts' potential, a force drifting at F / (m Gamma_t), a torque at T / (I Gamma)\n"
                         "ghosts = %zu\nghost_eps = %.17g\nwall_potential_max = %.6g\nmobility_t = %.17g\nmobility_r = %.17g\n"
                         "; the temperatures D / mobility the diffusions balance the potential at (g cm^2/s^2)\n"
                         "kT_t = %.6g\nkT_r = %.6g\n", wl.nghost, wl.eps, wl.most, mu_t, mu_r, r->D_t / mu_t, r->D_r / mu_r);
        fprintf(ini, "; the grid: cells of dx x dy over the domain's box, a cell in the fluid when its centre is\n"
                     "nx = %d\nny = %d\nangles = %d\nfluid_cells = %zu\nunknowns = %zu\n", nx, ny, nth, nc, n);
        if (nframes > 0)
            fprintf(ini, "; the outputs: the density averaged over the %d frames t = warmup + k / fps, as a particle run counts\n"
                         "frames_averaged = %d\n", nframes, nframes);
        fprintf(ini, "t = %.17g\nsteady = %s\n", st.t, st.steady ? "yes" : "no");
        if (steady && isfinite(rho_change))
            fprintf(ini, "; the spatial density's steady state, solved first (inverse iteration): its last relative change\n"
                         "rho_change = %.3g\n", rho_change);
        if (st.steady) fprintf(ini, "; the last Newton step's change, a share of the mass (L1)\ndistance_to_steady = %.3g\n", st.residual);
        fprintf(ini, "; the share of the mass moving per second at the end, ||df/dt||_1 / mass, 1/s\nmoving_rate = %.3g\n", st.moving);
        fprintf(ini, "; |mass(t) - mass(0)| / mass(0), measured (the fluxes move mass, never make it)\n"
                     "mass_error = %.3g\nmin_density = %.6g\nmax_density = %.6g\n"
                     "; the share of the mass in the detection region (the histogram's)\nmass_detection = %.9g\n",
                fabs(m1 - m0) / m0, least, most, mH / m1);
        ini_stats(ini, &st, ef_kingrid_banded(g) ? "the angle lines and the banded x, y LU as preconditioner" : "the angle, x and y line solves as preconditioner", t0);
        if (why_path[0]) fprintf(ini, "%s\n", why_path);
    }
    rc = outset_close(&o, rc, err);
    if (!rc && !quiet)
        printf("%s: kinetic, %d x %d cells x %d angles (%zu unknowns), %s at t = %.4g s (%ld steps), mass error "
               "%.2g; wrote %s/\n", c->name, nx, ny, nth, n, st.steady ? "steady" : "stopped", st.t, st.steps,
               fabs(m1 - m0) / m0, dir);
    free(f), free(rho), free(c2), free(s2), free(inH), free(res), free(gc), free(frame_t), free(avg.sum), free(wl.phi);
    ef_kinconv_free(mf.cv);
    ef_kingrid_free(g);
    ef_flow_free(flow);
    ef_domain_free(dom);
    return rc;
}

int ef_kinetic(ef_case *c, const char *given, int threads, int quiet, ef_err *err)
{
    const double t0 = ef_clock_s();
    reduced r = { 0 };
    int rc = reduce(c, &r, err);
    if (rc) return rc;
    char dir[EF_PATH_MAX + 8];
    ef_case_outdir(c, given, dir, sizeof dir);
    if (ef_output_mkdirs(dir) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", dir, strerror(errno));
    unlink_all(dir);
    if (!strcmp(c->kin_space, "grid")) return kinetic_grid(c, &r, dir, threads > 0 ? threads : 1, quiet, t0, err);
    return kinetic_none(c, &r, dir, quiet, t0, err);
}
