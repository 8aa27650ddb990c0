/* ef_run — see ef_run.h.
 *
 * Time loop invariant: on entry to each pass, y holds the state at time t
 * and every frame before t is written.  Frames sit at t_k = warmup + k/fps,
 * computed from k (never accumulated); the warm-up is integrated in pieces
 * of one frame interval so the automatic step bound follows the speed. */
#include "ef_run.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "ef_domain.h"
#include "ef_flow.h"
#include "ef_init.h"
#include "ef_output.h"
#include "ef_shape.h"
#include "ef_solver.h"
#include "ef_system.h"
#include "ef_version.h"

typedef struct run_state {
    ef_case *c;
    ef_solver *solver;
    ef_system *sys;
    size_t nghost;
    long frames_written;
    double wall_s;
    double t_end;
} run_state;

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void record(FILE *fp, void *ctx)
{
    run_state *r = ctx;
    ef_solver_stats st = { 0 };
    long nforce = 0;
    double tforce = 0.0;
    if (r->sys) ef_system_work(r->sys, &nforce, &tforce);
    if (r->solver) ef_solver_get_stats(r->solver, &st);
    fprintf(fp, "; ellipflow run record: every parameter this run used, defaults included.\n"
                "; Rerun it with: ellipflow run run.ini  (the [run] section is ignored on input)\n\n");
    ef_case_write(r->c, fp);
    fprintf(fp, "\n[run]\nprogram = ellipflow %s\ncase = %s\nseed = %llu\n", EF_VERSION,
            r->c->path, r->c->seed);
    fprintf(fp, "lambda = %.17g\nghosts = %zu\nframes = %ld\nt_end = %.17g\n",
            ef_shape_lambda(r->c->length, r->c->width), r->nghost, r->frames_written, r->t_end);
    fprintf(fp, "solver_steps = %ld\nsolver_attempts = %ld\nrhs_evals = %ld\n"
                "failed_steps = %ld\nnonlinear_failures = %ld\nwall_time_s = %.3f\n",
            st.steps, st.attempts, st.rhs_evals, st.failed_steps, st.nonlin_fails, r->wall_s);
    fprintf(fp, "force_evals = %ld\nforce_time_s = %.3f\n", nforce, tforce);
}

