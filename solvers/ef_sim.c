/* ef_sim — see ef_sim.h.
 *
 * Time-loop invariant: between calls, y holds the state at time t and
 * `next` frames have been given.  Frames sit at t_k = warmup + k/fps,
 * computed from k (never accumulated); the warm-up is integrated in pieces
 * of one frame interval so the automatic step bound follows the speed and
 * an escaping particle is caught early. */
#include "ef_sim.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_domain.h"
#include "ef_init.h"

struct ef_sim {
    ef_case *c;
    ef_flow *flow;         /* owned, or NULL when shared */
    const ef_flow *uflow;  /* the flow in use */
    ef_domain *dom;
    ef_system *sys;
    ef_solver *solver;
    double *y, *omega;
    double t;
    long next, nframes;
    int warmed;
};

/* The initial state; count is set from a CSV. */
static int initial_state(ef_case *c, const ef_domain *dom, double **y, ef_err *err)
{
    if (!strcmp(c->initial, "random")) {
        ef_model m = ef_case_model(c);
        *y = malloc(EF_NSTATE * m.n * sizeof **y);
        if (!*y) return ef_err_set(err, EF_ENOMEM, "out of memory");
        char where[EF_PATH_MAX + 64];
        int rc = ef_init_random(&m, dom, c->seed, *y, err);
        return rc ? ef_err_prefix(err, "%s", ef_case_where(c, "particles", "initial", where, sizeof where)) : 0;
    }
    char path[EF_PATH_MAX], where[EF_PATH_MAX + 64];
    size_t n;
    ef_case_path(c, c->initial, path, sizeof path);
    int rc = ef_init_read_csv(path, dom, y, &n, err);
    if (rc) return ef_err_prefix(err, "%s", ef_case_where(c, "particles", "initial", where, sizeof where));
    ef_case_where(c, "particles", "count", where, sizeof where);
    if (!strstr(where, "(default)") && (size_t)c->count != n)
        return ef_err_set(err, EF_EINPUT, "%s = %d, but %s has %zu particle rows", where,
                          c->count, path, n);
    c->count = (int)n;
    /* keep an absolute path, so the run record reruns from anywhere */
    char *abs = realpath(path, NULL);
    if (abs) {
        snprintf(c->initial, sizeof c->initial, "%s", abs);
        free(abs);
    }
    return 0;
}

static ef_solver_def solver_def(const ef_case *c)
{
    ef_solver_def d = { .kind = c->solver_kind, .table = c->table, .rtol = c->rtol,
                        .atol = c->atol, .step = c->step, .max_step = c->max_step,
                        .max_steps = c->max_steps, .seed = c->seed };
    return d;
}

ef_sim *ef_sim_create(ef_case *c, ef_err *err)
{
    return ef_sim_create_shared(c, NULL, err);
}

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

ef_sim *ef_sim_create_shared(ef_case *c, const ef_flow *shared, ef_err *err)
{
    if (ef_case_validate(c, err)) return NULL;
    ef_sim *s = calloc(1, sizeof *s);
    if (!s) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    s->c = c;
    s->uflow = shared ? shared : (s->flow = ef_case_flow(c, err));
    if (!s->uflow) goto fail;
    /* absolute, so that the run record finds them from its own directory */
    absolute(c, c->reference, sizeof c->reference);
    absolute(c, c->flow_file, sizeof c->flow_file);
    s->dom = ef_domain_create(c->domain_kind, c->xmin, c->xmax, c->ymin, c->ymax, err);
    if (!s->dom) {
        ef_err_prefix(err, "%s", c->path);
        goto fail;
    }
    if (initial_state(c, s->dom, &s->y, err)) goto fail;
    ef_model model = ef_case_model(c);
    if (!(s->sys = ef_system_create(&model, s->uflow, s->dom, err))) goto fail;
    if (!(s->omega = malloc((model.n + 1) * sizeof *s->omega))) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        goto fail;
    }
    ef_solver_def sdef = solver_def(c);
    if (!(s->solver = ef_solver_create(&sdef, s->sys, 0.0, s->y, err))) goto fail;
    s->nframes = ef_case_frames(c);
    return s;
fail:
    ef_sim_free(s);
    return NULL;
}

void ef_sim_free(ef_sim *s)
{
    if (!s) return;
    ef_solver_free(s->solver);
    free(s->omega);
    ef_system_free(s->sys);
    free(s->y);
    ef_domain_free(s->dom);
    ef_flow_free(s->flow);
    free(s);
}

/* Bound adaptive steps so no step moves a particle more than d/4: the
 * potential has compact support, so a free flight has a zero error
 * estimate and the step would otherwise grow past a collision. */
static void bound_step(ef_sim *s, double interval)
{
    const ef_case *c = s->c;
    if (c->max_step > 0 || c->step > 0) return;
    double v = ef_system_speed_scale(s->sys, s->y);
    double h = v > 0 ? 0.25 * c->width / v : interval;
    ef_solver_set_max_step(s->solver, fmin(h, interval));
}

static int advance(ef_sim *s, double tout, ef_err *err)
{
    bound_step(s, 1.0 / s->c->fps);
    int rc = ef_solver_advance(s->solver, tout, s->y, err);
    if (rc) return rc;
    s->t = tout;
    return ef_system_check_inside(s->sys, s->y, tout, "", err);
}

int ef_sim_next(ef_sim *s, double *t, const double **y, const double **omega, ef_err *err)
{
    const ef_case *c = s->c;
    const double dt = 1.0 / c->fps;
    if (s->next >= s->nframes) return 1;
    if (!s->warmed) {
        long nw = (long)ceil(c->warmup / dt - 1e-9);
        for (long k = 1; k <= nw; k++) {
            int rc = advance(s, k == nw ? c->warmup : (double)k * dt, err);
            if (rc) return rc;
        }
        s->warmed = 1;
    }
    double tk = c->warmup + (double)s->next * dt;
    if (tk > s->t) {
        int rc = advance(s, tk, err);
        if (rc) return rc;
    }
    const ef_model *m = ef_system_model(s->sys);
    if (m->rotation == EF_ROT_JEFFERY) ef_system_omega_jeffery(s->sys, s->y, s->omega);
    else
        for (size_t i = 0; i < m->n; i++) s->omega[i] = s->y[EF_NSTATE * i + 5];
    s->next++;
    *t = tk, *y = s->y, *omega = s->omega;
    return 0;
}

ef_system *ef_sim_system(const ef_sim *s) { return s->sys; }
const double *ef_sim_state(const ef_sim *s) { return s->y; }
long ef_sim_frames(const ef_sim *s) { return s->nframes; }
long ef_sim_frame_index(const ef_sim *s) { return s->next; }
double ef_sim_time(const ef_sim *s) { return s->t; }

void ef_sim_stats(const ef_sim *s, ef_solver_stats *st)
{
    memset(st, 0, sizeof *st);
    if (s->solver) ef_solver_get_stats(s->solver, st);
}
