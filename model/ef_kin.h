/* ef_kin — the kinetic (many-particle) limit of the model in its simplest
 * setting: the orientation density f(theta, t) of non-interacting particles
 * in a linear flow (no space: the homogeneous problem), for the reduced
 * model of fast relaxation (docs/kinetic.md derives it):
 *
 *   df/dt + d/dtheta (v f) = D f'',   theta in [0, pi), periodic,
 *   v(theta) = (gammabar / Gamma) g(theta, grad u),   D = B^2 / (2 Gamma^2),
 *   Gamma = gammabar + B^2 / 2,
 *
 * g Jeffery's rate.  In a linear flow v = a0 + ac cos 2 theta + as sin 2 theta
 * exactly, so a Fourier series f = sum_k c_k e^{2 i k theta} turns d/dtheta (v f)
 * into a coupling of neighbouring modes only: the discrete operator is exact
 * for every mode it keeps, and the error is the truncation at |k| <= M,
 * which falls faster than any power of M for this smooth density.
 *
 * The state: c_1 .. c_M as 2 M reals (Re, Im); c_0 = 1/pi is fixed (the
 * density is normalised over [0, pi), and d c_0 / dt = 0 exactly: the mass
 * is conserved by construction), c_{-k} = conj(c_k) (f is real). */
#ifndef EF_KIN_H
#define EF_KIN_H

#include <stddef.h>

#include "ef_err.h"

/* v(theta) = a0 + ac cos 2 theta + as sin 2 theta, rad/s */
typedef struct ef_kin_drift {
    double a0, ac, as;
} ef_kin_drift;

/* factor x Jeffery's rate in the flow gradient J (J[i][j] = du_i/dx_j) for
 * shape factor lambda: a0 = factor curl / 2, ac = factor lambda e12,
 * as = factor lambda (J11 - J00) / 2. */
ef_kin_drift ef_kin_jeffery_drift(const double J[2][2], double lambda, double factor);

/* The homogeneous problem: M modes, drift v, diffusion D (rad^2/s). */
typedef struct ef_kin_fourier {
    int M;
    ef_kin_drift v;
    double D;
} ef_kin_fourier;

/* dc/dt of the state c (2 M reals) with mode 0 equal to c0: the right-hand
 * side with c0 = 1/pi, its Jacobian times c with c0 = 0 (it is affine). */
void ef_kin_rhs(const ef_kin_fourier *p, double c0, const double *c, double *dc);

/* The part of the operator on mode k alone (diffusion and the mean drift):
 * dc_k/dt = (re + i im) c_k + (coupling to k - 1 and k + 1). */
void ef_kin_diagonal(const ef_kin_fourier *p, int k, double *re, double *im);

/* f(theta) of the state. */
double ef_kin_density(int M, const double *c, double theta);

/* The share of the density in each of nbins equal bins of [0, pi),
 * integrated exactly (mode by mode). */
void ef_kin_histogram(int M, const double *c, int nbins, double *freq);

/* The least of f over n equally spaced angles (a negative one: the
 * truncation is too coarse for the density's peaks). */
double ef_kin_min_density(int M, const double *c, int n);

/* The exact steady density at the n angles theta[] (normalised over
 * [0, pi)): the periodic solution of v f - D f' = const (the probability
 * flux), f(theta) ~ int_theta^{theta + pi} exp(Phi(theta) - Phi(phi)) dphi,
 * Phi' = v / D, by GSL's adaptive quadrature; 0 or an error. */
int ef_kin_steady_exact(const ef_kin_drift *v, double D, size_t n, const double *theta, double *f, ef_err *err);

#endif