/* The initial state, and count set from a CSV. */
static int initial_state(ef_case *c, const ef_domain *dom, double **y, ef_err *err)
{
    if (!strcmp(c->initial, "random")) {
        ef_model m = ef_case_model(c);
        *y = malloc(EF_NSTATE * m.n * sizeof **y);
        if (!*y) return ef_err_set(err, EF_ENOMEM, "out of memory");
        return ef_init_random(&m, dom, c->seed, *y, err);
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
    /* echo an absolute path, so run.ini reruns from anywhere */
    char *abs = realpath(path, NULL);
    if (abs) {
        snprintf(c->initial, sizeof c->initial, "%s", abs);
        free(abs);
    }
    return 0;
}

static ef_solver_def solver_def(const ef_case *c)
{
    ef_solver_def d = { 0 };
    d.kind = c->solver_kind;
    d.table = c->table;
    d.rtol = c->rtol, d.atol = c->atol;
    d.step = c->step, d.max_step = c->max_step;
    d.max_steps = c->max_steps;
    d.seed = c->seed;
    return d;
}

/* Bound adaptive steps so no step moves a particle more than d/4: the
 * potential has compact support, so a free flight has zero error estimate
 * and the step would otherwise grow past a collision. */
static void bound_step(const ef_case *c, ef_solver *s, ef_system *sys, const double *y,
                       double interval)
{
    if (c->max_step > 0 || c->step > 0) return;
    double v = ef_system_speed_scale(sys, y);
    double h = v > 0 ? 0.25 * c->width / v : interval;
    ef_solver_set_max_step(s, fmin(h, interval));
}

static int check_inside(const ef_system *sys, const double *y, double t, ef_err *err)
{
    long i = ef_system_first_outside(sys, y);
    if (i < 0) return 0;
    return ef_err_set(err, EF_EDOMAIN,
                      "particle %ld left the fluid domain at t = %.6g s: position (%.6g, %.6g) cm, "
                      "velocity (%.4g, %.4g) cm/s", i, t, y[EF_NSTATE * i], y[EF_NSTATE * i + 1],
                      y[EF_NSTATE * i + 2], y[EF_NSTATE * i + 3]);
}

int ef_run(ef_case *c, const ef_run_opts *opts, ef_err *err)
{
    double t0 = now();
    int rc = ef_case_validate(c, err);
    if (rc) return rc;

    char fpath[EF_PATH_MAX], outdir[EF_PATH_MAX + 8];
    ef_flow_def fdef = ef_case_flow_def(c, fpath, sizeof fpath);
    ef_flow *flow = NULL;
    ef_domain *dom = NULL;
    ef_system *sys = NULL;
    ef_output *out = NULL;
    double *y = NULL, *omega = NULL;
    run_state r = { c, NULL, NULL, 0, 0, 0.0, 0.0 };

    flow = ef_flow_create(&fdef, err);
    if (!flow) {
        rc = ef_err_prefix(err, "%s", c->path);
        goto done;
    }
    if (fdef.file) {
        char *abs = realpath(fdef.file, NULL);
        if (abs) snprintf(c->flow_file, sizeof c->flow_file, "%s", abs);
        free(abs);
    }
    dom = ef_domain_create(c->domain_kind, c->xmin, c->xmax, c->ymin, c->ymax, err);
    if (!dom) {
        rc = ef_err_prefix(err, "%s", c->path);
        goto done;
    }
    if ((rc = initial_state(c, dom, &y, err))) goto done;
    ef_model model = ef_case_model(c);
    sys = r.sys = ef_system_create(&model, flow, dom, err);
    if (!sys) {
        rc = err->code;
        goto done;
    }
    omega = malloc((model.n + 1) * sizeof *omega);
    if (!omega) {
        rc = ef_err_set(err, EF_ENOMEM, "out of memory");
        goto done;
    }
    ef_solver_def sdef = solver_def(c);
    r.solver = ef_solver_create(&sdef, sys, 0.0, y, err);
    if (!r.solver) {
        rc = err->code;
        goto done;
    }
    if (opts->outdir) snprintf(outdir, sizeof outdir, "%s", opts->outdir);
    else snprintf(outdir, sizeof outdir, "out/%s", c->name);
    out = ef_output_open(outdir, c->vtk, err);
    if (!out) {
        rc = err->code;
        goto done;
    }
    const double *ghosts;
    r.nghost = ef_system_ghosts(sys, &ghosts);
    if ((rc = ef_output_walls(out, ghosts, r.nghost, c->length, c->width, err))) goto done;

    const double dt = 1.0 / c->fps;
    const long nframes = ef_case_frames(c);
    const int jeffery = model.rotation == EF_ROT_JEFFERY;
    const int tty = !opts->quiet && isatty(fileno(stderr));
    double t = 0.0;
    /* warm-up, in pieces of one frame interval */
    long nw = (long)ceil(c->warmup / dt - 1e-9);
    for (long k = 1; k <= nw && !rc; k++) {
        double tk = k == nw ? c->warmup : (double)k * dt;
        bound_step(c, r.solver, sys, y, dt);
        rc = ef_solver_advance(r.solver, tk, y, err);
        if (!rc) rc = check_inside(sys, y, tk, err);
        t = tk;
    }
    for (long k = 0; k < nframes && !rc; k++) {
        double tk = c->warmup + (double)k * dt;
        if (tk > t) {
            bound_step(c, r.solver, sys, y, dt);
            rc = ef_solver_advance(r.solver, tk, y, err);
            if (!rc) rc = check_inside(sys, y, tk, err);
            if (rc) break;
            t = tk;
        }
        if (jeffery) ef_system_omega_jeffery(sys, y, omega);
        rc = ef_output_frame(out, tk, y, jeffery ? omega : NULL, model.n, c->length, c->width, err);
        r.frames_written++;
        if (tty && (k % 25 == 0 || k == nframes - 1))
            fprintf(stderr, "\r%s: t = %.3f s, frame %ld of %ld", c->name, tk, k + 1, nframes);
    }
    if (tty) fputc('\n', stderr);
    r.t_end = t;
done:
    r.wall_s = now() - t0;
    if (out) {
        ef_err cerr = { 0 };
        int crc = ef_output_close(out, rc == 0, rc ? err->msg : NULL, record, &r, &cerr);
        if (rc) ef_err_prefix(err, "run failed, frames so far in %s/frames.partial.csv", outdir);
        else if (crc) rc = ef_err_set(err, cerr.code, "%s", cerr.msg);
    }
    ef_solver_free(r.solver);
    free(omega);
    ef_system_free(sys);
    free(y);
    ef_domain_free(dom);
    ef_flow_free(flow);
    return rc;
}
