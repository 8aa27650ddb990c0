/* ef_motion — see ef_motion.h.  Every statistic is kept as sums, so
 * tracks and films pool by adding; the summary divides once. */
#include "ef_motion.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_randist.h>

enum { NOMEGA_LAGS = 4, NORIENT_LAGS = 5, NSLIP_LAGS = 4 };
static const double omega_lags[NOMEGA_LAGS] = { 0.2, 0.5, 1, 2 };      /* s */
static const double orient_lags[NORIENT_LAGS] = { 0.2, 0.5, 1, 2, 4 }; /* s */
static const double slip_lags[NSLIP_LAGS] = { 0.2, 0.5, 1, 2 };        /* s */

static const char *const family_names[EF_MOTION_NFAMILIES] = {
    "histogram", "omega", "omega_acf", "orientation", "relaxation", "slip", "slip_acf", "translation"
};
static const char *const region_names[EF_MOTION_NREGIONS] = { "detection", "upper", "lower", "walls" };
static const int family_of[EF_MOTION_NSTATS1] = { 0, 0, 0, 0, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3, 3, 4, 4,
                                                 5, 5, 5, 5, 6, 6, 6, 6, 7, 7 };
static const char *const stat_names[EF_MOTION_NSTATS1] = {
    "cos2theta", "sin2theta", "cos4theta", "sin4theta",
    "omega_mean", "omega_sd",
    "omega_acf_0.2", "omega_acf_0.5", "omega_acf_1", "omega_acf_2",
    "orientation_acf_0.2", "orientation_acf_0.5", "orientation_acf_1", "orientation_acf_2", "orientation_acf_4",
    "relaxation_g", "relaxation_omega",
    "slip_along_mean", "slip_along_sd", "slip_across_mean", "slip_across_sd",
    "slip_acf_0.2", "slip_acf_0.5", "slip_acf_1", "slip_acf_2",
    "translation_u", "translation_v"
};

/* sums for a correlation of a with b (vectors of dim components) */
typedef struct corr {
    double n, a[2], b[2], aa, bb, ab;
} corr;

/* sums for the least squares y = p x1 + q x2 */
typedef struct lsq {
    double n, x11, x12, x22, y1, y2;
} lsq;

typedef struct sums {
    double nh, c2, s2, c4, s4;     /* histogram harmonics */
    double nw, w, ww;              /* omega */
    corr wacf[NOMEGA_LAGS], sacf[NSLIP_LAGS];
    double no[NORIENT_LAGS], co[NORIENT_LAGS];
    lsq relax, trans;
    double ns, al, aal, ac, aac;   /* slip along and across */
} sums;

struct ef_motion {
    ef_motion_def def;
    int lw[NOMEGA_LAGS], lo[NORIENT_LAGS], ls[NSLIP_LAGS]; /* lags in frames */
    double split_y;                /* upper | lower, cm */
    sums s[EF_MOTION_NREGIONS];
    long cap;                      /* scratch capacity, frames */
    unsigned char *in;             /* bit r: frame k valid and in region r */
    ef_flow_sample *f;             /* the flow at frame k */
    double *w, *vx, *vy;           /* omega_k and the slip v_k - u: NaN where undefined */
};

static int lag_frames(double s, double dt)
{
    long k = lround(s / dt);
    return k < 1 ? 1 : (int)k;
}

ef_motion *ef_motion_create(const ef_motion_def *def, ef_err *err)
{
    if (!(def->dt > 0) || def->stride < 1) {
        ef_err_set(err, EF_EINPUT, "motion statistics need a frame interval > 0 and a stride >= 1 (got %g s, %d)",
                   def->dt, def->stride);
        return NULL;
    }
    ef_motion *m = calloc(1, sizeof *m);
    if (!m) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    m->def = *def;
    if (!m->def.regions) m->def.regions = 1u << EF_REGION_DETECTION;
    m->def.regions &= (1u << EF_MOTION_NREGIONS) - 1;
    const ef_domain_segment *w;
    if ((m->def.regions >> EF_REGION_WALLS & 1) && (!def->dom || !ef_domain_walls(def->dom, &w) || !(def->wall_reach > 0))) {
        ef_err_set(err, EF_EINPUT, "[fit] regions: walls needs a domain with walls and a reach > 0 ([domain] kind = %s, "
                   "reach %g cm)", def->dom ? ef_domain_kind(def->dom) : "none", def->wall_reach);
        free(m);
        return NULL;
    }
    double box[4];
    if (def->dom && !strcmp(ef_domain_kind(def->dom), "channel")) {
        const ef_domain_channel *g = ef_domain_channel_geometry();
        m->split_y = 0.5 * (g->div_y0 + g->div_y1);
    } else if (def->dom && ef_domain_bounds(def->dom, box)) m->split_y = 0.5 * (box[2] + box[3]);
    for (int k = 0; k < NOMEGA_LAGS; k++) m->lw[k] = lag_frames(omega_lags[k], def->dt);
    for (int k = 0; k < NORIENT_LAGS; k++) m->lo[k] = lag_frames(orient_lags[k], def->dt);
    for (int k = 0; k < NSLIP_LAGS; k++) m->ls[k] = lag_frames(slip_lags[k], def->dt);
    return m;
}

