/* ef_domain — see ef_domain.h.  Each kind is its wall list plus an inside
 * test; walls are closed polygons listed counter-clockwise. */
#include "ef_domain.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "ef_names.h"

enum { MAXSEG = 8 };

struct ef_domain {
    const struct kind_ops *ops;
    double box[4]; /* xmin, xmax, ymin, ymax */
    int bounded;   /* box holds the bounds */
    int periodic;  /* EF_PERIODIC_X | EF_PERIODIC_Y */
    size_t nseg;
    ef_domain_segment seg[MAXSEG];
};

struct kind_ops {
    const char *name;
    const char *keys; /* the [domain] keys the kind reads, space-separated */
    int (*setup)(ef_domain *d, ef_err *err);
    int (*contains)(const ef_domain *d, double x, double y);
    /* the first of points [0, n) (x, y at p[stride i]) outside, or -1 */
    long (*first_outside)(const ef_domain *d, const double *p, size_t stride, size_t n);
    int (*detect)(const ef_domain *d, double x, double y);
    double (*area)(const ef_domain *d);
};

static void add_rect(ef_domain *d, double x0, double x1, double y0, double y1)
{
    ef_domain_segment *s = d->seg + d->nseg;
    s[0] = (ef_domain_segment){ x0, y0, x1, y0 };
    s[1] = (ef_domain_segment){ x1, y0, x1, y1 };
    s[2] = (ef_domain_segment){ x1, y1, x0, y1 };
    s[3] = (ef_domain_segment){ x0, y1, x0, y0 };
    d->nseg += 4;
}

/* none */
static int none_setup(ef_domain *d, ef_err *err) { (void)d, (void)err; return 0; }
static int none_contains(const ef_domain *d, double x, double y)
{
    (void)d;
    return isfinite(x) && isfinite(y);
}
static double none_area(const ef_domain *d) { (void)d; return 0.0; }

/* box */
static int check_box(ef_domain *d, ef_err *err)
{
    const double *b = d->box;
    for (int k = 0; k < 4; k++)
        if (!isfinite(b[k]))
            return ef_err_set(err, EF_EINPUT,
                              "[domain] kind = %s needs finite xmin, xmax, ymin, ymax", d->ops->name);
    if (!(b[0] < b[1]) || !(b[2] < b[3]))
        return ef_err_set(err, EF_EINPUT,
                          "[domain] kind = %s needs xmin < xmax and ymin < ymax "
                          "(got x in [%g, %g], y in [%g, %g])", d->ops->name, b[0], b[1], b[2], b[3]);
    d->bounded = 1;
    return 0;
}
static int box_setup(ef_domain *d, ef_err *err)
{
    int rc = check_box(d, err);
    if (rc) return rc;
    add_rect(d, d->box[0], d->box[1], d->box[2], d->box[3]);
    return 0;
}
static int box_contains(const ef_domain *d, double x, double y)
{
    const double *b = d->box;
    return x > b[0] && x < b[1] && y > b[2] && y < b[3];
}
/* every step checks every particle: one branch a point, not four, and no call */
static long box_first_outside(const ef_domain *d, const double *p, size_t stride, size_t n)
{
    const double x0 = d->box[0], x1 = d->box[1], y0 = d->box[2], y1 = d->box[3];
    for (size_t i = 0; i < n; i++) {
        const double x = p[stride * i], y = p[stride * i + 1];
        if (!((x > x0) & (x < x1) & (y > y0) & (y < y1))) return (long)i;
    }
    return -1;
}
static double box_area(const ef_domain *d)
{
    return (d->box[1] - d->box[0]) * (d->box[3] - d->box[2]);
}

/* channel: the paper's Omega (MODEL.md) */
static const ef_domain_channel CHANNEL = {
    .length = 29.0, .height = 5.0,
    .div_x0 = 2.5, .div_x1 = 26.5, .div_y0 = 2.25, .div_y1 = 2.75,
    .outlet_y1 = 2.25,
};

const ef_domain_channel *ef_domain_channel_geometry(void) { return &CHANNEL; }

