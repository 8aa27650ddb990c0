/* ef_run — see ef_run.h: the simulation of ef_sim, written to files by
 * ef_output as it goes. */
#include "ef_run.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_clock.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_pool.h"
#include "ef_shape.h"
#include "ef_sim.h"
#include "ef_version.h"

typedef struct run_state {
    ef_case *c;
    ef_sim *sim;
    size_t nghost;
    double wall_s;
} run_state;

/* The run record: every parameter, then [run] (ignored on input). */
static void record(FILE *fp, void *ctx)
{
    run_state *r = ctx;
    ef_solver_stats st = { 0 };
    long nforce = 0, nbuild = 0, frames = 0;
    double tforce = 0.0, tend = 0.0;
    if (r->sim) {
        ef_sim_stats(r->sim, &st);
        ef_system_work(ef_sim_system(r->sim), &nforce, &tforce, &nbuild);
        frames = ef_sim_frame_index(r->sim);
        tend = ef_sim_time(r->sim);
    }
    fprintf(fp, "; ellipflow run record: every parameter this run used, defaults included.\n"
                "; Rerun it with: ellipflow run run.ini  (the [run] section is ignored on input)\n\n");
    ef_case_write(r->c, fp);
    fprintf(fp, "\n[run]\nprogram = ellipflow %s\ncase = %s\nseed = %llu\n", EF_VERSION,
            r->c->path, r->c->seed);
    fprintf(fp, "lambda = %.17g\nghosts = %zu\nframes = %ld\nt_end = %.17g\n",
            ef_shape_lambda(r->c->length, r->c->width), r->nghost, frames, tend);
    fprintf(fp, "solver_steps = %ld\nsolver_attempts = %ld\nrhs_evals = %ld\n"
                "failed_steps = %ld\nnonlinear_failures = %ld\nwall_time_s = %.3f\n",
            st.steps, st.attempts, st.rhs_evals, st.failed_steps, st.nonlin_fails, r->wall_s);
    fprintf(fp, "force_evals = %ld\nforce_time_s = %.3f\nneighbour_list_builds = %ld\n", nforce, tforce, nbuild);
    if (r->sim) fprintf(fp, "threads = %d\n", ef_system_threads(ef_sim_system(r->sim)));
    if (r->c->contact && r->c->contact[0])
        fprintf(fp, "; the stochastic step: the stiffest contact's stability limit, and the step taken\n"
                    "contact = %s\ncontact_omega = %.6g\nstep_limit = %.6g\nstep_used = %.17g\n",
                r->c->contact, r->c->contact_omega, r->c->step_limit, r->c->step_used);
}

static FILE *open_output(void *out, const char *name, ef_err *err)
{
    return ef_output_file(out, name, err);
}

int ef_run(ef_case *c, const ef_run_opts *opts, ef_err *err)
{
    double t0 = ef_clock_s();
    char outdir[EF_PATH_MAX + 8];
    run_state r = { c, NULL, 0, 0.0 };
    ef_output *out = NULL;
    ef_observe *obs = NULL;
    int rc = 0;

    ef_case_outdir(c, opts->outdir, outdir, sizeof outdir);
    ef_flow *flow = NULL;
    ef_sim_def def;
    if (!ef_case_resolve(c, err) && (flow = ef_case_flow(c, err))) {
        ef_case_sim_def(c, flow, &def);
        def.threads = opts->threads > 0 ? opts->threads : ef_pool_cores();
        r.sim = ef_sim_create(&def, err);
    }
    if (!r.sim) {
        ef_flow_free(flow);
        ef_output_clear(outdir);
        return err->code;
    }
    if (c->step_warning[0] && !opts->quiet) fprintf(stderr, "ellipflow: warning: %s\n", c->step_warning);
    if (strcmp(c->initial, "random") && !opts->quiet) {
        size_t walls, pairs = ef_system_contacts(ef_sim_system(r.sim), ef_sim_state(r.sim), &walls);
        if (pairs || walls)
            fprintf(stderr, "ellipflow: note: the initial state has %zu overlapping particle pairs and "
                            "%zu particle-wall overlaps (q < 1): the potential will push them apart\n",
                    pairs, walls);
    }
    obs = ef_observe_create(ef_sim_system(r.sim), err);
    out = obs ? ef_output_open(outdir, c->vtk, ef_system_domain(ef_sim_system(r.sim)), err) : NULL;
    if (!out) {
        ef_observe_free(obs);
        ef_sim_free(r.sim);
        ef_flow_free(flow);
        return err->code;
    }
    const double *ghosts;
    r.nghost = ef_system_ghosts(ef_sim_system(r.sim), &ghosts);
    rc = ef_output_walls(out, ghosts, r.nghost, c->length, c->width, err);

    const int tty = !opts->quiet && isatty(fileno(stderr));
    const long nframes = ef_sim_frames(r.sim);
    const size_t n = (size_t)c->count;
    double t;
    const double *y, *omega;
    while (!rc && (rc = ef_sim_next(r.sim, &t, &y, &omega, err)) == 0) {
        rc = ef_output_frame(out, t, y, omega, n, c->length, c->width, err);
        ef_observe_frame(obs, y);
        long k = ef_sim_frame_index(r.sim);
        if (tty && (k % 25 == 1 || k == nframes))
            fprintf(stderr, "\r%s: t = %.3f s, frame %ld of %ld", c->name, t, k, nframes);
    }
    if (rc == 1) rc = ef_observe_write(obs, open_output, out, err); /* every frame given */
    if (tty) fputc('\n', stderr);

    r.wall_s = ef_clock_s() - t0;
    ef_err cerr = { 0 };
    int crc = ef_output_close(out, rc == 0, rc ? err->msg : NULL, record, &r, &cerr);
    if (rc) ef_err_prefix(err, "run failed, frames so far in %s/frames.partial.csv", outdir);
    else if (crc) rc = ef_err_set(err, cerr.code, "%s", cerr.msg);
    else if (!opts->quiet)
        printf("%s: %ld frames to t = %g s in %.2f s; wrote %s/\n", c->name, ef_sim_frame_index(r.sim),
               ef_sim_time(r.sim), r.wall_s, outdir);
    ef_observe_free(obs);
    ef_sim_free(r.sim);
    ef_flow_free(flow);
    return rc;
}
