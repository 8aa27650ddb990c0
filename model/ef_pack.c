/* ef_pack — see ef_pack.h. */
#include "ef_pack.h"

#include <stdlib.h>
#include <string.h>

void ef_pack_put(ef_pack *b, const void *src, size_t n)
{
    if (b->bad || !n) return;
    if (b->len + n > b->cap) {
        size_t cap = b->cap ? b->cap : 4096;
        while (cap < b->len + n) cap *= 2;
        unsigned char *p = realloc(b->p, cap);
        if (!p) {
            b->bad = 1;
            return;
        }
        b->p = p, b->cap = cap;
    }
    memcpy(b->p + b->len, src, n);
    b->len += n;
}

void ef_pack_get(ef_pack *b, void *dst, size_t n)
{
    if (b->bad || n > b->len - b->pos) {
        b->bad = 1;
        memset(dst, 0, n);
        return;
    }
    memcpy(dst, b->p + b->pos, n);
    b->pos += n;
}

void ef_pack_io(ef_pack *b, int load, void *p, size_t n)
{
    if (load) ef_pack_get(b, p, n);
    else ef_pack_put(b, p, n);
}

void ef_pack_put_size(ef_pack *b, size_t n) { ef_pack_put(b, &n, sizeof n); }

int ef_pack_expect_size(ef_pack *b, size_t n)
{
    size_t got;
    ef_pack_get(b, &got, sizeof got);
    if (got != n) b->bad = 1;
    return !b->bad;
}

void ef_pack_free(ef_pack *b)
{
    free(b->p);
    memset(b, 0, sizeof *b);
}

unsigned long long ef_pack_hash(const void *p, size_t n, unsigned long long h)
{
    const unsigned char *c = p;
    for (size_t k = 0; k < n; k++) h = (h ^ c[k]) * 1099511628211ull;
    return h;
}
