/* ef_kinsolve_grid — see ef_kinsolve.h: the kinetic density in space
 * (ef_kingrid) on CVODE's BDF with SPGMR.  The operator is linear, so
 * CVODE's Jacobian times a vector is the operator itself.  CVODE's
 * preconditioner is ef_kingrid's product of line solves, one factor per
 * direction (angle, x, y): each inverts its direction's drift and
 * diffusion exactly, so GMRES is left with what the product misses, the
 * directions' coupling, which is O(gamma^2).  Every preconditioner factor
 * keeps a vector's sum and the operator's columns add to zero, so every
 * vector in the Krylov space keeps the mass, and CVODE's steps keep it to
 * rounding: the mass error reported is a measurement, not a claim.  The
 * steady state's Newton can instead be preconditioned by the whole
 * operator's sparse LU (def->direct, ef_sparse), which keeps the
 * directions' coupling; its vectors keep the mass by a projection
 * (pnewton). */
#include "ef_kinsolve.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#include "ef_nvec.h"
#include "ef_sparse.h"

typedef struct kg {
    ef_kingrid *op;
    double gamma; /* the preconditioner's, from CVODE's set-up; the steady solve's pseudo-time */
    double mass;  /* of the initial state */
    void (*phi)(void *ctx, const double *f, double *out); /* NULL: linear */
    void *phi_ctx;
    double *pbuf;     /* the potential at the last rate's state */
    N_Vector yn, fn;  /* the steady Newton's state and rate there (its difference quotients) */
    N_Vector wn;      /* and their work vector */
    /* the steady solve's direct preconditioner: the sparse LU of I - s A
     * at the frozen potential (NULL: the split one) and its triplets */
    ef_sparse_lu *lu;
    double lu_s;      /* its s (gamma is CVODE's between the steady attempts) */
    double *pnull;    /* (I - s A)^-1 y of unit sum: the steady mode at the frozen potential */
    int64_t *trow, *tcol;
    double *tval;
    size_t tnz;
    double ptc; /* > 0: the pseudo-time step of the continuation (ptc_steady) */
    char msg[512];
} kg;

/* the sparse LU of I - s A, A as the grid's coefficients are now (its
 * triplets scaled by -s, then the identity's); the pattern's analysis
 * kept across calls */
static int lu_factor(kg *k, double s, ef_err *err)
{
    const size_t n = ef_kingrid_size(k->op);
    if (!k->trow) {
        const size_t m = ef_kingrid_triplets_max(k->op) + n;
        k->trow = malloc(m * sizeof *k->trow), k->tcol = malloc(m * sizeof *k->tcol), k->tval = malloc(m * sizeof *k->tval);
        if (!k->trow || !k->tcol || !k->tval)
            return ef_err_set(err, EF_ENOMEM, "out of memory for the steady solve's sparse matrix (%zu unknowns)", n);
    }
    const size_t e = ef_kingrid_triplets(k->op, k->trow, k->tcol, k->tval);
    for (size_t i = 0; i < e; i++) k->tval[i] *= -s;
    for (size_t i = 0; i < n; i++) k->trow[e + i] = k->tcol[e + i] = (int64_t)i, k->tval[e + i] = 1.0;
    int rc = 0;
    if (k->lu && e + n == k->tnz) {
        rc = ef_sparse_lu_refactor(k->lu, k->tval, err);
    } else {
        ef_sparse_lu_free(k->lu);
        k->tnz = e + n;
        k->lu = ef_sparse_lu_create(n, k->tnz, k->trow, k->tcol, k->tval, err);
        rc = k->lu ? 0 : err->code;
    }
    if (!rc) k->lu_s = s;
    return rc;
}

/* the potential at f into the grid's coefficients: the preconditioner's
 * (frozen until the next set-up) */
static int freeze(kg *k, const double *f, ef_err *err)
{
    if (!k->phi) return 0;
    k->phi(k->phi_ctx, f, k->pbuf);
    return ef_kingrid_set_potential(k->op, k->pbuf, err);
}

/* a non-finite rate is an unrecoverable failure (CV_RHSFUNC_FAIL): the
 * run stops with CVODE's flag instead of carrying a NaN to the outputs */
static int rhs(sunrealtype t, N_Vector y, N_Vector ydot, void *user)
{
    (void)t;
    const kg *k = user;
    double *d = N_VGetArrayPointer(ydot);
    const double *f = N_VGetArrayPointer(y);
    if (k->phi) {
        k->phi(k->phi_ctx, f, k->pbuf);
        ef_kingrid_apply_in(k->op, k->pbuf, f, d);
    } else {
        ef_kingrid_apply(k->op, EF_KG_ALL, f, d);
    }
    double s = 0; /* d * 0 is 0 for a finite d, NaN for an infinite or NaN one */
    for (size_t i = 0, n = ef_kingrid_size(k->op); i < n; i++) s += d[i] * 0.0;
    return s == 0 ? 0 : -1;
}

