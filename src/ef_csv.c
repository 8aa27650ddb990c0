/* ef_csv — see ef_csv.h. */
#include "ef_csv.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

char *ef_csv_trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && strchr(" \t\r\n", s[n - 1])) s[--n] = 0;
    return s;
}

int ef_csv_column(const char *header, const char *name)
{
    char buf[1024];
    snprintf(buf, sizeof buf, "%s", header);
    int k = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save), k++)
        if (!strcmp(ef_csv_trim(tok), name)) return k;
    return -1;
}

/* the start of the k-th field, or NULL */
static const char *nth(const char *line, int k)
{
    const char *p = line;
    for (int i = 0; i < k && p; i++)
        if ((p = strchr(p, ','))) p++;
    return p;
}

int ef_csv_number(const char *line, int k, double *v)
{
    const char *p = nth(line, k);
    if (!p) return -1;
    char *end;
    errno = 0;
    *v = strtod(p, &end);
    while (*end == ' ' || *end == '\t') end++;
    if (end == p || errno == ERANGE || !isfinite(*v) || (*end && *end != ',' && *end != '\n' && *end != '\r'))
        return -1;
    return 0;
}

int ef_csv_text(const char *line, int k, char *out, size_t size)
{
    const char *p = nth(line, k);
    if (!p) return -1;
    size_t n = strcspn(p, ",");
    while (n && (*p == ' ' || *p == '\t')) p++, n--;
    while (n && strchr(" \t\r\n", p[n - 1])) n--;
    if (n >= size) n = size - 1;
    memcpy(out, p, n);
    out[n] = 0;
    return 0;
}
