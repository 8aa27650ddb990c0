/* ef_pack — a byte buffer for checkpoints: modules append their state with
 * ef_pack_put and read it back, in the same order, with ef_pack_get.
 * Native byte order and sizes: a checkpoint is read back by the same
 * program on the same kind of machine (src/ef_checkpoint.c checks both).
 * Allocation happens only while a checkpoint is written, never in the
 * time loop. */
#ifndef EF_PACK_H
#define EF_PACK_H

#include <stddef.h>

typedef struct ef_pack {
    unsigned char *p;
    size_t len, cap; /* bytes held, allocated */
    size_t pos;      /* the next byte ef_pack_get reads */
    int bad;         /* out of memory on put, or a get past the end */
} ef_pack;

/* Append n bytes (bad = 1 if out of memory). */
void ef_pack_put(ef_pack *b, const void *src, size_t n);
/* Read n bytes into dst (zeros and bad = 1 past the end). */
void ef_pack_get(ef_pack *b, void *dst, size_t n);
/* Put (load = 0) or get (load = 1) n bytes at p: one list of fields then
 * serves a state's save and its load, which cannot drift apart. */
void ef_pack_io(ef_pack *b, int load, void *p, size_t n);
/* A size_t written with its expected value: 1 and bad = 1 if they differ
 * (a state of another size: another case or another program). */
void ef_pack_put_size(ef_pack *b, size_t n);
int ef_pack_expect_size(ef_pack *b, size_t n);
void ef_pack_free(ef_pack *b);

/* FNV-1a (64 bit) of n bytes, continued from h (start with EF_PACK_HASH0):
 * a checksum against corruption, not against intent. */
#define EF_PACK_HASH0 14695981039346656037ull
unsigned long long ef_pack_hash(const void *p, size_t n, unsigned long long h);

#endif
