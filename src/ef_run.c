/* ef_run — see ef_run.h: the simulation of ef_sim, written to files by
 * ef_output as it goes.
 *
 * Checkpoints ([output] checkpoint_every = K): after every K-th frame but
 * the last, the solver is restarted if it cannot save its state
 * (ef_sim_restart), then the simulation, the observations and the outputs'
 * position are packed, in that order, into DIR/checkpoint.bin with the
 * case's text.  A resume reads the case from there, builds the run as the
 * original did, loads the three states and goes on: every step after the
 * checkpoint is the one the uninterrupted run took, so every output is the
 * same bytes (run.ini's timings and work counters aside).
 *
 * Over MPI ranks (mpirun -np K, K > 1) the run is one, cut into slabs
 * (ef_sim_def.decompose): every rank steps its slab, rank 0 alone writes
 * the outputs and checkpoints.  A failure of the run itself (a particle
 * out of the domain, a refused case) is every rank's, and rank 0 reports
 * it after writing the failure's files (the others wait at a barrier, then
 * return 0, so that the message is printed once); a failure of rank 0's
 * output is its own, and main stops every rank. */
#include "ef_run.h"

#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_checkpoint.h"
#include "ef_clock.h"
#include "ef_decomp.h"
#include "ef_mpi.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_pool.h"
#include "ef_shape.h"
#include "ef_sim.h"
#include "ef_trig.h"
#include "ef_version.h"

typedef struct run_state {
    ef_case *c;
    ef_sim *sim;
    size_t nghost;
    double wall_s;
    long resumed_at; /* the checkpoint's frame, or -1 */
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
        ef_sim_work(r->sim, &nforce, &tforce, &nbuild);
        frames = ef_sim_frame_index(r->sim);
        tend = ef_sim_time(r->sim);
    }
    fprintf(fp, "; ellipflow run record: every parameter this run used, defaults included.\n"
                "; Rerun it with: ellipflow run run.ini  (the [run] section is ignored on input)\n\n");
    ef_case_write(r->c, fp);
    fprintf(fp, "\n[run]\nprogram = ellipflow %s\ncase = %s\nseed = %llu\n", EF_VERSION,
            r->c->path, r->c->seed);
    fprintf(fp, "orientations = %s ; the cos and sin of the angles: the same bytes where the CPU takes this path\n",
            ef_trig_path());
    fprintf(fp, "lambda = %.17g\nghosts = %zu\nframes = %ld\nt_end = %.17g\n",
            ef_shape_lambda(r->c->length, r->c->width), r->nghost, frames, tend);
    fprintf(fp, "solver_steps = %ld\nsolver_attempts = %ld\nrhs_evals = %ld\n"
                "failed_steps = %ld\nnonlinear_failures = %ld\nwall_time_s = %.3f\n",
            st.steps, st.attempts, st.rhs_evals, st.failed_steps, st.nonlin_fails, r->wall_s);
    fprintf(fp, "force_evals = %ld\nforce_time_s = %.3f\nneighbour_list_builds = %ld\n", nforce, tforce, nbuild);
    if (r->sim && ef_sim_listed_pairs(r->sim))
        fprintf(fp, "neighbour_list_pairs = %zu ; pairs and particle-ghost pairs listed at the end\n",
                ef_sim_listed_pairs(r->sim));
    if (r->sim)
        fprintf(fp, "threads = %d%s\n", ef_system_threads(ef_sim_system(r->sim)),
                omp_get_dynamic() ? " ; at most: fewer while the machine is busy" : "");
    if (r->resumed_at >= 0) fprintf(fp, "resumed_at_frame = %ld\n", r->resumed_at);
    const ef_decomp *dc = r->sim ? ef_sim_decomp(r->sim) : NULL;
    const ef_share *sh = r->sim ? ef_sim_share(r->sim) : NULL;
    if (sh) {
        const double *edge;
        int k = ef_share_ranks(sh, &edge);
        fprintf(fp, "; one run over MPI ranks: every rank integrates the whole state, and each evaluates the\n"
                    "; drift of its slab along x (edges in cm); every rank gets every slab's\n"
                    "mpi_ranks = %d\nmpi_slab_edges =", k);
        for (int q = 0; q <= k; q++) fprintf(fp, " %.6g", edge[q]);
        fprintf(fp, "\nmpi_cut = shared drift\n");
    }
    if (dc) {
        const double *edge;
        int k = ef_decomp_ranks(dc, &edge, NULL, NULL);
        fprintf(fp, "; one run over MPI ranks, the domain cut into slabs along x at these edges (cm)\n"
                    "mpi_ranks = %d\nmpi_slab_edges =", k);
        for (int q = 0; q <= k; q++) fprintf(fp, " %.6g", edge[q]);
        fprintf(fp, "\nmpi_cut = slabs\nmpi_migrations = %ld%s\n", ef_decomp_migrations(dc),
                r->resumed_at >= 0 ? " ; since the resume" : "");
        fprintf(fp, "mpi_halo_copies = %ld ; over every rank at the last exchange: 24 bytes each travel every step\n",
                ef_decomp_halo_copies(dc));
    }
    if (r->c->contact && r->c->contact[0])
        fprintf(fp, "; the stochastic step: the stiffest contact's stability limit, and the step taken\n"
                    "contact = %s\ncontact_omega = %.6g\nstep_limit = %.6g\nstep_used = %.17g\n",
                r->c->contact, r->c->contact_omega, r->c->step_limit, r->c->step_used);
}

