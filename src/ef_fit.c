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
#include <stddef.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_fit_refine.h"
#include "ef_fit_report.h"
#include "ef_fit_motion.h"
#include "ef_fit_stats.h"
#include "ef_flow.h"
#include "ef_motion.h"
#include "ef_observe.h"
#include "ef_mpi.h"
#include "ef_output.h"
#include "ef_pool.h"
#include "ef_reference.h"
#include "ef_rng.h"
#include "ef_sim.h"
#include "ef_tracks.h"

/* The parameters a fit may vary: a [fit] list and the model field it sets. */
typedef struct axis_def {
    const char *name;
    size_t list, field; /* offsets in ef_case and ef_model */
} axis_def;

static const axis_def axes[] = {
    { "gammabar", offsetof(ef_case, fit_gammabar), offsetof(ef_model, gammabar) },
    { "B", offsetof(ef_case, fit_B), offsetof(ef_model, B) },
    { "gamma", offsetof(ef_case, fit_gamma), offsetof(ef_model, gamma) },
    { "A", offsetof(ef_case, fit_A), offsetof(ef_model, A) },
    { "eps0", offsetof(ef_case, fit_eps0), offsetof(ef_model, eps0) },
};
enum { NAXES = sizeof axes / sizeof axes[0] };

static const ef_case_list *axis_list(const ef_case *c, int a)
{
    return (const ef_case_list *)((const char *)c + axes[a].list);
}

typedef struct job {
    const ef_sim_def *base;  /* the case's simulation; the axes and the seed vary */
    const ef_reference *ref;
    int naxes, which[EF_SYNLIK_MAXAXES];      /* free axes: axes[which[a]] */
    const ef_synlik_grid *g;                  /* their values; NULL: one point, `at` */
    const int *pts;                           /* NULL, or the grid points to run (task t: pts[t / R]) */
    int r0;                                   /* the first replica's index (its seed's) */
    const double *at;
    int R, ntasks;
    ef_fit_run *out;
    const ef_motion_def *md;                  /* NULL: no motion statistics */
    double position_error, angle_error;       /* the simulated camera's (cm, rad) */
    int every;                                /* frames of the run per film frame */
    double *mot;                              /* ntasks x EF_MOTION_NSTATS */
    int *mok;
} job;

/* The motion statistics of one run's frames (buf: nf frames of 6 n), seen
 * through the simulated camera (its own stream of the replica's seed:
 * particle i's frames in turn, so the same seed gives the same noise). */
static int run_motion(const job *j, double *buf, long nf, size_t n, unsigned long long seed, double *s)
{
    ef_err err = { 0 };
    ef_motion *m = ef_motion_create(j->md, &err);
    int rc = m ? 0 : -1;
    if (!rc && (j->position_error > 0 || j->angle_error > 0)) {
        gsl_rng *r = ef_rng_stream(seed, EF_STREAM_CAMERA);
        if (!r) rc = -1;
        for (size_t i = 0; i < n && r; i++)
            ef_motion_camera_error(nf, buf + 6 * i, buf + 6 * i + 1, buf + 6 * i + 4, 6 * n, j->position_error,
                                   j->angle_error, r);
        gsl_rng_free(r);
    }
    for (size_t i = 0; i < n && !rc; i++)
        rc = ef_motion_add(m, nf, buf + 6 * i, buf + 6 * i + 1, buf + 6 * i + 4, 6 * n);
    if (!rc) ef_motion_summary(m, s);
    ef_motion_free(m);
    return rc;
}

