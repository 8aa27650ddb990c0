/* ef_conv — see ef_conv.h: slopes by GSL's least squares (gsl_fit_linear,
 * gsl_multifit_linear), and the ladder of fixed steps. */
#include "ef_conv.h"

#include <math.h>
#include <string.h>

#include <gsl/gsl_fit.h>
#include <gsl/gsl_multifit.h>

void ef_conv_fit(ef_conv *c)
{
    double lx[EF_CONV_MAX], ly[EF_CONV_MAX], c0, c1, cov00, cov01, cov11, sumsq;
    for (int k = 0; k < c->n; k++) lx[k] = log(c->h[k]), ly[k] = log(c->err[k]);
    gsl_fit_linear(lx, 1, ly, 1, (size_t)c->n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq);
    c->slope = c1;
    c->slope_se = sqrt(cov11);
}

void ef_conv_fit_corrected(ef_conv *c)
{
    gsl_matrix *X = gsl_matrix_alloc((size_t)c->n, 3), *cov = gsl_matrix_alloc(3, 3);
    gsl_vector *y = gsl_vector_alloc((size_t)c->n), *b = gsl_vector_alloc(3);
    gsl_multifit_linear_workspace *w = gsl_multifit_linear_alloc((size_t)c->n, 3);
    double chisq;
    for (int k = 0; k < c->n; k++) {
        gsl_matrix_set(X, (size_t)k, 0, 1.0);
        gsl_matrix_set(X, (size_t)k, 1, log(c->h[k]));
        gsl_matrix_set(X, (size_t)k, 2, c->h[k]);
        gsl_vector_set(y, (size_t)k, log(c->err[k]));
    }
    gsl_multifit_linear(X, y, b, cov, &chisq, w);
    c->slope = gsl_vector_get(b, 1);
    c->slope_se = sqrt(gsl_matrix_get(cov, 1, 1));
    gsl_multifit_linear_free(w);
    gsl_matrix_free(X), gsl_matrix_free(cov), gsl_vector_free(y), gsl_vector_free(b);
}

int ef_conv_ladder(const char *kind, const char *table, double unit, ef_conv_error_fn f, void *ctx,
                   double lo, double hi, ef_conv_how how, ef_conv *c, ef_err *err)
{
    static const int ladder[] = { 1, 2, 3, 4, 5, 6, 8, 10, 12, 16, 20, 24, 32, 40, 48, 64, 80,
                                  96, 128, 160, 192, 256, 320, 384, 512, 640, 768, 1024 };
    c->n = 0;
    for (size_t k = 0; k < sizeof ladder / sizeof ladder[0]; k++) {
        ef_solver_def sd = { .kind = kind, .table = table, .step = unit / ladder[k] };
        double e;
        int rc = f(ctx, &sd, &e, err);
        /* a step so coarse that a particle is shot through a wall is far
         * outside the asymptotic range: go on to the finer ones */
        if (rc == EF_EDOMAIN && c->n == 0) {
            err->code = 0, err->msg[0] = 0;
            continue;
        }
        if (rc) return rc;
        if (e > hi) continue;
        if (e < lo) break;
        if (c->n == EF_CONV_MAX) { /* keep the finest */
            memmove(c->h, c->h + 1, (EF_CONV_MAX - 1) * sizeof *c->h);
            memmove(c->err, c->err + 1, (EF_CONV_MAX - 1) * sizeof *c->err);
            c->n--;
        }
        c->h[c->n] = sd.step, c->err[c->n] = e, c->n++;
    }
    if (c->n < 4)
        return ef_err_set(err, EF_ESOLVER, "%s: only %d steps in the asymptotic range", table, c->n);
    /* fit the finest six: the coarse end of a high order is far from
     * asymptotic, and the error can change sign there */
    if (c->n > 6) {
        memmove(c->h, c->h + c->n - 6, 6 * sizeof *c->h);
        memmove(c->err, c->err + c->n - 6, 6 * sizeof *c->err);
        c->n = 6;
    }
    if (how == EF_CONV_PLAIN) ef_conv_fit(c);
    else ef_conv_fit_corrected(c);
    return 0;
}
