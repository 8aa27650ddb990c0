/* ef_kin — see ef_kin.h.  With f = sum_k c_k e^{2ik theta} and
 * v = a0 + a1 e^{2i theta} + conj(a1) e^{-2i theta}, a1 = (ac - i as) / 2,
 *   (v f)_k = a0 c_k + a1 c_{k-1} + conj(a1) c_{k+1},
 *   dc_k/dt = -2ik (v f)_k - 4 D k^2 c_k,   c_{M+1} = 0. */
#include "ef_kin.h"

#include <complex.h>
#include <math.h>
#include <stdlib.h>

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

ef_kin_drift ef_kin_jeffery_drift(const double J[2][2], double lambda, double factor)
{
    /* g = curl/2 + lambda (e12 (c^2 - s^2) + (J11 - J00) c s), c s = sin 2 theta / 2 */
    const double curl = J[1][0] - J[0][1], e12 = 0.5 * (J[0][1] + J[1][0]);
    return (ef_kin_drift){ factor * 0.5 * curl, factor * lambda * e12, factor * lambda * 0.5 * (J[1][1] - J[0][0]) };
}

static double complex mode(const double *c, int M, int k, double c0)
{
    if (k == 0) return c0;
    if (k > M) return 0;
    return c[2 * (k - 1)] + I * c[2 * (k - 1) + 1];
}

void ef_kin_diagonal(const ef_kin_fourier *p, int k, double *re, double *im)
{
    *re = -4.0 * p->D * k * k;
    *im = -2.0 * k * p->v.a0;
}

void ef_kin_rhs(const ef_kin_fourier *p, double c0, const double *c, double *dc)
{
    const double complex a1 = 0.5 * (p->v.ac - I * p->v.as);
    for (int k = 1; k <= p->M; k++) {
        const double complex vf = p->v.a0 * mode(c, p->M, k, c0) + a1 * mode(c, p->M, k - 1, c0)
                                  + conj(a1) * mode(c, p->M, k + 1, c0);
        const double complex d = -2.0 * I * k * vf - 4.0 * p->D * k * k * mode(c, p->M, k, c0);
        dc[2 * (k - 1)] = creal(d);
        dc[2 * (k - 1) + 1] = cimag(d);
    }
}

double ef_kin_density(int M, const double *c, double theta)
{
    double f = 1.0 / M_PI;
    for (int k = 1; k <= M; k++) f += 2.0 * creal(mode(c, M, k, 0) * cexp(2.0 * I * k * theta));
    return f;
}

void ef_kin_histogram(int M, const double *c, int nbins, double *freq)
{
    for (int b = 0; b < nbins; b++) {
        const double lo = M_PI * b / nbins, hi = M_PI * (b + 1) / nbins;
        double s = (hi - lo) / M_PI;
        for (int k = 1; k <= M; k++)
            s += 2.0 * creal(mode(c, M, k, 0) * (cexp(2.0 * I * k * hi) - cexp(2.0 * I * k * lo)) / (2.0 * I * k));
        freq[b] = s;
    }
}

double ef_kin_min_density(int M, const double *c, int n)
{
    double least = INFINITY;
    for (int j = 0; j < n; j++) least = fmin(least, ef_kin_density(M, c, M_PI * j / n));
    return least;
}

/* ---- the exact steady state ---------------------------------------------- */

typedef struct steady {
    ef_kin_drift v;
    double D, theta, shift;
} steady;

static double phi(const steady *s, double t)
{
    return (s->v.a0 * t + 0.5 * s->v.ac * sin(2 * t) + 0.5 * s->v.as * (1 - cos(2 * t))) / s->D;
}

static double integrand(double p, void *ctx)
{
    const steady *s = ctx;
    return exp(phi(s, s->theta) - phi(s, p) - s->shift);
}

/* the unnormalised density at theta */
static int unnormalised(steady *s, double theta, gsl_integration_workspace *w, double *g)
{
    s->theta = theta;
    gsl_function F = { integrand, s };
    double abserr;
    return gsl_integration_qag(&F, theta, theta + M_PI, 0.0, 1e-13, w->limit, GSL_INTEG_GAUSS61, w, g, &abserr);
}

int ef_kin_steady_exact(const ef_kin_drift *v, double D, size_t n, const double *theta, double *f, ef_err *err)
{
    if (!(D > 0)) return ef_err_set(err, EF_EINPUT, "the steady density needs a diffusion D > 0 (got %g)", D);
    /* exp(Phi(theta) - Phi(phi)) is at most exp(shift) on [theta, theta + pi] */
    steady s = { *v, D, 0, (fmax(0.0, -v->a0 * M_PI) + fabs(v->ac) + fabs(v->as)) / D };
    gsl_integration_workspace *w = gsl_integration_workspace_alloc(2000);
    if (!w) return ef_err_set(err, EF_ENOMEM, "out of memory");
    gsl_error_handler_t *old = gsl_set_error_handler_off();
    /* the normalisation: the periodic trapezoid rule, exact to rounding for
     * this smooth periodic density once its points resolve the peak */
    enum { NQ = 4096 };
    double Z = 0.0, g;
    int rc = 0;
    for (int j = 0; j < NQ && !rc; j++) {
        rc = unnormalised(&s, M_PI * j / NQ, w, &g);
        Z += g * M_PI / NQ;
    }
    for (size_t i = 0; i < n && !rc; i++) {
        rc = unnormalised(&s, theta[i], w, &g);
        f[i] = g / Z;
    }
    gsl_set_error_handler(old);
    gsl_integration_workspace_free(w);
    if (rc || !(Z > 0) || !isfinite(Z))
        return ef_err_set(err, EF_ESOLVER, "the steady density's quadrature failed (GSL error %d, norm %g): "
                          "the density is too peaked for double precision (drift / D = %g)", rc, Z, s.shift);
    return 0;
}
