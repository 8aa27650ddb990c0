/* ef_kinconv — see ef_kinconv.h.
 *
 * phi_k = sum_k' h_kk' * (f_k' dV), * a 2D convolution with the kernel
 * h_kk'(p) = U(D = -p; theta_k, theta_k'): the pair term of a particle at
 * x feels the partner at x' = x + D, and phi(x) = sum_D U(D) f(x + D) =
 * sum_p h(p) f(x - p).  In Fourier space phi^_k = sum_k' h^_kk' f^_k',
 * so one apply is nth forward transforms, nth^2 products of the
 * half-spectrum, and nth inverse transforms.
 *
 * U(D; a, b) = U(D; b, a) bit for bit (ef_bp_pair's M, q and cos(a - b)
 * add the two particles' terms in either order), so h_kk' = h_k'k: only
 * k <= k' is built and stored, nth (nth + 1) / 2 kernels. */
#include "ef_kinconv.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <fftw3.h>

#include "ef_par.h"
#include "ef_potential.h"

struct ef_kinconv {
    const ef_kingrid *g;
    int nt, threads, px, py, rx, ry;
    size_t ncell, pr, pc; /* a real plane's and a half-spectrum's stride (doubles, complexes) */
    size_t *pl;           /* fluid cell -> i py + j in the padded plane */
    fftw_plan fwd, bwd;
    fftw_complex *H;      /* nt (nt + 1) / 2 half-spectra of the kernels, [tri(k, k')] */
    fftw_complex *F;      /* nt half-spectra of the density */
    fftw_complex *G;      /* per thread: one half-spectrum */
    double *R;            /* per thread: one real plane */
};

/* the smallest n' >= n whose prime factors are 2, 3, 5, 7: FFTW's fast sizes */
static int smooth(int n)
{
    for (;; n++) {
        int m = n;
        for (int p = 2; p <= 7; p++)
            while (m % p == 0) m /= p;
        if (m == 1) return n;
    }
}

/* kernel (k, k')'s place in H: row min(k, k') of the upper triangle */
static size_t tri(size_t nt, size_t k, size_t kp)
{
    const size_t a = k < kp ? k : kp, b = k < kp ? kp : k;
    return a * (2 * nt + 1 - a) / 2 + (b - a); /* the rows before a hold nt, nt - 1, ... */
}

/* strides rounded up to 64 bytes, so every plane has the alignment the
 * plans were made for (fftw_execute_dft_* requires it) */
static size_t round8(size_t n) { return (n + 7) / 8 * 8; }

void ef_kinconv_free(ef_kinconv *cv)
{
    if (!cv) return;
    if (cv->fwd) fftw_destroy_plan(cv->fwd);
    if (cv->bwd) fftw_destroy_plan(cv->bwd);
    fftw_free(cv->H), fftw_free(cv->F), fftw_free(cv->G), fftw_free(cv->R);
    free(cv->pl), free(cv);
}

