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

/* One particle (rotation = jeffery) with friction gamma in the plane
 * Poiseuille flow u_x = 4 U s (1 - s), s = (y - Y0)/H, from y0 = (x, y, vx,
 * vy, theta): out gets (x, y, vx, vy, theta) at t, as long as it stays in
 * the gap.  A nonlinear system with a closed form: vy decays, so y(t) and
 * s(t) = a + b e^{-gamma t} are exact; u(t) along the path is then a sum of
 * exponentials that vx' = gamma (u - vx) integrates; and theta' =
 * G(t) (lambda cos 2 theta - 1)/2 with the local shear rate G = u'(y) is
 * separable: theta(t) is Jeffery's orbit at unit rate at the time
 * tau(t) = integral of G.  (Derivation in docs/verification.md.) */
void ef_exact_poiseuille(double gamma, double U, double Y0, double H, double r, const double *y0, double t,
                         double *out);

/* Time in [ta, tb] where the cubic Hermite interpolant of (y, y') crosses
 * `target` (bisection; the interpolant is accurate to O(dt^4)): for
 * timing a crossing between two samples. */
double ef_exact_hermite_cross(double ta, double ya, double da, double tb, double yb, double db,
                              double target);

#endif