/* z's sum made target, the difference shared in proportion to |z| (zeros
 * stay zero) */
static void put_sum(double target, double *z, size_t n)
{
    double sz = 0, sa = 0;
    for (size_t i = 0; i < n; i++) sz += z[i], sa += fabs(z[i]);
    if (!(sa > 0)) return;
    const double w = (target - sz) / sa;
    for (size_t i = 0; i < n; i++) z[i] += w * fabs(z[i]);
}

/* The preconditioner keeps r's sum in exact arithmetic; the banded LU's
 * rounding (pivoting) does not, and over hundreds of steps on 470,000
 * unknowns the mass drifted by 9e-12.  The sum's rounding error is put
 * back. */
static void keep_sum(const double *r, double *z, size_t n)
{
    double sr = 0;
    for (size_t i = 0; i < n; i++) sr += r[i];
    put_sum(sr, z, n);
}

/* J v by the forward difference (F(y + sigma v) - F(y)) / sigma, sigma =
 * sqrt(machine epsilon) |y| / |v|, tmp a work vector.  The exact J v adds
 * to zero (F's every value does); the difference's rounding, divided by
 * sigma, does not, and would leak mass through every Krylov vector: its
 * sum is put back to zero. */
static int dq(kg *k, N_Vector v, N_Vector Jv, N_Vector y, N_Vector fy, N_Vector tmp)
{
    const double nv = sqrt(N_VDotProd(v, v)), ny = sqrt(N_VDotProd(y, y));
    if (!(nv > 0)) {
        N_VConst(0.0, Jv);
        return 0;
    }
    const double sigma = 1.4901161193847656e-08 * (ny > 0 ? ny : 1.0) / nv;
    N_VLinearSum(1.0, y, sigma, v, tmp);
    const int r = rhs(0, tmp, Jv, k);
    N_VLinearSum(1.0 / sigma, Jv, -1.0 / sigma, fy, Jv);
    put_sum(0.0, N_VGetArrayPointer(Jv), ef_kingrid_size(k->op));
    return r;
}

/* J v.  Linear: the operator itself, for CVODE's Jacobian times v (jtimes)
 * and the steady solve's GMRES product (atimes).  With a potential of f
 * or limited faces: the difference quotient, at the Newton state yn for
 * atimes */
static int atimes(void *user, N_Vector v, N_Vector z)
{
    kg *k = user;
    if (!k->phi && !ef_kingrid_limited(k->op)) {
        ef_kingrid_apply(k->op, EF_KG_ALL, N_VGetArrayPointer(v), N_VGetArrayPointer(z));
        return 0;
    }
    const int r = dq(k, v, z, k->yn, k->fn, k->wn);
    if (k->ptc > 0) N_VLinearSum(1.0 / k->ptc, v, -1.0, z, z); /* (I / tau - J) v */
    return r;
}

static int jtimes(N_Vector v, N_Vector Jv, sunrealtype t, N_Vector y, N_Vector fy, void *user, N_Vector tmp)
{
    (void)t;
    kg *k = user;
    return k->phi || ef_kingrid_limited(k->op) ? dq(k, v, Jv, y, fy, tmp) : atimes(user, v, Jv);
}

static int psetup(sunrealtype t, N_Vector y, N_Vector fy, sunbooleantype jok, sunbooleantype *jcur,
                  sunrealtype gamma, void *user)
{
    (void)t, (void)fy;
    kg *k = user;
    k->gamma = gamma;
    /* the frozen potential is the Jacobian data: refreshed unless CVODE
     * says it may be reused, and reported so (a stale one lets CVODE retry
     * with a fresh set-up when its Newton iteration fails) */
    *jcur = k->phi ? !jok : SUNTRUE;
    ef_err err = { 0 };
    if ((!jok && freeze(k, N_VGetArrayPointer(y), &err)) || ef_kingrid_factor(k->op, gamma, &err)) {
        snprintf(k->msg, sizeof k->msg, "%.500s", err.msg);
        return -1; /* unrecoverable: CVODE stops with CV_LSETUP_FAIL */
    }
    return 0;
}

static int psolve(sunrealtype t, N_Vector y, N_Vector fy, N_Vector r, N_Vector z, sunrealtype gamma,
                  sunrealtype delta, int lr, void *user)
{
    (void)t, (void)y, (void)fy, (void)delta, (void)lr;
    const kg *k = user;
    ef_kingrid_precond(k->op, gamma, N_VGetArrayPointer(r), N_VGetArrayPointer(z));
    keep_sum(N_VGetArrayPointer(r), N_VGetArrayPointer(z), ef_kingrid_size(k->op));
    return 0;
}

