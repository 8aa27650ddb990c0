/* ef_sun — see ef_sun.h. */
#include "ef_sun.h"

#include <stdio.h>
#include <string.h>

#include <arkode/arkode_butcher_erk.h>

#include "ef_nvec.h"

int ef_sun_init(ef_sun *s, ef_system *sys, const double *y0, ef_err *err)
{
    memset(s, 0, sizeof *s);
    s->sys = sys;
    s->flags = EF_DRIFT_OU_DAMPING;
    if (SUNContext_Create(NULL, &s->ctx) != 0)
        return ef_err_set(err, EF_ESOLVER, "SUNDIALS context creation failed");
    sunindextype n = (sunindextype)ef_system_size(sys);
    s->y = ef_nvec_new(n, ef_system_threads(sys), s->ctx);
    if (!s->y) {
        ef_sun_fini(s);
        return ef_err_set(err, EF_ENOMEM, "out of memory for the state vector");
    }
    memcpy(N_VGetArrayPointer(s->y), y0, (size_t)n * sizeof(double));
    return 0;
}

void ef_sun_fini(ef_sun *s)
{
    if (s->y) N_VDestroy(s->y);
    if (s->ctx) SUNContext_Free(&s->ctx);
    s->y = NULL;
    s->ctx = NULL;
}

int ef_sun_rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user_data)
{
    ef_sun *s = user_data;
    (void)t;
    return ef_system_drift(s->sys, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot),
                           s->flags);
}

void ef_sun_errhandler(int code, const char *module, const char *function,
                       char *msg, void *user_data)
{
    ef_sun *s = user_data;
    snprintf(s->last_msg, sizeof s->last_msg, "%s %s (flag %d): %s", module,
             function, code, msg);
}

void ef_sun_get(const ef_sun *s, double *y)
{
    memcpy(y, N_VGetArrayPointer(s->y),
           (size_t)N_VGetLength(s->y) * sizeof(double));
}

/* SUNDIALS <= 6.6.2 (Debian ships 6.4.1) takes any table with c_s = 1 for
 * first-same-as-last and reuses its last stage as f(y_{n+1}) for the next
 * step (llnl/sundials issue 311, fixed in 6.7.0).  For tables whose last row
 * of A is not b this is wrong and cuts the global order to about 2 (seen
 * here: ARK324L2SA_ERK 2.0, VERNER_8_5_6 2.8).  The drift of ef_system does
 * not depend on t, and c enters ERKStep only through the stage times, so
 * moving c_s off 1 (the test has a tolerance: one ulp is not enough; any
 * value away from 1 does) changes no result and makes ERKStep evaluate
 * f(y_{n+1}) as it should.  Truly FSAL tables
 * (Dormand-Prince) keep their reuse. */
static void fix_fsal(ARKodeButcherTable B)
{
    int s = B->stages;
    if (B->c[s - 1] != 1.0) return;
    for (int j = 0; j < s; j++)
        if (B->A[s - 1][j] != B->b[j]) {
            B->c[s - 1] = 0.5;
            return;
        }
}

ARKodeButcherTable ef_sun_erk_table(const char *name)
{
    ARKodeButcherTable B = name ? ARKodeButcherTable_LoadERKByName(name) : NULL;
    if (B) fix_fsal(B);
    return B;
}
