/* ef_case_def — a case as a whole: the checks across keys, the resolution
 * of its paths and initial state, and the definitions (ef_sim_def) made
 * from it; see ef_case.h. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_case.h"
#include "ef_domain.h"
#include "ef_init.h"
#include "ef_motion.h"
#include "ef_shape.h"
#include "ef_solver.h"
#include "ef_system.h"

/* The names of a [fit] list (comma- or space-separated), each known to
 * index() (>= 0) or equal to also: their count, or -1 and the error naming
 * the key's place, the name and those expected. */
static int check_names(const char *list, int (*index)(const char *), const char *also, const char *where,
                       const char *what, const char *expected, ef_err *err)
{
    char buf[EF_PATH_MAX], *save = NULL;
    snprintf(buf, sizeof buf, "%s", list);
    int count = 0;
    for (char *tok = strtok_r(buf, ", ", &save); tok; tok = strtok_r(NULL, ", ", &save), count++)
        if (!(also && !strcmp(tok, also)) && index(tok) < 0) {
            ef_err_set(err, EF_EINPUT, "%s: unknown %s '%s' (expected %s)", where, what, tok, expected);
            return -1;
        }
    return count;
}

int ef_case_validate(const ef_case *c, ef_err *err)
{
    char w[EF_PATH_MAX + 64];
#define WHERE(s, k) ef_case_where(c, s, k, w, sizeof w)
    if (!(c->width < c->length))
        return ef_err_set(err, EF_EINPUT,
                          "%s: width d = %g must be smaller than length l = %g (l is the long axis)",
                          WHERE("particles", "width"), c->width, c->length);
    double nf = c->duration * c->fps;
    if (fabs(nf - nearbyint(nf)) > 1e-9 * fmax(1.0, nf))
        return ef_err_set(err, EF_EINPUT,
                          "%s: duration * fps = %g * %g = %.12g is not a whole number of frames",
                          WHERE("time", "duration"), c->duration, c->fps, nf);
    if (!strcmp(c->domain_kind, "box")) {
        const char *k4[4] = { "xmin", "xmax", "ymin", "ymax" };
        const double v4[4] = { c->xmin, c->xmax, c->ymin, c->ymax };
        for (int k = 0; k < 4; k++)
            if (!isfinite(v4[k]))
                return ef_err_set(err, EF_EINPUT, "%s = box needs %s (the wall position, cm)",
                                  WHERE("domain", "kind"), k4[k]);
        if (!(c->xmin < c->xmax))
            return ef_err_set(err, EF_EINPUT, "%s: expected xmin < xmax (got %g, %g)",
                              WHERE("domain", "xmax"), c->xmin, c->xmax);
        if (!(c->ymin < c->ymax))
            return ef_err_set(err, EF_EINPUT, "%s: expected ymin < ymax (got %g, %g)",
                              WHERE("domain", "ymax"), c->ymin, c->ymax);
    }
    /* the fit's refinement interpolates between grid neighbours */
    const ef_case_list *lists[5] = { &c->fit_gammabar, &c->fit_B, &c->fit_gamma, &c->fit_A, &c->fit_eps0 };
    const char *lkeys[5] = { "gammabar", "B", "gamma", "A", "eps0" };
    int naxes = 0, nfree = 0;
    for (int q = 0; q < 5; q++) {
        naxes += lists[q]->n > 0, nfree += lists[q]->n > 1;
        for (int k = 1; k < lists[q]->n; k++)
            if (!(lists[q]->v[k] > lists[q]->v[k - 1]))
                return ef_err_set(err, EF_EINPUT, "%s: expected strictly increasing values (%g then %g)",
                                  WHERE("fit", lkeys[q]), lists[q]->v[k - 1], lists[q]->v[k]);
    }
    if (nfree > 4)
        return ef_err_set(err, EF_EINPUT, "%s: %d axes of the fit have 2 or more values; at most 4 can be fitted "
                          "(a single value fixes a parameter)", WHERE("fit", "eps0"), nfree);
    if (c->fit_truth.n && c->fit_truth.n != naxes)
        return ef_err_set(err, EF_EINPUT, "%s: expected %d values, one per [fit] axis (gammabar, B%s%s%s), got %d",
                          WHERE("fit", "truth"), naxes, c->fit_gamma.n ? ", gamma" : "", c->fit_A.n ? ", A" : "",
                          c->fit_eps0.n ? ", eps0" : "", c->fit_truth.n);
    if (check_names(c->fit_observables, ef_motion_family, "all", WHERE("fit", "observables"), "observable",
                    "all, or some of histogram, omega, omega_acf, orientation, relaxation, slip, slip_acf, translation",
                    err) < 0)
        return err->code;
    {
        const int any = check_names(c->fit_regions, ef_motion_region, NULL, WHERE("fit", "regions"), "region",
                                    "some of detection, upper, lower, walls", err);
        if (any < 0) return err->code;
        if (!any) return ef_err_set(err, EF_EINPUT, "%s: expected one or more of detection, upper, lower, walls",
                                    WHERE("fit", "regions"));
        if (ef_motion_region_bits(c->fit_regions) >> EF_REGION_WALLS & 1) {
            ef_err quiet = { 0 }; /* a domain that does not build is refused below, with its own message */
            ef_domain *dom = ef_case_domain(c, &quiet);
            const ef_domain_segment *sw;
            const int none = dom && !ef_domain_walls(dom, &sw);
            ef_domain_free(dom);
            if (none)
                return ef_err_set(err, EF_EINPUT, "%s: walls needs a domain with walls, and [domain] kind = %s has none",
                                  WHERE("fit", "regions"), c->domain_kind);
        }
    }
    if (!strcmp(c->flow_kind, "grid") && !c->flow_file[0])
        return ef_err_set(err, EF_EINPUT, "%s: [flow] kind = grid needs a file",
                          WHERE("flow", "file"));
    int stochastic = 0, needs_step = 0; /* [solver] kind is one of the table's (parse_value) */
    ef_solver_kind_info(c->solver_kind, &stochastic, &needs_step);
    int q, p;
    if (!ef_solver_erk_table_info(c->table, &q, &p, NULL))
        return ef_err_set(err, EF_EINPUT,
                          "%s = '%s': not an ARKODE ERK table (see 'ellipflow run --help')",
                          WHERE("solver", "table"), c->table);
    if (!stochastic && (c->A > 0 || c->B > 0))
        return ef_err_set(err, EF_EINPUT,
                          "%s: A = %g, B = %g need a stochastic solver kind, but [solver] kind = %s",
                          WHERE("model", c->A > 0 ? "A" : "B"), c->A, c->B, c->solver_kind);
    if (c->step == EF_STEP_AUTO && !needs_step)
        return ef_err_set(err, EF_EINPUT, "%s = auto: only the stochastic kinds (lie, strang, baoab, em) choose "
                          "their step; %s adapts its own (step = 0) or takes a number", WHERE("solver", "step"),
                          c->solver_kind);
    if (c->step == EF_STEP_AUTO) {
        double w0 = c->warmup * c->fps;
        if (fabs(w0 - nearbyint(w0)) > 1e-9 * fmax(1, w0))
            return ef_err_set(err, EF_EINPUT, "%s = auto needs the warm-up to be a whole number of frame "
                              "intervals (warmup %g s at %g fps)", WHERE("solver", "step"), c->warmup, c->fps);
    } else if (needs_step && !(c->step > 0))
        return ef_err_set(err, EF_EINPUT, "%s: solver kind %s needs a fixed step > 0 (or auto)",
                          WHERE("solver", "step"), c->solver_kind);
    if (needs_step && c->step != EF_STEP_AUTO) {
        double per = 1.0 / (c->fps * c->step), w0 = c->warmup / c->step;
        if (fabs(per - nearbyint(per)) > 1e-9 * per || fabs(w0 - nearbyint(w0)) > 1e-9 * fmax(1, w0))
            return ef_err_set(err, EF_EINPUT,
                              "%s = %g: frame times (warmup %g + k/%g) must be multiples of the step",
                              WHERE("solver", "step"), c->step, c->warmup, c->fps);
    }
    if (!strcmp(c->rotation, "jeffery") && c->B > 0)
        return ef_err_set(err, EF_EINPUT,
                          "%s: rotation = jeffery has no angular velocity to add noise to; set B = 0",
                          WHERE("model", "rotation"));
    return 0;
#undef WHERE
}


