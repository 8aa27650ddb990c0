/* ef_init — the initial state of a run: particles placed at random in the
 * domain without overlaps, or read from a CSV file. */
#ifndef EF_INIT_H
#define EF_INIT_H

#include <stddef.h>

#include "ef_domain.h"
#include "ef_err.h"
#include "ef_system.h"

/* Place model->n particles uniformly in the bounded domain, angles uniform
 * in [0, 2 pi), v = omega = 0, rejecting any candidate with q < 1 against
 * a wall ghost (spacing l/2) or an earlier particle.  Draws from stream
 * EF_STREAM_PLACEMENT of `seed`.  y has 6 n numbers. */
int ef_init_random(const ef_model *model, const ef_domain *dom,
                   unsigned long long seed, double *y, ef_err *err);

/* Read a CSV with header x,y,vx,vy,theta,omega (cm, cm/s, rad, rad/s).
 * *y is allocated (6 numbers a row) and *n set to the row count.  Rows
 * outside the domain are errors naming the line. */
int ef_init_read_csv(const char *path, const ef_domain *dom, double **y,
                     size_t *n, ef_err *err);

#endif
