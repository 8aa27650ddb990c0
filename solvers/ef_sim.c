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

#include "ef_decomp.h"
#include "ef_init.h"

struct ef_sim {
    ef_sim_def def;        /* a copy; def.y0 and def.label are not kept */
    ef_flow *flow;         /* owned, or NULL when shared */
    const ef_flow *uflow;  /* the flow in use */
    ef_domain *dom;
    ef_system *sys;
    ef_solver *solver;
    ef_decomp *decomp;     /* instead of the solver: baoab over the MPI ranks */
    ef_share *share;       /* the other kinds over the ranks: the drift shared */
    double *y, *omega;
    double t;
    long next, nframes;
    int warmed;
    ef_solver_stats base;  /* the work of solvers replaced by ef_sim_restart */
};

ef_sim_def ef_sim_def_default(void)
{
    ef_sim_def d = { 0 };
    d.model = (ef_model){ .n = 25, .l = 0.49, .d = 0.25, .m = 0.97, .I = 0.25, .gamma = 0.115,
                          .gammabar = 0.36, .A = 0, .B = 0, .eps0 = 1000, .wall_factor = 10,
                          .rotation = EF_ROT_INERTIAL };
    d.flow = (ef_flow_def){ .kind = "uniform", .height = 1, .length_scale = 1, .velocity_scale = 1 };
    d.domain = (ef_domain_def){ .kind = "none", .xmin = NAN, .xmax = NAN, .ymin = NAN, .ymax = NAN };
    d.solver = (ef_solver_def){ .kind = "erk", .table = "ARKODE_DORMAND_PRINCE_7_4_5", .rtol = 1e-6,
                                .atol = 1e-9, .max_steps = 1000000 };
    d.seed = 1;
    d.duration = 1, d.fps = 25;
    d.bound_step = 1;
    d.threads = 1;
    return d;
}

void ef_sim_free(ef_sim *s)
{
    if (!s) return;
    ef_solver_free(s->solver);
    ef_share_free(s->share);
    ef_decomp_free(s->decomp);
    free(s->omega);
    ef_system_free(s->sys);
    free(s->y);
    ef_domain_free(s->dom);
    ef_flow_free(s->flow);
    free(s);
}

/* Prefix a set-up error with the definition's label. */
static ef_sim *setup_failed(ef_sim *s, const ef_sim_def *def, ef_err *err)
{
    if (def->label && def->label[0]) ef_err_prefix(err, "%s", def->label);
    ef_sim_free(s);
    return NULL;
}

ef_sim *ef_sim_create(const ef_sim_def *def, ef_err *err)
{
    ef_sim *s = calloc(1, sizeof *s);
    const size_t n = def->model.n;
    if (!s || !(s->y = malloc((EF_NSTATE * n + 1) * sizeof *s->y))
        || !(s->omega = malloc((n + 1) * sizeof *s->omega))) {
        ef_err_set(err, EF_ENOMEM, "out of memory for %zu particles", n);
        ef_sim_free(s);
        return NULL;
    }
    s->def = *def;
    s->def.y0 = NULL, s->def.label = NULL;
    s->def.solver.seed = def->seed;
    s->uflow = def->shared_flow ? def->shared_flow : (s->flow = ef_flow_create(&def->flow, err));
    if (!s->uflow || !(s->dom = ef_domain_create(&def->domain, err))) return setup_failed(s, def, err);
    if (def->y0) memcpy(s->y, def->y0, EF_NSTATE * n * sizeof *s->y);
    else if (ef_init_random(&def->model, s->dom, def->seed, s->y, err)) return setup_failed(s, def, err);
    /* cut into slabs, the whole system keeps the model, flow and ghosts but
     * no particles: each rank's part systems hold them (ef_decomp), and a
     * frame's omega comes with the gathered state */
    const int cut = def->decompose && ef_decomp_kind(def->solver.kind); /* else shared */
    const size_t held = cut ? 0 : n;
    if (!(s->sys = ef_system_create_part(&def->model, held, s->uflow, s->dom, err))) {
        ef_sim_free(s);
        return NULL;
    }
    ef_system_set_threads(s->sys, def->threads); /* before the solver, which reads it */
    if (def->decompose && !cut && !(s->share = ef_share_create(s->sys, s->y, def->threads, err))) {
        ef_sim_free(s); /* as a solver's refusal: the message names its own key */
        return NULL;
    }
    if (cut ? !(s->decomp = ef_decomp_create(&s->def.solver, s->sys, s->y, def->threads, err))
            : !(s->solver = ef_solver_create(&s->def.solver, s->sys, 0.0, s->y, err))) {
        ef_sim_free(s);
        return NULL;
    }
    s->nframes = (long)llround(def->duration * def->fps) + 1;
    return s;
}