/* One replica of one grid point: observe the run, compare. */
static void run_task(void *ctx, int t)
{
    job *j = ctx;
    int point = j->pts ? j->pts[t / j->R] : t / j->R, r = j->r0 + t % j->R;
    ef_fit_run *o = &j->out[t];
    ef_sim_def def = *j->base;
    for (int a = 0; a < j->naxes; a++) {
        double v = j->g ? j->g->v[a][ef_synlik_index(j->g, point, a)] : j->at[a];
        *(double *)((char *)&def.model + axes[j->which[a]].field) = v;
    }
    def.seed = ef_rng_derive(j->base->seed, (unsigned long long)r);
    ef_err err = { 0 };
    ef_sim *sim = ef_sim_create(&def, &err);
    ef_observe *obs = sim ? ef_observe_create(ef_sim_system(sim), &err) : NULL;
    int rc = obs ? 0 : -1;
    const size_t n = def.model.n;
    const long frames = lround(def.duration * def.fps) + 1;
    double *buf = j->md ? malloc((size_t)frames * 6 * n * sizeof *buf) : NULL;
    if (j->md && !buf) rc = -1, snprintf(err.msg, sizeof err.msg, "out of memory for the run's frames");
    long nf = 0, f = 0;
    double t_, hist[EF_NBINS];
    const double *y, *om;
    while (!rc && (rc = ef_sim_next(sim, &t_, &y, &om, &err)) == 0) {
        ef_observe_frame(obs, y);
        if (buf && f++ % j->every == 0 && nf < frames) memcpy(buf + (size_t)nf++ * 6 * n, y, 6 * n * sizeof *y);
    }
    if (rc == 1 && ef_observe_histogram(obs, hist) > 0) {
        o->ok = 1;
        memcpy(o->hist, hist, sizeof hist);
        o->e = ef_reference_hist_error(hist, j->ref->freq);
        o->sigma = ef_observe_sigma(obs);
        o->mean = ef_observe_theta_mean(obs);
        o->n = ef_observe_histogram(obs, hist);
        if (buf) j->mok[t] = !run_motion(j, buf, nf, n, def.seed, j->mot + (size_t)t * EF_MOTION_NSTATS);
    } else {
        snprintf(o->msg, sizeof o->msg, "%.190s", rc == 1 ? "no samples in the detection region" : err.msg);
    }
    free(buf);
    ef_observe_free(obs);
    ef_sim_free(sim);
}

/* task t's results as bytes, for the ranks that did not run it */
static size_t result_size(const job *j) { return sizeof *j->out + (j->md ? EF_MOTION_NSTATS * sizeof *j->mot + sizeof *j->mok : 0); }

static void put_result(void *ctx, int t, void *bytes)
{
    const job *j = ctx;
    unsigned char *b = bytes;
    memcpy(b, &j->out[t], sizeof *j->out);
    if (!j->md) return;
    memcpy(b + sizeof *j->out, j->mot + (size_t)t * EF_MOTION_NSTATS, EF_MOTION_NSTATS * sizeof *j->mot);
    memcpy(b + sizeof *j->out + EF_MOTION_NSTATS * sizeof *j->mot, &j->mok[t], sizeof *j->mok);
}

static void get_result(void *ctx, int t, const void *bytes)
{
    job *j = ctx;
    const unsigned char *b = bytes;
    memcpy(&j->out[t], b, sizeof *j->out);
    if (!j->md) return;
    memcpy(j->mot + (size_t)t * EF_MOTION_NSTATS, b + sizeof *j->out, EF_MOTION_NSTATS * sizeof *j->mot);
    memcpy(&j->mok[t], b + sizeof *j->out + EF_MOTION_NSTATS * sizeof *j->mot, sizeof *j->mok);
}

/* Every task of j on `threads` threads (0: one per online core), and over
 * the MPI ranks if there are several (ef_mpi): every rank ends with every
 * task's result.  A rank that cannot share them fails every task it did
 * not run, loudly. */
static void run_job(job *j, int threads, int tty)
{
    const ef_mpi_job mj = { j->ntasks, threads, run_task, result_size(j), put_result, get_result, j,
                            tty ? "fit" : NULL };
    char why[256] = "";
    if (ef_mpi_tasks(&mj, why, sizeof why) != 0)
        for (int t = 0; t < j->ntasks; t++) j->out[t].ok = 0, snprintf(j->out[t].msg, sizeof j->out[t].msg, "%.190s", why);
}

/* The reference's motion statistics: its tracks read, every film checked
 * to hold frames in the detection region, the statistics pooled. */
