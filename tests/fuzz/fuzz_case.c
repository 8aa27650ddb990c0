/* Fuzz the case file reader and the --set parser: the input read as a case
 * file, then each of its lines applied as a --set override, then the
 * cross-field checks and the echo that run.ini writes. */
#include <stdlib.h>
#include <string.h>

#include "ef_case.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ini");
    ef_case c;
    ef_err err = { 0 };
    if (!path || ef_case_init(&c, &err)) return 0;
    int rc = ef_case_read(&c, path, &err);
    char *text = malloc(size + 1);
    if (text) {
        memcpy(text, data, size);
        text[size] = 0;
        int k = 1;
        for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) ef_case_set(&c, line, k++, &err);
        free(text);
    }
    if (!rc) ef_case_validate(&c, &err);
    FILE *null = fopen("/dev/null", "w");
    if (null) {
        ef_case_write(&c, null);
        ef_case_notes(&c, null);
        fclose(null);
    }
    ef_case_fini(&c);
    return 0;
}
