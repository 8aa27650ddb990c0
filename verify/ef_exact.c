/* ef_exact — see ef_exact.h. */
#include "ef_exact.h"

#include <math.h>

/* Continuous psi(phi) = atan(tan(phi)/r) on the branch through 0. */
static double jeffery_psi(double phi, double r)
{
    double k = nearbyint(phi / M_PI);
    return atan(tan(phi - k * M_PI) / r) + k * M_PI;
}

/* Exact theta(t) in shear G for aspect ratio r, theta(0) = th0:
 * tan theta = -(1/r) tan(phi), phi = G r t/(r^2 + 1) + c. */
double ef_exact_jeffery_theta(double G, double r, double th0, double t)
{
    double k = nearbyint(-th0 / M_PI);
    double c = atan(r * tan(-th0 - k * M_PI)) + k * M_PI; /* psi(c) = -th0 */
    return -jeffery_psi(G * r * t / (r * r + 1) + c, r);
}

/* theta' = -(G/(r^2+1)) (cos^2 + r^2 sin^2) */
double ef_exact_jeffery_rate(double G, double r, double th)
{
    double c = cos(th), s = sin(th);
    return -G / (r * r + 1) * (c * c + r * r * s * s);
}

/* Exact translation of one particle with friction gamma in u = (G y, 0)
 * (G = 0: uniform flow (ux, uy)), from r0, v0 (MODEL.md; derivation in
 * docs/verification.md). */
void ef_exact_translation(double gamma, double G, double ux, double uy, const double *y0, double t,
                          double *out)
{
    double e = exp(-gamma * t), om = -expm1(-gamma * t); /* 1 - e */
    double x0 = y0[0], yy0 = y0[1], vx0 = y0[2], vy0 = y0[3];
    if (G == 0.0) {
        out[0] = x0 + ux * t + (vx0 - ux) * om / gamma;
        out[1] = yy0 + uy * t + (vy0 - uy) * om / gamma;
        out[2] = ux + (vx0 - ux) * e;
        out[3] = uy + (vy0 - uy) * e;
        return;
    }
    double Yinf = yy0 + vy0 / gamma, K = vx0 - G * Yinf;
    out[1] = yy0 + vy0 * om / gamma;
    out[3] = vy0 * e;
    out[2] = G * Yinf - G * vy0 * t * e + K * e;
    out[0] = x0 + G * Yinf * t - G * vy0 * (om - gamma * t * e) / (gamma * gamma) + K * om / gamma;
}

/* Time in [ta, tb] where the cubic Hermite interpolant of (y, y') crosses
 * `target` (bisection; the interpolant is accurate to O(dt^4)). */
double ef_exact_hermite_cross(double ta, double ya, double da, double tb, double yb, double db,
                              double target)
{
    double h = tb - ta, lo = 0.0, hi = 1.0;
    for (int it = 0; it < 80; it++) {
        double s = 0.5 * (lo + hi), s2 = s * s, s3 = s2 * s;
        double v = (2 * s3 - 3 * s2 + 1) * ya + (s3 - 2 * s2 + s) * h * da
                   + (-2 * s3 + 3 * s2) * yb + (s3 - s2) * h * db;
        if ((v - target) * (ya - target) > 0) lo = s;
        else hi = s;
    }
    return ta + 0.5 * (lo + hi) * h;
}

void ef_exact_poiseuille(double gamma, double U, double Y0, double H, double r, const double *y0, double t,
                         double *out)
{
    const double g = gamma, e = exp(-g * t), om = -expm1(-g * t); /* 1 - e */
    const double A = y0[1] + y0[3] / g, B = -y0[3] / g;          /* y = A + B e */
    const double a = (A - Y0) / H, b = B / H;                    /* s = a + b e */
    const double c0 = a - a * a, c1 = b - 2 * a * b, c2 = -b * b; /* u / 4U = c0 + c1 e + c2 e^2 */
    /* vx = vx0 e + 4 U g e int_0^t e^{g tau} (c0 + c1 e^{-g tau} + c2 e^{-2 g tau}) dtau */
    const double vx = y0[2] * e + 4 * U * (c0 * om + c1 * g * t * e + c2 * (e - e * e));
    /* x = x0 + int vx: int e = om/g, int t e = (1 - e (1 + g t))/g^2, int (e - e^2) = om/g - (1 - e^2)/(2 g) */
    const double x = y0[0] + y0[2] * om / g
                     + 4 * U * (c0 * (t - om / g) + c1 * (1 - e * (1 + g * t)) / g + c2 * (om / g - (1 - e * e) / (2 * g)));
    /* G = u'(y) = 4 U (1 - 2 s) / H; tau = int G = (4 U / H) ((1 - 2 a) t - 2 b om / g) */
    const double tau = 4 * U / H * ((1 - 2 * a) * t - 2 * b * om / g);
    out[0] = x;
    out[1] = A + B * e;
    out[2] = vx;
    out[3] = y0[3] * e;
    out[4] = ef_exact_jeffery_theta(1.0, r, y0[4], tau);
}