/* the share of the mass that moves per second: ||A f||_1 dV / mass */
static double rate(kg *k, N_Vector y, N_Vector work)
{
    double *d = N_VGetArrayPointer(work);
    rhs(0, y, work, k);
    double s = 0;
    for (size_t i = 0, n = ef_kingrid_size(k->op); i < n; i++) s += fabs(d[i]);
    return s * ef_kingrid_volume(k->op) / k->mass;
}

/* ---- the steady solve: Newton on A f = 0 with GMRES ------------------------ */

/* z = -s P(s)^-1 r: for a pseudo-time s long against the operator's
 * times, P(s) = prod (I - s A_d) ~ -s A, so z ~ A^-1 r, and the
 * preconditioned residual GMRES measures is about the error it leaves */
static int pnewton(void *user, N_Vector r, N_Vector z, sunrealtype tol, int lr)
{
    (void)tol, (void)lr;
    kg *k = user;
    if (k->lu) {
        /* (I - s A)^-1 multiplies the steady mode by 1 and every other
         * mode by 1 / (1 + s |lambda|), and -s then makes whatever lands
         * on the steady mode a mass change: r's rounding away from a zero
         * sum, the solve's, s |A| eps of z.  Newton's every r is a rate,
         * of zero sum (J's columns add to zero), and so must its every
         * step be: z's steady mode is taken out, the multiple of pnull
         * that makes its sum zero (to rounding) */
        ef_err err = { 0 };
        double *zz = N_VGetArrayPointer(z);
        if (ef_sparse_lu_solve(k->lu, N_VGetArrayPointer(r), zz, &err)) {
            snprintf(k->msg, sizeof k->msg, "%.500s", err.msg);
            return -1;
        }
        const size_t n = ef_kingrid_size(k->op);
        if (k->ptc > 0) { /* s (I - s A)^-1 ~ (I / tau - J)^-1 for s near tau: no steady mode to take out */
            N_VScale(k->lu_s, z, z);
            return 0;
        }
        double sz = 0;
        for (size_t i = 0; i < n; i++) sz += zz[i];
        for (size_t i = 0; i < n; i++) zz[i] = -k->lu_s * (zz[i] - sz * k->pnull[i]);
        return 0;
    } else {
        ef_kingrid_precond(k->op, k->gamma, N_VGetArrayPointer(r), N_VGetArrayPointer(z));
    }
    keep_sum(N_VGetArrayPointer(r), N_VGetArrayPointer(z), ef_kingrid_size(k->op));
    N_VScale(-k->gamma, z, z);
    return 0;
}

/* The steady solve's GMRES (60 vectors, 4 restarts; atimes, pnewton) and
 * the difference quotients' base point, rate and work vector (k->yn, fn,
 * wn), shared by Newton, the continuation and the stability test.  NULL
 * with err set (naming what, and SUNDIALS's flag) if it cannot be had. */
static void gmres_close(kg *k, SUNLinearSolver gm)
{
    if (gm) SUNLinSolFree(gm);
    if (k->yn) N_VDestroy(k->yn);
    if (k->fn) N_VDestroy(k->fn);
    if (k->wn) N_VDestroy(k->wn);
    k->yn = k->fn = k->wn = NULL;
}

static SUNLinearSolver gmres_open(kg *k, N_Vector y, SUNContext ctx, const char *what, ef_err *err)
{
    k->yn = N_VClone(y), k->fn = N_VClone(y), k->wn = N_VClone(y);
    SUNLinearSolver gm = k->yn && k->fn && k->wn ? SUNLinSol_SPGMR(y, SUN_PREC_LEFT, 60, ctx) : NULL;
    int flag = 0;
    if (!gm) {
        ef_err_set(err, EF_ENOMEM, "out of memory for %s's GMRES", what);
    } else if ((flag = SUNLinSolSetATimes(gm, k, atimes)) || (flag = SUNLinSolSetPreconditioner(gm, k, NULL, pnewton))
               || (flag = SUNLinSol_SPGMRSetMaxRestarts(gm, 4)) || (flag = SUNLinSolInitialize(gm))
               || (flag = SUNLinSolSetup(gm, NULL))) {
        ef_err_set(err, EF_ESOLVER, "%s's GMRES set-up failed (SUNLinSol flag %d)", what, flag);
        SUNLinSolFree(gm), gm = NULL;
    }
    if (!gm) gmres_close(k, NULL);
    return gm;
}

/* Newton steps from y: J d = -F(y), y += d, until a step changes less than
 * tol of the mass (L1).  Linear (no potential of f), J = A and one step is
 * exact up to GMRES's tolerance; with one, J v is the difference quotient
 * and the preconditioner is refrozen at each step's y.  Returns 1 if steady (y updated), 0 if GMRES did
 * not get there (y as it was), or an error. */
