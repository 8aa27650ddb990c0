/* ef_domain — the fluid domain: which points are inside, its walls as
 * segments, and the static ghost particles along them (MODEL.md, "Walls").
 * Kinds are a table chosen by name: none (unbounded), box, channel (the
 * paper's Omega = [0,29] x [0,5] minus the divider [2.5,26.5] x [2.25,2.75]),
 * periodic (the box xmin..xmax x ymin..ymax, periodic in both directions,
 * no walls) and periodic-channel (periodic in x, walls at ymin and ymax).
 *
 * Periodic directions: positions are never wrapped in the state (a user
 * wants the distance travelled, and the integrators a smooth state); what
 * needs the primary cell (flow, cells, observables, pictures) wraps with
 * ef_domain_wrap, and pairs meet through the minimum image
 * (ef_domain_min_image).  Units: cm. */
#ifndef EF_DOMAIN_H
#define EF_DOMAIN_H

#include <math.h>
#include <stddef.h>

#include "ef_err.h"

typedef struct ef_domain_segment {
    double x0, y0, x1, y1;
} ef_domain_segment;

typedef struct ef_domain ef_domain;

/* Every key of the [domain] section; each kind reads the ones it needs. */
typedef struct ef_domain_def {
    const char *kind;
    double xmin, xmax, ymin, ymax; /* box: the walls; periodic: the cell, cm (xmin < xmax, ymin < ymax) */
} ef_domain_def;

/* The paper's channel (MODEL.md): Omega = [0, length] x [0, height] minus
 * the divider [div_x0, div_x1] x [div_y0, div_y1]; the CFD's outflow is at
 * x = length, y in [0, outlet_y1] (closed by ghosts in the particle model).
 * The one place that holds these numbers: observables and flow-info ask. */
typedef struct ef_domain_channel {
    double length, height;
    double div_x0, div_x1, div_y0, div_y1;
    double outlet_y1;
} ef_domain_channel;

const ef_domain_channel *ef_domain_channel_geometry(void);

ef_domain *ef_domain_create(const ef_domain_def *def, ef_err *err);
void ef_domain_free(ef_domain *dom);

const char *ef_domain_kind(const ef_domain *dom);
/* The i-th kind's name (i = 0, 1, ...), NULL past the end (ef_names.h). */
const char *ef_domain_kind_name(int i);
/* 1 if domain kind `kind` reads [domain] key (box: xmin, ...). */
int ef_domain_kind_reads(const char *kind, const char *key);

/* 1 if (x, y) lies in the open fluid domain (always 1 for none). */
int ef_domain_contains(const ef_domain *dom, double x, double y);
/* The first of the n points (x, y) = (p[stride i], p[stride i + 1]) that
 * ef_domain_contains refuses, or -1: the same answers, in one call. */
long ef_domain_first_outside(const ef_domain *dom, const double *p, size_t stride, size_t n);

/* 1 if the point lies in the channel's detection region Omega_H (the
 * middle part x in [2.5, 26.5], divider excluded); for other kinds the
 * whole domain. */
int ef_domain_in_detection(const ef_domain *dom, double x, double y);

/* Bounding box {xmin, xmax, ymin, ymax} (a periodic domain: its cell);
 * returns 0 for an unbounded domain. */
int ef_domain_bounds(const ef_domain *dom, double box[4]);

/* The periodic directions: returns EF_PERIODIC_X | EF_PERIODIC_Y bits and
 * writes the periods (cm; 0 where not periodic) into period (if not NULL). */
enum { EF_PERIODIC_X = 1, EF_PERIODIC_Y = 2 };
int ef_domain_periods(const ef_domain *dom, double period[2]);

/* (x, y) moved into the primary cell [xmin, xmax) x [ymin, ymax) along the
 * periodic directions (unchanged along the others); image[k] (if not NULL)
 * gets how many periods were taken off: x = x_wrapped + image[0] Lx. */
void ef_domain_wrap(const ef_domain *dom, double *x, double *y, long image[2]);

/* The nearest image of a separation d along a direction of period L (0:
 * not periodic): d - L round(d / L). */
static inline double ef_domain_min_image(double d, double L)
{
    return L > 0 ? d - L * nearbyint(d / L) : d;
}

/* A pair within the cutoff must meet one image only, and the cell search
 * needs three cells across a period: every period must be at least three
 * cutoffs.  0 if so; else EF_EINPUT naming the period and the cutoff. */
int ef_domain_check_periods(const ef_domain *dom, double cutoff, double l, ef_err *err);

/* Area of the fluid domain (cm^2); 0 if unbounded. */
double ef_domain_area(const ef_domain *dom);

/* The wall segments; returns their count. */
size_t ef_domain_walls(const ef_domain *dom, const ef_domain_segment **walls);

/* Distance from (x, y) to the nearest wall segment, cm (INFINITY without
 * walls); *dir (if not NULL) gets that segment's direction, rad. */
double ef_domain_wall_distance(const ef_domain *dom, double x, double y, double *dir);

/* The ghost spacing for particles of length l (MODEL.md, "Walls"): l/2,
 * so that neighbouring ghosts' supports overlap and a particle meets a
 * continuous wall. */
static inline double ef_domain_ghost_spacing(double l) { return 0.5 * l; }

/* Ghosts along every wall at spacing at most `spacing`, each oriented along
 * its wall; writes (x, y, theta) triples into ghosts (if not NULL) and
 * returns the count.  Every segment gets ceil(length/spacing) equal gaps;
 * a corner holds one ghost, aligned with the segment that starts there. */
size_t ef_domain_ghosts(const ef_domain *dom, double spacing, double *ghosts);

#endif
