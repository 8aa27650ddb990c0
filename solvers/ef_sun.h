/* ef_sun — what the SUNDIALS-based integrators share: a context with its
 * error handler, the RHS adapter, and the state vector.  Internal to
 * solvers/. */
#ifndef EF_SUN_H
#define EF_SUN_H

#include <stdio.h> /* arkode_butcher.h uses FILE without including it */

#include <arkode/arkode_butcher.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>

#include "ef_err.h"
#include "ef_system.h"

typedef struct ef_sun {
    SUNContext ctx;
    N_Vector y;
    ef_system *sys;
    unsigned flags;     /* ef_system_drift flags: OU damping in or out */
    char last_msg[512]; /* the integrator's last error message */
} ef_sun;

/* Context and state vector (copy of y0); returns 0 or an error. */
int ef_sun_init(ef_sun *s, ef_system *sys, const double *y0, ef_err *err);
void ef_sun_fini(ef_sun *s);

/* ARKRhsFn / CVRhsFn: user_data is the ef_sun. */
int ef_sun_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data);

/* Error handler for both packages: keeps the message in last_msg. */
void ef_sun_errhandler(int code, const char *module, const char *function,
                       char *msg, void *user_data);

/* Copy the integrator's state into y. */
void ef_sun_get(const ef_sun *s, double *y);

/* ARKODE's ERK table of that name (NULL if unknown; free it with
 * ARKodeButcherTable_Free), with the false first-same-as-last of SUNDIALS
 * <= 6.6.2 worked around (ef_sun.c says how and why). */
ARKodeButcherTable ef_sun_erk_table(const char *name);

#endif
