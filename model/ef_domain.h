/* ef_domain — the fluid domain: which points are inside, its walls as
 * segments, and the static ghost particles along them (MODEL.md, "Walls").
 * Kinds are a table chosen by name: none (unbounded), box, channel (the
 * paper's Omega = [0,29] x [0,5] minus the divider [2.5,26.5] x [2.25,2.75]).
 * Units: cm. */
#ifndef EF_DOMAIN_H
#define EF_DOMAIN_H

#include <stddef.h>

#include "ef_err.h"

typedef struct ef_segment {
    double x0, y0, x1, y1;
} ef_segment;

typedef struct ef_domain ef_domain;

/* box reads xmin < xmax, ymin < ymax; the other kinds ignore them. */
ef_domain *ef_domain_create(const char *kind, double xmin, double xmax,
                            double ymin, double ymax, ef_err *err);
void ef_domain_free(ef_domain *dom);

const char *ef_domain_kind(const ef_domain *dom);
const char *ef_domain_kind_names(void);

/* 1 if (x, y) lies in the open fluid domain (always 1 for none). */
int ef_domain_contains(const ef_domain *dom, double x, double y);

/* 1 if the point lies in the channel's detection region Omega_H (the
 * middle part x in [2.5, 26.5], divider excluded); for other kinds the
 * whole domain. */
int ef_domain_in_detection(const ef_domain *dom, double x, double y);

/* Bounding box {xmin, xmax, ymin, ymax}; returns 0 for an unbounded domain. */
int ef_domain_bounds(const ef_domain *dom, double box[4]);

/* Area of the fluid domain (cm^2); 0 if unbounded. */
double ef_domain_area(const ef_domain *dom);

/* The wall segments; returns their count. */
size_t ef_domain_walls(const ef_domain *dom, const ef_segment **walls);

/* Ghosts along every wall at spacing at most `spacing`, each oriented along
 * its wall; writes (x, y, theta) triples into ghosts (if not NULL) and
 * returns the count.  Every segment gets ceil(length/spacing) equal gaps;
 * a corner holds one ghost, aligned with the segment that starts there. */
size_t ef_domain_ghosts(const ef_domain *dom, double spacing, double *ghosts);

#endif
