/* Fuzz the reference reader (18-bin histogram of counts or frequencies, or
 * a list of angles; '# sigma' and '# runs' lines). */
#include "ef_reference.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".csv");
    ef_reference ref;
    ef_err err = { 0 };
    if (path) ef_reference_read(path, &ref, &err);
    return 0;
}
