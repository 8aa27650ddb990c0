/* ef_domain — see ef_domain.h.  Each kind is its wall list plus an inside
 * test; walls are closed polygons listed counter-clockwise. */
#include "ef_domain.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAXSEG = 8 };

struct ef_domain {
    const struct kind_ops *ops;
    double box[4]; /* xmin, xmax, ymin, ymax */
    size_t nseg;
    ef_segment seg[MAXSEG];
};

struct kind_ops {
    const char *name;
    int (*setup)(ef_domain *d, ef_err *err);
    int (*contains)(const ef_domain *d, double x, double y);
    int (*detect)(const ef_domain *d, double x, double y);
    double (*area)(const ef_domain *d);
};

static void add_rect(ef_domain *d, double x0, double x1, double y0, double y1)
{
    ef_segment *s = d->seg + d->nseg;
    s[0] = (ef_segment){ x0, y0, x1, y0 };
    s[1] = (ef_segment){ x1, y0, x1, y1 };
    s[2] = (ef_segment){ x1, y1, x0, y1 };
    s[3] = (ef_segment){ x0, y1, x0, y0 };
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
static int box_setup(ef_domain *d, ef_err *err)
{
    const double *b = d->box;
    for (int k = 0; k < 4; k++)
        if (!isfinite(b[k]))
            return ef_err_set(err, EF_EINPUT,
                              "[domain] kind = box needs finite xmin, xmax, ymin, ymax");
    if (!(b[0] < b[1]) || !(b[2] < b[3]))
        return ef_err_set(err, EF_EINPUT,
                          "[domain] box needs xmin < xmax and ymin < ymax "
                          "(got x in [%g, %g], y in [%g, %g])", b[0], b[1], b[2], b[3]);
    add_rect(d, b[0], b[1], b[2], b[3]);
    return 0;
}
static int box_contains(const ef_domain *d, double x, double y)
{
    const double *b = d->box;
    return x > b[0] && x < b[1] && y > b[2] && y < b[3];
}
static double box_area(const ef_domain *d)
{
    return (d->box[1] - d->box[0]) * (d->box[3] - d->box[2]);
}

/* channel: the paper's Omega (MODEL.md) */
#define CH_X1 29.0
#define CH_Y1 5.0
#define DIV_X0 2.5
#define DIV_X1 26.5
#define DIV_Y0 2.25
#define DIV_Y1 2.75

static int channel_setup(ef_domain *d, ef_err *err)
{
    (void)err;
    d->box[0] = 0.0, d->box[1] = CH_X1, d->box[2] = 0.0, d->box[3] = CH_Y1;
    add_rect(d, 0.0, CH_X1, 0.0, CH_Y1);
    add_rect(d, DIV_X0, DIV_X1, DIV_Y0, DIV_Y1);
    return 0;
}
static int in_divider(double x, double y)
{
    return x >= DIV_X0 && x <= DIV_X1 && y >= DIV_Y0 && y <= DIV_Y1;
}
static int channel_contains(const ef_domain *d, double x, double y)
{
    return box_contains(d, x, y) && !in_divider(x, y);
}
static int channel_detect(const ef_domain *d, double x, double y)
{
    return channel_contains(d, x, y) && x >= DIV_X0 && x <= DIV_X1;
}
static double channel_area(const ef_domain *d)
{
    (void)d;
    return CH_X1 * CH_Y1 - (DIV_X1 - DIV_X0) * (DIV_Y1 - DIV_Y0);
}

static const struct kind_ops kinds[] = {
    { "none", none_setup, none_contains, none_contains, none_area },
    { "box", box_setup, box_contains, box_contains, box_area },
    { "channel", channel_setup, channel_contains, channel_detect, channel_area },
};
enum { NKINDS = sizeof kinds / sizeof kinds[0] };

const char *ef_domain_kind_names(void) { return "none|box|channel"; }

ef_domain *ef_domain_create(const char *kind, double xmin, double xmax,
                            double ymin, double ymax, ef_err *err)
{
    const struct kind_ops *ops = NULL;
    for (int k = 0; k < NKINDS; k++)
        if (kind && strcmp(kind, kinds[k].name) == 0) ops = &kinds[k];
    if (!ops) {
        ef_err_set(err, EF_EINPUT, "unknown domain kind '%s' (expected %s)",
                   kind ? kind : "", ef_domain_kind_names());
        return NULL;
    }
    ef_domain *d = calloc(1, sizeof *d);
    if (!d) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    d->ops = ops;
    d->box[0] = xmin, d->box[1] = xmax, d->box[2] = ymin, d->box[3] = ymax;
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

int ef_domain_in_detection(const ef_domain *dom, double x, double y)
{
    return dom->ops->detect(dom, x, y);
}

int ef_domain_bounds(const ef_domain *dom, double box[4])
{
    if (dom->nseg == 0) return 0;
    memcpy(box, dom->box, sizeof dom->box);
    return 1;
}

double ef_domain_area(const ef_domain *dom) { return dom->ops->area(dom); }

size_t ef_domain_walls(const ef_domain *dom, const ef_segment **walls)
{
    *walls = dom->seg;
    return dom->nseg;
}

size_t ef_domain_ghosts(const ef_domain *dom, double spacing, double *ghosts)
{
    size_t n = 0;
    for (size_t k = 0; k < dom->nseg; k++) {
        const ef_segment *s = &dom->seg[k];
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
