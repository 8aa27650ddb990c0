/* ef_verify_sde — strong and weak orders of the stochastic kinds, on one
 * Brownian path per particle shared by all step sizes (ef_solver_noise). */
#ifndef EF_VERIFY_SDE_H
#define EF_VERIFY_SDE_H

#include <stddef.h>

#include "ef_conv.h"
#include "ef_err.h"

/* Strong: root-mean-square state error at T = 2 s against the kind's own
 * run at step T/2048, for steps T/16 .. T/256 (256 free particles in shear,
 * A = 0.4, B = 0.7). */
int ef_verify_strong(const char *kind, ef_conv *c, ef_err *err);

/* Weak: error of E[vx^2] + E[x^2]/T^2 at T = 2 s in a uniform flow (exact
 * OU moments), estimated on M paths coupled to the kind's own fine run to
 * cut the sampling error: steps T/8 .. T/64 against T/2048 for lie and em,
 * T/2 .. T/16 against T/512 for strang and baoab. */
typedef struct ef_verify_weak_result {
    ef_conv c;                 /* |E f_h - E f| against h, fitted slope */
    double bias[EF_CONV_MAX];  /* coupled E f_h - E f_ref */
    double bias_se[EF_CONV_MAX];
    double ref, ref_se, exact; /* E f_ref (plain mean, its s.e.) and the exact E f */
    double seconds[EF_CONV_MAX]; /* wall time of a run at each step (M particles, own streams) */
} ef_verify_weak_result;
int ef_verify_weak(const char *kind, size_t M, ef_verify_weak_result *w, ef_err *err);

/* Zero noise: `kind` at A = B = 0 (inertial rotation, gamma = 0.83,
 * gammabar = 1.1) for one particle over T = 2 s in shear (flow "shear") or
 * planar extension ("extension") at G = 1.3, against ERK Dormand-Prince at
 * rtol 1e-12: max state error against the fixed step; *order gets the
 * kind's deterministic order (lie and strang: their ERK table's, which is
 * Heun-Euler's 2 here, since their O step is then the identity; baoab 2;
 * em 1).  Every drift, kick
 * and relaxation term of the stochastic kinds shows here, in a flow with a
 * gradient. */
int ef_verify_zero_noise(const char *kind, const char *flow, ef_conv *c, int *order, ef_err *err);

#endif