static FILE *open_output(void *out, const char *name, ef_err *err)
{
    return ef_output_file(out, name, err);
}

/* The case as run.ini echoes it, into *text (malloc'd): for checkpoints and the HDF5 attributes. */
static int case_text(const ef_case *c, char **text, size_t *len, ef_err *err)
{
    FILE *fp = open_memstream(text, len);
    if (!fp) return ef_err_set(err, EF_ENOMEM, "out of memory for the case text");
    ef_case_write(c, fp);
    return fclose(fp) == 0 ? 0 : ef_err_set(err, EF_ENOMEM, "out of memory for the case text");
}

/* A checkpoint after frame k of the run: the simulation's state is
 * collective, the file rank 0's. */
static int checkpoint(const ef_case *c, const char *dir, const char *text, size_t len, ef_sim *sim,
                      ef_observe *obs, ef_output *out, int *alone, ef_err *err)
{
    ef_pack body = { 0 };
    int rc = ef_sim_restart(sim, err);
    if (!rc) ef_sim_save(sim, &body);
    if (!rc && body.bad) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the checkpoint"); /* every rank's */
    if (!rc && out) {
        ef_observe_save(obs, &body);
        rc = ef_output_save(out, &body, err);
        if (!rc) rc = ef_checkpoint_write(dir, c->path, text, len, &body, err);
        *alone = rc != 0;
    }
    ef_pack_free(&body);
    return rc;
}

