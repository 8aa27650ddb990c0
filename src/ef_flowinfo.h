/* ef_flowinfo — `ellipflow flow-info CASE`: checks on a case's flow field
 * inside its domain: the largest speed, the divergence, the speed on the
 * walls (no slip), and the volume flux (per unit depth, cm^2/s) through
 * cross-sections; for the channel, through the upper and the lower
 * channel, which carry the inflow around.  Optionally writes the field on
 * a grid (x,y,ux,uy,speed, fluid points only) for plotting. */
#ifndef EF_FLOWINFO_H
#define EF_FLOWINFO_H

#include <stdio.h>

#include "ef_case.h"
#include "ef_err.h"

typedef struct ef_flowinfo {
    double umax, umax_x, umax_y;  /* largest speed and where */
    double div_max, div_rms;      /* |du/dx + dv/dy| over fluid samples, 1/s */
    double grad_rms;              /* rms |grad u|, for scale */
    double wall_umax;             /* largest speed sampled on the walls */
    int nsections;
    double sec_x[8], sec_y0[8], sec_y1[8], flux[8]; /* int u_x dy over x = sec_x */
} ef_flowinfo;

/* sample: CSV path or NULL; spacing of that grid in cm. */
int ef_flowinfo_run(ef_case *c, ef_flowinfo *fi, const char *sample, double spacing, ef_err *err);
void ef_flowinfo_print(const ef_case *c, const ef_flowinfo *fi, FILE *fp);

#endif
