/* ef_observe — see ef_observe.h.  Running means and deviations are GSL's
 * (gsl_rstat), histograms gsl_histogram and gsl_histogram2d. */
#include "ef_observe.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_histogram.h>
#include <gsl/gsl_histogram2d.h>
#include <gsl/gsl_rstat.h>

#include "ef_domain.h"

enum { R_ALL, R_UPPER, R_LOWER, R_WALL, NREG };
static const char *const region_names[NREG] = { "all", "upper_channel", "lower_channel",
                                                "near_walls" };

#define CELL 0.25 /* residence cell, cm */

struct ef_observe {
    ef_system *sys;
    const ef_domain *dom;
    int channel;
    double divide;           /* channel: the divider's centre line y, upper above */
    double l;
    gsl_histogram *hist;     /* degrees, [0, 180) */
    gsl_rstat_workspace *theta;
    gsl_histogram2d *res;    /* NULL for an unbounded domain */
    gsl_rstat_workspace *speed[NREG], *th[NREG], *order[NREG];
    long frames;
    double pair_contacts, wall_contacts, detected;
};

int ef_observe_angle_bin(double theta)
{
    double t = fmod(theta, M_PI);
    if (t < 0) t += M_PI;
    /* t in bin widths; within 1e-9 of an edge (1e-8 degrees, far below any
     * camera's resolution) it counts in the bin that starts there, so that
     * 150 degrees, read in degrees or as the double nearest 15 pi/18, and
     * that angle plus pi (whose fmod rounds below the edge) land in bin 15 */
    double u = t / (M_PI / EF_NBINS), r = nearbyint(u);
    int b = (int)(fabs(u - r) < 1e-9 ? r : floor(u));
    return b < 0 ? 0 : b % EF_NBINS;
}

/* theta mod pi in [0, pi) */
static double mod_pi(double theta)
{
    double t = fmod(theta, M_PI);
    if (t < 0) t += M_PI;
    return t >= M_PI ? 0.0 : t;
}

void ef_observe_free(ef_observe *o)
{
    if (!o) return;
    if (o->hist) gsl_histogram_free(o->hist);
    if (o->res) gsl_histogram2d_free(o->res);
    if (o->theta) gsl_rstat_free(o->theta);
    for (int r = 0; r < NREG; r++) {
        if (o->speed[r]) gsl_rstat_free(o->speed[r]);
        if (o->th[r]) gsl_rstat_free(o->th[r]);
        if (o->order[r]) gsl_rstat_free(o->order[r]);
    }
    free(o);
}

ef_observe *ef_observe_create(ef_system *sys, ef_err *err)
{
    ef_observe *o = calloc(1, sizeof *o);
    if (!o) goto nomem;
    o->sys = sys;
    o->dom = ef_system_domain(sys);
    o->channel = !strcmp(ef_domain_kind(o->dom), "channel");
    o->divide = 0.5 * (ef_domain_channel_geometry()->div_y0 + ef_domain_channel_geometry()->div_y1);
    o->l = ef_system_model(sys)->l;
    if (!(o->hist = gsl_histogram_alloc(EF_NBINS))) goto nomem;
    gsl_histogram_set_ranges_uniform(o->hist, 0.0, 180.0);
    if (!(o->theta = gsl_rstat_alloc())) goto nomem;
    for (int r = 0; r < NREG; r++)
        if (!(o->speed[r] = gsl_rstat_alloc()) || !(o->th[r] = gsl_rstat_alloc())
            || !(o->order[r] = gsl_rstat_alloc()))
            goto nomem;
    double box[4];
    if (ef_domain_bounds(o->dom, box)) {
        size_t nx = (size_t)ceil((box[1] - box[0]) / CELL - 1e-9);
        size_t ny = (size_t)ceil((box[3] - box[2]) / CELL - 1e-9);
        if (!(o->res = gsl_histogram2d_alloc(nx, ny))) goto nomem;
        gsl_histogram2d_set_ranges_uniform(o->res, box[0], box[0] + (double)nx * CELL, box[2],
                                           box[2] + (double)ny * CELL);
    }
    return o;
nomem:
    ef_observe_free(o);
    ef_err_set(err, EF_ENOMEM, "out of memory for the observables");
    return NULL;
}

/* distance from (x, y) to the nearest wall segment */
static double wall_distance(const ef_domain *dom, double x, double y)
{
    const ef_domain_segment *w;
    size_t n = ef_domain_walls(dom, &w);
    double best = INFINITY;
    for (size_t k = 0; k < n; k++) {
        double dx = w[k].x1 - w[k].x0, dy = w[k].y1 - w[k].y0;
        double t = ((x - w[k].x0) * dx + (y - w[k].y0) * dy) / (dx * dx + dy * dy);
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        best = fmin(best, hypot(x - w[k].x0 - t * dx, y - w[k].y0 - t * dy));
    }
    return best;
}

static void add_region(ef_observe *o, int r, double speed, double t, double c2)
{
    gsl_rstat_add(speed, o->speed[r]);
    gsl_rstat_add(t, o->th[r]);
    gsl_rstat_add(c2, o->order[r]);
}