/* A run of c into outdir; with ck, continued from that checkpoint. */
static int run_case(ef_case *c, const ef_run_opts *opts, ef_checkpoint *ck, ef_err *err)
{
    double t0 = ef_clock_s();
    char outdir[EF_PATH_MAX + 8];
    run_state r = { c, NULL, 0, 0.0, -1 };
    char *text = NULL;
    size_t text_len = 0;
    ef_output *out = NULL;
    ef_observe *obs = NULL;
    int rc = 0;

    ef_case_outdir(c, opts->outdir, outdir, sizeof outdir);
    const int over = opts->over_ranks && ef_mpi_size() > 1, root = !over || ef_mpi_rank() == 0;
    ef_flow *flow = NULL;
    ef_sim_def def;
    if (!ef_case_resolve(c, err) && (flow = ef_case_flow(c, err))) {
        ef_case_sim_def(c, flow, &def);
        def.threads = opts->threads > 0 ? opts->threads : ef_pool_cores();
        /* the default: up to every core, fewer while the machine is busy
         * (libgomp reads the load average), since a thread that waits for
         * a core stalls the others at every loop; the bytes are the same */
        omp_set_dynamic(opts->threads <= 0);
        def.decompose = over;
        r.sim = ef_sim_create(&def, err);
        ef_case_drop_initial(c); /* the run holds its own copy: N x 48 bytes less at the peak */
    }
    if (r.sim && ck && ef_sim_load(r.sim, &ck->body, err)) ef_sim_free(r.sim), r.sim = NULL;
    if (r.sim && case_text(c, &text, &text_len, err)) ef_sim_free(r.sim), r.sim = NULL;
    int report = 1;
    if (over && !ef_mpi_all_well(r.sim ? 0 : err->code, &report) && !report) { /* another rank reports it */
        ef_sim_free(r.sim);
        ef_flow_free(flow);
        free(text);
        return 0;
    }
    if (!r.sim) {
        ef_flow_free(flow);
        free(text);
        if (!ck && root) ef_output_clear(outdir); /* a refused resume keeps what it found */
        return err->code;
    }
    if (ck) r.resumed_at = ef_sim_frame_index(r.sim);
    const int quiet = opts->quiet || !root;
    if (c->step_warning[0] && !quiet && !ck) fprintf(stderr, "ellipflow: warning: %s\n", c->step_warning);
    if (strcmp(c->initial, "random") && !opts->quiet && !ck) { /* collective over ranks */
        size_t walls = 0, pairs = 0;
        if (!ef_sim_contacts(r.sim, &pairs, &walls, err) && root && (pairs || walls))
            fprintf(stderr, "ellipflow: note: the initial state has %zu overlapping particle pairs and "
                            "%zu particle-wall overlaps (q < 1): the potential will push them apart\n",
                    pairs, walls);
    }
    const ef_domain *dom = ef_system_domain(ef_sim_system(r.sim));
    const ef_output_def od = { c->vtk, !strcmp(c->format, "hdf5"), c->compression, (size_t)c->count, dom, text, ef_case_key_whole };
    if (root) { /* the outputs are rank 0's */
        obs = ef_observe_create(ef_sim_system(r.sim), err);
        if (obs && ck && ef_observe_load(obs, &ck->body, err)) ef_observe_free(obs), obs = NULL;
        if (obs) out = ck ? ef_output_resume(outdir, &od, &ck->body, err) : ef_output_open(outdir, &od, err);
    }
    if (root && !out) {
        ef_observe_free(obs);
        ef_sim_free(r.sim);
        ef_flow_free(flow);
        free(text);
        return err->code;
    }
    const double *ghosts;
    r.nghost = ef_system_ghosts(ef_sim_system(r.sim), &ghosts);
    if (root) rc = ef_output_walls(out, ghosts, r.nghost, c->length, c->width, err);

    const int tty = !quiet && isatty(fileno(stderr));
    const long nframes = ef_sim_frames(r.sim);
    const size_t n = (size_t)c->count;
    double t;
    const double *y, *omega;
    int alone = rc != 0; /* a failure of rank 0's own output, not the run's */
    while (!rc && (rc = ef_sim_next(r.sim, &t, &y, &omega, err)) == 0) {
        size_t pairs = 0, walls = 0;
        rc = ef_sim_contacts(r.sim, &pairs, &walls, err); /* collective over ranks */
        if (root && !rc) {
            rc = ef_output_frame(out, t, y, omega, n, c->length, c->width, err);
            alone = rc != 0;
            ef_observe_frame_contacts(obs, y, pairs, walls);
        }
        long k = ef_sim_frame_index(r.sim);
        if (!rc && c->checkpoint_every > 0 && k % c->checkpoint_every == 0 && k < nframes)
            rc = checkpoint(c, outdir, text, text_len, r.sim, obs, out, &alone, err);
        if (tty && (k % 25 == 1 || k == nframes))
            fprintf(stderr, "\r%s: t = %.3f s, frame %ld of %ld", c->name, t, k, nframes);
    }
    if (rc == 1) { /* every frame given */
        rc = root ? ef_observe_write(obs, open_output, out, err) : 0;
        alone = rc != 0;
    }
    if (tty) fputc('\n', stderr);
    if (!root) { /* rank 0 writes and reports; a failure here is the run's, so every rank's */
        ef_sim_free(r.sim);
        ef_flow_free(flow);
        free(text);
        ef_mpi_barrier();
        return 0;
    }

    r.wall_s = ef_clock_s() - t0;
    ef_err cerr = { 0 };
    int crc = ef_output_close(out, rc == 0, rc ? err->msg : NULL, record, &r, &cerr);
    if (rc) ef_err_prefix(err, "run failed, frames so far in %s/frames.partial.%s", outdir, od.hdf5 ? "h5" : "csv");
    else if (crc) rc = ef_err_set(err, cerr.code, "%s", cerr.msg), alone = 1;
    else {
        char ckp[EF_PATH_MAX + 32]; /* complete: the checkpoint has nothing left to resume */
        ef_checkpoint_file(outdir, ckp, sizeof ckp);
        unlink(ckp);
        if (!opts->quiet)
            printf("%s: %ld frames to t = %g s in %.2f s; wrote %s/\n", c->name, ef_sim_frame_index(r.sim),
                   ef_sim_time(r.sim), r.wall_s, outdir);
    }
    ef_observe_free(obs);
    ef_sim_free(r.sim);
    ef_flow_free(flow);
    free(text);
    if (over && (rc == 0 || !alone)) { /* the others wait here once rank 0 has written */
        ef_mpi_barrier();
        if (rc) ef_mpi_failed_together();
    } /* else rank 0 failed alone: main stops every rank, wherever it waits */
    return rc;
}