static int reference_motion(const char *path, const ef_motion_def *md0, ef_fit_result *res, double *seconds,
                            int *films, ef_err *err)
{
    ef_tracks tr;
    int rc = ef_tracks_read(path, &tr, err);
    if (rc) return rc;
    ef_motion_def md = *md0;
    md.dt = tr.dt;
    res->film_dt = tr.dt, *seconds = tr.seconds, *films = tr.films;
    ef_motion *m = ef_motion_create(&md, err);
    if (!m) rc = err->code;
    for (int f = 0; f < tr.films && !rc; f++) {
        size_t inside = 0;
        for (size_t k = 0; k < tr.ntracks; k++) {
            const ef_tracks_track *t = &tr.track[k];
            for (long q = 0; q < t->n && t->film == f && !inside; q++) {
                double x = t->x[q], y = t->y[q];
                if (!isfinite(t->theta[q])) continue;
                ef_domain_wrap(md.dom, &x, &y, NULL);
                inside += (size_t)ef_domain_in_detection(md.dom, x, y);
            }
        }
        if (!inside)
            rc = ef_err_set(err, EF_EINPUT, "%s: film %d (in order of appearance) has no track point in the detection "
                            "region", path, f + 1);
    }
    if (!rc && ef_motion_add_tracks(m, &tr)) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    if (!rc) ef_motion_summary(m, res->mot_ref);
    ef_motion_free(m);
    ef_tracks_free(&tr);
    return rc;
}

/* [fit] observables into the family flags */
static void observables(const ef_case *c, int *fam)
{
    char buf[sizeof c->fit_observables], *save = NULL;
    snprintf(buf, sizeof buf, "%s", c->fit_observables);
    memset(fam, 0, EF_MOTION_NFAMILIES * sizeof *fam);
    for (char *t = strtok_r(buf, ", ", &save); t; t = strtok_r(NULL, ", ", &save))
        if (!strcmp(t, "all"))
            for (int f = 0; f < EF_MOTION_NFAMILIES; f++) fam[f] = 1;
        else if (ef_motion_family(t) >= 0)
            fam[ef_motion_family(t)] = 1;
}

void ef_fit_result_free(ef_fit_result *res)
{
    free(res->p);
    free(res->mot_best), free(res->mok_best);
    ef_synlik_free(&res->sl);
    res->p = NULL;
    res->mot_best = NULL, res->mok_best = NULL;
}

/* The paper's histogram fit over the runs j->out: ranking, refinement and
 * its check (at the refined gammabar, B). */
static void histogram_fit(ef_fit_result *res, const ef_case *c, job *j, const ef_reference *ref, double kref,
                          const ef_fit_opts *o, int tty)
{
    const int ng = res->ng, nb = res->nb, R = j->R;
    for (int k = 0; k < ng * nb; k++) res->p[k].gammabar = c->fit_gammabar.v[k / nb], res->p[k].B = c->fit_B.v[k % nb];
    ef_fit_summarise(res, j->out, R, ref);
    if (res->best >= 0) ef_fit_refine(res, j->out, R, ref->freq, c->fit_gammabar.v, c->fit_B.v, kref);
    if (res->refined && !(c->reference_runs > 0) && ref->runs > 0) res->ref_runs_how = "from the reference's '# runs'";
    else if (res->refined && !(c->reference_runs > 0) && ref->seconds > 0) res->ref_runs_how = "from the film's length";
    if (!res->refined) return;
    /* the check: R replicas at the refined point, on the same seeds; a
     * surrogate that misleads shows as a worse fit than the best point's */
    ef_fit_run *check = calloc((size_t)R, sizeof *check);
    if (!check) return;
    double at[EF_SYNLIK_MAXAXES];
    for (int a = 0; a < j->naxes; a++) at[a] = j->which[a] == 0 ? res->gb_hat : res->B_hat;
    job jc = *j;
    jc.g = NULL, jc.at = at, jc.ntasks = R, jc.out = check, jc.md = NULL;
    run_job(&jc, o->threads, tty);
    res->check.gammabar = res->gb_hat, res->check.B = res->B_hat;
    ef_fit_point_stats(&res->check, check, R, ref, ng * nb);
    double se = ef_fit_paired_se(j->out + res->best * R, check, R, ref->freq, 7000u);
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
    free(check);
}