static int polish(kg *k, SUNContext ctx, N_Vector y, double tol, ef_kinsolve_stats *st, ef_err *err)
{
    const size_t n = ef_kingrid_size(k->op);
    const double scale = k->mass / ef_kingrid_volume(k->op); /* the L1 norm of the unit mass */
    N_Vector b = N_VClone(y), d = N_VClone(y), y0 = N_VClone(y);
    int rc = 0, flag = 0;
    SUNLinearSolver gm = NULL;
    if (!b || !d || !y0) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the steady solve's GMRES");
    else if (!(gm = gmres_open(k, y, ctx, "the steady solve", err))) rc = err->code;
    if (!rc) N_VScale(1.0, y, y0);
    for (int it = 0; it < 6 && !rc; it++) {
        rhs(0, y, b, k);
        if (k->phi) { /* the difference quotients' base point */
            N_VScale(1.0, y, k->yn), N_VScale(1.0, b, k->fn);
            /* the LU stays as it was factored: a preconditioner, GMRES makes up
             * for the potential's change */
            if ((rc = freeze(k, N_VGetArrayPointer(y), err)) || (!k->lu && (rc = ef_kingrid_factor(k->op, k->gamma, err))))
                break;
        }
        N_VScale(-1.0, b, b);
        N_VConst(0.0, d);
        flag = SUNLinSolSolve(gm, NULL, d, b, 0.1 * tol * scale / sqrt((double)n));
        st->gmres_iters += SUNLinSolNumIters(gm);
        if (flag < 0) {
            rc = ef_err_set(err, EF_ESOLVER, "the steady solve's GMRES failed (SUNLinSol flag %d)", flag);
            break;
        }
        if (flag > 0) break; /* not converged: back to time steps */
        N_VLinearSum(1.0, y, 1.0, d, y);
        st->newton_steps++;
        double change = 0;
        const double *dd = N_VGetArrayPointer(d);
        for (size_t i = 0; i < n; i++) change += fabs(dd[i]);
        st->residual = change / scale;
        if (st->residual <= tol) {
            rc = 1;
            break;
        }
    }
    if (rc == 0 && y0) {
        N_VScale(1.0, y0, y);
        /* CVODE goes on from y: the preconditioner's potential too */
        rc = freeze(k, N_VGetArrayPointer(y), err);
    }
    gmres_close(k, gm);
    if (b) N_VDestroy(b);
    if (d) N_VDestroy(d);
    if (y0) N_VDestroy(y0);
    return rc;
}

/* The steady solve's pseudo-time: 1e9 over the operator's fastest rate */
static double steady_s(const kg *k)
{
    double fastest = 0;
    for (int p = 0; p < 3; p++) fastest = fmax(fastest, ef_kingrid_rate(k->op, p));
    return 1e9 / (fastest > 0 ? fastest : 1.0);
}

/* a factorisation done: counted, its time, memory and ordering into st */
static void count_factor(const kg *k, ef_kinsolve_stats *st)
{
    const ef_sparse_info in = ef_sparse_lu_info(k->lu);
    st->lu_factors++, st->lu_seconds += in.seconds, st->lu_bytes = in.factor_bytes;
    st->lu_ordering = ef_sparse_ordering_name(in.ordering);
}

/* The LU's memory was not there: given back, and the path taken instead
 * (st->lu_failed says so).  0. */
static int lu_drop(kg *k, ef_kinsolve_stats *st, ef_err *err)
{
    ef_sparse_lu_free(k->lu), k->lu = NULL;
    free(k->pnull), free(k->trow), free(k->tcol), free(k->tval);
    k->pnull = NULL, k->trow = k->tcol = NULL, k->tval = NULL;
    st->lu_failed = 1;
    *err = (ef_err){ 0 };
    return 0;
}

/* the LU of I - s A at the potential of y, s = 1e9 over the operator's
 * fastest rate, and pnull = (I - s A)^-1 y of unit sum: -s (I - s A)^-1
 * is A^-1 (1 + 1 / (s lambda))^-1 on a mode of rate lambda, A's inverse to
 * within 1e-3 on every mode up to 1e6 times slower than the fastest (the
 * steady mode is projected out, pnewton).  Linear, a second call keeps
 * the LU and makes pnull alone.  0; 0 without the LU (k->lu NULL) where
 * its memory is not there; or an error. */
static int direct_factor(kg *k, N_Vector y, ef_kinsolve_stats *st, ef_err *err)
{
    const size_t n = ef_kingrid_size(k->op);
    int rc = 0;
    if (!k->pnull && !(k->pnull = malloc(n * sizeof *k->pnull))) rc = EF_ENOMEM;
    /* linear: the operator does not change, nor its LU */
    const int again = k->lu && !k->phi;
    if (!rc && !again) {
        rc = freeze(k, N_VGetArrayPointer(y), err);
        if (!rc) rc = lu_factor(k, steady_s(k), err);
    }
    if (rc == EF_ENOMEM) return lu_drop(k, st, err); /* the path instead */
    if (!rc) rc = ef_sparse_lu_solve(k->lu, N_VGetArrayPointer(y), k->pnull, err);
    if (!rc) {
        double sum = 0;
        for (size_t i = 0; i < n; i++) sum += k->pnull[i];
        for (size_t i = 0; i < n; i++) k->pnull[i] /= sum;
        if (!again) count_factor(k, st);
    }
    return rc;
}

