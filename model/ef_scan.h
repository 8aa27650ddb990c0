/* ef_scan — a text (or partly binary) input file in memory with a cursor,
 * for the flow-field readers: words and lines with their line numbers, and
 * errors that name the file and the line (or, past binary data, the byte
 * offset) of the last word read.  Internal to model/. */
#ifndef EF_SCAN_H
#define EF_SCAN_H

#include <stddef.h>

#include "ef_err.h"

typedef struct ef_scan {
    const char *path;
    unsigned char *b;       /* the whole file, NUL-terminated (owned) */
    size_t n, pos;
    long line;        /* line of b[pos], from 1 */
    long tok_line;    /* line and offset of the last word read */
    size_t tok_pos;
    int past_binary;  /* binary data were passed: lines no longer count */
    ef_err *err;
} ef_scan;

/* Read the file into memory; errors name it ("cannot open flow grid"). */
int ef_scan_open(ef_scan *r, const char *path, ef_err *err);
void ef_scan_close(ef_scan *r);

/* An input error at a line (line > 0), at a byte offset (line = 0), or in
 * the file as a whole (line < 0); returns EF_EINPUT. */
int ef_scan_fail(const ef_scan *r, long line, size_t off, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
/* ... at the last word read: its line, or its byte offset past binary data. */
#define EF_SCAN_FAIL_TOK(r, ...) \
    ef_scan_fail((r), (r)->past_binary ? 0 : (r)->tok_line, (r)->tok_pos, __VA_ARGS__)

int ef_scan_at_end(const ef_scan *r);
/* The next word into w (cut to size - 1 characters); 0 if none is left in
 * the file, or on this line when !cross_lines. */
int ef_scan_word(ef_scan *r, char *w, size_t size, int cross_lines);
/* The rest of the current line (without '\r\n') into w; moves past it. */
void ef_scan_line(ef_scan *r, char *w, size_t size);
/* Nothing but blanks may follow on this line (what: the line's kind, for
 * the message); moves to the next line, where binary data start. */
int ef_scan_end_line(ef_scan *r, const char *what);
/* w equals keyword, ignoring case */
int ef_scan_is(const char *w, const char *keyword);
/* w as a whole is a number; a long that fits */
int ef_scan_double(const char *w, double *v);
int ef_scan_long(const char *w, long *v);
/* The next word on this line as a finite number or a long (what names it). */
int ef_scan_header_double(ef_scan *r, const char *what, double *v);
int ef_scan_header_long(ef_scan *r, const char *what, long *v);

#endif
