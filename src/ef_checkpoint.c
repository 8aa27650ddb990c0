/* ef_checkpoint — see ef_checkpoint.h. */
#include "ef_checkpoint.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "ef_version.h"

static const char MAGIC[] = "ellipflow checkpoint\n"; /* 21 bytes, no NUL */
enum { FORMAT = 1, VERSION_LEN = 32 };

void ef_checkpoint_file(const char *dir, char *out, size_t size)
{
    snprintf(out, size, "%s/checkpoint.bin", dir);
}

/* the fixed header: magic, format, byte order, sizes, version */
static void header(ef_pack *b)
{
    const uint32_t f[2] = { FORMAT, 0x01020304u };
    const unsigned char sz[2] = { (unsigned char)sizeof(long), (unsigned char)sizeof(size_t) };
    char v[VERSION_LEN] = { 0 };
    snprintf(v, sizeof v, "%s", EF_VERSION);
    ef_pack_put(b, MAGIC, sizeof MAGIC - 1);
    ef_pack_put(b, f, sizeof f);
    ef_pack_put(b, sz, sizeof sz);
    ef_pack_put(b, v, sizeof v);
}

static void put_string(ef_pack *b, const char *s, size_t n)
{
    ef_pack_put_size(b, n);
    ef_pack_put(b, s, n);
}

int ef_checkpoint_write(const char *dir, const char *case_path, const char *text, size_t text_len,
                        const ef_pack *body, ef_err *err)
{
    char path[1200], part[1210];
    ef_checkpoint_file(dir, path, sizeof path);
    snprintf(part, sizeof part, "%s.part", path);
    ef_pack b = { 0 };
    header(&b);
    put_string(&b, case_path, strlen(case_path));
    put_string(&b, text, text_len);
    put_string(&b, (const char *)body->p, body->len);
    unsigned long long h = ef_pack_hash(b.p, b.len, EF_PACK_HASH0);
    ef_pack_put(&b, &h, sizeof h);
    if (b.bad || body->bad) {
        ef_pack_free(&b);
        return ef_err_set(err, EF_ENOMEM, "%s: out of memory for the checkpoint", path);
    }
    FILE *fp = fopen(part, "wb");
    int ok = fp && fwrite(b.p, 1, b.len, fp) == b.len && fflush(fp) == 0 && fsync(fileno(fp)) == 0;
    int e = errno;
    if (fp && fclose(fp) != 0) ok = 0;
    ef_pack_free(&b);
    if (ok && rename(part, path) == 0) return 0;
    if (ok) e = errno;
    unlink(part);
    return ef_err_set(err, EF_EIO, "%s: cannot write the checkpoint: %s", path, strerror(e));
}

/* a string of the file: a copy, NUL-terminated */
static char *get_string(ef_pack *b, size_t *len)
{
    size_t n;
    ef_pack_get(b, &n, sizeof n);
    if (b->bad || n > b->len - b->pos) return b->bad = 1, NULL;
    char *s = malloc(n + 1);
    if (!s) return b->bad = 1, NULL;
    ef_pack_get(b, s, n);
    s[n] = 0;
    if (len) *len = n;
    return s;
}

int ef_checkpoint_read(const char *dir, ef_checkpoint *ck, ef_err *err)
{
    char path[1200];
    ef_checkpoint_file(dir, path, sizeof path);
    memset(ck, 0, sizeof *ck);
    FILE *fp = fopen(path, "rb");
    if (!fp)
        return ef_err_set(err, EF_EIO, "%s: cannot open it: %s (is %s the output folder of a run with "
                          "[output] checkpoint_every > 0?)", path, strerror(errno), dir);
    ef_pack f = { 0 };
    unsigned char buf[65536];
    for (size_t n; (n = fread(buf, 1, sizeof buf, fp)) > 0;) ef_pack_put(&f, buf, n);
    int rd = ferror(fp);
    fclose(fp);
    if (rd || f.bad) {
        ef_pack_free(&f);
        return ef_err_set(err, EF_EIO, "%s: cannot read it", path);
    }
    /* the header first: a foreign file gets its own message */
    ef_pack want = { 0 };
    header(&want);
    const size_t fixed = sizeof MAGIC - 1 + 2 * sizeof(uint32_t) + 2;
    const char *why = NULL;
    if (want.bad) why = "out of memory";
    else if (f.len < want.len || memcmp(f.p, MAGIC, sizeof MAGIC - 1) != 0) why = "not an ellipflow checkpoint";
    else if (memcmp(f.p, want.p, fixed) != 0)
        why = "written in another checkpoint format, byte order or word size";
    else if (memcmp(f.p, want.p, want.len) != 0) {
        ef_err_set(err, EF_EINPUT, "%s: refused: written by ellipflow %.*s; this is ellipflow %s", path,
                   VERSION_LEN, (const char *)f.p + fixed, EF_VERSION);
        ef_pack_free(&want);
        ef_pack_free(&f);
        return EF_EINPUT;
    } else {
        unsigned long long h;
        if (f.len < want.len + sizeof h) why = "cut short";
        else {
            memcpy(&h, f.p + f.len - sizeof h, sizeof h);
            if (h != ef_pack_hash(f.p, f.len - sizeof h, EF_PACK_HASH0)) why = "corrupt (its checksum does not match)";
        }
    }
    const size_t head = want.len;
    ef_pack_free(&want);
    if (why) {
        ef_pack_free(&f);
        return ef_err_set(err, EF_EINPUT, "%s: refused: %s", path, why);
    }
    f.pos = head;
    f.len -= sizeof(unsigned long long); /* the checksum is not content */
    size_t body_len = 0;
    ck->path = get_string(&f, NULL);
    ck->text = get_string(&f, &ck->text_len);
    char *body = get_string(&f, &body_len);
    if (f.bad || f.pos != f.len) {
        free(body);
        ef_pack_free(&f);
        ef_checkpoint_free(ck);
        return ef_err_set(err, EF_EINPUT, "%s: refused: its sections do not add up", path);
    }
    ef_pack_free(&f);
    ck->body = (ef_pack){ .p = (unsigned char *)body, .len = body_len, .cap = body_len };
    return 0;
}

void ef_checkpoint_free(ef_checkpoint *ck)
{
    free(ck->path);
    free(ck->text);
    ef_pack_free(&ck->body);
    memset(ck, 0, sizeof *ck);
}