static int channel_setup(ef_domain *d, ef_err *err)
{
    (void)err;
    const ef_domain_channel *g = &CHANNEL;
    d->box[0] = 0.0, d->box[1] = g->length, d->box[2] = 0.0, d->box[3] = g->height;
    d->bounded = 1;
    add_rect(d, 0.0, g->length, 0.0, g->height);
    add_rect(d, g->div_x0, g->div_x1, g->div_y0, g->div_y1);
    return 0;
}
static int in_divider(double x, double y)
{
    const ef_domain_channel *g = &CHANNEL;
    return x >= g->div_x0 && x <= g->div_x1 && y >= g->div_y0 && y <= g->div_y1;
}
static int channel_contains(const ef_domain *d, double x, double y)
{
    return box_contains(d, x, y) && !in_divider(x, y);
}
static int channel_detect(const ef_domain *d, double x, double y)
{
    return channel_contains(d, x, y) && x >= CHANNEL.div_x0 && x <= CHANNEL.div_x1;
}
static double channel_area(const ef_domain *d)
{
    (void)d;
    const ef_domain_channel *g = &CHANNEL;
    return g->length * g->height - (g->div_x1 - g->div_x0) * (g->div_y1 - g->div_y0);
}

/* periodic: the box's cell, periodic in x and y, no walls */
static int periodic_setup(ef_domain *d, ef_err *err)
{
    d->periodic = EF_PERIODIC_X | EF_PERIODIC_Y;
    return check_box(d, err);
}

/* periodic-channel: periodic in x, walls along y = ymin and y = ymax (each
 * wall one segment across the period: its ghosts, spaced L / gaps from
 * its start and stopping one gap short of its end, continue across the
 * seam at the same spacing) */
static int pchannel_setup(ef_domain *d, ef_err *err)
{
    d->periodic = EF_PERIODIC_X;
    int rc = check_box(d, err);
    if (rc) return rc;
    const double *b = d->box;
    d->seg[d->nseg++] = (ef_domain_segment){ b[0], b[2], b[1], b[2] };
    d->seg[d->nseg++] = (ef_domain_segment){ b[1], b[3], b[0], b[3] };
    return 0;
}
static int pchannel_contains(const ef_domain *d, double x, double y)
{
    return isfinite(x) && y > d->box[2] && y < d->box[3];
}

/* the first outside by the kind's contains, point by point */
static long any_first_outside(const ef_domain *d, const double *p, size_t stride, size_t n)
{
    for (size_t i = 0; i < n; i++)
        if (!d->ops->contains(d, p[stride * i], p[stride * i + 1])) return (long)i;
    return -1;
}

