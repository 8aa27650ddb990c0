/* ef_exact — the exact answers of MODEL.md ("Limits that have exact
 * answers") that the studies and the tests compare with.  Pure functions.
 * Units: cm, s, rad. */
#ifndef EF_EXACT_H
#define EF_EXACT_H

/* Overdamped rotation theta' = g in shear u = (G y, 0), aspect ratio
 * r = l/d, theta(0) = th0: tan theta = -(1/r) tan(G r t/(r^2+1) + c),
 * continued through the branches (theta falls by pi per period
 * pi (r^2+1)/(G r)), and the rate -(G/(r^2+1)) (cos^2 + r^2 sin^2). */
double ef_exact_jeffery_theta(double G, double r, double th0, double t);
double ef_exact_jeffery_rate(double G, double r, double theta);

/* One particle with friction gamma and no interaction in u = (G y, 0)
 * (G = 0: the uniform flow (ux, uy)) from y0 = (x, y, vx, vy): out gets
 * (x, y, vx, vy) at t (derivation in docs/verification.md). */
void ef_exact_translation(double gamma, double G, double ux, double uy, const double *y0, double t,
                          double *out);

/* Time in [ta, tb] where the cubic Hermite interpolant of (y, y') crosses
 * `target` (bisection; the interpolant is accurate to O(dt^4)): for
 * timing a crossing between two samples. */
double ef_exact_hermite_cross(double ta, double ya, double da, double tb, double yb, double db,
                              double target);

#endif
