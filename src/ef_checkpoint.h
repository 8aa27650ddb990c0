/* ef_checkpoint — a run's checkpoint file, DIR/checkpoint.bin: the case
 * (its full text, as run.ini echoes it, and the path it was read from) and
 * the modules' packed states (ef_sim, ef_observe, ef_output), written
 * atomically (checkpoint.bin.part, flushed to the disk, then renamed), so
 * a run killed at any moment leaves either the previous checkpoint or the
 * new one, whole.
 *
 * Layout (native byte order: the same program on the same kind of machine
 * reads it back):
 *   "ellipflow checkpoint\n"       magic, 21 bytes
 *   u32 format (1), u32 0x01020304, u8 sizeof(long), u8 sizeof(size_t)
 *   char[32] program version (EF_VERSION)
 *   size_t path length, path; size_t case length, case text
 *   size_t body length, body
 *   u64 FNV-1a of every byte before it
 * A file that is not one, is cut short, fails its checksum, or comes from
 * another program version or machine is refused with a message naming it. */
#ifndef EF_CHECKPOINT_H
#define EF_CHECKPOINT_H

#include <stddef.h>

#include "ef_err.h"
#include "ef_pack.h"

typedef struct ef_checkpoint {
    char *path;     /* the case file the run was read from */
    char *text;     /* the case */
    size_t text_len;
    ef_pack body;   /* the modules' states, read position at the start */
} ef_checkpoint;

int ef_checkpoint_write(const char *dir, const char *case_path, const char *text, size_t text_len,
                        const ef_pack *body, ef_err *err);
int ef_checkpoint_read(const char *dir, ef_checkpoint *ck, ef_err *err);
void ef_checkpoint_free(ef_checkpoint *ck);

/* DIR/checkpoint.bin (for messages and removal). */
void ef_checkpoint_file(const char *dir, char *out, size_t size);

#endif