#define WHERE_STEP(c, buf) ef_case_where(c, "solver", "step", buf, sizeof buf)

/* A case path (relative to the case file) made absolute in place; left as
 * it is if it does not resolve (the reader reports it). */
static void absolute(const ef_case *c, char *path, size_t size)
{
    if (!path[0]) return;
    char rel[EF_PATH_MAX];
    ef_case_path(c, path, rel, sizeof rel);
    char *abs = realpath(rel, NULL);
    if (abs) snprintf(path, size, "%s", abs);
    free(abs);
}

static ef_domain_def domain_def(const ef_case *c)
{
    return (ef_domain_def){ c->domain_kind, c->xmin, c->xmax, c->ymin, c->ymax };
}

ef_domain *ef_case_domain(const ef_case *c, ef_err *err)
{
    ef_domain_def dd = domain_def(c);
    ef_domain *dom = ef_domain_create(&dd, err);
    if (!dom) ef_err_prefix(err, "%s", c->path);
    return dom;
}

/* The initial CSV into c->y_initial; its rows set [particles] count. */
static int read_initial(ef_case *c, ef_err *err)
{
    char path[EF_PATH_MAX], where[EF_PATH_MAX + 64];
    ef_domain_def dd = domain_def(c);
    ef_domain *dom = ef_domain_create(&dd, err);
    if (!dom) return ef_err_prefix(err, "%s", c->path);
    size_t n = 0;
    ef_case_path(c, c->initial, path, sizeof path);
    int rc = ef_init_read_csv(path, dom, &c->y_initial, &n, err);
    ef_domain_free(dom);
    if (rc) return ef_err_prefix(err, "%s", ef_case_where(c, "particles", "initial", where, sizeof where));
    if (ef_case_is_set(c, "particles", "count") && (size_t)c->count != n)
        return ef_err_set(err, EF_EINPUT, "%s = %d, but %s has %zu particle rows",
                          ef_case_where(c, "particles", "count", where, sizeof where), c->count, path, n);
    c->count = (int)n;
    return 0;
}

