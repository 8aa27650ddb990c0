/* ef_fit — see ef_fit.h.
 *
 * Ranking: by e_pooled, the error of the histogram pooled over a point's
 * replicas, with a bootstrap standard error over replicas; fit.csv also
 * gives the replica mean e_mean and its s.e. (the paper's one-run error).
 * A point's distance from the best, z_best, is its excess error over the
 * standard error of that excess, from a paired bootstrap: replica r of both
 * points ran on the same seed, so each resample takes the same replicas at
 * both, and whatever noise they share cancels.  Points with z_best < 2 are
 * consistent with the best; their span on each axis is what the data leave
 * open.
 *
 * Refinement (ef_fit_refine): a quadratic surrogate of the histogram over
 * the 3 x 3 block of grid points around the best, its e minimised by GSL's
 * simplex, a bootstrap for the uncertainty (model and reference noise), and
 * a check run at the refined point.  The runs are spread over threads
 * (ef_pool); statistics in ef_fit_stats, files and summary in
 * ef_fit_report. */
#include "ef_fit.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_fit_refine.h"
#include "ef_fit_report.h"
#include "ef_fit_stats.h"
#include "ef_flow.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_pool.h"
#include "ef_reference.h"
#include "ef_rng.h"
#include "ef_sim.h"

typedef struct job {
    const ef_sim_def *base;  /* the case's simulation; gammabar, B and the seed vary */
    const ef_reference *ref;
    const double *gb, *B;
    int nb, R, ntasks;
    ef_fit_run *out;
} job;

/* One replica of one grid point: observe the run, compare. */
static void run_task(void *ctx, int t)
{
    job *j = ctx;
    int point = t / j->R, r = t % j->R;
    ef_fit_run *o = &j->out[t];
    ef_sim_def def = *j->base;
    def.model.gammabar = j->gb[point / j->nb];
    def.model.B = j->B[point % j->nb];
    def.seed = ef_rng_derive(j->base->seed, (unsigned long long)r);
    ef_err err = { 0 };
    ef_sim *sim = ef_sim_create(&def, &err);
    ef_observe *obs = sim ? ef_observe_create(ef_sim_system(sim), &err) : NULL;
    int rc = obs ? 0 : -1;
    double t_, hist[EF_NBINS];
    const double *y, *om;
    while (!rc && (rc = ef_sim_next(sim, &t_, &y, &om, &err)) == 0) ef_observe_frame(obs, y);
    if (rc == 1 && ef_observe_histogram(obs, hist) > 0) {
        o->ok = 1;
        memcpy(o->hist, hist, sizeof hist);
        o->e = ef_reference_hist_error(hist, j->ref->freq);
        o->sigma = ef_observe_sigma(obs);
        o->mean = ef_observe_theta_mean(obs);
        o->n = ef_observe_histogram(obs, hist);
    } else {
        snprintf(o->msg, sizeof o->msg, "%.190s", rc == 1 ? "no samples in the detection region" : err.msg);
    }
    ef_observe_free(obs);
    ef_sim_free(sim);
}

/* Every task of j on `threads` threads (0: one per online core). */
static void run_job(job *j, int threads, int tty)
{
    ef_pool_run(j->ntasks, threads, run_task, j, tty ? "fit" : NULL);
}


void ef_fit_result_free(ef_fit_result *res)
{
    free(res->p);
    res->p = NULL;
}

