/* ef_flowinfo — `ellipflow flow-info CASE`: checks on a case's flow field
 * inside its domain: the largest speed, the divergence, the speed on the
 * walls (no slip), and the volume flux (per unit depth, cm^2/s) through
 * cross-sections; for the channel, through the upper and the lower
 * channel, the outlet and the right end above the divider (the "riser"),
 * whose balance checks mass conservation.  Optionally writes the field on
 * a grid (x,y,ux,uy,speed, fluid points only) for plotting. */
#ifndef EF_FLOWINFO_H
#define EF_FLOWINFO_H

#include <stdio.h>

#include "ef_case.h"
#include "ef_err.h"

/* A straight cross-section: axis 'x' is the line x = at, s in [s0, s1] = y,
 * flux = int u_x dy; axis 'y' is y = at, s = x, flux = int u_y dx. */
typedef struct ef_flowinfo_section {
    const char *label;
    char axis;
    double at, s0, s1;
    double flux; /* cm^2/s */
} ef_flowinfo_section;

typedef struct ef_flowinfo {
    double umax, umax_x, umax_y;  /* largest speed and where */
    double div_max, div_rms;      /* |du/dx + dv/dy| over fluid samples, 1/s */
    double grad_rms;              /* rms |grad u|, for scale */
    double wall_umax;             /* largest speed sampled on the walls */
    int has_extent;               /* a grid: where it has a flow, cm */
    double extent[4];
    int nsections;
    ef_flowinfo_section sec[12];
} ef_flowinfo;

/* sample: CSV path or NULL; spacing of that grid in cm. */
int ef_flowinfo_run(ef_case *c, ef_flowinfo *fi, const char *sample, double spacing, ef_err *err);
void ef_flowinfo_print(const ef_case *c, const ef_flowinfo *fi, FILE *fp);

#endif