/* The stochastic kinds' step: the stability limit of the stiffest contact
 * (ef_system_stiffest_contact, ef_solver_stability); auto takes
 * EF_STEP_SAFETY of it, rounded down to divide the frame interval. */
static int resolve_step(ef_case *c, ef_err *err)
{
    char w[EF_PATH_MAX + 64];
    int stochastic = 0;
    c->step_used = c->step, c->step_limit = INFINITY, c->contact_omega = 0, c->contact = "";
    c->step_warning[0] = 0;
    ef_solver_kind_info(c->solver_kind, &stochastic, NULL);
    if (!stochastic) return 0;
    ef_sim_def def;
    ef_case_sim_def(c, NULL, &def);
    double real, imag;
    c->contact_omega = ef_system_stiffest_contact(&def.model, &c->contact, err);
    if (isnan(c->contact_omega)) return err->code ? err->code : EF_ENOMEM;
    ef_solver_stability(c->solver_kind, c->table, &real, &imag);
    if (c->contact_omega > 0) c->step_limit = imag > 0 ? imag / c->contact_omega : 0;
    if (c->step == EF_STEP_AUTO) {
        if (!(c->step_limit > 0))
            return ef_err_set(err, EF_EINPUT, "%s = auto: %s has no stable step for an undamped contact (%s, "
                              "omega = %.4g rad/s): give a step", WHERE_STEP(c, w), c->solver_kind, c->contact,
                              c->contact_omega);
        const double dt = 1.0 / c->fps;
        /* no contact at all: one step a frame */
        double n = isinf(c->step_limit) ? 1 : ceil(dt / (EF_STEP_SAFETY * c->step_limit) - 1e-9);
        c->step_used = dt / n;
    } else if (c->step > c->step_limit) {
        snprintf(c->step_warning, sizeof c->step_warning,
                 "%s = %g s is above %s's stability limit %.4g s for the stiffest contact the case can make (%s, "
                 "omega = %.4g rad/s): a particle may be shot through a wall; step = auto takes %g of the limit",
                 WHERE_STEP(c, w), c->step, c->solver_kind, c->step_limit, c->contact, c->contact_omega,
                 EF_STEP_SAFETY);
    }
    return 0;
}

/* [particles] density without mass (inertia): a solid prolate spheroid of
 * full axes l, d (semi-axes l/2, d/2), I about a transverse axis. */
static void density_mass(ef_case *c)
{
    if (!ef_case_is_set(c, "particles", "density")) return;
    const double L = c->length / 2, D = c->width / 2;
    if (!ef_case_is_set(c, "particles", "mass")) c->mass = ef_shape_spheroid_mass(L, D, c->density);
    if (!ef_case_is_set(c, "particles", "inertia")) c->inertia = ef_shape_spheroid_inertia(c->mass, L, D);
}

