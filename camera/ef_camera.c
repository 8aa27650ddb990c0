/* ef_camera — the camera file's key table, parser, help and echo; see
 * ef_camera.h. */
#include "ef_camera.h"

#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stddef.h>
#include <stdlib.h>
#include <string.h>

typedef enum { K_DOUBLE, K_INT, K_SEED, K_PATH, K_LOOK, K_AUTO } ktype;

typedef struct key {
    const char *section, *name;
    ktype type;
    size_t offset;
    const char *def;
    double lo, hi;
    int lo_open;
    const char *units, *doc;
} key;

#define F(field) offsetof(ef_camera, field)
#define INF HUGE_VAL

static const key table[] = {
    { "camera", "scale", K_DOUBLE, F(scale), "40", 0, INF, 1, "px/cm", "pixels per cm" },
    { "camera", "x0", K_DOUBLE, F(x0), "0", -INF, INF, 0, "cm", "x at the image's left edge" },
    { "camera", "y0", K_DOUBLE, F(y0), "0", -INF, INF, 0, "cm",
      "y at the image's bottom edge (image rows run downward; y runs upward)" },
    { "camera", "fps", K_DOUBLE, F(fps), "25", 0, INF, 1, "1/s", "frames per second" },
    { "camera", "t0", K_DOUBLE, F(t0), "0", -INF, INF, 0, "s", "time of the first frame" },
    { "camera", "particles", K_LOOK, F(bright), "dark", 0, 0, 0, "",
      "dark (backlit, on a bright background) or bright (lit, on a dark background)" },
    { "camera", "mask", K_PATH, F(mask), "", 0, 0, 0, "",
      "PNG or TIFF of the frame's size: non-zero pixels are not fluid (walls, divider, labels)" },
    { "camera", "background", K_PATH, F(background), "", 0, 0, 0, "",
      "a shot of the empty channel; none: the per-pixel median over the film" },
    { "camera", "blur", K_DOUBLE, F(blur), "0", 0, 50, 0, "px",
      "the optics' Gaussian blur sigma: render applies it, detect takes it out of the axes" },

    { "detect", "threshold", K_AUTO, F(threshold), "auto", 0, 1, 1, "",
      "signal |I - background| / background that makes a particle pixel; auto = Otsu's over the film" },
    { "detect", "min_area", K_DOUBLE, F(min_area), "8", 0, INF, 0, "px",
      "blobs with fewer pixels are flagged small (noise)" },
    { "detect", "margin", K_AUTO, F(margin), "auto", 0, 50, 0, "px",
      "ring around a blob whose signal joins its moments (the blurred edge); auto = 3 blur, at least 1" },
    { "detect", "merged", K_DOUBLE, F(merged), "1.5", 1, INF, 1, "",
      "a blob whose ellipse has this many times the typical particle's area (or 1.3 x its major axis) is flagged merged" },

    { "render", "width", K_INT, F(width), "0", 0, 32768, 0, "px", "frame width; 0 = the case domain's extent" },
    { "render", "height", K_INT, F(height), "0", 0, 32768, 0, "px", "frame height; 0 = the case domain's extent" },
    { "render", "level", K_DOUBLE, F(level), "200", 0, INF, 1, "grey levels", "background brightness" },
    { "render", "contrast", K_DOUBLE, F(contrast), "0.7", 0, 1, 1, "",
      "a particle's darkening (dark) or brightening (bright) as a fraction of level" },
    { "render", "noise", K_DOUBLE, F(noise), "0", 0, INF, 0, "grey levels", "Gaussian sensor noise sigma" },
    { "render", "illumination", K_DOUBLE, F(illumination), "0", 0, 1.99, 0, "",
      "uneven lighting: brightness runs linearly from 1 - g/2 (left) to 1 + g/2 (right)" },
    { "render", "exposure", K_DOUBLE, F(exposure), "0", 0, INF, 0, "s",
      "shutter time centred on the frame time (motion blur)" },
    { "render", "bits", K_INT, F(bits), "8", 8, 16, 0, "", "PNG depth: 8 or 16" },
    { "render", "seed", K_SEED, F(seed), "1", 0, 0, 0, "", "seed of the noise stream" },
};
enum { NKEYS = sizeof table / sizeof table[0] };
static const char *const sections = "camera, detect, render";

