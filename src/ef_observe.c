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

#define CELL EF_RESIDENCE_CELL

/* The profile across the flow: bands of distance from the nearest wall, l/4
 * wide (at most MAXBAND), out to the largest distance in the detection
 * region.  Each band's area is counted on a grid of the bounding box (at
 * most 4e6 points), so its density can be set against a uniform one. */
enum { MAXBAND = 200 };
#define AREA_POINTS 4e6

typedef struct band {
    gsl_rstat_workspace *speed, *order, *th;
} band;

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
    double band_w;           /* profile band width, cm; 0: no walls, no profile */
    double box[4];           /* the domain's bounding box (with bands) */
    size_t nband;
    band *bands;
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
    for (size_t b = 0; o->bands && b < o->nband; b++) {
        if (o->bands[b].speed) gsl_rstat_free(o->bands[b].speed);
        if (o->bands[b].order) gsl_rstat_free(o->bands[b].order);
        if (o->bands[b].th) gsl_rstat_free(o->bands[b].th);
    }
    free(o->bands);
    free(o);
}

/* the profile's bands (detection region, walls present): the largest
 * distance from a wall on a coarse grid (40,000 points: a sample beyond
 * it counts in the last band) */
static int make_bands(ef_observe *o, const double box[4])
{
    const ef_domain_segment *w;
    if (ef_domain_walls(o->dom, &w) == 0) return 0;
    const double W = box[1] - box[0], H = box[3] - box[2];
    const double h = fmax(fmin(W, H) / 100, sqrt(W * H / 40000));
    const size_t nx = (size_t)ceil(W / h), ny = (size_t)ceil(H / h);
    double dmax = 0;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            double x = box[0] + (i + 0.5) * W / (double)nx, y = box[2] + (j + 0.5) * H / (double)ny;
            if (ef_domain_in_detection(o->dom, x, y)) dmax = fmax(dmax, ef_domain_wall_distance(o->dom, x, y, NULL));
        }
    if (!(dmax > 0)) return 0;
    memcpy(o->box, box, sizeof o->box);
    o->band_w = fmax(0.25 * o->l, dmax / MAXBAND);
    o->nband = (size_t)ceil(dmax / o->band_w - 1e-9);
    if (!(o->bands = calloc(o->nband, sizeof *o->bands))) return -1;
    for (size_t b = 0; b < o->nband; b++)
        if (!(o->bands[b].speed = gsl_rstat_alloc()) || !(o->bands[b].order = gsl_rstat_alloc())
            || !(o->bands[b].th = gsl_rstat_alloc()))
            return -1;
    return 0;
}

/* Each band's area, once (the fit's replicas never ask): cell centres of
 * a grid of squares from the box's corner, a whole number of them to a
 * band, at most about AREA_POINTS; a wall along the box's edge then
 * splits no cell between two bands.  Returns the largest distance seen. */
static double band_areas(const ef_observe *o, double *area)
{
    double dmax = 0;
    const double *box = o->box, W = box[1] - box[0], H = box[3] - box[2];
    const double h0 = fmax(fmin(W, H) / 400, sqrt(W * H / AREA_POINTS));
    const double h = o->band_w / ceil(o->band_w / h0);
    const size_t nx = (size_t)ceil(W / h - 1e-9), ny = (size_t)ceil(H / h - 1e-9);
    for (size_t b = 0; b < o->nband; b++) area[b] = 0;
    for (size_t j = 0; j < ny; j++)
        for (size_t i = 0; i < nx; i++) {
            double x = box[0] + (i + 0.5) * h, y = box[2] + (j + 0.5) * h;
            if (!ef_domain_in_detection(o->dom, x, y)) continue;
            double dist = ef_domain_wall_distance(o->dom, x, y, NULL);
            size_t b = (size_t)(dist / o->band_w);
            area[b < o->nband ? b : o->nband - 1] += h * h;
            dmax = fmax(dmax, dist);
        }
    return dmax; /* the last band reaches it */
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
        if (make_bands(o, box)) goto nomem;
    }
    return o;
nomem:
    ef_observe_free(o);
    ef_err_set(err, EF_ENOMEM, "out of memory for the observables");
    return NULL;
}

static void add_region(ef_observe *o, int r, double speed, double t, double c2)
{
    gsl_rstat_add(speed, o->speed[r]);
    gsl_rstat_add(t, o->th[r]);
    gsl_rstat_add(c2, o->order[r]);
}

void ef_observe_frame(ef_observe *o, const double *y)
{
    size_t wall = 0, pairs = ef_system_contacts(o->sys, y, &wall);
    ef_observe_frame_contacts(o, y, pairs, wall);
}