/* Toward the steady state with a mean field: pseudo-transient
 * continuation (Kelley & Keyes, SIAM J. Numer. Anal. 35, 1998).  Implicit
 * Euler steps (f - f_k) / tau = F(f), one Newton step each: (I / tau - J)
 * d = F(f_k), J v by the difference quotient at f_k, GMRES preconditioned
 * by s (I - s A(phi))^-1, the sparse LU at a frozen potential, which
 * is (I / s - J)^-1 but for the potential's own change with f.  tau grows
 * as the rate falls (switched evolution relaxation, tau F fixed) and by
 * at least 1.3 a step, so the steps become Newton's on F = 0.  CVODE's
 * path holds each step to an accuracy (1,524 steps on the channel at
 * 0.25 cm, 18 angles); here only Newton's reach and positivity limit tau
 * (18 steps there, to the same steady state: docs/kinetic.md).
 * - The first step moves a tenth of the mass (tau = 0.1 / rate).
 * - A step that leaves a density below -1e-3 of the largest, or GMRES
 *   short of its tolerance, is retried at tau / 2; one within that has its
 *   negative values, Newton's linearisation's undershoot, set to 0 (the
 *   mass put back).
 * - The LU is refactored when tau leaves a factor 10 of its own, after more
 *   than 25 GMRES iterations, or after a retry: it only preconditions (a
 *   factor 3 and 12 took 10 factorisations at 0.2 cm, 36 angles, and 60 s;
 *   these 6 and 52 s).
 * Returns 1 once a step changes less than `hand` of the mass (L1), the
 * hand-over to Newton (direct_steady); 0 if tau falls 1e6 below its start
 * or 400 steps pass (the path then; y somewhere along this one, which the
 * path, from its own start, ignores); or an error. */
static int ptc_steady(kg *k, SUNContext ctx, N_Vector y, double hand, ef_kinsolve_stats *st, ef_err *err)
{
    enum { MAXSTEPS = 400 };
    const double first = 0.1, grow = 1.3, shrink = 2, clip = 1e-3;
    const size_t n = ef_kingrid_size(k->op);
    const double scale = k->mass / ef_kingrid_volume(k->op); /* the L1 norm of the unit mass */
    const double tau_max = steady_s(k);
    N_Vector b = N_VClone(y), d = N_VClone(y), y1 = N_VClone(y);
    int rc = 0, flag = 0, refactor = 1, nolu = 0;
    SUNLinearSolver gm = NULL;
    if (!b || !d || !y1) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the continuation's GMRES");
    else if (!(gm = gmres_open(k, y, ctx, "the continuation", err))) rc = err->code;
    double tau = 0, tau_min = 0, Fprev = 0;
    for (int it = 0; it < MAXSTEPS && !rc; it++) {
        rhs(0, y, b, k);
        double Fn = 0; /* the rate: the share of the mass moving per second */
        const double *bb = N_VGetArrayPointer(b);
        for (size_t i = 0; i < n; i++) Fn += fabs(bb[i]);
        Fn /= scale;
        if (!(Fn > 0)) break; /* steady already (or not finite: the path reports it) */
        if (it == 0) tau = fmin(tau_max, first / Fn), tau_min = 1e-6 * tau;
        else tau = fmin(tau_max, tau * fmax(grow, fmin(10.0, Fprev / Fn)));
        Fprev = Fn;
        N_VScale(1.0, y, k->yn), N_VScale(1.0, b, k->fn);
        double change = -1;
        while (tau >= tau_min) {
            if (refactor || tau > 10 * k->lu_s || tau < k->lu_s / 10) {
                if ((rc = freeze(k, N_VGetArrayPointer(y), err))) break;
                if ((rc = lu_factor(k, tau, err))) {
                    if (rc == EF_ENOMEM) rc = lu_drop(k, st, err), nolu = 1;
                    break;
                }
                count_factor(k, st);
                refactor = 0;
            }
            k->ptc = tau;
            N_VConst(0.0, d);
            flag = SUNLinSolSolve(gm, NULL, d, b, 1e-3 * Fn * scale / sqrt((double)n));
            st->gmres_iters += SUNLinSolNumIters(gm);
            k->ptc = 0;
            if (flag < 0) {
                rc = ef_err_set(err, EF_ESOLVER, "the steady solve's GMRES failed (SUNLinSol flag %d)", flag);
                break;
            }
            refactor = SUNLinSolNumIters(gm) > 25;
            N_VLinearSum(1.0, y, 1.0, d, y1);
            double *yy = N_VGetArrayPointer(y1), lo = 0, hi = 0;
            for (size_t i = 0; i < n; i++) lo = fmin(lo, yy[i]), hi = fmax(hi, yy[i]);
            if (flag == 0 && lo >= -clip * hi) {
                for (size_t i = 0; i < n; i++) yy[i] = fmax(yy[i], 0.0);
                put_sum(k->mass / ef_kingrid_volume(k->op), yy, n);
                change = 0;
                const double *yo = N_VGetArrayPointer(y);
                for (size_t i = 0; i < n; i++) change += fabs(yy[i] - yo[i]);
                change /= scale;
                N_VScale(1.0, y1, y);
                st->ptc_steps++;
                break;
            }
            tau /= shrink, refactor = 1;
        }
        if (rc || nolu || change < 0) break; /* an error, no memory for the LU, or tau gone below tau_min */
        if (change <= hand) {
            rc = 1;
            break;
        }
    }
    gmres_close(k, gm);
    if (b) N_VDestroy(b);
    if (d) N_VDestroy(d);
    if (y1) N_VDestroy(y1);
    return rc;
}

