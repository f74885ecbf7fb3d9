"""The compiled loop of waves.shoaling_by_depth: one pass over the cells, no temporaries."""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def shoaling_lookup(depth, k0_per_m, table, log_first, per_log, out):
    """out[i] = Ks at depth[i]: linear in log k0 h between the table's points, 1 past its
    deep end, (4 k0 h)^(-1/4) before its shallow end."""
    last = table.shape[0] - 1
    for i in range(depth.shape[0]):
        x = math.log(max(depth[i] * k0_per_m, 1e-300))
        u = (x - log_first) * per_log
        if u < 0.0:
            out[i] = math.exp(-0.25 * (math.log(4.0) + x))
        elif u >= last:
            out[i] = 1.0
        else:
            j = int(u)
            f = u - j
            out[i] = table[j] * (1.0 - f) + table[j + 1] * f