static int parse(ef_camera *c, const key *k, const char *text)
{
    char *at = (char *)c + k->offset, *end;
    while (*text == ' ' || *text == '\t') text++;
    errno = 0;
    switch (k->type) {
    case K_AUTO:
        if (!strcmp(text, "auto")) {
            *(double *)at = NAN;
            return 0;
        }
        /* fall through */
    case K_DOUBLE: {
        double v = strtod(text, &end);
        if (end == text || *end || errno == ERANGE || !isfinite(v) || v < k->lo || v > k->hi
            || (k->lo_open && v == k->lo))
            return -1;
        *(double *)at = v;
        return 0;
    }
    case K_INT: {
        long v = strtol(text, &end, 10);
        if (end == text || *end || errno == ERANGE || v < k->lo || v > k->hi) return -1;
        if (!strcmp(k->name, "bits") && v != 8 && v != 16) return -1;
        *(int *)at = (int)v;
        return 0;
    }
    case K_SEED: {
        if (*text == '-') return -1;
        unsigned long long v = strtoull(text, &end, 10);
        if (end == text || *end || errno == ERANGE) return -1;
        *(unsigned long long *)at = v;
        return 0;
    }
    case K_LOOK:
        if (strcmp(text, "dark") && strcmp(text, "bright")) return -1;
        *(int *)at = !strcmp(text, "bright");
        return 0;
    case K_PATH:
        if (strlen(text) >= EF_CAMERA_PATH) return -1;
        strcpy(at, text);
        return 0;
    }
    return -1;
}

static void expected(const key *k, char *buf, size_t size)
{
    switch (k->type) {
    case K_LOOK: snprintf(buf, size, "dark or bright"); break;
    case K_PATH: snprintf(buf, size, "a path"); break;
    case K_SEED: snprintf(buf, size, "a whole number >= 0"); break;
    case K_INT:
        if (!strcmp(k->name, "bits")) snprintf(buf, size, "8 or 16");
        else snprintf(buf, size, "a whole number in %g..%g", k->lo, k->hi);
        break;
    default: {
        int n = snprintf(buf, size, "%sa number", k->type == K_AUTO ? "auto or " : "");
        if (isfinite(k->hi)) snprintf(buf + n, size - n, " in %s%g, %g]", k->lo_open ? "(" : "[", k->lo, k->hi);
        else if (isfinite(k->lo)) snprintf(buf + n, size - n, " %s %g", k->lo_open ? ">" : ">=", k->lo);
    }
    }
}

void ef_camera_default(ef_camera *c)
{
    memset(c, 0, sizeof *c);
    for (int k = 0; k < NKEYS; k++) parse(c, &table[k], table[k].def);
}

/* The stream and the handler's user are one struct, so the handler knows
 * the line it is on (Debian's inih is built without INI_HANDLER_LINENO). */
typedef struct reader {
    FILE *fp;
    int line;
    ef_camera *c;
    const char *path;
    int set[NKEYS];
    ef_err *err;
    int failed;
} reader;