/* Newton and the continuation converge to any steady state, an unstable
 * one too; time does not.  Measured: the mean-field case at eps0 = 5000
 * (0.4 cm, 18 angles) gave a steady state that, perturbed by 1e-3, left
 * it after 100-250 s for the path's (docs/kinetic.md).  So the state is
 * tested: power iteration on the linearised implicit Euler propagator
 * P = (I - tau J)^-1 at y, on zero-sum vectors (J's other eigenvectors:
 * the steady mode is left out), J v by difference quotients, each
 * application a GMRES solve preconditioned by the LU of I - tau A at y's
 * potential.  P's eigenvalues are 1 / (1 - tau lambda): inside the unit
 * disc for every Re lambda < 0, outside it for lambda in the disc
 * |1 - tau lambda| < 1 (centre and radius 1 / tau), so a growing iterate
 * is an unstable mode there.  tau = 10 s (growth rates up to 0.2 /s; the
 * case above's is about 0.03 /s, P's 1.38); 30 iterations, and the growth
 * per iteration over the last 5 is st->stability_mu.  0 (st set), or an
 * error. */
static int stability(kg *k, SUNContext ctx, N_Vector y, ef_kinsolve_stats *st, ef_err *err)
{
    enum { ITERS = 30, LAST = 5 };
    const double tau = 10.0;
    const size_t n = ef_kingrid_size(k->op);
    N_Vector v = N_VClone(y), w = N_VClone(y);
    int rc = 0, flag = 0;
    SUNLinearSolver gm = NULL;
    if (!v || !w) rc = ef_err_set(err, EF_ENOMEM, "out of memory for the stability test's GMRES");
    else if (!(gm = gmres_open(k, y, ctx, "the stability test", err))) rc = err->code;
    if (!rc) rc = freeze(k, N_VGetArrayPointer(y), err);
    if (!rc) rc = lu_factor(k, tau, err);
    if (!rc) {
        count_factor(k, st);
        rhs(0, y, k->fn, k), N_VScale(1.0, y, k->yn);
        /* the start: y's own shape times a fixed pseudo-random sign, its sum taken out */
        double *vv = N_VGetArrayPointer(v), sv = 0;
        const double *yy = N_VGetArrayPointer(y);
        for (size_t i = 0; i < n; i++) vv[i] = yy[i] * sin(12.9898 * (double)i + 1.0), sv += vv[i];
        for (size_t i = 0; i < n; i++) vv[i] -= sv / k->mass * ef_kingrid_volume(k->op) * yy[i];
        N_VScale(1.0 / sqrt(N_VDotProd(v, v)), v, v);
        double logg = 0;
        k->ptc = tau;
        for (int it = 0; it < ITERS && !rc; it++) {
            N_VScale(1.0 / tau, v, w); /* (I / tau - J) x = v / tau: x = P v */
            N_VConst(0.0, v);
            flag = SUNLinSolSolve(gm, NULL, v, w, 1e-6); /* the power iteration forgives an inexact solve */
            st->gmres_iters += SUNLinSolNumIters(gm);
            if (flag < 0) {
                rc = ef_err_set(err, EF_ESOLVER, "the stability test's GMRES failed (SUNLinSol flag %d)", flag);
                break;
            }
            put_sum(0.0, N_VGetArrayPointer(v), n);
            const double g = sqrt(N_VDotProd(v, v));
            if (!(g > 0) || !isfinite(g)) {
                rc = ef_err_set(err, EF_ESOLVER, "the stability test's iterate is %g", g);
                break;
            }
            N_VScale(1.0 / g, v, v);
            if (it >= ITERS - LAST) logg += log(g);
        }
        k->ptc = 0;
        st->stability_mu = exp(logg / LAST);
        st->stability_tau = tau;
    }
    gmres_close(k, gm);
    if (v) N_VDestroy(v);
    if (w) N_VDestroy(w);
    return rc;
}

