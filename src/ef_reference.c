/* ef_reference — see ef_reference.h. */
#include "ef_reference.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <gsl/gsl_rstat.h>

double ef_reference_hist_error(const double *h, const double *r)
{
    double sh = 0, sr = 0, e = 0;
    for (int b = 0; b < EF_NBINS; b++) sh += h[b], sr += r[b];
    if (!(sh > 0) || !(sr > 0)) return NAN;
    for (int b = 0; b < EF_NBINS; b++) e += fabs(h[b] / sh - r[b] / sr);
    return e; /* sum |r_i / sr| = 1 */
}

double ef_reference_sigma_error(double sigma, double sigma_ref)
{
    return fabs(sigma_ref - sigma) / fabs(sigma_ref);
}

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && strchr(" \t\r\n", s[n - 1])) s[--n] = 0;
    return s;
}

/* Column index of name in a comma-separated header, or -1. */
static int column(const char *header, const char *name)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", header);
    int k = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save), k++)
        if (!strcmp(trim(tok), name)) return k;
    return -1;
}

/* The k-th comma-separated field of line as a finite number. */
static int field(const char *line, int k, double *v)
{
    const char *p = line;
    for (int i = 0; i < k; i++) {
        p = strchr(p, ',');
        if (!p) return -1;
        p++;
    }
    char *end;
    errno = 0;
    *v = strtod(p, &end);
    while (*end == ' ' || *end == '\t') end++;
    if (end == p || errno == ERANGE || !isfinite(*v) || (*end && *end != ',')) return -1;
    return 0;
}

