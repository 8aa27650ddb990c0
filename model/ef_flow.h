/* ef_flow — the stationary 2D fluid velocity u(r) and its gradient.
 *
 * Flow kinds form a table chosen by name ([flow] kind in a case file); each
 * kind is one file and one row.  Evaluation is pure: it reads the flow and
 * writes the sample, so any number of threads may evaluate one flow.
 * Units: positions cm, velocities cm/s, gradients 1/s. */
#ifndef EF_FLOW_H
#define EF_FLOW_H

#include "ef_err.h"

typedef struct ef_flow_sample {
    double u[2];    /* velocity (ux, uy) */
    double J[2][2]; /* J[a][b] = d u_a / d x_b */
} ef_flow_sample;

/* Every key of the [flow] section; each kind reads the ones it needs. */
typedef struct ef_flow_def {
    const char *kind;
    double ux, uy;     /* uniform: cm/s */
    double rate;       /* shear, extension, rotation: 1/s */
    double umax;       /* poiseuille: centre-line speed, cm/s */
    double y0, height; /* poiseuille: lower wall and width, cm */
    const char *file;  /* grid: path of the field file */
    double length_scale;   /* grid: file length unit in cm (1 = cm) */
    double velocity_scale; /* grid: file velocity unit in cm/s (1 = cm/s) */
    double period[2];      /* grid: the domain's x, y periods, cm (0: none); a grid spanning one
                              period exactly, its two ends equal, is extended periodically so
                              that its interpolation sees no end at the seam */
} ef_flow_def;

typedef struct ef_flow ef_flow;

/* Create a flow from its definition; NULL with *err set on bad input. */
ef_flow *ef_flow_create(const ef_flow_def *def, ef_err *err);
void ef_flow_free(ef_flow *flow);

/* u and grad u at (x, y). */
void ef_flow_eval(const ef_flow *flow, double x, double y, ef_flow_sample *s);

/* 1 and the box {xmin, xmax, ymin, ymax} (cm) if the flow is defined only
 * there (a grid: outside it u = 0); 0 if it is defined everywhere. */
int ef_flow_extent(const ef_flow *flow, double box[4]);

/* How far the flow is from repeating along x (dir 0) or y (dir 1) over
 * box {xmin, xmax, ymin, ymax}: at 401 points along the two opposite
 * edges, the largest difference of u between them over the largest |u|
 * on them (*du), and of the velocity gradient J over the largest |J| in
 * the box (*dJ, on a 41 x 41 lattice); 0 where the flow (or its gradient)
 * is zero throughout.  An exactly periodic flow gives 0, 0. */
void ef_flow_periodic_mismatch(const ef_flow *flow, const double box[4], int dir, double *du, double *dJ);

/* The name of the flow's kind; the i-th kind's name (i = 0, 1, ...; NULL
 * past the end, ef_names.h); 1 if kind `kind` reads [flow] key. */
const char *ef_flow_kind(const ef_flow *flow);
const char *ef_flow_kind_name(int i);
int ef_flow_kind_reads(const char *kind, const char *key);

/* Jeffery's rotation rate g(theta, r) = curl(u)/2 + lambda p^T E n, with
 * n = (c, s), p = (-s, c), E = (J + J^T)/2 (MODEL.md):
 * p^T E n = E12 (c^2 - s^2) + (E22 - E11) c s. */
static inline double ef_flow_jeffery_rate(const ef_flow_sample *f, double lambda,
                                     double c, double s)
{
    double curl = f->J[1][0] - f->J[0][1];
    double e12 = 0.5 * (f->J[0][1] + f->J[1][0]);
    return 0.5 * curl
           + lambda * (e12 * (c * c - s * s) + (f->J[1][1] - f->J[0][0]) * c * s);
}

/* --- for flow kinds (ef_flow_*.c) ------------------------------------- */

typedef struct ef_flow_kind_ops {
    const char *name;
    const char *keys; /* the [flow] keys it reads, space-separated */
    /* Build the kind's private state from def; NULL with *err on failure. */
    void *(*create)(const ef_flow_def *def, ef_err *err);
    void (*eval)(const void *state, double x, double y, ef_flow_sample *s);
    void (*free)(void *state);
    /* where the kind has a flow: box {xmin, xmax, ymin, ymax} (cm); NULL or
     * 0: everywhere */
    int (*extent)(const void *state, double box[4]);
} ef_flow_kind_ops;

extern const ef_flow_kind_ops ef_flow_grid_ops; /* ef_flow_grid.c */

#endif