/* The steady state the direct way, from y: the LU, the inverse
 * iteration's step M^-1 y scaled to y's mass, and Newton preconditioned
 * by the LU.  1 steady (y updated), 0 not (y then the inverse iteration's
 * step, which CVODE's path, from its own start, ignores; or y as it was
 * without the LU's memory), or an error.  With a potential of f, the
 * continuation (ptc_steady) takes the place of the inverse iteration:
 * on the channel (0.25 cm, 18 angles, interactions = yes) Newton from the
 * start did not converge, nor did a continuation in the pairs' strength
 * from 0, even at its first 1/64 (the walls-alone steady state packs the
 * mass into the outlet's corner cell, and the pairs' field there moved
 * 40 % of the mass in one Newton step). */
static int direct_steady(kg *k, SUNContext ctx, N_Vector y, double tol, ef_kinsolve_stats *st, ef_err *err)
{
    if (k->phi) { /* nonlinear: the continuation first, then Newton; a hand-over that
                   * Newton cannot finish goes on with a stricter one */
        for (double hand = 1e-3; hand >= 1e-9; hand *= 1e-2) {
            int p = ptc_steady(k, ctx, y, hand, st, err);
            if (p != 1) return p;
            if ((p = direct_factor(k, y, st, err)) || !k->lu) return p;
            if ((p = polish(k, ctx, y, tol, st, err)) != 1) {
                if (p) return p;
                continue;
            }
            if ((p = stability(k, ctx, y, st, err))) return p;
            st->ptc_mu = st->stability_mu;
            if (st->stability_mu <= 1) return 1;
            return 0; /* unstable: the path, from the start */
        }
        return 0;
    }
    int p = direct_factor(k, y, st, err);
    if (p || !k->lu) return p;
    const size_t n = ef_kingrid_size(k->op);
    double *yy = N_VGetArrayPointer(y);
    const double c = k->mass / ef_kingrid_mass(k->op, k->pnull); /* compensated: the mass to rounding */
    for (size_t i = 0; i < n; i++) yy[i] = c * k->pnull[i];
    return polish(k, ctx, y, tol, st, err);
}

static void handler(int code, const char *module, const char *function, char *msg, void *user)
{
    kg *k = user;
    snprintf(k->msg, sizeof k->msg, "%s %s (flag %d): %s", module, function, code, msg);
}

