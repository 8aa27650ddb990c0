/* ef_potential — the Berne–Pechukas Gaussian-overlap pair potential with
 * compact support (MODEL.md, "Pair potential"), with its analytic force and
 * torques.  Pure inline math: no state, no allocation, safe in any thread.
 *
 *   G(t)  = (l^2 - d^2) eta eta^T + d^2 Id,   eta = (cos t, sin t)
 *   M     = G(theta_i) + G(theta_j)
 *   q     = D^T M^-1 D,                       D = r_j - r_i
 *   a     = eps (1 - lambda^2 cos^2(theta_i - theta_j))^(-1/2)
 *   U     = a exp(-q / (1 - q))  for q < 1, else 0
 *
 * Derivatives (w = M^-1 D, f(q) = exp(-q/(1-q)), f' = -f/(1-q)^2):
 *   dq/dr_i      = -2 w                       so  F_i = -dU/dr_i = 2 a f' w
 *   dq/dtheta_i  = -2 (l^2 - d^2) (w . eta_i')(w . eta_i),  eta' = (-sin, cos)
 *   da/dtheta_i  = -a lambda^2 C S / (1 - lambda^2 C^2),   C = cos, S = sin of
 *                  (theta_i - theta_j); da/dtheta_j is its negative.
 * Units: lengths cm, eps and U in g cm^2/s^2, torques in g cm^2/s^2 per rad. */
#ifndef EF_POTENTIAL_H
#define EF_POTENTIAL_H

#include <math.h>

typedef struct ef_bp_shape {
    double l2md2;   /* l^2 - d^2, cm^2 */
    double d2;      /* d^2, cm^2 */
    double lambda2; /* lambda^2, lambda = (l^2 - d^2)/(l^2 + d^2) */
} ef_bp_shape;

typedef struct ef_pair {
    double U;      /* pair energy */
    double fx, fy; /* force on i, -dU/dr_i; the force on j is its negative */
    double ti, tj; /* torques -dU/dtheta_i and -dU/dtheta_j */
} ef_pair;

static inline ef_bp_shape ef_bp_shape_make(double l, double d)
{
    double lam = (l * l - d * d) / (l * l + d * d);
    return (ef_bp_shape){ l * l - d * d, d * d, lam * lam };
}

/* Beyond this distance q >= 1 for every pair of angles: the largest
 * eigenvalue of M is at most 2 l^2, so q >= |D|^2 / (2 l^2). */
static inline double ef_bp_cutoff(double l) { return sqrt(2.0) * l; }

/* Pair (i, j): D = (dx, dy) = r_j - r_i, orientations (ci, si) and (cj, sj)
 * as unit vectors, strength eps.  Returns 1 and fills *out inside the
 * support; returns 0 (and leaves *out alone) where U = 0. */
static inline int ef_bp_pair(const ef_bp_shape *s, double eps, double dx,
                             double dy, double ci, double si, double cj,
                             double sj, ef_pair *out)
{
    /* No cheap |D| < sqrt(2) l test first: in a list of reach 1.2 sqrt(2) l
     * it fails for a third of the pairs, at random, and the branch
     * mispredicted cost more than the division it saved (7 % of a BAOAB
     * step at N = 1e4). */
    double m11 = s->l2md2 * (ci * ci + cj * cj) + 2.0 * s->d2;
    double m12 = s->l2md2 * (ci * si + cj * sj);
    double m22 = s->l2md2 * (si * si + sj * sj) + 2.0 * s->d2;
    double det = m11 * m22 - m12 * m12; /* >= 4 d^4 > 0 */
    /* the support's test q < 1 as det q < det: no division before the
     * branch, which then resolves sooner when it is mispredicted */
    double ux = m22 * dx - m12 * dy, uy = m11 * dy - m12 * dx; /* det M^-1 D */
    if (!(dx * ux + dy * uy < det)) return 0;
    double idet = 1.0 / det;
    double wx = ux * idet, wy = uy * idet;
    double q = dx * wx + dy * wy;
    if (!(q < 1.0)) return 0; /* rounding at the edge, where U is below 1e-300 anyway */

    double C = ci * cj + si * sj; /* cos(theta_i - theta_j) */
    double S = si * cj - ci * sj; /* sin(theta_i - theta_j) */
    double den = 1.0 - s->lambda2 * C * C;
    double rden = 1.0 / sqrt(den); /* one division for a and da_i */
    double a = eps * rden;
    double romq = 1.0 / (1.0 - q); /* one for f and f' */
    double f = exp(-q * romq);
    double fp = -f * romq * romq;

    double wei = wx * ci + wy * si, wpi = -wx * si + wy * ci;
    double wej = wx * cj + wy * sj, wpj = -wx * sj + wy * cj;
    double dq_i = -2.0 * s->l2md2 * wpi * wei;
    double dq_j = -2.0 * s->l2md2 * wpj * wej;
    double da_i = -a * s->lambda2 * C * S * (rden * rden);

    out->U = a * f;
    out->fx = 2.0 * a * fp * wx;
    out->fy = 2.0 * a * fp * wy;
    out->ti = -(da_i * f + a * fp * dq_i);
    out->tj = -(-da_i * f + a * fp * dq_j);
    return 1;
}

#endif