void ef_motion_free(ef_motion *m)
{
    if (!m) return;
    free(m->in), free(m->f), free(m->w), free(m->vx), free(m->vy);
    free(m);
}

void ef_motion_camera_error(long n, double *x, double *y, double *theta, size_t step, double position_sd,
                            double angle_sd, gsl_rng *r)
{
    for (long k = 0; k < n; k++) {
        const size_t i = (size_t)k * step;
        if (isnan(theta[i])) continue;
        /* three draws a frame whatever is zero, so one error's stream does not depend on the other's s.d. */
        double ex = gsl_ran_gaussian_ziggurat(r, 1), ey = gsl_ran_gaussian_ziggurat(r, 1),
               et = gsl_ran_gaussian_ziggurat(r, 1);
        x[i] += position_sd * ex, y[i] += position_sd * ey, theta[i] += angle_sd * et;
    }
}

void ef_motion_clear(ef_motion *m) { memset(m->s, 0, sizeof m->s); }

static int reserve(ef_motion *m, long n)
{
    if (n <= m->cap) return 0;
    unsigned char *in = realloc(m->in, (size_t)n);
    if (in) m->in = in;
    ef_flow_sample *f = realloc(m->f, (size_t)n * sizeof *f);
    if (f) m->f = f;
    double *p[3] = { m->w, m->vx, m->vy };
    int ok = in && f;
    for (int k = 0; k < 3; k++) {
        double *q = realloc(p[k], (size_t)n * sizeof *q);
        if (q) p[k] = q;
        ok = ok && q;
    }
    m->w = p[0], m->vx = p[1], m->vy = p[2];
    if (!ok) return -1;
    m->cap = n;
    return 0;
}

static void flow_at(const ef_motion *m, double x, double y, ef_flow_sample *f)
{
    if (m->def.flow) ef_flow_eval(m->def.flow, x, y, f);
    else memset(f, 0, sizeof *f);
}

static void corr_add(corr *c, int dim, const double *a, const double *b)
{
    c->n++;
    for (int d = 0; d < dim; d++) {
        c->a[d] += a[d], c->b[d] += b[d];
        c->aa += a[d] * a[d], c->bb += b[d] * b[d], c->ab += a[d] * b[d];
    }
}

static double corr_value(const corr *c, int dim)
{
    if (c->n < 2) return NAN;
    double va = c->aa / c->n, vb = c->bb / c->n, cab = c->ab / c->n;
    for (int d = 0; d < dim; d++) {
        double ma = c->a[d] / c->n, mb = c->b[d] / c->n;
        va -= ma * ma, vb -= mb * mb, cab -= ma * mb;
    }
    return va > 0 && vb > 0 ? cab / sqrt(va * vb) : NAN;
}

static void lsq_add(lsq *l, double x1, double x2, double y)
{
    l->n++;
    l->x11 += x1 * x1, l->x12 += x1 * x2, l->x22 += x2 * x2, l->y1 += x1 * y, l->y2 += x2 * y;
}

/* p, q of the least squares; NaN if (nearly) singular */
static void lsq_solve(const lsq *l, double *p, double *q)
{
    double det = l->x11 * l->x22 - l->x12 * l->x12;
    if (l->n < 3 || !(det > 1e-12 * l->x11 * l->x22)) {
        *p = *q = NAN;
        return;
    }
    *p = (l->y1 * l->x22 - l->y2 * l->x12) / det;
    *q = (l->y2 * l->x11 - l->y1 * l->x12) / det;
}

/* the regions (x, y) lies in, as bits */
static unsigned regions_at(const ef_motion *m, double x, double y)
{
    const ef_domain *dom = m->def.dom;
    if (dom && !ef_domain_in_detection(dom, x, y)) return 0;
    unsigned r = 1u << EF_REGION_DETECTION;
    r |= 1u << (y > m->split_y ? EF_REGION_UPPER : EF_REGION_LOWER);
    if ((m->def.regions >> EF_REGION_WALLS & 1) && ef_domain_wall_distance(dom, x, y, NULL) < m->def.wall_reach)
        r |= 1u << EF_REGION_WALLS;
    return r & m->def.regions;
}