int ef_run(ef_case *c, const ef_run_opts *opts, ef_err *err) { return run_case(c, opts, NULL, err); }

int ef_run_resume(const char *dir, const ef_run_opts *opts, ef_err *err)
{
    /* the checks, then one point where the ranks agree on them: a refusal
     * every rank met (the folder, the checkpoint) is rank 0's to report,
     * one rank's own failure (its copy unreadable) that rank's */
    char p[EF_PATH_MAX + 32];
    int rc = 0, have_ck = 0, have_case = 0;
    snprintf(p, sizeof p, "%s/run.ini", dir);
    if (access(p, F_OK) == 0)
        rc = ef_err_set(err, EF_EINPUT, "%s: the run completed (run.ini is there): nothing to resume", dir);
    snprintf(p, sizeof p, "%s/run.failed.ini", dir);
    if (!rc && access(p, F_OK) == 0)
        rc = ef_err_set(err, EF_EINPUT, "%s: the run failed (run.failed.ini says why); resuming would "
                        "repeat the failure: fix the case and run it again", dir);
    ef_checkpoint ck;
    ef_case c;
    if (!rc && !(rc = ef_checkpoint_read(dir, &ck, err))) have_ck = 1;
    if (!rc && !(rc = ef_case_init(&c, err))) {
        have_case = 1;
        char where[EF_PATH_MAX + 64];
        ef_checkpoint_file(dir, where, sizeof where);
        if ((rc = ef_case_read_text(&c, ck.text, ck.text_len, ck.path, err))) ef_err_prefix(err, "%s: its case", where);
    }
    int report = 1, quiet = opts->over_ranks && !ef_mpi_all_well(rc, &report) && !report; /* another rank reports */
    if (!rc && !quiet && have_case) {
        ef_run_opts o = *opts;
        o.outdir = dir;
        rc = run_case(&c, &o, &ck, err);
    }
    if (have_case) ef_case_fini(&c);
    if (have_ck) ef_checkpoint_free(&ck);
    return quiet ? 0 : rc;
}