/* The automatic step bound (ef_sim_def.bound_step) for the next interval. */
static void bound_step(ef_sim *s, double interval)
{
    const ef_sim_def *d = &s->def;
    if (!d->bound_step || d->solver.max_step > 0 || d->solver.step > 0) return;
    double v = ef_system_speed_scale(s->sys, s->y);
    double h = v > 0 ? 0.25 * d->model.d / v : interval;
    ef_solver_set_max_step(s->solver, fmin(h, interval));
}

int ef_sim_contacts(ef_sim *s, size_t *pairs, size_t *walls, ef_err *err)
{
    if (s->decomp) return ef_decomp_contacts(s->decomp, pairs, walls, err);
    *pairs = ef_system_contacts(s->sys, s->y, walls);
    return 0;
}

void ef_sim_work(const ef_sim *s, long *force_evals, double *force_seconds, long *list_builds)
{
    if (s->decomp) ef_decomp_work(s->decomp, force_evals, force_seconds, list_builds);
    else if (s->share) ef_share_work(s->share, force_evals, force_seconds, list_builds);
    else ef_system_work(s->sys, force_evals, force_seconds, list_builds);
}

size_t ef_sim_listed_pairs(const ef_sim *s)
{
    return s->decomp || s->share ? 0 : ef_system_listed_pairs(s->sys);
}

int ef_sim_advance(ef_sim *s, double tout, ef_err *err)
{
    if (s->decomp) { /* every step checks the domain */
        int rc = ef_decomp_advance(s->decomp, tout, err);
        if (!rc) s->t = tout;
        return rc;
    }
    bound_step(s, 1.0 / s->def.fps);
    int rc = ef_solver_advance(s->solver, tout, s->y, err);
    if (rc) return rc;
    s->t = tout;
    return ef_system_check_inside(s->sys, s->y, tout, "", err);
}

int ef_sim_next(ef_sim *s, double *t, const double **y, const double **omega, ef_err *err)
{
    const ef_sim_def *d = &s->def;
    const double dt = 1.0 / d->fps;
    if (s->next >= s->nframes) return 1;
    if (!s->warmed) {
        long nw = (long)ceil(d->warmup / dt - 1e-9);
        for (long k = 1; k <= nw; k++) {
            int rc = ef_sim_advance(s, k == nw ? d->warmup : (double)k * dt, err);
            if (rc) return rc;
        }
        s->warmed = 1;
    }
    double tk = d->warmup + (double)s->next * dt;
    if (tk > s->t) {
        int rc = ef_sim_advance(s, tk, err);
        if (rc) return rc;
    }
    if (s->decomp) { /* whole on rank 0 */
        if (ef_decomp_gather(s->decomp, s->y, s->omega))
            return ef_err_set(err, EF_ENOMEM, "out of memory gathering the state of %zu particles on rank 0",
                              d->model.n);
    } else if (d->model.rotation == EF_ROT_JEFFERY) ef_system_omega_jeffery(s->sys, s->y, s->omega);
    else
        for (size_t i = 0; i < d->model.n; i++) s->omega[i] = s->y[EF_NSTATE * i + 5];
    s->next++;
    *t = tk, *y = s->y, *omega = s->omega;
    return 0;
}

ef_system *ef_sim_system(const ef_sim *s) { return s->sys; }
const ef_decomp *ef_sim_decomp(const ef_sim *s) { return s->decomp; }
const ef_share *ef_sim_share(const ef_sim *s) { return s->share; }
const double *ef_sim_state(const ef_sim *s) { return s->y; }
long ef_sim_frames(const ef_sim *s) { return s->nframes; }
long ef_sim_frame_index(const ef_sim *s) { return s->next; }
double ef_sim_time(const ef_sim *s) { return s->t; }

