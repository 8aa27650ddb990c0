/* ef_analyze — see ef_analyze.h.  frames.csv is read row by row; a frame
 * is complete when the time changes.  Outputs are written as NAME.part and
 * renamed once all are complete. */
#include "ef_analyze.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_case.h"
#include "ef_domain.h"
#include "ef_frames.h"
#include "ef_flow.h"
#include "ef_motion.h"
#include "ef_tracks.h"
#include "ef_observe.h"
#include "ef_output.h"
#include "ef_reference.h"
#include "ef_system.h"

enum { MAXOUT = 8 };

typedef struct writer {
    const char *dir;
    int n;
    char name[MAXOUT][64];
    FILE *fp[MAXOUT];
} writer;

static FILE *open_part(void *ctx, const char *name, ef_err *err)
{
    writer *w = ctx;
    char p[EF_PATH_MAX + 80];
    snprintf(p, sizeof p, "%s/%s.part", w->dir, name);
    FILE *fp = w->n < MAXOUT ? fopen(p, "w") : NULL;
    if (!fp) {
        ef_err_set(err, EF_EIO, "%s: cannot write: %s", p, strerror(errno));
        return NULL;
    }
    snprintf(w->name[w->n], sizeof w->name[0], "%s", name);
    w->fp[w->n++] = fp;
    return fp;
}

static int finish(writer *w, int ok, ef_err *err)
{
    int rc = 0;
    char a[EF_PATH_MAX + 80], b[EF_PATH_MAX + 80];
    for (int k = 0; k < w->n; k++) {
        if (fclose(w->fp[k]) != 0) ok = 0;
        snprintf(a, sizeof a, "%s/%s.part", w->dir, w->name[k]);
        snprintf(b, sizeof b, "%s/%s", w->dir, w->name[k]);
        if (ok && rename(a, b) != 0 && !rc) rc = ef_err_set(err, EF_EIO, "%s: cannot rename", a);
        if (!ok) remove(a);
    }
    return rc;
}

static int observe(void *ctx, double t, const double *y, size_t n, ef_err *err)
{
    (void)t, (void)n, (void)err;
    ef_observe_frame(ctx, y);
    return 0;
}

/* The motion statistics of the run's frames as a camera would see them
 * at the run's frame rate ([fit] stride), in the case's flow. */
static int motion_of(ef_case *c, const char *dir, double l, double d, const ef_domain *dom, double *s, ef_err *err)
{
    char path[EF_PATH_MAX + 32];
    ef_output_frames_path(dir, c->format, path, sizeof path);
    ef_tracks tr;
    int rc = ef_tracks_read(path, &tr, err);
    if (rc) return rc;
    ef_flow *flow = ef_case_flow(c, err);
    ef_motion_def md = { flow, dom, (l * l - d * d) / (l * l + d * d), tr.dt, c->fit_stride,
                         ef_motion_region_bits(c->fit_regions), l };
    ef_motion *mo = flow ? ef_motion_create(&md, err) : NULL;
    if (!mo) rc = err->code ? err->code : EF_ENOMEM;
    else if (ef_motion_add_tracks(mo, &tr)) rc = ef_err_set(err, EF_ENOMEM, "out of memory");
    if (!rc) ef_motion_summary(mo, s);
    ef_motion_free(mo);
    ef_flow_free(flow);
    ef_tracks_free(&tr);
    return rc;
}

int ef_analyze(const char *dir, const char *reference, FILE *report, ef_err *err)
{
    char path[EF_PATH_MAX + 32];
    ef_case c;
    if (ef_case_init(&c, err)) return err->code;
    snprintf(path, sizeof path, "%s/run.failed.ini", dir);
    FILE *failed = fopen(path, "r");
    if (failed) {
        fclose(failed);
        ef_case_fini(&c);
        return ef_err_set(err, EF_EINPUT, "%s holds a failed run (run.failed.ini, frames.partial.csv): "
                          "there is no complete record to analyze", dir);
    }
    snprintf(path, sizeof path, "%s/run.ini", dir);
    int rc = ef_case_read(&c, path, err);
    ef_reference ref;
    /* the run's model and domain; the flow does not enter the observables */
    ef_sim_def def;
    ef_case_sim_def(&c, NULL, &def);
    ef_flow_def fd = { .kind = "uniform" };
    ef_flow *flow = rc ? NULL : ef_flow_create(&fd, err);
    ef_domain *dom = rc ? NULL : ef_domain_create(&def.domain, err);
    if (!rc && !dom) rc = err->code;
    if (!rc && reference) rc = ef_reference_read_in(reference, dom, &ref, err);
    const ef_model m = def.model;
    ef_system *sys = (flow && dom) ? ef_system_create(&m, flow, dom, err) : NULL;
    ef_observe *o = sys ? ef_observe_create(sys, err) : NULL;
    if (!rc && !o) rc = err->code ? err->code : EF_ENOMEM;
    if (!rc) {
        ef_output_frames_path(dir, c.format, path, sizeof path);
        rc = ef_frames_read(path, m.n, observe, o, NULL, err);
        /* frames at t = warmup + k / fps, k = 0 .. duration * fps */
        long want = lround(c.duration * c.fps) + 1;
        if (!rc && ef_observe_frames(o) != want)
            rc = ef_err_set(err, EF_EINPUT, "%s: %ld frames, but run.ini's [time] (duration %g s at %g fps) "
                            "makes %ld: the file is cut off or from another run", path, ef_observe_frames(o),
                            c.duration, c.fps, want);
    }
    double mot[EF_MOTION_NSTATS];
    if (!rc) rc = motion_of(&c, dir, m.l, m.d, dom, mot, err);
    if (!rc) {
        writer w = { dir, 0, { { 0 } }, { 0 } };
        rc = ef_observe_write(o, open_part, &w, err);
        FILE *fm = rc ? NULL : open_part(&w, "motion.csv", err);
        if (!rc && !fm) rc = err->code;
        if (fm) {
            fprintf(fm, "statistic,family,value\n");
            const unsigned regions = ef_motion_region_bits(c.fit_regions);
            char label[64];
            for (int i = 0; i < EF_MOTION_NSTATS; i++) {
                if (!(regions >> ef_motion_stat_region(i) & 1)) continue;
                ef_motion_stat_label(i, label, sizeof label);
                fprintf(fm, "%s,%s,%.9g\n", label, ef_motion_family_name(ef_motion_stat_family(i)), mot[i]);
            }
        }
        int frc = finish(&w, rc == 0, err);
        if (!rc) rc = frc;
    }
    if (!rc && report) { /* NULL: quiet */
        double h[EF_NBINS];
        size_t ns = ef_observe_histogram(o, h);
        double sigma = ef_observe_sigma(o);
        fprintf(report, "%s: %ld frames, %zu samples in the detection region, sigma = %.4f rad\n", dir,
                ef_observe_frames(o), ns, sigma);
        if (reference) {
            fprintf(report, "reference %s (%s): e = %.4f", reference, ref.format, ef_reference_hist_error(h, ref.freq));
            if (!isnan(ref.sigma))
                fprintf(report, ", sigma_ref = %.4f, e_sigma = %.4f", ref.sigma, ef_reference_sigma_error(sigma, ref.sigma));
            fputc('\n', report);
        }
        fprintf(report, "wrote histogram.csv, residence.csv, regions.csv, profile.csv (with walls), observables.ini, motion.csv\n");
    }
    ef_observe_free(o);
    ef_system_free(sys);
    ef_domain_free(dom);
    ef_flow_free(flow);
    ef_case_fini(&c);
    return rc;
}
