"""Neighbour search on a uniform grid and the competition rule, compiled with numba.

Radii vary by two orders of magnitude (recruits of 1 cm, Porites of metres), so a pair is
found from its larger member: if r_i >= r_j and the two overlap, then d < r_i + r_j <= 2 r_i,
so scanning the cells within 2 r_i of i finds every pair exactly once.

The kernels work on arrays sorted by cell (``Grid.sorted``), so a cell's members are
contiguous in memory. ``compete`` runs its rows of cells in parallel chunks, each writing its
own copy of the results, which are then reduced with min / or: the outcome does not depend on
thread scheduling, so runs stay bit-for-bit deterministic.
"""

from __future__ import annotations

import numpy as np
from numba import config, njit, prange

# The TBB layer clashes with the TBB that manifold3d loads; the built-in pool needs nothing.
config.THREADING_LAYER = "workqueue"

CHUNKS = 8  # parallel work units of compete(); fixed, so results never depend on core count


class Grid:
    """Individuals bucketed by cell (a counting sort), rebuilt each step."""

    def __init__(self, x: np.ndarray, y: np.ndarray, extent: tuple[float, float], cell: float,
                 origin: tuple[float, float] = (0.0, 0.0)):
        """``extent`` metres from ``origin``: a tile's area of the map, or the whole map.
        Positions stay in map coordinates; the origin only places the cells, so a distance
        is computed from the same numbers whatever area the grid covers."""
        self.cell = float(cell)
        self.ox, self.oy = float(origin[0]), float(origin[1])
        self.ncx = max(1, int(np.ceil(extent[0] / cell)))
        self.ncy = max(1, int(np.ceil(extent[1] / cell)))
        self.start, self.order = _bucket(x, y, self.cell, self.ncx, self.ncy, self.ox,
                                         self.oy)

    def sorted(self, a: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(a[self.order])

    def unsorted(self, a_sorted: np.ndarray) -> np.ndarray:
        out = np.empty_like(a_sorted)
        out[self.order] = a_sorted
        return out


def grid_cell_size(radius: np.ndarray, extent: tuple[float, float]) -> float:
    """Cells holding about one individual each, and at least two typical radii wide."""
    n = max(len(radius), 1)
    per_one = np.sqrt(extent[0] * extent[1] / n)
    typical = 2.0 * float(np.median(radius)) if len(radius) else 1.0
    return max(per_one, typical, max(extent) / 4096.0, 1e-3)


@njit(cache=True)
def _cell_of(x, y, cell, ncx, ncy, ox, oy):
    cx = min(max(int((x - ox) / cell), 0), ncx - 1)
    cy = min(max(int((y - oy) / cell), 0), ncy - 1)
    return cx, cy


@njit(cache=True)
def _bucket(x, y, cell, ncx, ncy, ox, oy):
    n = x.shape[0]
    ids = np.empty(n, dtype=np.int64)
    start = np.zeros(ncx * ncy + 1, dtype=np.int64)
    for i in range(n):
        cx, cy = _cell_of(x[i], y[i], cell, ncx, ncy, ox, oy)
        ids[i] = cy * ncx + cx
        start[ids[i] + 1] += 1
    for c in range(ncx * ncy):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    order = np.empty(n, dtype=np.int64)
    for i in range(n):
        order[fill[ids[i]]] = i
        fill[ids[i]] += 1
    return start, order


# Layer codes (species_table.LAYERS). Individuals meet in competition within their layer,
# except the substrate between colonies (turf, crustose coralline algae): its patches are
# pieces of one living cover, which fuse where they meet. A benthic colony meets a substrate
# patch once it is at least as large: it overgrows it and cuts it back. A smaller colony on a
# larger patch stands inside it (a disc cannot hold the hole it makes). Coral larvae settle on
# substrate as on bare rock; substrate settles only where no colony and no substrate stands.
BENTHIC, MOBILE, SUBSTRATE = 0, 1, 2


@njit(cache=True)
def meets(larger, smaller):
    """Whether an individual of layer ``larger`` contests the space of a no larger one of
    layer ``smaller``."""
    if larger == smaller:
        return larger != SUBSTRATE
    return larger == BENTHIC and smaller == SUBSTRATE


@njit(cache=True)
def _compete_rows(y0, y1, x, y, r, score, layer, ids, counted, start, cell, ncx, ncy, ox, oy,
                  keep, cap, inhibited):
    pairs = 0
    for cyi in range(y0, y1):
        for cxi in range(ncx):
            ci = cyi * ncx + cxi
            for i in range(start[ci], start[ci + 1]):
                ri = r[i]
                gx0, gy0 = _cell_of(x[i] - 2.0 * ri, y[i] - 2.0 * ri, cell, ncx, ncy, ox, oy)
                gx1, gy1 = _cell_of(x[i] + 2.0 * ri, y[i] + 2.0 * ri, cell, ncx, ncy, ox, oy)
                for gy in range(gy0, gy1 + 1):
                    for gx in range(gx0, gx1 + 1):
                        c = gy * ncx + gx
                        for j in range(start[c], start[c + 1]):
                            rj = r[j]
                            if j == i or rj > ri or (rj == ri and ids[j] < ids[i]) \
                                    or not meets(layer[i], layer[j]):
                                continue
                            dx = x[j] - x[i]
                            dy = y[j] - y[i]
                            s = ri + rj
                            d2 = dx * dx + dy * dy
                            if d2 >= s * s:
                                continue
                            if counted[i]:
                                pairs += 1
                            if layer[i] != layer[j]:  # a colony overgrows the substrate
                                loser, winner = j, i
                            elif score[j] > score[i]:
                                loser, winner = i, j
                            else:
                                loser, winner = j, i
                            # a patch of substrate loses the ground it is overgrown on (the
                            # cap), not its vigour: a mat has no weapons and none are used on it
                            if layer[i] == layer[j]:
                                inhibited[loser] = True
                            limit = np.sqrt(d2) * keep - r[winner]
                            if limit < cap[loser]:
                                cap[loser] = limit
    return pairs


@njit(cache=True, parallel=True)
def compete(x, y, r, score, layer, ids, counted, start, cell, ncx, ncy, ox, oy, allowed):
    """Resolve every overlapping pair of layers that meet (arrays sorted by cell).

    Returns, per individual, whether it lost any contest (inhibited), the largest radius it
    may keep so that no pair overlaps by more than ``allowed`` (r_i + r_j) -- the loser of a
    pair at distance d keeps at most d / (1 - allowed) - r_winner -- and the count of pairs
    whose larger member is ``counted`` (a tile's own individuals, not its neighbours'). Radii
    only ever shrink, so a pair satisfied once stays satisfied. Ties go to the larger, then
    to the smaller id: never to a place in the arrays, which differs from tile to tile.
    """
    n = x.shape[0]
    keep = 1.0 / (1.0 - allowed)
    caps = np.empty((CHUNKS, n))
    flags = np.zeros((CHUNKS, n), dtype=np.bool_)
    counts = np.zeros(CHUNKS, dtype=np.int64)
    for k in prange(CHUNKS):
        caps[k] = r
        y0 = ncy * k // CHUNKS
        y1 = ncy * (k + 1) // CHUNKS
        counts[k] = _compete_rows(y0, y1, x, y, r, score, layer, ids, counted, start, cell,
                                  ncx, ncy, ox, oy, keep, caps[k], flags[k])
    cap = r.copy()
    inhibited = np.zeros(n, dtype=np.bool_)
    for k in range(CHUNKS):
        for i in range(n):
            if caps[k, i] < cap[i]:
                cap[i] = caps[k, i]
            if flags[k, i]:
                inhibited[i] = True
    return inhibited, cap, counts.sum()


@njit(cache=True, parallel=True)
def _covered(px, py, pr, player, x, y, r, layer, start, cell, ncx, ncy, ox, oy, reach, keep):
    m = px.shape[0]
    out = np.zeros(m, dtype=np.bool_)
    for k in prange(m):
        w = reach + pr[k]
        gx0, gy0 = _cell_of(px[k] - w, py[k] - w, cell, ncx, ncy, ox, oy)
        gx1, gy1 = _cell_of(px[k] + w, py[k] + w, cell, ncx, ncy, ox, oy)
        hit = False
        for gy in range(gy0, gy1 + 1):
            for gx in range(gx0, gx1 + 1):
                c = gy * ncx + gx
                for j in range(start[c], start[c + 1]):
                    if layer[j] == player[k] or (player[k] == SUBSTRATE and layer[j] == BENTHIC):
                        s = keep * (r[j] + pr[k])
                        if (x[j] - px[k]) ** 2 + (y[j] - py[k]) ** 2 < s * s:
                            hit = True
                            break
                if hit:
                    break
            if hit:
                break
        out[k] = hit
    return out


@njit(cache=True)
def _outranked(px, py, pr, player, rank, start, cell, ncx, ncy, ox, oy, keep):
    """Per candidate (sorted by cell): does a candidate of its layer with a smaller rank
    overlap it? A rule of pairs, so its answer for a candidate depends only on the
    candidates around it."""
    m = px.shape[0]
    out = np.zeros(m, dtype=np.bool_)
    w = 2.0 * pr.max() if m else 0.0
    for k in range(m):
        gx0, gy0 = _cell_of(px[k] - w, py[k] - w, cell, ncx, ncy, ox, oy)
        gx1, gy1 = _cell_of(px[k] + w, py[k] + w, cell, ncx, ncy, ox, oy)
        for gy in range(gy0, gy1 + 1):
            for gx in range(gx0, gx1 + 1):
                c = gy * ncx + gx
                for q in range(start[c], start[c + 1]):
                    if rank[q] < rank[k] and player[q] == player[k]:
                        s = keep * (pr[q] + pr[k])
                        if (px[q] - px[k]) ** 2 + (py[q] - py[k]) ** 2 < s * s:
                            out[k] = True
    return out


def settle(px, py, pr, player, rank, x, y, r, layer, extent, origin, cell, allowed):
    """Which candidate recruits find free substrate.

    A candidate is free when it overlaps no resident of its layer (and a substrate candidate no
    benthic colony) by more than the competition rule allows; a free candidate settles unless a
    free candidate of its layer with a smaller ``rank`` (its priority, drawn per larva) overlaps
    it so. Residents are split into size classes (radius up to cell * 2^L), each bucketed on a
    grid of its own cell size -- a hierarchical hash grid -- so a query near a 4 m Porites does
    not scan hundreds of cells of 1 cm recruits. Both rules are local: the answer for a
    candidate depends on what lies within a few radii of it, which is what lets a tile decide
    its own settlers (reefcli/simulate/phases.py).
    """
    keep = 1.0 - allowed
    m = len(px)
    if m == 0:
        return np.zeros(0, dtype=np.bool_)
    covered = np.zeros(m, dtype=np.bool_)
    alive = layer >= 0
    level = np.maximum(np.ceil(np.log2(np.maximum(r, 1e-12) / cell)), 0).astype(np.int64)
    for lv in np.unique(level[alive]):
        sel = np.flatnonzero(alive & (level == lv))
        size = cell * 2.0**lv
        grid = Grid(x[sel], y[sel], extent, size, origin)
        members = sel[grid.order]
        todo = np.flatnonzero(~covered)
        covered[todo] = _covered(px[todo], py[todo], pr[todo], player[todo], x[members],
                                 y[members], r[members], layer[members], grid.start, grid.cell,
                                 grid.ncx, grid.ncy, grid.ox, grid.oy, size, keep)
    idx = np.flatnonzero(~covered)
    free = ~covered
    if len(idx):
        grid = Grid(px[idx], py[idx], extent, max(cell, 2.0 * float(pr[idx].max())), origin)
        o = idx[grid.order]
        lost = _outranked(px[o], py[o], pr[o], player[o], rank[o], grid.start, grid.cell,
                          grid.ncx, grid.ncy, grid.ox, grid.oy, keep)
        free[o[lost]] = False
    return free


@njit(cache=True)
def _worst_rows(y0, y1, x, y, r, layer, start, cell, ncx, ncy, ox, oy):
    worst = 0.0
    for cyi in range(y0, y1):
        for cxi in range(ncx):
            ci = cyi * ncx + cxi
            for i in range(start[ci], start[ci + 1]):
                ri = r[i]
                gx0, gy0 = _cell_of(x[i] - 2.0 * ri, y[i] - 2.0 * ri, cell, ncx, ncy, ox, oy)
                gx1, gy1 = _cell_of(x[i] + 2.0 * ri, y[i] + 2.0 * ri, cell, ncx, ncy, ox, oy)
                for gy in range(gy0, gy1 + 1):
                    for gx in range(gx0, gx1 + 1):
                        c = gy * ncx + gx
                        for j in range(start[c], start[c + 1]):
                            if j == i or r[j] > ri or layer[j] != layer[i] \
                                    or layer[i] == SUBSTRATE:
                                continue
                            s = ri + r[j]
                            d = np.sqrt((x[j] - x[i]) ** 2 + (y[j] - y[i]) ** 2)
                            if d < s and (s - d) / s > worst:
                                worst = (s - d) / s
    return worst


@njit(cache=True, parallel=True)
def max_overlap(x, y, r, layer, start, cell, ncx, ncy, ox=0.0, oy=0.0):
    """Largest (r_i + r_j - d) / (r_i + r_j) over same-layer pairs (arrays sorted by cell;
    substrate patches fuse, so not theirs): the self-check of the competition rule."""
    worst = np.zeros(CHUNKS)
    for k in prange(CHUNKS):
        worst[k] = _worst_rows(ncy * k // CHUNKS, ncy * (k + 1) // CHUNKS, x, y, r, layer,
                               start, cell, ncx, ncy, ox, oy)
    return worst.max()


@njit(cache=True)
def _host_of_points(px, py, want, reach, hx, hy, hr, hsp, hid, start, cell, ncx, ncy, ox, oy,
                    span):
    m = px.shape[0]
    out = -np.ones(m, dtype=np.int64)
    for k in range(m):
        w = span + reach[k]
        gx0, gy0 = _cell_of(px[k] - w, py[k] - w, cell, ncx, ncy, ox, oy)
        gx1, gy1 = _cell_of(px[k] + w, py[k] + w, cell, ncx, ncy, ox, oy)
        for gy in range(gy0, gy1 + 1):
            for gx in range(gx0, gx1 + 1):
                c = gy * ncx + gx
                for j in range(start[c], start[c + 1]):
                    if hsp[j] == want[k] and (out[k] < 0 or hid[j] < hid[out[k]]):
                        s = hr[j] + reach[k]
                        if (hx[j] - px[k]) ** 2 + (hy[j] - py[k]) ** 2 <= s * s:
                            out[k] = j
    return out


def host_within_reach(px, py, want, reach, hx, hy, hr, hsp, hid, extent, origin=(0.0, 0.0)):
    """For each point, the index (into hx, hy, hr, hsp) of a host of species ``want`` whose
    edge is within ``reach`` (distance to its centre <= its radius + reach), or -1; of
    several, the one with the smallest id ``hid``. Hosts are few (anemones): cells at least
    as wide as the largest host plus reach, and no more than 128 across the area (fewer
    cells to set up each step than there would be hosts to scan)."""
    m = len(px)
    if m == 0 or len(hx) == 0:
        return -np.ones(m, dtype=np.int64)
    span = float(hr.max())
    grid = Grid(hx, hy, extent, max(span + float(reach.max()), max(extent) / 128.0, 1e-3),
                origin)
    found = _host_of_points(px, py, want, reach, grid.sorted(hx), grid.sorted(hy),
                            grid.sorted(hr), grid.sorted(hsp), grid.sorted(hid), grid.start,
                            grid.cell, grid.ncx, grid.ncy, grid.ox, grid.oy, span)
    return np.where(found >= 0, grid.order[np.maximum(found, 0)], -1)


def nearest_host(px, py, want, search, hx, hy, hsp):
    """Index (into hx, hy, hsp) of the nearest host of species ``want`` whose centre is
    within ``search`` of each point, or -1: where a guest's larva, searching the reef
    around where it arrives, finds a host. Searches reach tens of metres, so a k-d tree
    per host species answers them (a grid would scan every host in range)."""
    from scipy.spatial import cKDTree

    out = -np.ones(len(px), dtype=np.int64)
    for k in np.unique(want):
        cand = np.flatnonzero(hsp == k)
        if len(cand) == 0:
            continue
        tree = cKDTree(np.stack([hx[cand], hy[cand]], axis=1), balanced_tree=False)
        mine = want == k
        for reach in np.unique(search[mine]):
            ask = np.flatnonzero(mine & (search == reach))
            dist, at = tree.query(np.stack([px[ask], py[ask]], axis=1), k=1,
                                  distance_upper_bound=float(reach))
            hit = np.isfinite(dist)
            out[ask[hit]] = cand[at[hit]]
    return out