void ef_observe_frame(ef_observe *o, const double *y)
{
    const size_t n = ef_system_model(o->sys)->n;
    size_t wall = 0;
    o->pair_contacts += (double)ef_system_contacts(o->sys, y, &wall);
    o->wall_contacts += (double)wall;
    o->frames++;
    for (size_t i = 0; i < n; i++) {
        const double *p = y + EF_NSTATE * i;
        double x = p[0], yy = p[1]; /* in the periodic cell, if any */
        ef_domain_wrap(o->dom, &x, &yy, NULL);
        if (o->res) gsl_histogram2d_increment(o->res, x, yy);
        if (!ef_domain_in_detection(o->dom, x, yy)) continue;
        o->detected += 1;
        double t = mod_pi(p[4]);
        /* bin by ef_observe_angle_bin, the one rule for edges (readers use it too) */
        gsl_histogram_increment(o->hist, 10.0 * ef_observe_angle_bin(p[4]) + 5.0);
        gsl_rstat_add(t, o->theta);
        double speed = hypot(p[2], p[3]), c2 = cos(2.0 * p[4]);
        add_region(o, R_ALL, speed, t, c2);
        if (o->channel) add_region(o, p[1] > o->divide ? R_UPPER : R_LOWER, speed, t, c2);
        if (wall_distance(o->dom, x, yy) < o->l) add_region(o, R_WALL, speed, t, c2);
    }
}

size_t ef_observe_histogram(const ef_observe *o, double count[EF_NBINS])
{
    double s = 0;
    for (int b = 0; b < EF_NBINS; b++) s += count[b] = gsl_histogram_get(o->hist, (size_t)b);
    return (size_t)s;
}

double ef_observe_sigma(const ef_observe *o) { return gsl_rstat_sd(o->theta); }
double ef_observe_theta_mean(const ef_observe *o) { return gsl_rstat_mean(o->theta); }
long ef_observe_frames(const ef_observe *o) { return o->frames; }

int ef_observe_write(const ef_observe *o, FILE *(*open)(void *, const char *, ef_err *),
                     void *ctx, ef_err *err)
{
    double count[EF_NBINS];
    size_t total = ef_observe_histogram(o, count);
    FILE *fp = open(ctx, "histogram.csv", err);
    if (!fp) return err->code;
    fputs("bin_lo_deg,bin_hi_deg,count,frequency\n", fp);
    for (int b = 0; b < EF_NBINS; b++)
        fprintf(fp, "%d,%d,%.0f,%.9g\n", 10 * b, 10 * b + 10, count[b],
                total ? count[b] / (double)total : 0.0);

    if (o->res) {
        if (!(fp = open(ctx, "residence.csv", err))) return err->code;
        fputs("x_lo,x_hi,y_lo,y_hi,count,fraction\n", fp);
        double sum = gsl_histogram2d_sum(o->res);
        for (size_t i = 0; i < gsl_histogram2d_nx(o->res); i++)
            for (size_t j = 0; j < gsl_histogram2d_ny(o->res); j++) {
                double xl, xu, yl, yu, c = gsl_histogram2d_get(o->res, i, j);
                gsl_histogram2d_get_xrange(o->res, i, &xl, &xu);
                gsl_histogram2d_get_yrange(o->res, j, &yl, &yu);
                fprintf(fp, "%.6g,%.6g,%.6g,%.6g,%.0f,%.9g\n", xl, xu, yl, yu, c,
                        sum > 0 ? c / sum : 0.0);
            }
    }

    if (!(fp = open(ctx, "regions.csv", err))) return err->code;
    fputs("region,samples,speed_mean,speed_sd,sigma,order_cos2theta\n", fp);
    for (int r = 0; r < NREG; r++) {
        if (!o->channel && (r == R_UPPER || r == R_LOWER)) continue;
        size_t ns = gsl_rstat_n(o->speed[r]);
        fprintf(fp, "%s,%zu,%.9g,%.9g,%.9g,%.9g\n", region_names[r], ns,
                ns ? gsl_rstat_mean(o->speed[r]) : NAN, ns > 1 ? gsl_rstat_sd(o->speed[r]) : NAN,
                ns > 1 ? gsl_rstat_sd(o->th[r]) : NAN, ns ? gsl_rstat_mean(o->order[r]) : NAN);
    }

    if (!(fp = open(ctx, "observables.ini", err))) return err->code;
    double fr = o->frames ? (double)o->frames : 1.0;
    fprintf(fp, "[observables]\nframes = %ld\nsamples = %zu\nsigma = %.9g\n"
                "detected_per_frame = %.6g\npair_contacts_per_frame = %.6g\n"
                "wall_contacts_per_frame = %.6g\n",
            o->frames, total, total > 1 ? ef_observe_sigma(o) : NAN, o->detected / fr,
            o->pair_contacts / fr, o->wall_contacts / fr);
    return 0;
}