/* The second stage: `extra` more replicas (seeds R, R + 1, ...) at the
 * points of the block around the first stage's best point, into the
 * statistics of R + extra replicas a point (*S2, *ok2; 0 elsewhere). */
static int second_stage(ef_fit_result *res, job *j, int extra, const ef_fit_opts *o, int tty, double **S2, int **ok2)
{
    const int R = j->R, R2 = R + extra, P = ef_synlik_points(&res->grid);
    int *pts = malloc((size_t)P * sizeof *pts);
    *S2 = calloc((size_t)P * R2 * EF_MOTION_NSTATS, sizeof **S2);
    *ok2 = calloc((size_t)P * R2, sizeof **ok2);
    const int np = pts ? ef_synlik_block(&res->grid, res->sl.refined ? res->sl.centre : res->sl.best, pts) : 0;
    ef_fit_run *out = calloc((size_t)np * extra, sizeof *out);
    double *mot = calloc((size_t)np * extra * EF_MOTION_NSTATS, sizeof *mot);
    int *mok = calloc((size_t)np * extra, sizeof *mok), rc = -1;
    if (pts && *S2 && *ok2 && out && mot && mok) {
        for (int k = 0; k < P; k++) {
            memcpy(*S2 + (size_t)k * R2 * EF_MOTION_NSTATS, j->mot + (size_t)k * R * EF_MOTION_NSTATS,
                   (size_t)R * EF_MOTION_NSTATS * sizeof **S2);
            memcpy(*ok2 + (size_t)k * R2, j->mok + (size_t)k * R, (size_t)R * sizeof **ok2);
        }
        job je = *j;
        je.pts = pts, je.r0 = R, je.R = extra, je.ntasks = np * extra, je.out = out, je.mot = mot, je.mok = mok;
        run_job(&je, o->threads, tty);
        for (int p = 0; p < np; p++) {
            memcpy(*S2 + ((size_t)pts[p] * R2 + R) * EF_MOTION_NSTATS, mot + (size_t)p * extra * EF_MOTION_NSTATS,
                   (size_t)extra * EF_MOTION_NSTATS * sizeof **S2);
            memcpy(*ok2 + (size_t)pts[p] * R2 + R, mok + (size_t)p * extra, (size_t)extra * sizeof **ok2);
            for (int r = 0; r < extra; r++) res->failed += !out[p * extra + r].ok;
        }
        res->extra_runs = np * extra;
        rc = 0;
    }
    free(pts), free(out), free(mot), free(mok);
    return rc;
}

/* The motion fit over the runs' statistics j->mot (and a second stage's),
 * and its check. */
