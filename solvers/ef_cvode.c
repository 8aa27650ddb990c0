/* ef_cvode — CVODE kinds.  BDF uses Newton iteration with matrix-free
 * SPGMR (the Jacobian is never formed: 6 N unknowns, a dense matrix would
 * cost 36 N^2 numbers).  Adams uses the fixed-point solver: with CVODE's
 * default Newton solver and no linear solver it fails with flag -13. */
#include <stdlib.h>

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include "ef_solver.h"
#include "ef_sun.h"

typedef struct cvode_impl {
    ef_sun sun;
    void *mem;
    SUNLinearSolver ls;
    SUNNonlinearSolver nls;
} cvode_impl;

static void cv_free(void *p)
{
    cvode_impl *c = p;
    if (!c) return;
    if (c->mem) CVodeFree(&c->mem);
    if (c->ls) SUNLinSolFree(c->ls);
    if (c->nls) SUNNonlinSolFree(c->nls);
    ef_sun_fini(&c->sun);
    free(c);
}

static void *cv_create(int lmm, const ef_solver_def *def, ef_system *sys,
                       double t0, const double *y0, ef_err *err)
{
    cvode_impl *c = calloc(1, sizeof *c);
    if (!c) {
        ef_err_set(err, EF_ENOMEM, "out of memory");
        return NULL;
    }
    if (ef_sun_init(&c->sun, sys, y0, err) != 0) {
        free(c);
        return NULL;
    }
    int flag = 0;
    c->mem = CVodeCreate(lmm, c->sun.ctx);
    if (!c->mem) goto fail;
    flag |= CVodeSetErrHandlerFn(c->mem, ef_sun_errhandler, &c->sun);
    flag |= CVodeInit(c->mem, ef_sun_rhs, t0, c->sun.y);
    flag |= CVodeSetUserData(c->mem, &c->sun);
    flag |= CVodeSStolerances(c->mem, def->rtol, def->atol);
    flag |= CVodeSetMaxNumSteps(c->mem, def->max_steps > 0 ? def->max_steps : 1000000);
    if (def->max_step > 0) flag |= CVodeSetMaxStep(c->mem, def->max_step);
    if (lmm == CV_BDF) {
        c->ls = SUNLinSol_SPGMR(c->sun.y, SUN_PREC_NONE, 0, c->sun.ctx);
        if (!c->ls) goto fail;
        flag |= CVodeSetLinearSolver(c->mem, c->ls, NULL);
    } else {
        c->nls = SUNNonlinSol_FixedPoint(c->sun.y, 0, c->sun.ctx);
        if (!c->nls) goto fail;
        flag |= CVodeSetNonlinearSolver(c->mem, c->nls);
    }
    if (flag != 0) goto fail;
    return c;
fail:
    ef_err_set(err, EF_ESOLVER, "CVODE set-up failed: %s",
               c->sun.last_msg[0] ? c->sun.last_msg : "out of memory");
    cv_free(c);
    return NULL;
}

static void *bdf_create(const ef_solver_def *def, ef_system *sys, double t0,
                        const double *y0, ef_err *err)
{
    return cv_create(CV_BDF, def, sys, t0, y0, err);
}

static void *adams_create(const ef_solver_def *def, ef_system *sys, double t0,
                          const double *y0, ef_err *err)
{
    return cv_create(CV_ADAMS, def, sys, t0, y0, err);
}

static int cv_advance(void *p, double tout, double *y, ef_err *err)
{
    cvode_impl *c = p;
    sunrealtype t;
    CVodeSetStopTime(c->mem, tout);
    int flag = CVode(c->mem, tout, c->sun.y, &t, CV_NORMAL);
    if (flag == CV_TOO_MUCH_WORK)
        return ef_err_set(err, EF_ESOLVER, "CVODE took [solver] max_steps steps without reaching "
                          "the frame at t = %g: raise max_steps, or check the tolerances", tout);
    if (flag < 0)
        return ef_err_set(err, EF_ESOLVER, "CVODE failed before t = %g: %s", tout,
                          c->sun.last_msg);
    ef_sun_get(&c->sun, y);
    return 0;
}

static void cv_set_max_step(void *p, double hmax)
{
    cvode_impl *c = p;
    CVodeSetMaxStep(c->mem, hmax > 0 ? hmax : 0.0);
}

static void cv_stats(const void *p, ef_solver_stats *st)
{
    const cvode_impl *c = p;
    long v;
    CVodeGetNumSteps(c->mem, &st->steps);
    CVodeGetNumRhsEvals(c->mem, &st->rhs_evals);
    CVodeGetNumErrTestFails(c->mem, &st->failed_steps);
    CVodeGetNumNonlinSolvConvFails(c->mem, &st->nonlin_fails);
    st->attempts = st->steps + st->failed_steps + st->nonlin_fails;
    if (c->ls && CVodeGetNumLinRhsEvals(c->mem, &v) == 0) st->rhs_evals += v;
}

const ef_solver_ops ef_solver_cvode_bdf = {
    "cvode-bdf", "rtol atol max_step max_steps", 0, 0, bdf_create, cv_advance, cv_set_max_step, cv_stats, cv_free, NULL, NULL
};
const ef_solver_ops ef_solver_cvode_adams = {
    "cvode-adams", "rtol atol max_step max_steps", 0, 0, adams_create, cv_advance, cv_set_max_step, cv_stats, cv_free, NULL, NULL
};
