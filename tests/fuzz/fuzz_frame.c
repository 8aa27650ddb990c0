/* Fuzz the frame readers: a PNG or a TIFF (by its signature), as a lab's
 * camera writes them (libpng and libtiff themselves are not instrumented;
 * what they hand to ef_image is). */
#include "ef_image.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".img");
    ef_image img = { 0 };
    ef_err err = { 0 };
    if (path) ef_image_read(path, &img, &err);
    ef_image_fini(&img);
    return 0;
}
