/* ef_assign — see ef_assign.h.
 *
 * Rows are added one at a time; each is given a column by the shortest
 * augmenting path in the reduced costs c_ij - u_i - v_j >= 0 (Dijkstra
 * over columns), after which the potentials u, v are updated so that
 * every reduced cost stays non-negative and every assigned one is 0.
 * Indices are 1-based inside, with column 0 the path's virtual start. */
#include "ef_assign.h"

#include <math.h>
#include <stdlib.h>

size_t ef_assign_work(int n, int m)
{
    return (size_t)(n + 1) + 3 * (size_t)(m + 1) + 2 * (size_t)(m + 1);
}

double ef_assign(const double *cost, int n, int m, int *row_col, double *work)
{
    double *u = work, *v = u + n + 1, *minv = v + m + 1;
    /* integer arrays stored in the double workspace (exact for any index) */
    double *p = minv + m + 1, *way = p + m + 1, *used = way + m + 1;
    for (int j = 0; j <= m; j++) v[j] = 0, p[j] = 0, way[j] = 0;
    for (int i = 0; i <= n; i++) u[i] = 0;
    for (int i = 1; i <= n; i++) {
        p[0] = i;
        int j0 = 0;
        for (int j = 0; j <= m; j++) minv[j] = INFINITY, used[j] = 0;
        do {
            used[j0] = 1;
            int i0 = (int)p[j0], j1 = -1;
            double delta = INFINITY;
            for (int j = 1; j <= m; j++) {
                if (used[j]) continue;
                double cur = cost[(size_t)(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
                if (cur < minv[j]) minv[j] = cur, way[j] = j0;
                if (minv[j] < delta) delta = minv[j], j1 = j;
            }
            if (j1 < 0 || !isfinite(delta)) return INFINITY; /* row i cannot be placed */
            for (int j = 0; j <= m; j++) {
                if (used[j]) u[(int)p[j]] += delta, v[j] -= delta;
                else minv[j] -= delta;
            }
            j0 = j1;
        } while (p[j0] != 0);
        do { /* flip the path */
            int j1 = (int)way[j0];
            p[j0] = p[j1];
            j0 = j1;
        } while (j0);
    }
    double total = 0;
    for (int j = 1; j <= m; j++)
        if (p[j] > 0) {
            row_col[(int)p[j] - 1] = j - 1;
            total += cost[(size_t)(p[j] - 1) * m + (j - 1)];
        }
    return total;
}