int ef_case_resolve_model(ef_case *c, ef_err *err)
{
    char w[EF_PATH_MAX + 64];
    density_mass(c);
    if (!(c->width < c->length))
        return ef_err_set(err, EF_EINPUT, "%s: width d = %g must be smaller than length l = %g (l is the long axis)",
                          ef_case_where(c, "particles", "width", w, sizeof w), c->width, c->length);
    return resolve_step(c, err);
}

int ef_case_resolve(ef_case *c, ef_err *err)
{
    density_mass(c);
    int rc = ef_case_validate(c, err);
    if (rc) return rc;
    if ((rc = resolve_step(c, err))) return rc;
    if (strcmp(c->initial, "random") && !c->y_initial && (rc = read_initial(c, err))) return rc;
    /* absolute, so that the run record finds them from its own directory */
    if (c->y_initial) absolute(c, c->initial, sizeof c->initial);
    absolute(c, c->reference, sizeof c->reference);
    absolute(c, c->flow_file, sizeof c->flow_file);
    return 0;
}

void ef_case_outdir(const ef_case *c, const char *given, char *out, size_t size)
{
    if (given) snprintf(out, size, "%s", given);
    else snprintf(out, size, "out/%s", c->name);
}

void ef_case_path(const ef_case *c, const char *rel, char *out, size_t size)
{
    if (rel[0] == '/' || !strcmp(c->dir, ".")) snprintf(out, size, "%s", rel);
    else snprintf(out, size, "%s/%s", c->dir, rel);
}

void ef_case_sim_def(const ef_case *c, const ef_flow *flow, ef_sim_def *def)
{
    *def = ef_sim_def_default();
    ef_model *m = &def->model;
    m->n = (size_t)c->count;
    m->l = c->length, m->d = c->width, m->m = c->mass, m->I = c->inertia;
    m->gamma = c->gamma, m->gammabar = c->gammabar, m->A = c->A, m->B = c->B;
    m->eps0 = c->eps0, m->wall_factor = c->wall_factor;
    m->rotation = ef_system_rotation(c->rotation);
    m->coupling = ef_system_coupling(c->coupling);
    def->flow = (ef_flow_def){ .kind = c->flow_kind, .ux = c->ux, .uy = c->uy, .rate = c->rate,
                               .umax = c->umax, .y0 = c->y0, .height = c->height,
                               .file = c->flow_file[0] ? c->flow_file : NULL,
                               .length_scale = c->length_scale, .velocity_scale = c->velocity_scale };
    def->shared_flow = flow;
    def->domain = domain_def(c);
    def->solver = (ef_solver_def){ .kind = c->solver_kind, .table = c->table, .rtol = c->rtol,
                                   .atol = c->atol, .step = c->step == EF_STEP_AUTO ? c->step_used : c->step,
                                   .max_step = c->max_step,
                                   .max_steps = c->max_steps };
    def->y0 = c->y_initial;
    def->seed = c->seed;
    def->warmup = c->warmup, def->duration = c->duration, def->fps = c->fps;
    def->bound_step = 1;
    def->label = c->path[0] ? c->path : "case";
}

/* A grid flow must cover the fluid domain: beyond the grid u = 0, which a
 * wrong length unit or a domain set wider than the file makes silently. */
