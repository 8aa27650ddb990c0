/* ef_scan — see ef_scan.h. */
#include "ef_scan.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static int load(const char *path, unsigned char **buf, size_t *len, ef_err *err)
{
    FILE *fp = fopen(path, "rb");
    if (!fp) return ef_err_set(err, EF_EIO, "%s: cannot open flow grid: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    unsigned char *b = malloc(cap + 1);
    while (b) {
        n += fread(b + n, 1, cap - n, fp);
        if (n < cap) break;
        unsigned char *t = realloc(b, 2 * cap + 1);
        if (!t) free(b);
        b = t, cap *= 2;
    }
    int bad = ferror(fp);
    fclose(fp);
    if (!b) return ef_err_set(err, EF_ENOMEM, "%s: out of memory reading the flow grid", path);
    if (bad) {
        free(b);
        return ef_err_set(err, EF_EIO, "%s: read error", path);
    }
    b[n] = 0;
    *buf = b, *len = n;
    return 0;
}

/* An input error at a line (line > 0), at a byte offset (line = 0), or in
 * the file as a whole (line < 0). */
int ef_scan_fail(const ef_scan *r, long line, size_t off, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (line > 0) return ef_err_set(r->err, EF_EINPUT, "%s:%ld: %s", r->path, line, msg);
    if (line == 0) return ef_err_set(r->err, EF_EINPUT, "%s: byte %zu: %s", r->path, off, msg);
    return ef_err_set(r->err, EF_EINPUT, "%s: %s", r->path, msg);
}

int ef_scan_at_end(const ef_scan *r) { return r->pos >= r->n; }

static void skip_blank(ef_scan *r, int cross_lines)
{
    while (!ef_scan_at_end(r)) {
        int c = r->b[r->pos];
        if (c == '\n') {
            if (!cross_lines) return;
            r->line++;
        } else if (!isspace(c)) {
            return;
        }
        r->pos++;
    }
}

/* The next word (up to white space) into w, NUL-terminated, at most
 * size - 1 characters (a longer word is cut, and so cannot parse as a
 * number or keyword).  0 if none is left in the file, or on this line
 * when !cross_lines. */
int ef_scan_word(ef_scan *r, char *w, size_t size, int cross_lines)
{
    skip_blank(r, cross_lines);
    r->tok_line = r->line, r->tok_pos = r->pos;
    if (ef_scan_at_end(r) || r->b[r->pos] == '\n') {
        w[0] = 0;
        return 0;
    }
    size_t k = 0;
    while (!ef_scan_at_end(r) && !isspace(r->b[r->pos])) {
        if (k + 1 < size) w[k++] = (char)r->b[r->pos];
        r->pos++;
    }
    w[k] = 0;
    return 1;
}

/* The rest of the current line (without '\r\n') into w; moves past it. */
void ef_scan_line(ef_scan *r, char *w, size_t size)
{
    r->tok_line = r->line, r->tok_pos = r->pos;
    size_t k = 0;
    while (!ef_scan_at_end(r) && r->b[r->pos] != '\n') {
        if (k + 1 < size) w[k++] = (char)r->b[r->pos];
        r->pos++;
    }
    while (k && (w[k - 1] == '\r' || w[k - 1] == ' ' || w[k - 1] == '\t')) k--;
    w[k] = 0;
    if (!ef_scan_at_end(r)) r->pos++, r->line++;
}

/* Nothing but blanks may follow on this line; moves to the next line,
 * where binary data start. */
int ef_scan_end_line(ef_scan *r, const char *what)
{
    char w[64];
    if (ef_scan_word(r, w, sizeof w, 0))
        return EF_SCAN_FAIL_TOK(r, "unexpected '%s' after %s (expected the end of the line)", w, what);
    if (!ef_scan_at_end(r)) r->pos++, r->line++;
    return 0;
}

int ef_scan_is(const char *w, const char *keyword) { return strcasecmp(w, keyword) == 0; }

int ef_scan_double(const char *w, double *v)
{
    char *end;
    errno = 0;
    *v = strtod(w, &end);
    return end != w && *end == 0;
}

int ef_scan_long(const char *w, long *v)
{
    char *end;
    errno = 0;
    *v = strtol(w, &end, 10);
    return end != w && *end == 0 && errno == 0;
}

/* The next word on this line as a finite number (what names it). */
int ef_scan_header_double(ef_scan *r, const char *what, double *v)
{
    char w[128];
    if (!ef_scan_word(r, w, sizeof w, 0))
        return EF_SCAN_FAIL_TOK(r, "%s: expected a number, found the end of the line", what);
    if (!ef_scan_double(w, v) || !isfinite(*v))
        return EF_SCAN_FAIL_TOK(r, "%s: expected a finite number, found '%s'", what, w);
    return 0;
}

int ef_scan_header_long(ef_scan *r, const char *what, long *v)
{
    char w[128];
    if (!ef_scan_word(r, w, sizeof w, 0))
        return EF_SCAN_FAIL_TOK(r, "%s: expected an integer, found the end of the line", what);
    if (!ef_scan_long(w, v)) return EF_SCAN_FAIL_TOK(r, "%s: expected an integer, found '%s'", what, w);
    return 0;
}

int ef_scan_open(ef_scan *r, const char *path, ef_err *err)
{
    unsigned char *buf = NULL;
    size_t len = 0;
    memset(r, 0, sizeof *r);
    if (load(path, &buf, &len, err)) return err ? err->code : EF_EIO;
    *r = (ef_scan){ .path = path, .b = buf, .n = len, .line = 1, .tok_line = 1, .err = err };
    return 0;
}

void ef_scan_close(ef_scan *r)
{
    free(r->b);
    r->b = NULL;
}