#define TH(k) theta[(size_t)(k) * step]
#define X(k) x[(size_t)(k) * step]
#define Y(k) y[(size_t)(k) * step]
#define IN(k) (m->in[k] >> reg & 1)

/* One track's samples in region reg into its sums. */
static void add_region(ef_motion *m, int reg, long n, const double *x, const double *y, const double *theta, size_t step)
{
    sums *S = &m->s[reg];
    const int s = m->def.stride;
    const double h = s * m->def.dt;
    for (long k = 0; k < n; k++) {
        m->w[k] = m->vx[k] = m->vy[k] = NAN;
        if (!IN(k)) continue;
        const double t = TH(k);
        S->nh++, S->c2 += cos(2 * t), S->s2 += sin(2 * t), S->c4 += cos(4 * t), S->s4 += sin(4 * t);
        for (int q = 0; q < NORIENT_LAGS; q++)
            if (k + m->lo[q] < n && IN(k + m->lo[q])) S->no[q]++, S->co[q] += cos(2 * (TH(k + m->lo[q]) - t));
        if (k + s >= n || !IN(k + s)) continue;
        const double w = (TH(k + s) - t) / h, vx = (X(k + s) - X(k)) / h, vy = (Y(k + s) - Y(k)) / h;
        S->nw++, S->w += w, S->ww += w * w;
        m->w[k] = w;
        /* the slip against the flow at the midpoint, along and across it */
        double mx = 0.5 * (X(k) + X(k + s)), my = 0.5 * (Y(k) + Y(k + s));
        if (m->def.dom) ef_domain_wrap(m->def.dom, &mx, &my, NULL);
        ef_flow_sample fm;
        flow_at(m, mx, my, &fm);
        const double sx = vx - fm.u[0], sy = vy - fm.u[1], un = hypot(fm.u[0], fm.u[1]);
        const double ex = un > 1e-9 ? fm.u[0] / un : 1, ey = un > 1e-9 ? fm.u[1] / un : 0; /* at rest: along x */
        const double al = sx * ex + sy * ey, ac = -sx * ey + sy * ex;
        S->ns++, S->al += al, S->aal += al * al, S->ac += ac, S->aac += ac * ac;
        m->vx[k] = sx, m->vy[k] = sy;
        if (k + 2 * s >= n || !IN(k + 2 * s)) continue;
        const double tm = TH(k + s), h2 = h * h;
        const double alpha = (TH(k + 2 * s) - 2 * tm + t) / h2, wbar = (TH(k + 2 * s) - t) / (2 * h);
        lsq_add(&S->relax, ef_flow_jeffery_rate(&m->f[k + s], m->def.lambda, cos(tm), sin(tm)), wbar, alpha);
        const double ax = (X(k + 2 * s) - 2 * X(k + s) + X(k)) / h2, ay = (Y(k + 2 * s) - 2 * Y(k + s) + Y(k)) / h2;
        const double vbx = (X(k + 2 * s) - X(k)) / (2 * h), vby = (Y(k + 2 * s) - Y(k)) / (2 * h);
        lsq_add(&S->trans, m->f[k + s].u[0], vbx, ax);
        lsq_add(&S->trans, m->f[k + s].u[1], vby, ay);
    }
    for (long k = 0; k < n; k++) {
        if (isnan(m->w[k])) continue;
        for (int q = 0; q < NOMEGA_LAGS; q++)
            if (k + m->lw[q] < n && !isnan(m->w[k + m->lw[q]])) corr_add(&S->wacf[q], 1, &m->w[k], &m->w[k + m->lw[q]]);
        const double a[2] = { m->vx[k], m->vy[k] };
        for (int q = 0; q < NSLIP_LAGS; q++) {
            long j = k + m->ls[q];
            if (j >= n || isnan(m->vx[j])) continue;
            const double b[2] = { m->vx[j], m->vy[j] };
            corr_add(&S->sacf[q], 2, a, b);
        }
    }
}

int ef_motion_add(ef_motion *m, long n, const double *x, const double *y, const double *theta, size_t step)
{
    if (n < 1) return 0;
    if (reserve(m, n)) return -1;
    for (long k = 0; k < n; k++) {
        double px = X(k), py = Y(k);
        m->in[k] = 0;
        if (!isfinite(TH(k)) || !isfinite(px) || !isfinite(py)) continue;
        if (m->def.dom) ef_domain_wrap(m->def.dom, &px, &py, NULL);
        m->in[k] = (unsigned char)regions_at(m, px, py);
        if (m->in[k]) flow_at(m, px, py, &m->f[k]);
    }
    for (int reg = 0; reg < EF_MOTION_NREGIONS; reg++)
        if (m->def.regions >> reg & 1) add_region(m, reg, n, x, y, theta, step);
    return 0;
}
#undef TH
#undef X
#undef Y
#undef IN