int ef_reference_read(const char *path, ef_reference *ref, ef_err *err)
{
    memset(ref, 0, sizeof *ref);
    ref->sigma = ref->runs = NAN;
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open the reference: %s", path, strerror(errno));
    char buf[1024], header[1024] = "";
    long line = 0, hline = 0;
    int rc = 0, kind = 0, col = -1, lo = -1, cnt = -1, rows = 0; /* kind 1 counts, 2 freq, 3 deg, 4 rad */
    int newline = 1;
    double h[EF_NBINS] = { 0 }, counts[EF_NBINS] = { 0 };
    gsl_rstat_workspace *st = gsl_rstat_alloc();
    while (fgets(buf, sizeof buf, fp)) {
        line++;
        newline = strchr(buf, '\n') != NULL;
        char *s = trim(buf);
        if (!*s) continue;
        if (*s == '#') {
            /* '# sigma = VALUE' (rad) and '# runs = VALUE': numbers > 0 */
            static const char *const keys[2] = { "sigma", "runs" };
            double *dest[2] = { &ref->sigma, &ref->runs };
            char *q = s + 1;
            while (*q == ' ' || *q == '\t') q++;
            for (int k = 0; k < 2 && !rc; k++) {
                size_t len = strlen(keys[k]);
                if (strncmp(q, keys[k], len)) continue;
                char *e2 = q + len, *end = NULL;
                while (*e2 == ' ' || *e2 == '\t') e2++;
                double v = NAN;
                int good = *e2 == '=';
                if (good) {
                    v = strtod(e2 + 1, &end);
                    while (*end == ' ' || *end == '\t') end++;
                    good = end != e2 + 1 && !*end;
                }
                if (!good)
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: expected '# %s = VALUE' (a number > 0%s)", path,
                                    line, keys[k], k ? "" : ", radians");
                else if (!(v > 0) || !isfinite(v))
                    rc = ef_err_set(err, EF_EINPUT, "%s:%ld: %s must be a number > 0%s", path, line, keys[k],
                                    k ? "" : " (radians)");
                else
                    *dest[k] = v;
            }
            if (rc) break;
            continue;
        }
        if (!kind) {
            snprintf(header, sizeof header, "%s", s);
            hline = line;
            if ((col = column(s, "angle_deg")) >= 0) kind = 3;
            else if ((col = column(s, "angle_rad")) >= 0) kind = 4;
            else if ((col = column(s, "frequency")) >= 0) kind = 2;
            else if ((col = column(s, "count")) >= 0) kind = 1;
            else {
                rc = ef_err_set(err, EF_EINPUT,
                                "%s:%ld: expected a header with a 'count' or 'frequency' column "
                                "(18 bins) or 'angle_deg' / 'angle_rad' (a list of angles)", path, line);
                break;
            }
            lo = column(s, "bin_lo_deg");
            if (kind == 2) cnt = column(s, "count"); /* both given: they must agree */
            continue;
        }
        double v;
        if (field(s, col, &v)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d: expected a finite number", path, line, col + 1);
            break;
        }
        if (kind >= 3) {
            double th = kind == 3 ? v * M_PI / 180.0 : v;
            h[ef_observe_angle_bin(th)] += 1;
            double t = fmod(th, M_PI);
            gsl_rstat_add(t < 0 ? t + M_PI : t, st);
            ref->samples++;
            continue;
        }
        if (rows == EF_NBINS) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: more than 18 bins (expected 18 rows of 10 degrees)", path, line);
            break;
        }
        if (v < 0) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: a bin value must be >= 0, got %g", path, line, v);
            break;
        }
        /* counts are whole numbers a double holds exactly (up to 2^53): so
         * they sum exactly and convert to a sample count */
        if (kind == 1 && (v != floor(v) || v > 0x1p53)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: a count must be a whole number from 0 to 2^53, got %g", path,
                            line, v);
            break;
        }
        double b;
        if (lo >= 0 && (field(s, lo, &b) || fabs(b - 10.0 * rows) > 1e-9)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: bin_lo_deg: expected %d", path, line, 10 * rows);
            break;
        }
        if (cnt >= 0 && (field(s, cnt, &counts[rows]) || counts[rows] < 0 || counts[rows] != floor(counts[rows])
                         || counts[rows] > 0x1p53)) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d (count): expected a whole number from 0 to 2^53",
                            path, line, cnt + 1);
            break;
        }
        h[rows++] = v;
        if (kind == 1) ref->samples += (size_t)v;
    }
    fclose(fp);
    /* a cut-off file ends inside its last line; every writer ends lines */
    if (!rc && !newline)
        rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the last line has no newline: the file may be truncated "
                        "(end it with a newline if it is complete)", path, line);
    if (!rc && !kind) rc = ef_err_set(err, EF_EINPUT, "%s: empty reference (expected a header line)", path);
    if (!rc && kind <= 2 && rows != EF_NBINS)
        rc = ef_err_set(err, EF_EINPUT, "%s: %d bin rows after the header on line %ld; expected 18",
                        path, rows, hline);
    if (!rc && kind >= 3 && ref->samples < 2)
        rc = ef_err_set(err, EF_EINPUT, "%s: fewer than 2 angles", path);
    double sum = 0;
    for (int k = 0; k < EF_NBINS; k++) sum += h[k];
    if (!rc && !(sum > 0)) rc = ef_err_set(err, EF_EINPUT, "%s: the bins sum to 0", path);
    if (!rc && kind == 2 && fabs(sum - 1) > 5e-3)
        rc = ef_err_set(err, EF_EINPUT, "%s: the frequency column sums to %.6g, expected 1 (within 0.5 %%); "
                        "unnormalised values go in a 'count' column", path, sum);
    if (!rc && cnt >= 0) {
        double sc = 0;
        for (int k = 0; k < EF_NBINS; k++) sc += counts[k];
        for (int k = 0; k < EF_NBINS && !rc; k++)
            if (!(sc > 0) || fabs(counts[k] / sc - h[k] / sum) > 1e-6 + 1e-3 * h[k] / sum)
                rc = ef_err_set(err, EF_EINPUT, "%s: bin %d (%d-%d degrees): count %g of %g disagrees with "
                                "frequency %g", path, k + 1, 10 * k, 10 * k + 10, counts[k], sc, h[k]);
        if (!rc) ref->samples = (size_t)sc;
    }
    if (!rc) {
        for (int k = 0; k < EF_NBINS; k++) ref->freq[k] = h[k] / sum;
        if (kind >= 3 && isnan(ref->sigma)) ref->sigma = gsl_rstat_sd(st);
        snprintf(ref->format, sizeof ref->format, "%s",
                 kind == 1 ? "histogram counts" : kind == 2 ? "histogram frequencies"
                 : kind == 3 ? "angles (degrees)" : "angles (radians)");
    }
    gsl_rstat_free(st);
    return rc;
}