ef_kinconv *ef_kinconv_create(const ef_kinconv_def *def, ef_err *err)
{
    const ef_kingrid *g = def->grid;
    int nx, ny;
    double dx, dy, period[2];
    ef_kingrid_layout(g, &nx, &ny, &dx, &dy, period);
    ef_kinconv *cv = calloc(1, sizeof *cv);
    if (!cv) goto nomem;
    cv->g = g, cv->nt = ef_kingrid_angles(g), cv->ncell = ef_kingrid_cells(g);
    cv->threads = def->threads > 0 ? def->threads : 1;
    const double cut = ef_bp_cutoff(def->l);
    const int m = def->sub > 0 ? def->sub : 1; /* sub-points per cell side */
    /* offsets reach one cell further with sub-points: up to (m-1)/m cells */
    cv->rx = (int)ceil(cut / dx + (m > 1)), cv->ry = (int)ceil(cut / dy + (m > 1));
    /* walled: padded by the reach, so nothing wraps; periodic: the period */
    cv->px = period[0] > 0 ? nx : smooth(nx + cv->rx);
    cv->py = period[1] > 0 ? ny : smooth(ny + cv->ry);
    const size_t nt = (size_t)cv->nt, nthr = (size_t)(cv->threads < EF_PAR_MAX ? cv->threads : EF_PAR_MAX);
    cv->pr = round8((size_t)cv->px * (size_t)cv->py);
    cv->pc = round8((size_t)cv->px * (size_t)(cv->py / 2 + 1));
    cv->pl = malloc(cv->ncell * sizeof *cv->pl);
    cv->H = fftw_malloc(nt * (nt + 1) / 2 * cv->pc * sizeof *cv->H);
    cv->F = fftw_malloc(nt * cv->pc * sizeof *cv->F);
    cv->G = fftw_malloc(nthr * cv->pc * sizeof *cv->G);
    cv->R = fftw_malloc(nthr * cv->pr * sizeof *cv->R);
    if (!cv->pl || !cv->H || !cv->F || !cv->G || !cv->R) goto nomem;
    for (size_t c = 0; c < cv->ncell; c++) {
        const size_t q = ef_kingrid_place(g, c);
        cv->pl[c] = (q % (size_t)nx) * (size_t)cv->py + q / (size_t)nx;
    }
    cv->fwd = fftw_plan_dft_r2c_2d(cv->px, cv->py, cv->R, cv->F, FFTW_ESTIMATE);
    cv->bwd = fftw_plan_dft_c2r_2d(cv->px, cv->py, cv->G, cv->R, FFTW_ESTIMATE);
    if (!cv->fwd || !cv->bwd) {
        ef_err_set(err, EF_ESOLVER, "FFTW could not plan the kinetic convolution's %d x %d transforms", cv->px, cv->py);
        ef_kinconv_free(cv);
        return NULL;
    }
    /* The kernels, with dV and FFTW's 1 / (px py) folded in.  Cell p's
     * value is U averaged over the offsets between a point of one cell and
     * a point of the other, both uniform in their cells (m x m sub-points
     * each): the offsets u dx / m, |u| < m, weighted by the tent
     * (m - |u|) / m^2 per direction.  Point values (m = 1) sample U, whose
     * support across a particle is only sqrt(2) d wide, too coarsely: at
     * dx = 0.4 cm they made the mean field's effect 7 times too large. */
    const ef_bp_shape sh = ef_bp_shape_make(def->l, def->d);
    const double dth = M_PI / cv->nt, w = dx * dy * dth / ((double)cv->px * cv->py);
    double *h = cv->R;
    for (size_t k = 0; k < nt; k++)
        for (size_t kp = k; kp < nt; kp++) {
            const double tk = (k + 0.5) * dth, tp = (kp + 0.5) * dth;
            const double ck = cos(tk), sk = sin(tk), cp = cos(tp), sp = sin(tp);
            memset(h, 0, cv->pr * sizeof *h);
            for (int i = -cv->rx; i <= cv->rx; i++)
                for (int j = -cv->ry; j <= cv->ry; j++) {
                    double sum = 0;
                    for (int u = 1 - m; u < m; u++)
                        for (int v = 1 - m; v < m; v++) {
                            ef_pair p;
                            if (ef_bp_pair(&sh, def->eps, -(i + (double)u / m) * dx, -(j + (double)v / m) * dy, ck, sk,
                                           cp, sp, &p))
                                sum += p.U * (m - abs(u)) * (m - abs(v));
                        }
                    if (sum == 0) continue;
                    const int a = ((i % cv->px) + cv->px) % cv->px, b = ((j % cv->py) + cv->py) % cv->py;
                    h[(size_t)a * cv->py + b] += sum / ((double)m * m * m * m) * w; /* every image, where periodic */
                }
            fftw_execute_dft_r2c(cv->fwd, h, cv->H + tri(nt, k, kp) * cv->pc);
        }
    return cv;
nomem:
    ef_err_set(err, EF_ENOMEM, "out of memory for the kinetic convolution (%d angles)", ef_kingrid_angles(g));
    ef_kinconv_free(cv);
    return NULL;
}

void ef_kinconv_shape(const ef_kinconv *cv, int *px, int *py, int *rx, int *ry)
{
    *px = cv->px, *py = cv->py, *rx = cv->rx, *ry = cv->ry;
}

/* angles [a0, a1) of f into their half-spectra */
static void forward(ef_kinconv *cv, const double *f, int k_, size_t a0, size_t a1)
{
    double *in = cv->R + (size_t)k_ * cv->pr;
    const size_t nt = (size_t)cv->nt;
    for (size_t k = a0; k < a1; k++) {
        memset(in, 0, cv->pr * sizeof *in);
        for (size_t c = 0; c < cv->ncell; c++) in[cv->pl[c]] = f[c * nt + k];
        fftw_execute_dft_r2c(cv->fwd, in, cv->F + k * cv->pc);
    }
}

/* phi at angles [a0, a1): the kernels' products summed over k' in order */
static void backward(ef_kinconv *cv, double *phi, int k_, size_t a0, size_t a1)
{
    fftw_complex *G = cv->G + (size_t)k_ * cv->pc;
    double *out = cv->R + (size_t)k_ * cv->pr;
    const size_t nt = (size_t)cv->nt, m = (size_t)cv->px * (size_t)(cv->py / 2 + 1);
    for (size_t k = a0; k < a1; k++) {
        memset(G, 0, cv->pc * sizeof *G);
        for (size_t kp = 0; kp < nt; kp++) {
            fftw_complex *h = cv->H + tri(nt, k, kp) * cv->pc, *F = cv->F + kp * cv->pc;
            for (size_t q = 0; q < m; q++) {
                G[q][0] += h[q][0] * F[q][0] - h[q][1] * F[q][1];
                G[q][1] += h[q][0] * F[q][1] + h[q][1] * F[q][0];
            }
        }
        fftw_execute_dft_c2r(cv->bwd, G, out);
        for (size_t c = 0; c < cv->ncell; c++) phi[c * nt + k] = out[cv->pl[c]];
    }
}

void ef_kinconv_apply(ef_kinconv *cv, const double *f, double *phi)
{
    EF_PAR_RANGES(cv->threads, (size_t)cv->nt, forward, cv, f);
    EF_PAR_RANGES(cv->threads, (size_t)cv->nt, backward, cv, phi);
}