void ef_sim_stats(const ef_sim *s, ef_solver_stats *st)
{
    memset(st, 0, sizeof *st);
    if (s->solver) ef_solver_get_stats(s->solver, st);
    if (s->decomp) ef_decomp_stats(s->decomp, st);
    st->steps += s->base.steps, st->attempts += s->base.attempts, st->rhs_evals += s->base.rhs_evals;
    st->failed_steps += s->base.failed_steps, st->nonlin_fails += s->base.nonlin_fails;
}

/* A new solver at (t, y), its predecessor's work kept in base. */
static int new_solver(ef_sim *s, ef_err *err)
{
    ef_solver_stats st;
    ef_sim_stats(s, &st);
    ef_solver *fresh = ef_solver_create(&s->def.solver, s->sys, s->t, s->y, err);
    if (!fresh) return err->code;
    ef_solver_free(s->solver);
    s->solver = fresh;
    s->base = st;
    return 0;
}

int ef_sim_restart(ef_sim *s, ef_err *err)
{
    return s->decomp || ef_solver_saves(s->solver) ? 0 : new_solver(s, err);
}

/* The checkpoint's own fields, in one order for both ways (load = 0: save):
 * the frame reached, the state, the work of earlier solvers and the
 * system's work counters. */
static void sim_fields(ef_sim *s, ef_pack *b, int load, long *evals, double *secs, long *builds)
{
    const size_t n = s->def.model.n;
    if (!load) ef_pack_put_size(b, n);
    else if (!ef_pack_expect_size(b, n)) return;
    ef_pack_io(b, load, &s->next, sizeof s->next);
    ef_pack_io(b, load, &s->warmed, sizeof s->warmed);
    ef_pack_io(b, load, &s->t, sizeof s->t);
    ef_pack_io(b, load, s->y, EF_NSTATE * n * sizeof *s->y);
    ef_pack_io(b, load, &s->base, sizeof s->base);
    ef_pack_io(b, load, evals, sizeof *evals);
    ef_pack_io(b, load, secs, sizeof *secs);
    ef_pack_io(b, load, builds, sizeof *builds);
}

void ef_sim_save(ef_sim *s, ef_pack *b)
{
    long evals, builds;
    double secs;
    if (s->decomp && ef_decomp_gather(s->decomp, s->y, NULL)) b->bad = 1;
    ef_sim_work(s, &evals, &secs, &builds);
    sim_fields(s, b, 0, &evals, &secs, &builds);
    if (s->decomp) ef_decomp_save(s->decomp, b);
    else ef_solver_save(s->solver, b);
}

int ef_sim_load(ef_sim *s, ef_pack *b, ef_err *err)
{
    long evals = 0, builds = 0;
    double secs = 0;
    sim_fields(s, b, 1, &evals, &secs, &builds);
    if (b->bad || s->next < 0 || s->next > s->nframes)
        return ef_err_set(err, EF_EINPUT, "the checkpoint's run state does not fit this case (%zu particles, "
                          "%ld frames)", s->def.model.n, s->nframes);
    if (s->share) ef_share_set_work(s->share, evals, secs, builds);
    if (!s->decomp) ef_system_set_work(s->sys, evals, secs, builds);
    else {
        if (ef_decomp_load(s->decomp, b))
            return ef_err_set(err, EF_EINPUT, "the checkpoint's solver state does not fit [solver] kind = %s",
                              s->def.solver.kind);
        ef_decomp_set_work(s->decomp, evals, secs, builds);
        return 0;
    }
    /* the solver: its own state, or (a kind restarted at checkpoints) a new
     * one at (t, y), as the uninterrupted run made at this frame */
    const ef_solver_stats saved = s->base;
    if (ef_solver_load(s->solver, b))
        return ef_err_set(err, EF_EINPUT, "the checkpoint's solver state does not fit [solver] kind = %s",
                          s->def.solver.kind);
    if (ef_solver_saves(s->solver)) return 0;
    int rc = new_solver(s, err);
    s->base = saved; /* the solver made at t = 0 did no work */
    return rc;
}
