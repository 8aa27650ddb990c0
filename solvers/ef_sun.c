/* ef_sun — see ef_sun.h. */
#include "ef_sun.h"

#include <stdio.h>
#include <string.h>

int ef_sun_init(ef_sun *s, ef_system *sys, const double *y0, ef_err *err)
{
    memset(s, 0, sizeof *s);
    s->sys = sys;
    s->flags = EF_DRIFT_OU_DAMPING;
    if (SUNContext_Create(NULL, &s->ctx) != 0)
        return ef_err_set(err, EF_ESOLVER, "SUNDIALS context creation failed");
    sunindextype n = (sunindextype)ef_system_size(sys);
    s->y = N_VNew_Serial(n, s->ctx);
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