int ef_motion_add_tracks(ef_motion *m, const ef_tracks *tr)
{
    for (size_t k = 0; k < tr->ntracks; k++) {
        const ef_tracks_track *t = &tr->track[k];
        if (ef_motion_add(m, t->n, t->x, t->y, t->theta, 1)) return -1;
    }
    return 0;
}

static double mean_of(double sum, double n) { return n >= 2 ? sum / n : NAN; }

static double sd_of(double sum, double sq, double n)
{
    if (n < 2) return NAN;
    double mu = sum / n, v = (sq - n * mu * mu) / (n - 1);
    return sqrt(fmax(v, 0));
}

static void summary1(const sums *S, double *s)
{
    int i = 0;
    s[i++] = mean_of(S->c2, S->nh), s[i++] = mean_of(S->s2, S->nh);
    s[i++] = mean_of(S->c4, S->nh), s[i++] = mean_of(S->s4, S->nh);
    s[i++] = mean_of(S->w, S->nw), s[i++] = sd_of(S->w, S->ww, S->nw);
    for (int q = 0; q < NOMEGA_LAGS; q++) s[i++] = corr_value(&S->wacf[q], 1);
    for (int q = 0; q < NORIENT_LAGS; q++) s[i++] = mean_of(S->co[q], S->no[q]);
    lsq_solve(&S->relax, &s[i], &s[i + 1]);
    i += 2;
    s[i++] = mean_of(S->al, S->ns), s[i++] = sd_of(S->al, S->aal, S->ns);
    s[i++] = mean_of(S->ac, S->ns), s[i++] = sd_of(S->ac, S->aac, S->ns);
    for (int q = 0; q < NSLIP_LAGS; q++) s[i++] = corr_value(&S->sacf[q], 2);
    lsq_solve(&S->trans, &s[i], &s[i + 1]);
    i += 2;
}

void ef_motion_summary(const ef_motion *m, double *s)
{
    for (int r = 0; r < EF_MOTION_NREGIONS; r++) {
        double *sr = s + r * EF_MOTION_NSTATS1;
        if (m->def.regions >> r & 1) summary1(&m->s[r], sr);
        else
            for (int i = 0; i < EF_MOTION_NSTATS1; i++) sr[i] = NAN;
    }
}

const char *ef_motion_stat_name(int i) { return i >= 0 && i < EF_MOTION_NSTATS ? stat_names[i % EF_MOTION_NSTATS1] : NULL; }
int ef_motion_stat_family(int i) { return i >= 0 && i < EF_MOTION_NSTATS ? family_of[i % EF_MOTION_NSTATS1] : -1; }
int ef_motion_stat_region(int i) { return i >= 0 && i < EF_MOTION_NSTATS ? i / EF_MOTION_NSTATS1 : -1; }
const char *ef_motion_family_name(int f) { return f >= 0 && f < EF_MOTION_NFAMILIES ? family_names[f] : NULL; }
const char *ef_motion_region_name(int r) { return r >= 0 && r < EF_MOTION_NREGIONS ? region_names[r] : NULL; }

void ef_motion_stat_label(int i, char *buf, size_t size)
{
    const int r = ef_motion_stat_region(i);
    if (r < 0) snprintf(buf, size, "?");
    else if (r == 0) snprintf(buf, size, "%s", ef_motion_stat_name(i));
    else snprintf(buf, size, "%s.%s", region_names[r], ef_motion_stat_name(i));
}

unsigned ef_motion_region_bits(const char *list)
{
    unsigned bits = 0;
    char buf[256], *save = NULL;
    snprintf(buf, sizeof buf, "%s", list);
    for (char *t = strtok_r(buf, ", ", &save); t; t = strtok_r(NULL, ", ", &save))
        if (ef_motion_region(t) >= 0) bits |= 1u << ef_motion_region(t);
    return bits;
}

int ef_motion_region(const char *name)
{
    for (int r = 0; r < EF_MOTION_NREGIONS; r++)
        if (!strcmp(name, region_names[r])) return r;
    return -1;
}

int ef_motion_family(const char *name)
{
    for (int f = 0; f < EF_MOTION_NFAMILIES; f++)
        if (!strcmp(name, family_names[f])) return f;
    return -1;
}