static int check_cover(const ef_case *c, const ef_flow *f, ef_err *err)
{
    double g[4], b[4];
    if (!ef_flow_extent(f, g) || !strcmp(c->flow_outside, "zero")) return 0;
    char where[EF_PATH_MAX + 64];
    ef_domain_def dd = domain_def(c);
    ef_domain *dom = ef_domain_create(&dd, err);
    if (!dom) return ef_err_prefix(err, "%s", c->path);
    int bounded = ef_domain_bounds(dom, b);
    ef_domain_free(dom);
    const double tol = 1e-9 * fmax(fmax(fabs(g[0]), fabs(g[1])), fmax(fmax(fabs(g[2]), fabs(g[3])), 1.0));
    if (bounded && b[0] >= g[0] - tol && b[1] <= g[1] + tol && b[2] >= g[2] - tol && b[3] <= g[3] + tol) return 0;
    char hint[200] = "";
    if (bounded) {
        /* a unit off by a power of ten shows as a ratio of sizes */
        double ratio = fmax((b[1] - b[0]) / (g[1] - g[0]), (b[3] - b[2]) / (g[3] - g[2]));
        double k = nearbyint(log10(ratio));
        if (k >= 1 && fabs(log10(ratio) - k) < 0.35)
            snprintf(hint, sizeof hint, " (the domain is %.3g times the grid's size: length_scale = %g would match if "
                     "the file is in units %g times larger)", ratio, c->length_scale * pow(10, k), pow(10, k));
    }
    ef_case_where(c, "flow", "file", where, sizeof where);
    if (!bounded)
        return ef_err_set(err, EF_EINPUT, "%s: the grid covers x in [%g, %g], y in [%g, %g] cm, but the fluid domain "
                          "(kind = %s) is unbounded: give the domain walls, or set [flow] outside = zero for no flow "
                          "beyond the grid", where, g[0], g[1], g[2], g[3], c->domain_kind);
    return ef_err_set(err, EF_EINPUT, "%s: the grid covers x in [%g, %g], y in [%g, %g] cm, but the fluid domain (%s) "
                      "spans x in [%g, %g], y in [%g, %g] cm, where the flow would be zero; [flow] length_scale = %g "
                      "cm per file unit%s; set [flow] outside = zero if no flow there is meant", where, g[0], g[1],
                      g[2], g[3], c->domain_kind, b[0], b[1], b[2], b[3], c->length_scale, hint);
}

/* A periodic domain needs a flow that repeats over its period: compare the
 * flow on opposite edges of the cell.  u must agree to 1e-3 of the largest
 * speed in the cell, the gradient to 1 % of its largest in the cell (a grid spanning the
 * period was extended periodically, so its two ends are the same nodes;
 * a larger grid differs there by its interpolation error). */
static int check_periodic(const ef_case *c, const ef_flow *f, ef_err *err)
{
    ef_domain_def dd = domain_def(c);
    ef_domain *dom = ef_domain_create(&dd, err);
    if (!dom) return ef_err_prefix(err, "%s", c->path);
    double b[4], du, dJ;
    int per = ef_domain_periods(dom, NULL);
    ef_domain_bounds(dom, b);
    ef_domain_free(dom);
    for (int dir = 0; dir < 2; dir++) {
        if (!(per & (dir ? EF_PERIODIC_Y : EF_PERIODIC_X))) continue;
        ef_flow_periodic_mismatch(f, b, dir, &du, &dJ);
        if (du <= 1e-3 && dJ <= 0.01) continue;
        char where[EF_PATH_MAX + 64];
        ef_case_where(c, "flow", "kind", where, sizeof where);
        return ef_err_set(err, EF_EINPUT, "%s = %s does not repeat along %c over the %s domain's period, %c in "
                          "[%g, %g] cm: between the period's two ends u differs by %.3g %% of the largest speed "
                          "in the cell and the velocity gradient by %.3g %% of its largest in the cell (allowed 0.1 %% and 1 %%); a "
                          "periodic domain takes a flow that repeats (uniform; shear or poiseuille along x for "
                          "periodic-channel; a grid that is itself periodic)", where, c->flow_kind, "xy"[dir],
                          c->domain_kind, "xy"[dir], b[2 * dir], b[2 * dir + 1], 100 * du, 100 * dJ);
    }
    return 0;
}

ef_flow *ef_case_flow(const ef_case *c, ef_err *err)
{
    char path[EF_PATH_MAX], where[EF_PATH_MAX + 64];
    ef_sim_def def;
    ef_case_sim_def(c, NULL, &def);
    ef_case_path(c, c->flow_file, path, sizeof path);
    def.flow.file = c->flow_file[0] ? path : NULL;
    /* a periodic domain's periods: a grid spanning one is extended periodically */
    ef_domain *dom = ef_domain_create(&def.domain, err);
    if (!dom) {
        ef_err_prefix(err, "%s", c->path);
        return NULL;
    }
    ef_domain_periods(dom, def.flow.period);
    ef_domain_free(dom);
    ef_flow *f = ef_flow_create(&def.flow, err);
    if (!f && def.flow.file) ef_err_prefix(err, "%s", ef_case_where(c, "flow", "file", where, sizeof where));
    else if (!f) ef_err_prefix(err, "%s", c->path);
    if (f && (check_cover(c, f, err) || check_periodic(c, f, err))) {
        ef_flow_free(f);
        return NULL;
    }
    return f;
}
