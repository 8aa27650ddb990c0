/* ef_frames — see ef_frames.h. */
#include "ef_frames.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ef_h5frames.h"

enum { NSTATE = 6 };

int ef_frames_read(const char *path, size_t n, ef_frames_fn fn, void *ctx, long *frames, ef_err *err)
{
    if (ef_h5frames_is_hdf5(path)) return ef_h5frames_read(path, n, fn, ctx, frames, NULL, err);
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open: %s", path, strerror(errno));
    double *y = calloc(NSTATE * (n ? n : 1), sizeof *y);
    if (!y) {
        fclose(fp);
        return ef_err_set(err, EF_ENOMEM, "out of memory for %zu particles", n);
    }
    char buf[1024];
    long line = 1, nframes = 0;
    int rc = 0;
    if (!fgets(buf, sizeof buf, fp) || strncmp(buf, "t,id,x,y,vx,vy,theta,omega", 26) != 0)
        rc = ef_err_set(err, EF_EINPUT, "%s:1: expected the header t,id,x,y,vx,vy,theta,omega", path);
    double tcur = NAN;
    size_t seen = 0;
    while (!rc && fgets(buf, sizeof buf, fp)) {
        line++;
        if (!strchr(buf, '\n')) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the line has no newline: the file is cut off", path, line);
            break;
        }
        double v[8];
        char *p = buf, *end;
        int k;
        for (k = 0; k < 8; k++) {
            v[k] = strtod(p, &end);
            if (end == p || !isfinite(v[k]) || (k < 7 && *end != ',')) break;
            p = end + 1;
        }
        if (k < 8) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: column %d: expected a finite number", path, line, k + 1);
            break;
        }
        size_t id = (size_t)v[1];
        if (v[1] < 0 || (double)id != v[1] || id >= n) {
            rc = ef_err_set(err, EF_EINPUT, "%s:%ld: particle id %g is not in 0..%zu (run.ini count)", path, line,
                            v[1], n - 1);
            break;
        }
        if (v[0] != tcur) {
            if (seen && seen != n) {
                rc = ef_err_set(err, EF_EINPUT, "%s:%ld: the frame at t = %g has %zu rows, expected %zu", path,
                                line, tcur, seen, n);
                break;
            }
            if (seen && (rc = fn(ctx, tcur, y, n, err))) break;
            if (seen) nframes++;
            tcur = v[0], seen = 0;
        }
        memcpy(y + NSTATE * id, v + 2, NSTATE * sizeof *y);
        seen++;
    }
    if (!rc && seen == n) {
        if (!(rc = fn(ctx, tcur, y, n, err))) nframes++;
    } else if (!rc && seen) {
        rc = ef_err_set(err, EF_EINPUT, "%s: the last frame is incomplete", path);
    }
    fclose(fp);
    free(y);
    if (frames) *frames = nframes;
    return rc;
}
