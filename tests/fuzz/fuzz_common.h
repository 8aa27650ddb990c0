/* fuzz_common.h — what the libFuzzer harnesses share: the input written to
 * a file of its own (every reader takes a path, as a user gives one), named
 * with the extension that picks the reader.  The file lives in /dev/shm
 * when there is one (a tmpfs: no disk traffic at 10^5 inputs a second). */
#ifndef FUZZ_COMMON_H
#define FUZZ_COMMON_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <unistd.h>

static inline const char *fuzz_file(const uint8_t *data, size_t size, const char *ext)
{
    static char path[128];
    const char *dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    snprintf(path, sizeof path, "%s/ellipflow_fuzz_%ld%s", dir, (long)getpid(), ext);
    FILE *fp = fopen(path, "wb");
    if (!fp) return NULL;
    if (size) fwrite(data, 1, size, fp);
    fclose(fp);
    return path;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

#endif
