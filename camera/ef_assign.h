/* ef_assign — the linear assignment problem: given an n x m cost matrix
 * (n <= m), the one-to-one choice of a column for every row of least
 * total cost (Kuhn-Munkres with potentials, shortest augmenting paths in
 * the manner of Jonker and Volgenant: O(n^2 m)).  No C solver is packaged
 * in Debian; this one is tested against brute force (tests/test_camera.c).
 *
 * Entries may be +inf (forbidden); a problem whose every complete choice
 * uses a forbidden entry has no solution.  Pure: the caller passes the
 * workspace. */
#ifndef EF_ASSIGN_H
#define EF_ASSIGN_H

#include <stddef.h>

/* Doubles needed by ef_assign's workspace for n rows, m columns. */
size_t ef_assign_work(int n, int m);

/* cost[i * m + j]; row_col[i] gets row i's column.  Returns the total
 * cost, or +inf when no complete choice avoids forbidden entries. */
double ef_assign(const double *cost, int n, int m, int *row_col, double *work);

#endif
