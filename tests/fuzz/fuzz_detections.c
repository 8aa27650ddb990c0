/* Fuzz `track` on a detections.csv: the reader (columns by name, frame
 * times checked) and the linking of whatever detections it accepts. */
#include <stdlib.h>
#include <string.h>

#include "ef_film.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    static char out[160];
    if (!out[0]) snprintf(out, sizeof out, "%s.out", path ? path : "/tmp/ellipflow_fuzz");
    ef_err err = { 0 };
    const char *files[1] = { path };
    if (path) ef_film_track(1, files, 0, 2, out, NULL, &err);
    return 0;
}