static void motion_fit(ef_fit_result *res, job *j, double kref, int extra, const ef_fit_opts *o, int tty)
{
    const int R = j->R;
    char msg[200];
    if (ef_synlik_fit(&res->grid, R, R, j->mot, j->mok, res->mot_ref, kref, res->families, &res->sl, msg, sizeof msg)) {
        snprintf(res->motion_note, sizeof res->motion_note, "%s", msg);
        return;
    }
    double *S2 = NULL;
    int *ok2 = NULL;
    if (extra > 0) {
        res->first_best = res->sl.best;
        if (second_stage(res, j, extra, o, tty, &S2, &ok2)) {
            snprintf(res->motion_note, sizeof res->motion_note, "out of memory for the second stage");
            free(S2), free(ok2);
            return;
        }
        ef_synlik_free(&res->sl);
        int rc = ef_synlik_fit(&res->grid, R + extra, R, S2, ok2, res->mot_ref, kref, res->families, &res->sl, msg,
                               sizeof msg);
        free(S2), free(ok2);
        if (rc) {
            snprintf(res->motion_note, sizeof res->motion_note, "%s", msg);
            return;
        }
    }
    res->motion = 1;
    res->mot_best = malloc((size_t)R * EF_MOTION_NSTATS * sizeof *res->mot_best);
    res->mok_best = malloc((size_t)R * sizeof *res->mok_best);
    if (res->mot_best && res->mok_best) {
        memcpy(res->mot_best, j->mot + (size_t)res->sl.best * R * EF_MOTION_NSTATS,
               (size_t)R * EF_MOTION_NSTATS * sizeof *res->mot_best);
        memcpy(res->mok_best, j->mok + (size_t)res->sl.best * R, (size_t)R * sizeof *res->mok_best);
    }
    if (!res->sl.refined) return;
    double at[EF_SYNLIK_MAXAXES];
    for (int a = 0; a < j->naxes; a++) at[a] = res->sl.axis[a].hat;
    ef_fit_run *check = calloc((size_t)R, sizeof *check);
    double *mot = calloc((size_t)R * EF_MOTION_NSTATS, sizeof *mot);
    int *mok = calloc((size_t)R, sizeof *mok);
    if (check && mot && mok && res->mot_best && res->mok_best) {
        job jc = *j;
        jc.g = NULL, jc.at = at, jc.ntasks = R, jc.out = check, jc.mot = mot, jc.mok = mok;
        run_job(&jc, o->threads, tty);
        for (int r = 0; r < R; r++) res->check_failed += !mok[r];
        ef_synlik_check(&res->sl, &res->grid, R, mot, mok, res->mot_best, res->mok_best, res->mot_ref);
    }
    free(check), free(mot), free(mok);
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
    /* the free axes (2 or more values), in the table's order */
    job j = { .R = c->replicas, .every = 1 };
    int histogram = 1;
    /* [fit] truth lists a value for every axis list given (n >= 1), in the table's order */
    for (int a = 0, t = 0; a < NAXES; t += axis_list(c, a)->n > 0, a++)
        if (axis_list(c, a)->n >= 2) {
            histogram &= a < 2;
            res->grid.n[j.naxes] = axis_list(c, a)->n, res->grid.v[j.naxes] = axis_list(c, a)->v;
            res->grid.name[j.naxes] = axes[a].name;
            res->truth[j.naxes] = t < c->fit_truth.n ? c->fit_truth.v[t] : NAN;
            j.which[j.naxes++] = a;
        }
    res->grid.naxes = j.naxes;
    ef_reference ref;
    ef_sim_def shape;
    ef_case_sim_def(c, NULL, &shape);
    ef_domain *dom = ef_domain_create(&shape.domain, err);
    if (!dom) return err->code;
    rc = ef_reference_read_in(refpath, dom, &ref, err);
    /* a track (or a run's particle id) column: the motion fit's reference */
    const int tracks = !rc && !strcmp(ref.format, "camera tracks");
    if (!rc && !histogram && !tracks)
        rc = ef_err_set(err, EF_EINPUT, "%s: fitting gamma, A or eps0 needs the motion statistics of a tracks "
                        "reference (tracks.csv of 'ellipflow track', or a run's frames.csv)", refpath);
    ef_flow *flow = rc ? NULL : ef_case_flow(c, err);
    if (!rc && !flow) rc = err->code;
    if (rc) {
        ef_domain_free(dom);
        return rc;
    }
    if (c->step_warning[0] && !o->quiet && ef_mpi_rank() == 0) fprintf(stderr, "ellipflow: warning: %s\n", c->step_warning);
    ef_sim_def base;
    ef_case_sim_def(c, flow, &base);
    for (int a = 0; a < NAXES; a++) /* a single value fixes its parameter */
        if (axis_list(c, a)->n == 1) *(double *)((char *)&base.model + axes[a].field) = axis_list(c, a)->v[0];
    const double l = base.model.l, d = base.model.d;
    ef_motion_def md = { flow, dom, (l * l - d * d) / (l * l + d * d), 1 / c->fps, c->fit_stride,
                         ef_motion_region_bits(c->fit_regions), l };
    res->regions = md.regions;
    double seconds = ref.seconds;
    int films = ref.films;
    observables(c, res->families);
    if (!rc && tracks && !(rc = reference_motion(refpath, &md, res, &seconds, &films, err))) {
        /* the runs sampled at the film's frame rate */
        double q = res->film_dt * c->fps;
        j.every = (int)lround(q);
        if (j.every < 1 || fabs(q - j.every) > 1e-6 * q)
            rc = ef_err_set(err, EF_EINPUT, "%s: the film's frame interval %.9g s is not a whole multiple of the "
                            "case's 1 / fps = %.9g s ([time] fps)", refpath, res->film_dt, 1 / c->fps);
        md.dt = res->film_dt;
        if (!rc && !j.naxes)
            snprintf(res->motion_note, sizeof res->motion_note, "no [fit] axis has 2 or more values");
    } else if (!tracks)
        snprintf(res->motion_note, sizeof res->motion_note, "the reference (%s) has no tracks: only the histogram "
                 "observable is available", ref.format);
    const int motion = !rc && tracks && j.naxes > 0;
    const int P = ef_synlik_points(&res->grid), R = c->replicas;
    j.base = &base, j.ref = &ref, j.g = &res->grid, j.ntasks = P * R, j.md = motion ? &md : NULL;
    j.position_error = c->fit_position_error, j.angle_error = c->fit_angle_error * M_PI / 180;
    j.out = rc ? NULL : calloc((size_t)j.ntasks, sizeof *j.out);
    j.mot = motion ? calloc((size_t)j.ntasks * EF_MOTION_NSTATS, sizeof *j.mot) : NULL;
    j.mok = motion ? calloc((size_t)j.ntasks, sizeof *j.mok) : NULL;
    res->histogram = histogram;
    res->ng = histogram ? c->fit_gammabar.n : 0, res->nb = histogram ? c->fit_B.n : 0, res->ref_sigma = ref.sigma;
    res->p = histogram ? calloc((size_t)(res->ng * res->nb), sizeof *res->p) : NULL;
    if (!rc && (!j.out || (motion && (!j.mot || !j.mok)) || (histogram && !res->p)))
        rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    /* the reference's worth in runs: the case's, else the file's, else a film's seconds in runs */
    const double kref = c->reference_runs > 0 ? c->reference_runs
                      : ref.runs > 0 ? ref.runs
                      : seconds > 0 ? seconds / c->duration : 0;
    const int tty = !o->quiet && isatty(fileno(stderr)) && ef_mpi_size() == 1;
    if (!rc) {
        run_job(&j, o->threads, tty);
        res->best = -1;
        if (histogram) histogram_fit(res, c, &j, &ref, kref, o, tty);
        if (motion) motion_fit(res, &j, kref > 0 ? kref : 1, c->fit_refine_replicas, o, tty);
        for (int k = 0; k < P * R; k++) res->failed += !j.out[k].ok;
        res->failed += res->check.failed;
    }
    free(j.out), free(j.mot), free(j.mok);
    ef_flow_free(flow);
    ef_domain_free(dom);
    if (rc) return rc;
    if (histogram && res->best < 0)
        return ef_err_set(err, EF_ESOLVER, "every run of the fit failed: %s", res->p[0].failure);
    if (!histogram && !res->motion)
        return ef_err_set(err, EF_EINPUT, "%s: the motion fit found no estimate: %s", refpath, res->motion_note);

    if (ef_mpi_rank() != 0) return 0; /* every rank fitted the same; rank 0 writes it */
    ef_case_outdir(c, o->outdir, outdir, sizeof outdir);
    if (ef_output_mkdirs(outdir) != 0)
        return ef_err_set(err, EF_EIO, "%s: cannot create the output directory: %s", outdir, strerror(errno));
    if ((rc = ef_fit_write(outdir, c, res, refpath, err))) return rc;
    const double *truth = c->fit_truth.n >= 2 ? c->fit_truth.v : NULL;
    if (report && histogram) ef_fit_report(report, res, R, refpath, &ref, truth, outdir);
    if (report) ef_fit_motion_report(report, res, c, R, outdir);
    return 0;
}