static int handler(void *user, const char *section, const char *name, const char *value)
{
    reader *r = user;
    int line = r->line;
    if (r->failed) return 0;
    r->failed = 1;
    if (!section[0]) {
        ef_err_set(r->err, EF_EINPUT, "%s:%d: key '%s' is outside any section (expected [camera], [detect] "
                   "or [render] first)", r->path, line, name);
        return 0;
    }
    int found = -1, known = 0;
    char keys[512] = "";
    for (int k = 0; k < NKEYS; k++) {
        if (strcmp(table[k].section, section)) continue;
        known = 1;
        snprintf(keys + strlen(keys), sizeof keys - strlen(keys), "%s%s", keys[0] ? ", " : "", table[k].name);
        if (!strcmp(table[k].name, name)) found = k;
    }
    if (!known) {
        ef_err_set(r->err, EF_EINPUT, "%s:%d: unknown section [%s] (expected one of: %s)", r->path, line, section,
                   sections);
        return 0;
    }
    if (found < 0) {
        ef_err_set(r->err, EF_EINPUT, "%s:%d: unknown key '%s' in [%s] (expected one of: %s)", r->path, line, name,
                   section, keys);
        return 0;
    }
    if (r->set[found]) {
        ef_err_set(r->err, EF_EINPUT, "%s:%d: [%s] %s is set twice (first on line %d)", r->path, line, section,
                   name, r->set[found]);
        return 0;
    }
    if (parse(r->c, &table[found], value)) {
        char e[128];
        expected(&table[found], e, sizeof e);
        ef_err_set(r->err, EF_EINPUT, "%s:%d: [%s] %s = '%s': expected %s%s%s", r->path, line, section, name,
                   value, e, table[found].units[0] ? ", in " : "", table[found].units);
        return 0;
    }
    r->set[found] = line;
    r->failed = 0;
    return 1;
}

static char *next_line(char *str, int num, void *stream)
{
    reader *r = stream;
    if (!fgets(str, num, r->fp)) return NULL;
    r->line++;
    return str;
}

static void resolve(char *path, const char *dir)
{
    if (!path[0] || path[0] == '/' || !dir[0]) return;
    char buf[EF_CAMERA_PATH];
    if (snprintf(buf, sizeof buf, "%s/%s", dir, path) < (int)sizeof buf) strcpy(path, buf);
}

int ef_camera_read(ef_camera *c, const char *path, ef_err *err)
{
    ef_camera_default(c);
    snprintf(c->path, sizeof c->path, "%s", path);
    FILE *fp = fopen(path, "r");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open the camera file: %s", path, strerror(errno));
    reader r = { .fp = fp, .c = c, .path = path, .err = err };
    int rc = ini_parse_stream(next_line, &r, handler, &r);
    fclose(fp);
    if (r.failed) return EF_EINPUT;
    if (rc > 0)
        return ef_err_set(err, EF_EINPUT, "%s:%d: cannot parse this line (expected '[section]', 'key = value' or "
                          "a comment)", path, rc);
    if (rc < 0) return ef_err_set(err, EF_EIO, "%s: cannot read the file", path);
    char dir[EF_CAMERA_PATH] = "";
    const char *slash = strrchr(path, '/');
    if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    resolve(c->mask, dir);
    resolve(c->background, dir);
    return 0;
}

static void value_of(const ef_camera *c, const key *k, char *buf, size_t size)
{
    const char *at = (const char *)c + k->offset;
    double v;
    switch (k->type) {
    case K_INT: snprintf(buf, size, "%d", *(const int *)at); return;
    case K_SEED: snprintf(buf, size, "%llu", *(const unsigned long long *)at); return;
    case K_LOOK: snprintf(buf, size, "%s", *(const int *)at ? "bright" : "dark"); return;
    case K_PATH: snprintf(buf, size, "%s", at); return;
    default:
        v = *(const double *)at;
        if (isnan(v)) snprintf(buf, size, "auto");
        else snprintf(buf, size, "%.12g", v);
    }
}

void ef_camera_write(const ef_camera *c, FILE *fp)
{
    const char *section = "";
    for (int k = 0; k < NKEYS; k++) {
        char v[EF_CAMERA_PATH + 8];
        if (strcmp(section, table[k].section)) fprintf(fp, "%s[%s]\n", k ? "\n" : "", section = table[k].section);
        value_of(c, &table[k], v, sizeof v);
        fprintf(fp, "%s = %s\n", table[k].name, v);
    }
}

void ef_camera_help(FILE *fp)
{
    const char *section = "";
    for (int k = 0; k < NKEYS; k++) {
        if (strcmp(section, table[k].section)) fprintf(fp, "\n[%s]\n", section = table[k].section);
        char e[128];
        expected(&table[k], e, sizeof e);
        fprintf(fp, "  %-13s %s%s%s: %s (default %s)\n", table[k].name, e, table[k].units[0] ? ", in " : "",
                table[k].units, table[k].doc, table[k].def[0] ? table[k].def : "none");
    }
}
