/* ef_flow — the flow-kind table and the analytic kinds (uniform, shear,
 * extension, rotation, poiseuille).  The gridded kind lives in
 * ef_flow_grid.c.  Each analytic kind keeps a copy of its definition. */
#include "ef_flow.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_names.h"

struct ef_flow {
    const ef_flow_kind_ops *ops;
    void *state;
};

static void *analytic_create(const ef_flow_def *def, ef_err *err)
{
    ef_flow_def *copy = malloc(sizeof *copy);
    if (!copy) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    *copy = *def;
    copy->kind = copy->file = NULL; /* not owned */
    return copy;
}

static void zero(ef_flow_sample *s) { memset(s, 0, sizeof *s); }

static void uniform_eval(const void *st, double x, double y, ef_flow_sample *s)
{
    const ef_flow_def *d = st;
    (void)x, (void)y;
    zero(s);
    s->u[0] = d->ux;
    s->u[1] = d->uy;
}

/* u = (G y, 0) */
static void shear_eval(const void *st, double x, double y, ef_flow_sample *s)
{
    const ef_flow_def *d = st;
    (void)x;
    zero(s);
    s->u[0] = d->rate * y;
    s->J[0][1] = d->rate;
}

/* u = (G x, -G y) */
static void extension_eval(const void *st, double x, double y, ef_flow_sample *s)
{
    const ef_flow_def *d = st;
    zero(s);
    s->u[0] = d->rate * x;
    s->u[1] = -d->rate * y;
    s->J[0][0] = d->rate;
    s->J[1][1] = -d->rate;
}

/* u = G (-y, x): rigid rotation, curl = 2 G */
static void rotation_eval(const void *st, double x, double y, ef_flow_sample *s)
{
    const ef_flow_def *d = st;
    zero(s);
    s->u[0] = -d->rate * y;
    s->u[1] = d->rate * x;
    s->J[0][1] = -d->rate;
    s->J[1][0] = d->rate;
}

/* Plane Poiseuille between y0 and y0 + height: u_x = 4 umax s (1 - s),
 * s = (y - y0)/height; zero outside the gap. */
static void poiseuille_eval(const void *st, double x, double y, ef_flow_sample *s)
{
    const ef_flow_def *d = st;
    (void)x;
    zero(s);
    double h = d->height, t = (y - d->y0) / h;
    if (t < 0.0 || t > 1.0) return;
    s->u[0] = 4.0 * d->umax * t * (1.0 - t);
    s->J[0][1] = 4.0 * d->umax * (1.0 - 2.0 * t) / h;
}

static const ef_flow_kind_ops uniform_ops = { "uniform", "ux uy", analytic_create, uniform_eval, free, NULL };
static const ef_flow_kind_ops shear_ops = { "shear", "rate", analytic_create, shear_eval, free, NULL };
static const ef_flow_kind_ops extension_ops = { "extension", "rate", analytic_create, extension_eval, free, NULL };
static const ef_flow_kind_ops rotation_ops = { "rotation", "rate", analytic_create, rotation_eval, free, NULL };
static const ef_flow_kind_ops poiseuille_ops = { "poiseuille", "umax y0 height", analytic_create,
                                                 poiseuille_eval, free, NULL };

static const ef_flow_kind_ops *const kinds[] = {
    &uniform_ops, &shear_ops, &extension_ops, &rotation_ops, &poiseuille_ops,
    &ef_flow_grid_ops,
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

const char *ef_flow_kind_name(int i) { return i >= 0 && i < NKINDS ? kinds[i]->name : NULL; }

static const ef_flow_kind_ops *find(const char *kind)
{
    for (int k = 0; k < NKINDS; k++)
        if (kind && strcmp(kind, kinds[k]->name) == 0) return kinds[k];
    return NULL;
}

int ef_flow_kind_reads(const char *kind, const char *key)
{
    const ef_flow_kind_ops *ops = find(kind);
    return ops && ef_names_listed(ops->keys, key);
}

ef_flow *ef_flow_create(const ef_flow_def *def, ef_err *err)
{
    const ef_flow_kind_ops *ops = find(def->kind);
    if (!ops) {
        char names[128];
        ef_err_set(err, EF_EINPUT, "unknown flow kind '%s' (expected %s)", def->kind ? def->kind : "",
                   ef_names_join(ef_flow_kind_name, "|", names, sizeof names));
        return NULL;
    }
    ef_flow *f = malloc(sizeof *f);
    if (!f) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    f->ops = ops;
    f->state = ops->create(def, err);
    if (!f->state) {
        free(f);
        return NULL;
    }
    return f;
}

void ef_flow_free(ef_flow *flow)
{
    if (!flow) return;
    flow->ops->free(flow->state);
    free(flow);
}

void ef_flow_eval(const ef_flow *flow, double x, double y, ef_flow_sample *s)
{
    flow->ops->eval(flow->state, x, y, s);
}

const char *ef_flow_kind(const ef_flow *flow) { return flow->ops->name; }

int ef_flow_extent(const ef_flow *flow, double box[4])
{
    return flow->ops->extent ? flow->ops->extent(flow->state, box) : 0;
}

void ef_flow_periodic_mismatch(const ef_flow *flow, const double box[4], int dir, double *du, double *dJ)
{
    enum { N = 401 };
    double dumax = 0, dJmax = 0, umax = 0, Jmax = 0;
    for (int k = 0; k < N; k++) {
        double t = (k + 0.5) / N;
        ef_flow_sample a, b;
        if (dir == 0) {
            double y = box[2] + t * (box[3] - box[2]);
            ef_flow_eval(flow, box[0], y, &a);
            ef_flow_eval(flow, box[1], y, &b);
        } else {
            double x = box[0] + t * (box[1] - box[0]);
            ef_flow_eval(flow, x, box[2], &a);
            ef_flow_eval(flow, x, box[3], &b);
        }
        for (int i = 0; i < 2; i++) {
            dumax = fmax(dumax, fabs(a.u[i] - b.u[i]));
            umax = fmax(umax, fmax(fabs(a.u[i]), fabs(b.u[i])));
            for (int j = 0; j < 2; j++) {
                dJmax = fmax(dJmax, fabs(a.J[i][j] - b.J[i][j]));
                Jmax = fmax(Jmax, fmax(fabs(a.J[i][j]), fabs(b.J[i][j])));
            }
        }
    }
    /* the scales are the cell's: on the ends alone either can vanish
     * (u_x = 1 + cos(2 pi x / L) has u' = 0 there, Kolmogorov's
     * u_x = sin(2 pi y / L) has u = 0, and rounding would be 100 % of it) */
    for (int i = 0; i <= 40; i++)
        for (int j = 0; j <= 40; j++) {
            ef_flow_sample a;
            ef_flow_eval(flow, box[0] + (box[1] - box[0]) * i / 40.0, box[2] + (box[3] - box[2]) * j / 40.0, &a);
            for (int p = 0; p < 4; p++) Jmax = fmax(Jmax, fabs(a.J[p / 2][p % 2]));
            umax = fmax(umax, fmax(fabs(a.u[0]), fabs(a.u[1])));
        }
    *du = umax > 0 ? dumax / umax : 0;
    *dJ = Jmax > 0 ? dJmax / Jmax : 0;
}