int ef_fit(ef_case *c, const ef_fit_opts *o, ef_fit_result *res, FILE *report, ef_err *err)
{
    memset(res, 0, sizeof *res);
    char refpath[EF_PATH_MAX], outdir[EF_PATH_MAX + 8];
    if (o->reference) snprintf(refpath, sizeof refpath, "%s", o->reference);
    else if (c->reference[0]) ef_case_path(c, c->reference, refpath, sizeof refpath);
    else return ef_err_set(err, EF_EINPUT, "fit needs a reference: --reference FILE or [fit] reference");
    int rc = ef_case_resolve(c, err);
    if (rc) return rc;
    int stochastic = 0;
    ef_solver_kind_info(c->solver_kind, &stochastic, NULL);
    if (!stochastic)
        return ef_err_set(err, EF_EINPUT, "%s: fit varies B, so [solver] kind must be stochastic "
                          "(lie, strang, baoab or em), not %s", c->path, c->solver_kind);
    ef_reference ref;
    ef_sim_def shape;
    ef_case_sim_def(c, NULL, &shape);
    ef_domain *dom = ef_domain_create(&shape.domain, err);
    if (!dom) return err->code;
    rc = ef_reference_read_in(refpath, dom, &ref, err);
    ef_domain_free(dom);
    if (rc) return rc;
    if (c->step_warning[0] && !o->quiet) fprintf(stderr, "ellipflow: warning: %s\n", c->step_warning);
    ef_flow *flow = ef_case_flow(c, err);
    if (!flow) return err->code;
    ef_sim_def base;
    ef_case_sim_def(c, flow, &base);

    const int ng = c->fit_gammabar.n, nb = c->fit_B.n, R = c->replicas;
    res->ng = ng, res->nb = nb, res->ref_sigma = ref.sigma;
    res->p = calloc((size_t)(ng * nb), sizeof *res->p);
    job j = { .base = &base, .ref = &ref, .gb = c->fit_gammabar.v, .B = c->fit_B.v,
              .nb = nb, .R = R, .ntasks = ng * nb * R };
    j.out = calloc((size_t)j.ntasks, sizeof *j.out);
    ef_fit_run *check = calloc((size_t)R, sizeof *check);
    if (!res->p || !j.out || !check) {
        free(j.out), free(check);
        ef_flow_free(flow);
        return ef_err_set(err, EF_ENOMEM, "out of memory");
    }
    for (int k = 0; k < ng * nb; k++) res->p[k].gammabar = j.gb[k / nb], res->p[k].B = j.B[k % nb];
    const int tty = !o->quiet && isatty(fileno(stderr));
    run_job(&j, o->threads, tty);
    ef_fit_summarise(res, j.out, R, &ref);
    /* the reference's worth in runs: the case's, else the file's, else estimated */
    const double kref = c->reference_runs > 0 ? c->reference_runs
                      : ref.runs > 0 ? ref.runs
                      : ref.seconds > 0 ? ref.seconds / c->duration : 0; /* a film's seconds in runs */
    if (res->best >= 0) ef_fit_refine(res, j.out, R, ref.freq, c->fit_gammabar.v, c->fit_B.v, kref);
    if (res->refined && !(c->reference_runs > 0) && ref.runs > 0) res->ref_runs_how = "from the reference's '# runs'";
    else if (res->refined && !(c->reference_runs > 0) && ref.seconds > 0) res->ref_runs_how = "from the film's length";
    if (res->refined) {
        /* the check: R replicas at the refined point, on the same seeds; a
         * surrogate that misleads shows as a worse fit than the best point's */
        job jc = { .base = &base, .ref = &ref, .gb = &res->gb_hat, .B = &res->B_hat,
                   .nb = 1, .R = R, .ntasks = R, .out = check };
        run_job(&jc, o->threads, tty);
        res->check.gammabar = res->gb_hat, res->check.B = res->B_hat;
        ef_fit_point_stats(&res->check, check, R, &ref, ng * nb);
        double se = ef_fit_paired_se(j.out + res->best * R, check, R, ref.freq, 7000u);
        double d = res->check.e_pooled - res->p[res->best].e_pooled;
        res->check_z = se > 0 ? d / se : (d > 0 ? INFINITY : d <= 0 ? 0 : NAN); /* NaN: every check run failed */
        if (!(res->check_z < 2)) {
            for (int a = 0; a < 2; a++) {
                int *det = a ? &res->det_B : &res->det_gb;
                char *why = a ? res->why_B : res->why_gb;
                if (*det) snprintf(why, sizeof res->why_gb, "the check fits worse than the best grid point");
                *det = 0;
            }
            res->determined = 0;
        }
    }
    free(j.out);
    free(check);
    for (int k = 0; k < ng * nb; k++) res->failed += res->p[k].failed;
    res->failed += res->check.failed;
    ef_flow_free(flow);
    if (res->best < 0) return ef_err_set(err, EF_ESOLVER, "every run of the fit failed: %s", res->p[0].failure);

    ef_case_outdir(c, o->outdir, outdir, sizeof outdir);
    if (ef_output_mkdirs(outdir) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", outdir, strerror(errno));
    if ((rc = ef_fit_write(outdir, c, res, refpath, err))) return rc;

    if (report) ef_fit_report(report, res, R, refpath, &ref, c->fit_truth.n == 2 ? c->fit_truth.v : NULL, outdir);
    return 0;
}