static const struct kind_ops kinds[] = {
    { "none", "", none_setup, none_contains, any_first_outside, none_contains, none_area },
    { "box", "xmin xmax ymin ymax", box_setup, box_contains, box_first_outside, box_contains, box_area },
    { "channel", "", channel_setup, channel_contains, any_first_outside, channel_detect, channel_area },
    { "periodic", "xmin xmax ymin ymax", periodic_setup, none_contains, any_first_outside, none_contains, box_area },
    { "periodic-channel", "xmin xmax ymin ymax", pchannel_setup, pchannel_contains, any_first_outside,
      pchannel_contains, box_area },
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

const char *ef_domain_kind_name(int i) { return i >= 0 && i < NKINDS ? kinds[i].name : NULL; }

static const struct kind_ops *find(const char *kind)
{
    for (int k = 0; k < NKINDS; k++)
        if (kind && strcmp(kind, kinds[k].name) == 0) return &kinds[k];
    return NULL;
}

int ef_domain_kind_reads(const char *kind, const char *key)
{
    const struct kind_ops *ops = find(kind);
    return ops && ef_names_listed(ops->keys, key);
}

ef_domain *ef_domain_create(const ef_domain_def *def, ef_err *err)
{
    const struct kind_ops *ops = find(def->kind);
    if (!ops) {
        char names[128];
        ef_err_set(err, EF_EINPUT, "unknown domain kind '%s' (expected %s)",
                   def->kind ? def->kind : "", ef_names_join(ef_domain_kind_name, "|", names, sizeof names));
        return NULL;
    }
    ef_domain *d = calloc(1, sizeof *d);
    if (!d) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    d->ops = ops;
    d->box[0] = def->xmin, d->box[1] = def->xmax, d->box[2] = def->ymin, d->box[3] = def->ymax;
    if (ops->setup(d, err) != 0) {
        free(d);
        return NULL;
    }
    return d;
}

void ef_domain_free(ef_domain *dom) { free(dom); }

const char *ef_domain_kind(const ef_domain *dom) { return dom->ops->name; }

int ef_domain_contains(const ef_domain *dom, double x, double y)
{
    return dom->ops->contains(dom, x, y);
}

long ef_domain_first_outside(const ef_domain *dom, const double *p, size_t stride, size_t n)
{
    return dom->ops->first_outside(dom, p, stride, n);
}

int ef_domain_in_detection(const ef_domain *dom, double x, double y)
{
    return dom->ops->detect(dom, x, y);
}

double ef_domain_wall_distance(const ef_domain *dom, double x, double y, double *dir)
{
    const ef_domain_segment *w;
    size_t n = ef_domain_walls(dom, &w);
    double best = INFINITY; /* squared: one sqrt at the end, not a hypot a segment */
    for (size_t k = 0; k < n; k++) {
        double dx = w[k].x1 - w[k].x0, dy = w[k].y1 - w[k].y0;
        double t = ((x - w[k].x0) * dx + (y - w[k].y0) * dy) / (dx * dx + dy * dy);
        t = t < 0 ? 0 : (t > 1 ? 1 : t);
        double ex = x - w[k].x0 - t * dx, ey = y - w[k].y0 - t * dy, d2 = ex * ex + ey * ey;
        if (d2 < best) {
            best = d2;
            if (dir) *dir = atan2(dy, dx);
        }
    }
    return sqrt(best);
}

int ef_domain_bounds(const ef_domain *dom, double box[4])
{
    if (!dom->bounded) return 0;
    memcpy(box, dom->box, sizeof dom->box);
    return 1;
}

int ef_domain_periods(const ef_domain *dom, double period[2])
{
    if (period) {
        period[0] = (dom->periodic & EF_PERIODIC_X) ? dom->box[1] - dom->box[0] : 0.0;
        period[1] = (dom->periodic & EF_PERIODIC_Y) ? dom->box[3] - dom->box[2] : 0.0;
    }
    return dom->periodic;
}

/* v moved into [lo, lo + L); returns the periods taken off */
static long wrap1(double *v, double lo, double L)
{
    double k = floor((*v - lo) / L);
    if (!(fabs(k) < 1e15)) return 0; /* NaN, inf, or beyond a long's exact range */
    double w = *v - k * L;
    if (w >= lo + L) w -= L, k += 1; /* rounding at the top edge */
    if (w < lo) w = lo;
    *v = w;
    return (long)k;
}

void ef_domain_wrap(const ef_domain *dom, double *x, double *y, long image[2])
{
    long ix = 0, iy = 0;
    if (dom->periodic & EF_PERIODIC_X) ix = wrap1(x, dom->box[0], dom->box[1] - dom->box[0]);
    if (dom->periodic & EF_PERIODIC_Y) iy = wrap1(y, dom->box[2], dom->box[3] - dom->box[2]);
    if (image) image[0] = ix, image[1] = iy;
}

int ef_domain_check_periods(const ef_domain *dom, double cutoff, double l, ef_err *err)
{
    double L[2];
    ef_domain_periods(dom, L);
    for (int k = 0; k < 2; k++)
        if (L[k] > 0 && L[k] < 3 * cutoff)
            return ef_err_set(err, EF_EINPUT,
                              "[domain] kind = %s: the period in %c, %g cm, must be at least three cutoffs of "
                              "the potential (3 x %.4g = %.4g cm for l = %g cm), so that a pair meets one image "
                              "of the other at most", dom->ops->name, "xy"[k], L[k], cutoff, 3 * cutoff, l);
    return 0;
}

double ef_domain_area(const ef_domain *dom) { return dom->ops->area(dom); }

size_t ef_domain_walls(const ef_domain *dom, const ef_domain_segment **walls)
{
    *walls = dom->seg;
    return dom->nseg;
}

size_t ef_domain_ghosts(const ef_domain *dom, double spacing, double *ghosts)
{
    size_t n = 0;
    for (size_t k = 0; k < dom->nseg; k++) {
        const ef_domain_segment *s = &dom->seg[k];
        double dx = s->x1 - s->x0, dy = s->y1 - s->y0;
        double len = hypot(dx, dy);
        size_t gaps = (size_t)ceil(len / spacing - 1e-9);
        if (gaps < 1) gaps = 1;
        double th = atan2(dy, dx);
        for (size_t i = 0; i < gaps; i++, n++) {
            if (!ghosts) continue;
            double t = (double)i / (double)gaps;
            ghosts[3 * n + 0] = s->x0 + t * dx;
            ghosts[3 * n + 1] = s->y0 + t * dy;
            ghosts[3 * n + 2] = th;
        }
    }
    return n;
}
