/* ef_csv — the little a comma-separated line needs: columns found by name
 * in a header, fields read as finite numbers or trimmed text. */
#ifndef EF_CSV_H
#define EF_CSV_H

#include <stddef.h>

/* s without leading and trailing blanks (and the line end), in place. */
char *ef_csv_trim(char *s);

/* The index of column `name` in a comma-separated header, or -1. */
int ef_csv_column(const char *header, const char *name);

/* The k-th field of line as a finite number: 0, else -1. */
int ef_csv_number(const char *line, int k, double *v);

/* The k-th field of line as trimmed text (cut to size - 1): 0, else -1. */
int ef_csv_text(const char *line, int k, char *out, size_t size);

#endif
