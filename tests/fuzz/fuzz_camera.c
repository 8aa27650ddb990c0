/* Fuzz the camera file reader ([camera], [detect], [render] keys). */
#include "ef_camera.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".ini");
    ef_camera c;
    ef_err err = { 0 };
    if (path) ef_camera_read(&c, path, &err);
    return 0;
}