void ef_observe_frame_contacts(ef_observe *o, const double *y, size_t pairs, size_t wall)
{
    const size_t n = ef_system_model(o->sys)->n;
    o->pair_contacts += (double)pairs;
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
        double dir = 0, dist = ef_domain_wall_distance(o->dom, x, yy, &dir); /* INFINITY without walls */
        if (dist < o->l) add_region(o, R_WALL, speed, t, c2);
        if (o->nband) {
            size_t b = (size_t)(dist / o->band_w);
            band *bd = &o->bands[b < o->nband ? b : o->nband - 1];
            gsl_rstat_add(speed, bd->speed);
            gsl_rstat_add(cos(2.0 * (p[4] - dir)), bd->order);
            gsl_rstat_add(t, bd->th);
        }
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

    if (o->nband) {
        if (!(fp = open(ctx, "profile.csv", err))) return err->code;
        fputs("dist_lo,dist_hi,area,samples,density,speed_mean,speed_sd,order_wall,sigma\n", fp);
        double *ba = malloc(o->nband * sizeof *ba), area = 0;
        if (!ba) return ef_err_set(err, EF_ENOMEM, "out of memory for the profile");
        double dmax = band_areas(o, ba);
        for (size_t b = 0; b < o->nband; b++) area += ba[b];
        for (size_t b = 0; b < o->nband; b++) {
            const band *bd = &o->bands[b];
            size_t ns = gsl_rstat_n(bd->speed);
            double dens = total && ba[b] > 0 ? ((double)ns / (double)total) / (ba[b] / area) : NAN;
            double hi = b + 1 < o->nband ? (double)(b + 1) * o->band_w : fmax((double)(b + 1) * o->band_w, dmax);
            fprintf(fp, "%.6g,%.6g,%.6g,%zu,%.6g,%.6g,%.6g,%.6g,%.6g\n", (double)b * o->band_w, hi, ba[b], ns, dens, ns ? gsl_rstat_mean(bd->speed) : NAN,
                    ns > 1 ? gsl_rstat_sd(bd->speed) : NAN, ns ? gsl_rstat_mean(bd->order) : NAN,
                    ns > 1 ? gsl_rstat_sd(bd->th) : NAN);
        }
        free(ba);
    }

    if (!(fp = open(ctx, "observables.ini", err))) return err->code;
    double fr = o->frames ? (double)o->frames : 1.0;
    fprintf(fp, "; the run's observables (MODEL.md, \"Observables\"), over every recorded frame and the\n"
                "; particles in the detection region (the channel's Omega_H; elsewhere the whole domain)\n"
                "[observables]\n; frames recorded, and particle-frames counted (the histogram's samples)\n"
                "frames = %ld\nsamples = %zu\n", o->frames, total);
    if (total > 1)
        fprintf(fp, "; sigma: the standard deviation of theta mod pi over the samples, rad (the spread of the\n"
                    "; orientations the paper fits with the histogram; 0.907 = pi / sqrt(12) if uniform)\n"
                    "sigma = %.9g\n", ef_observe_sigma(o));
    else
        fputs("; sigma (the s.d. of theta mod pi) needs two samples: this run has fewer\n", fp);
    fprintf(fp, "; per frame: particles detected, pairs in contact (q < 1), particle-ghost contacts\n"
                "detected_per_frame = %.6g\npair_contacts_per_frame = %.6g\nwall_contacts_per_frame = %.6g\n",
            o->detected / fr, o->pair_contacts / fr, o->wall_contacts / fr);
    return 0;
}

/* ---- checkpoints ------------------------------------------------------- */

/* gsl_rstat's public fields and its median's (a plain struct) */
static void put_rstat(ef_pack *b, const gsl_rstat_workspace *w)
{
    const double m[6] = { w->min, w->max, w->mean, w->M2, w->M3, w->M4 };
    ef_pack_put(b, m, sizeof m);
    ef_pack_put(b, &w->n, sizeof w->n);
    ef_pack_put(b, w->median_workspace_p, sizeof *w->median_workspace_p);
}

static void get_rstat(ef_pack *b, gsl_rstat_workspace *w)
{
    double m[6];
    ef_pack_get(b, m, sizeof m);
    w->min = m[0], w->max = m[1], w->mean = m[2], w->M2 = m[3], w->M3 = m[4], w->M4 = m[5];
    ef_pack_get(b, &w->n, sizeof w->n);
    ef_pack_get(b, w->median_workspace_p, sizeof *w->median_workspace_p);
}

/* the regions' and bands' accumulators, in one order for both ways */
static void each_rstat(const ef_observe *o, ef_pack *b, int load)
{
    gsl_rstat_workspace *all[3 * NREG + 1];
    size_t k = 0;
    all[k++] = o->theta;
    for (int r = 0; r < NREG; r++) all[k++] = o->speed[r], all[k++] = o->th[r], all[k++] = o->order[r];
    for (size_t i = 0; i < k; i++) load ? get_rstat(b, all[i]) : put_rstat(b, all[i]);
    for (size_t i = 0; i < o->nband; i++) {
        gsl_rstat_workspace *w[3] = { o->bands[i].speed, o->bands[i].order, o->bands[i].th };
        for (int j = 0; j < 3; j++) load ? get_rstat(b, w[j]) : put_rstat(b, w[j]);
    }
}

/* every accumulator, in one order for both ways (load = 0: save) */
static void observe_fields(ef_observe *o, ef_pack *b, int load)
{
    double c[3] = { o->pair_contacts, o->wall_contacts, o->detected };
    ef_pack_io(b, load, &o->frames, sizeof o->frames);
    ef_pack_io(b, load, c, sizeof c);
    o->pair_contacts = c[0], o->wall_contacts = c[1], o->detected = c[2];
    const size_t nres = o->res ? o->res->nx * o->res->ny : 0;
    const size_t sizes[3] = { o->hist->n, nres, o->nband };
    for (int k = 0; k < 3; k++)
        if (!load) ef_pack_put_size(b, sizes[k]);
        else if (!ef_pack_expect_size(b, sizes[k])) return;
    ef_pack_io(b, load, o->hist->bin, o->hist->n * sizeof *o->hist->bin);
    if (nres) ef_pack_io(b, load, o->res->bin, nres * sizeof *o->res->bin);
    each_rstat(o, b, load);
}

void ef_observe_save(ef_observe *o, ef_pack *b) { observe_fields(o, b, 0); }

int ef_observe_load(ef_observe *o, ef_pack *b, ef_err *err)
{
    observe_fields(o, b, 1);
    return b->bad ? ef_err_set(err, EF_EINPUT, "the checkpoint's observations do not fit this case") : 0;
}
