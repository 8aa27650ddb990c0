/* ef_erk — ARKODE ERKStep with a named Butcher table, at a fixed step
 * (step > 0) or adaptive with the table's embedding (step = 0).  Every
 * advance sets the frame time as ARKODE's stop time, so the last step of a
 * frame is shortened to land on it. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <arkode/arkode_butcher_erk.h>
#include <arkode/arkode_erkstep.h>

#include "ef_solver.h"
#include "ef_sun.h"

/* The named ERK tables of SUNDIALS 6.4.1 (arkode_butcher_erk.h). */
static const char *const tables[] = {
    "ARKODE_HEUN_EULER_2_1_2",      "ARKODE_BOGACKI_SHAMPINE_4_2_3",
    "ARKODE_ARK324L2SA_ERK_4_2_3",  "ARKODE_ZONNEVELD_5_3_4",
    "ARKODE_ARK436L2SA_ERK_6_3_4",  "ARKODE_SAYFY_ABURUB_6_3_4",
    "ARKODE_CASH_KARP_6_4_5",       "ARKODE_FEHLBERG_6_4_5",
    "ARKODE_DORMAND_PRINCE_7_4_5",  "ARKODE_ARK548L2SA_ERK_8_4_5",
    "ARKODE_VERNER_8_5_6",          "ARKODE_FEHLBERG_13_7_8",
    "ARKODE_KNOTH_WOLKE_3_3",       "ARKODE_ARK437L2SA_ERK_7_3_4",
    "ARKODE_ARK548L2SAb_ERK_8_4_5",
};
enum { NTABLES = sizeof tables / sizeof tables[0] };

const char *ef_solver_erk_table_name(int i)
{
    return (i >= 0 && i < NTABLES) ? tables[i] : NULL;
}

int ef_solver_erk_table_info(const char *name, int *order, int *embedded_order, int *stages)
{
    int known = 0;
    for (int i = 0; i < NTABLES && name; i++) known |= strcmp(name, tables[i]) == 0;
    if (!known) return 0;
    ARKodeButcherTable B = ARKodeButcherTable_LoadERKByName(name);
    if (!B) return 0;
    if (order) *order = B->q;
    if (embedded_order) *embedded_order = B->p;
    if (stages) *stages = B->stages;
    ARKodeButcherTable_Free(B);
    return 1;
}

int ef_solver_erk_table_coeffs(const char *name, double *A, double *b, double *c)
{
    int known = 0;
    for (int i = 0; i < NTABLES && name; i++) known |= strcmp(name, tables[i]) == 0;
    ARKodeButcherTable B = known ? ARKodeButcherTable_LoadERKByName(name) : NULL;
    if (!B) return 0;
    int s = B->stages;
    if (s > EF_ERK_MAX_STAGES) s = 0;
    for (int i = 0; i < s; i++) {
        b[i] = B->b[i], c[i] = B->c[i];
        for (int j = 0; j < s; j++) A[i * s + j] = B->A[i][j];
    }
    ARKodeButcherTable_Free(B);
    return s;
}

typedef struct erk_impl {
    ef_sun sun;
    void *mem;
    int fixed;
} erk_impl;

static void erk_free(void *p)
{
    erk_impl *e = p;
    if (!e) return;
    if (e->mem) ERKStepFree(&e->mem);
    ef_sun_fini(&e->sun);
    free(e);
}

static void *erk_create(const ef_solver_def *def, ef_system *sys, double t0,
                        const double *y0, ef_err *err)
{
    int q, p;
    if (!ef_solver_erk_table_info(def->table, &q, &p, NULL)) {
        ef_err_set(err, EF_EINPUT, "unknown ERK table '%s' (see 'ellipflow run --help')",
                   def->table ? def->table : "");
        return NULL;
    }
    if (def->step <= 0 && p <= 0) {
        ef_err_set(err, EF_EINPUT,
                   "ERK table %s has no embedding, so it cannot adapt its step: "
                   "set [solver] step > 0", def->table);
        return NULL;
    }
    erk_impl *e = calloc(1, sizeof *e);
    if (!e) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    if (ef_sun_init(&e->sun, sys, y0, err) != 0) {
        free(e);
        return NULL;
    }
    int flag = 0;
    e->mem = ERKStepCreate(ef_sun_rhs, t0, e->sun.y, e->sun.ctx);
    if (!e->mem) goto fail;
    flag |= ERKStepSetErrHandlerFn(e->mem, ef_sun_errhandler, &e->sun);
    flag |= ERKStepSetUserData(e->mem, &e->sun);
    ARKodeButcherTable B = ef_sun_erk_table(def->table);
    flag |= B ? ERKStepSetTable(e->mem, B) : -1;
    ARKodeButcherTable_Free(B);
    flag |= ERKStepSetMaxNumSteps(e->mem, def->max_steps > 0 ? def->max_steps : 1000000);
    e->fixed = def->step > 0;
    if (e->fixed) {
        flag |= ERKStepSetFixedStep(e->mem, def->step);
    } else {
        flag |= ERKStepSStolerances(e->mem, def->rtol, def->atol);
        if (def->max_step > 0) flag |= ERKStepSetMaxStep(e->mem, def->max_step);
    }
    if (flag != 0) goto fail;
    return e;
fail:
    ef_err_set(err, EF_ESOLVER, "ERKStep set-up failed: %s",
               e->sun.last_msg[0] ? e->sun.last_msg : "out of memory");
    erk_free(e);
    return NULL;
}

static int erk_advance(void *p, double tout, double *y, ef_err *err)
{
    erk_impl *e = p;
    sunrealtype t;
    ERKStepSetStopTime(e->mem, tout);
    int flag = ERKStepEvolve(e->mem, tout, e->sun.y, &t, ARK_NORMAL);
    if (flag == ARK_TOO_MUCH_WORK)
        return ef_err_set(err, EF_ESOLVER, "ERKStep took [solver] max_steps steps without reaching "
                          "the frame at t = %g: raise max_steps, or check the tolerances", tout);
    if (flag < 0)
        return ef_err_set(err, EF_ESOLVER, "ERKStep failed before t = %g: %s", tout,
                          e->sun.last_msg);
    ef_sun_get(&e->sun, y);
    return 0;
}

static void erk_set_max_step(void *p, double hmax)
{
    erk_impl *e = p;
    if (!e->fixed) ERKStepSetMaxStep(e->mem, hmax > 0 ? hmax : 0.0);
}

static void erk_stats(const void *p, ef_solver_stats *st)
{
    const erk_impl *e = p;
    long expsteps, accsteps;
    ERKStepGetTimestepperStats(e->mem, &expsteps, &accsteps, &st->attempts,
                               &st->rhs_evals, &st->failed_steps);
    ERKStepGetNumSteps(e->mem, &st->steps);
}

const ef_solver_ops ef_solver_erk = {
    "erk", "table rtol atol step max_step max_steps", 0, 0, erk_create, erk_advance, erk_set_max_step,
    erk_stats, erk_free, NULL, NULL
};