int ef_kinsolve_grid(const ef_kinsolve_grid_def *def, double *f, ef_kinsolve_stats *st, ef_err *err)
{
    const size_t n = ef_kingrid_size(def->op);
    memset(st, 0, sizeof *st);
    kg k = { .op = def->op, .mass = ef_kingrid_mass(def->op, f), .phi = def->phi, .phi_ctx = def->phi_ctx };
    if (!(k.mass > 0) || !isfinite(k.mass))
        return ef_err_set(err, EF_EINPUT, "the kinetic grid's initial density has mass %g (needs > 0)", k.mass);
    SUNContext ctx = NULL;
    N_Vector y = NULL, work = NULL;
    SUNLinearSolver ls = NULL;
    void *cv = NULL;
    int rc = 0, flag = 0;
    if (SUNContext_Create(NULL, &ctx) != 0) return ef_err_set(err, EF_ESOLVER, "SUNDIALS context creation failed");
    y = ef_nvec_new((sunindextype)n, def->threads, ctx);
    work = y ? N_VClone(y) : NULL;
    cv = CVodeCreate(CV_BDF, ctx);
    if (!y || !work || !cv) {
        rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic solver (%zu unknowns)", n);
        goto done;
    }
    memcpy(N_VGetArrayPointer(y), f, n * sizeof *f);
    if (k.phi && !(k.pbuf = malloc(n * sizeof *k.pbuf))) {
        rc = ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic potential");
        goto done;
    }
    if ((rc = freeze(&k, f, err))) goto done;
    /* 30 Krylov vectors and a linear tolerance of 1e-5 of the nonlinear
     * one (CVODE's defaults: 5 and 0.05): with the defaults the Krylov
     * error became the local error CVODE saw, and held the step at 0.055 s
     * for 27,000 steps on the channel (docs/kinetic.md) */
    ls = SUNLinSol_SPGMR(y, SUN_PREC_LEFT, 30, ctx);
    CVodeSetErrHandlerFn(cv, handler, &k);
    /* to the steady state only the end point matters, and Newton sets its
     * accuracy (steady_tol): the path there runs at rtol 1e-4 and an atol
     * of 1e-6 of the mean density, unless the case asks for looser.  At
     * the case's transient tolerances (1e-10, 1e-14) the channel's 0.25 cm
     * grid with 36 angles took 1794 steps and 196 s; at these, 339 steps
     * and 8.3 s, to the same state (histograms 1.2e-10 apart in L1) */
    const int steady = def->nframes <= 0 && !(def->t_end > 0);
    const double mean = k.mass / ((double)n * ef_kingrid_volume(def->op));
    const double rtol = steady ? fmax(def->rtol, 1e-4) : def->rtol, atol = steady ? fmax(def->atol, 1e-6 * mean) : def->atol;
    if ((flag = CVodeInit(cv, rhs, 0.0, y)) || (flag = CVodeSetUserData(cv, &k))
        || (flag = CVodeSStolerances(cv, rtol, atol)) || (flag = CVodeSetMaxNumSteps(cv, 1000000))
        || !ls || (flag = CVodeSetLinearSolver(cv, ls, NULL))
        || (flag = CVodeSetJacTimes(cv, NULL, jtimes))
        || (flag = CVodeSetPreconditioner(cv, psetup, psolve)) || (flag = CVodeSetEpsLin(cv, 1e-5))) {
        rc = ef_err_set(err, EF_ESOLVER, "the kinetic solver's set-up failed (CVODE flag %d): %s", flag,
                        k.msg[0] ? k.msg : "no message");
        goto done;
    }
    double t = 0.0;
    if (def->nframes > 0) {
        /* the frames: CVODE's interpolant at each (exact to its order) */
        for (int j = 0; j < def->nframes && flag >= 0; j++) {
            if (def->frame_t[j] > t) flag = CVode(cv, def->frame_t[j], y, &t, CV_NORMAL);
            if (flag >= 0) def->frame(def->frame_ctx, j, N_VGetArrayPointer(y));
        }
        if (flag >= 0) st->residual = rate(&k, y, work);
    } else if (def->t_end > 0) {
        flag = CVode(cv, def->t_end, y, &t, CV_NORMAL);
        if (flag >= 0) st->residual = rate(&k, y, work);
    } else {
        /* to the steady state: CVODE until the density moves less than 1 %
         * of its mass over the time run so far, then Newton at a pseudo-time
         * of 3 of CVODE's last steps (the preconditioner's splitting is
         * good there: CVODE's own solves converged with it) */
        double tout = def->t_first;
        /* 1 steady, 0 not yet, or an error: the direct way first, then the path */
        int p = def->direct ? direct_steady(&k, ctx, y, def->steady_tol, st, err) : 0;
        const int direct_done = p == 1;
        while (p == 0 && flag >= 0) {
            tout = fmin(tout, def->t_max);
            flag = CVode(cv, tout, y, &t, CV_NORMAL);
            if (flag < 0) break;
            st->residual = rate(&k, y, work);
            if (st->residual * t <= 1e-2) {
                double h = 0;
                CVodeGetLastStep(cv, &h);
                p = def->direct && !st->lu_failed ? direct_factor(&k, y, st, err) : 0;
                if (!p && !k.lu) { /* the split preconditioner, at 3 steps */
                    k.gamma = 3 * h;
                    p = freeze(&k, N_VGetArrayPointer(y), err);
                    if (!p) p = ef_kingrid_factor(k.op, k.gamma, err);
                }
                if (!p) p = polish(&k, ctx, y, def->steady_tol, st, err);
            }
            if (p || tout >= def->t_max) break;
            tout *= 1.5;
        }
        if (p < 0) {
            rc = p;
            goto done;
        }
        /* the path's end is Newton's too, and tested the same way (where the LU is there) */
        if (p == 1 && !direct_done && k.phi && k.lu && (rc = stability(&k, ctx, y, st, err))) goto done;
        if (p == 1) {
            st->steady = 1;
            st->unstable = st->stability_mu > 1;
            st->moving = rate(&k, y, work);
        }
    }
    if (flag < 0) {
        rc = ef_err_set(err, EF_ESOLVER, "the kinetic solver failed at t = %g s (CVODE flag %d): %s", t, flag,
                        k.msg[0] ? k.msg : "no message");
        goto done;
    }
    if (!st->steady) st->moving = st->residual;
    st->t = t;
    memcpy(f, N_VGetArrayPointer(y), n * sizeof *f);
    ef_kinsolve_cvode_stats(cv, st);
done:
    if (cv) CVodeFree(&cv);
    if (ls) SUNLinSolFree(ls);
    if (y) N_VDestroy(y);
    if (work) N_VDestroy(work);
    SUNContext_Free(&ctx);
    free(k.pbuf);
    ef_sparse_lu_free(k.lu);
    free(k.pnull), free(k.trow), free(k.tcol), free(k.tval);
    return rc;
}
