/* Fuzz the gridded flow's text reader: the file read, scaled and checked as
 * [flow] kind = grid does, then the interpolant evaluated across the grid
 * and beyond it (no GSL call may fail on a grid that was accepted). */
#include "ef_flow.h"
#include "fuzz_common.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *path = fuzz_file(data, size, ".txt");
    ef_err err = { 0 };
    ef_flow_def fd = { .kind = "grid", .file = path, .length_scale = 1, .velocity_scale = 1 };
    ef_flow *f = path ? ef_flow_create(&fd, &err) : NULL;
    if (!f) return 0;
    double box[4] = { -1, 1, -1, 1 };
    ef_flow_extent(f, box);
    for (int i = -1; i <= 8; i++)
        for (int j = -1; j <= 8; j++) {
            ef_flow_sample s;
            ef_flow_eval(f, box[0] + (box[1] - box[0]) * i / 7.0, box[2] + (box[3] - box[2]) * j / 7.0, &s);
        }
    ef_flow_free(f);
    return 0;
}
