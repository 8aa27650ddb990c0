/* ef_field — a 2D velocity field on a regular grid as a file gives it, in
 * the file's units, and its readers:
 *   - legacy VTK STRUCTURED_POINTS (ef_field_vtk.c): ASCII or big-endian
 *     BINARY; DIMENSIONS nx ny 1; the first VECTORS array of POINT_DATA is
 *     the velocity, an optional SCALARS array named "solid" marks solid
 *     nodes (nonzero = solid); every other section is read and passed over;
 *   - a text grid (ef_field_text.c) of lines "x y ux uy [solid]" in any
 *     order ('#' starts a comment line) that must fill a regular grid.
 * Errors name the file and the line (or byte) and what was expected.
 * Internal to model/: ef_flow_grid chooses the reader (a file whose name
 * ends in .vtk or that starts with "# vtk" is VTK), scales the field and
 * interpolates it. */
#ifndef EF_FIELD_H
#define EF_FIELD_H

#include <stddef.h>

#include "ef_err.h"
#include "ef_scan.h"

enum { EF_FIELD_MIN_NODES = 4 }; /* bicubic interpolation needs 4 nodes a direction */

typedef struct ef_field {
    size_t nx, ny;
    double x0, y0, hx, hy; /* first node and spacing, file units */
    double *ux, *uy;       /* nx*ny, x fastest */
    unsigned char *solid;  /* nx*ny, 1 = solid; NULL: no mask */
} ef_field;

/* The readers: the file under r into f; 0, or an error with f empty. */
int ef_field_read_vtk(ef_scan *r, ef_field *f);
int ef_field_read_text(ef_scan *r, ef_field *f);

void ef_field_clear(ef_field *f);
/* for the readers */
size_t ef_field_nodes(size_t nx, size_t ny); /* nx*ny, 0 if it would overflow an allocation */
int ef_field_alloc(ef_field *f, int with_solid, ef_err *err);

#endif
