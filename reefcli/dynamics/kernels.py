"""The soft branches' step, compiled with numba (paper section 6, eqs. 1-3).

Points are stored chain by chain, root first: point ``i`` of a chain hangs from point
``i - 1`` of the same chain, and a chain's root is pinned to the body. Per point, with ``x``
its position, ``v`` its velocity, ``p`` its parent:

- spring tension to the parent, f_s = -k1 (l - d1) (x - x_p) / l (eq. 1), on both points;
- a pull toward the rest pose, f_b = kb (x_p + r - x), r the rest offset from the parent,
  on the point and back on the parent (a spring of rest vector r, so energy is conserved):
  what keeps a chain's shape (the paper's chains have none and fold under any flow);
- buoyancy, f_u = b m along +z (0: neutrally buoyant, the rest pose is in equilibrium);
- friction against the water, f_f = -k3 (v - u) (eq. 3), u the water's velocity there (the
  ambient surge and a current);
- the flow from each source (a fish) within its influence distance R, f_w = k2 / s^2 along
  the line from the source to the point (eq. 2), s clamped below at the point's contact
  distance (and SOURCE_CORE_M) so a source on a point gives a bounded push.

Integration is semi-implicit Euler (velocity first, then position): stable for a step below
2 / omega of the stiffest point, which the solver keeps to (solver.max_step).

Chains are independent within a step, so ``step`` runs them in parallel; ``collide`` runs
the clusters (individuals) in parallel, each in one fixed order. Results do not depend on
the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import config, njit, prange

config.THREADING_LAYER = "workqueue"  # as reefcli/simulate/kernels.py: no TBB clash

SOURCE_CORE_M = 0.01  # a flow source's push is that of this distance at any closer one
COLLIDE_CHUNKS = 64  # fixed parallel runs of clusters (results never depend on the cores)


@njit(parallel=True, cache=True, fastmath=False, nogil=True)
def step(x, v, rest, chain_start, k1, kb, k3, mass, buoy, length, current, surge_amp,
         surge_phase, omega, t, sources, src_k2, src_radius, contact, h):
    """One substep of ``h`` seconds at time ``t``, in place. Per point: ``k1``, ``kb``,
    ``k3``, ``mass``, ``buoy``, ``length`` (rest distance to the parent), ``contact``, and the
    water's velocity there, ``current`` (3,) plus ``surge_amp`` (N, 3) times
    sin(omega t + ``surge_phase``); per chain ``chain_start`` (c+1,); flow sources (F, 3)
    with ``src_k2`` and ``src_radius``."""
    n_chains = len(chain_start) - 1
    n_src = sources.shape[0]
    for c in prange(n_chains):
        a, b = chain_start[c], chain_start[c + 1]
        if b - a < 2:
            continue
        force = np.zeros((b - a, 3))
        near = n_src > 0 and _sources_near(x, a, b, length, sources, src_radius)
        for i in range(a + 1, b):
            p = i - 1
            d0 = x[i, 0] - x[p, 0]
            d1 = x[i, 1] - x[p, 1]
            d2 = x[i, 2] - x[p, 2]
            dist = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            if dist > 1e-12:
                tension = -k1[i] * (dist - length[i]) / dist
                force[i - a, 0] += tension * d0
                force[i - a, 1] += tension * d1
                force[i - a, 2] += tension * d2
                force[p - a, 0] -= tension * d0
                force[p - a, 1] -= tension * d1
                force[p - a, 2] -= tension * d2
            wave = np.sin(omega * t + surge_phase[i])
            for k in range(3):
                pull = kb[i] * (x[p, k] + rest[i, k] - rest[p, k] - x[i, k])
                force[i - a, k] += pull
                force[p - a, k] -= pull  # and back on the parent: a potential, no pumping
                flow = current[k] + surge_amp[i, k] * wave
                force[i - a, k] += k3[i] * (flow - v[i, k])
            force[i - a, 2] += buoy[i] * mass[i]
            if near:
                f0, f1, f2 = _source_push(x, i, sources, src_k2, src_radius, contact[i])
                force[i - a, 0] += f0
                force[i - a, 1] += f1
                force[i - a, 2] += f2
        for i in range(a + 1, b):  # the root stays pinned to the body
            for k in range(3):
                v[i, k] += h * force[i - a, k] / mass[i]
                x[i, k] += h * v[i, k]


MAX_STRETCH = 0.05  # XPBD: the most a link may stretch after a step


@njit(cache=True)
def _sources_near(x, a, b, length, sources, src_radius):
    """Whether any flow source is within its radius of chain a:b anywhere it can reach
    (its root plus its rest length, which the links keep): most chains have none, and skip
    eq. 2's sum."""
    reach = 0.0
    for i in range(a + 1, b):
        reach += length[i]
    for j in range(sources.shape[0]):
        s0 = x[a, 0] - sources[j, 0]
        s1 = x[a, 1] - sources[j, 1]
        s2 = x[a, 2] - sources[j, 2]
        r = src_radius[j] + 1.2 * reach
        if s0 * s0 + s1 * s1 + s2 * s2 < r * r:
            return True
    return False


@njit(cache=True)
def _source_push(x, i, sources, src_k2, src_radius, contact):
    """eq. 2 on point ``i``: the sum over the flow sources within their radius of k2 / s^2
    along the line from the source, s clamped at the point's contact distance and
    SOURCE_CORE_M."""
    f0, f1, f2 = 0.0, 0.0, 0.0
    for j in range(sources.shape[0]):
        s0 = x[i, 0] - sources[j, 0]
        s1 = x[i, 1] - sources[j, 1]
        s2 = x[i, 2] - sources[j, 2]
        s = np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
        if s < src_radius[j] and s > 1e-12:
            sc = max(s, max(contact, SOURCE_CORE_M))
            g = src_k2[j] / (sc * sc) / s
            f0 += g * s0
            f1 += g * s1
            f2 += g * s2
    return f0, f1, f2


@njit(cache=True)
def _hash(a, b, c, size):
    """A cell's slot in a table of ``size`` (a power of two) slots."""
    return ((a * 73856093) ^ (b * 19349663) ^ (c * 83492791)) & (size - 1)


@njit(parallel=True, cache=True, nogil=True)
def collide(x, v, cluster_start, chain_of, pinned, contact, iterations):
    """Contacts between the control points of each cluster (an individual: its points are
    ``cluster_start[c]`` .. ``cluster_start[c + 1]``), the clusters in parallel: a pair closer
    than the larger of their contact distances, not neighbours on one chain, bounces (each
    point's velocity towards the other, s, is reflected: v' = v - 2 s) and is pushed apart to
    that distance (a pinned root does not move; its partner takes the whole push). Up to
    ``iterations`` passes while any pair was found. Returns the contacts handled.

    The clusters go in COLLIDE_CHUNKS fixed runs, each with one set of scratch arrays (sized
    for its largest cluster); a cluster's outcome does not depend on its run."""
    n_clusters = len(cluster_start) - 1
    chunks = min(COLLIDE_CHUNKS, max(n_clusters, 1))
    found = np.zeros(chunks, np.int64)
    # Runs of about equal points (an anemone holds a thousand times a seaweed's), found by
    # the clusters' starts: cluster c is in the run its first point falls in.
    edges = np.searchsorted(cluster_start[:-1], cluster_start[-1] * np.arange(chunks + 1)
                            // chunks)
    edges[-1] = n_clusters
    for ch in prange(chunks):
        c0, c1 = edges[ch], edges[ch + 1]
        largest = 2
        for c in range(c0, c1):
            largest = max(largest, cluster_start[c + 1] - cluster_start[c])
        size = 1
        while size < 2 * largest:
            size *= 2
        keys = np.empty((largest, 3), np.int64)
        slot = np.empty(largest, np.int64)
        count = np.empty(size + 1, np.int64)
        fill = np.empty(size, np.int64)
        order = np.empty(largest, np.int64)
        total = 0
        for c in range(c0, c1):
            total += _collide_cluster(x, v, cluster_start[c], cluster_start[c + 1], chain_of,
                                      pinned, contact, iterations, keys, slot, count, fill,
                                      order)
        found[ch] = total
    return found.sum()


@njit(cache=True)
def _collide_cluster(x, v, a, b, chain_of, pinned, contact, iterations, keys, slot, count,
                     fill, order):
    """One cluster through a spatial hash of cells two contact distances wide, in one fixed
    order: a partner closer than a contact distance lies in the point's cell or in its
    neighbours on the side of the cell's middle the point is on, 8 cells in all."""
    m = b - a
    if m < 2:
        return 0
    cell = 0.0
    for i in range(a, b):
        cell = max(cell, contact[i])
    if cell <= 0.0:
        return 0
    cell *= 2.0
    size = 1
    while size < 2 * m:
        size *= 2
    handled = 0
    for _it in range(iterations):
        count[:size + 1] = 0
        for q in range(m):
            for k in range(3):
                keys[q, k] = np.int64(np.floor(x[a + q, k] / cell))
            slot[q] = _hash(keys[q, 0], keys[q, 1], keys[q, 2], size)
            count[slot[q] + 1] += 1
        for s in range(size):
            count[s + 1] += count[s]
        fill[:size] = count[:size]
        for q in range(m):
            order[fill[slot[q]]] = q
            fill[slot[q]] += 1
        found = 0
        for qi in range(m):
            i = a + qi
            sx = 1 if x[i, 0] / cell - keys[qi, 0] >= 0.5 else -1
            sy = 1 if x[i, 1] / cell - keys[qi, 1] >= 0.5 else -1
            sz = 1 if x[i, 2] / cell - keys[qi, 2] >= 0.5 else -1
            for dx in range(2):
                for dy in range(2):
                    for dz in range(2):
                        kx = keys[qi, 0] + dx * sx
                        ky = keys[qi, 1] + dy * sy
                        kz = keys[qi, 2] + dz * sz
                        hb = _hash(kx, ky, kz, size)
                        for r in range(count[hb], count[hb + 1]):
                            qj = order[r]
                            if qj <= qi:
                                continue
                            if keys[qj, 0] != kx or keys[qj, 1] != ky or keys[qj, 2] != kz:
                                continue  # another cell in the same hash slot
                            j = a + qj
                            if chain_of[j] == chain_of[i] and j - i == 1:
                                continue
                            dc = max(contact[i], contact[j])
                            e0 = x[j, 0] - x[i, 0]
                            e1 = x[j, 1] - x[i, 1]
                            e2 = x[j, 2] - x[i, 2]
                            if e0 * e0 + e1 * e1 + e2 * e2 >= dc * dc:
                                continue  # the common case, without a square root
                            if _resolve(x, v, pinned, i, j, dc):
                                found += 1
        handled += found
        if found == 0:
            break
    return handled


@njit(cache=True)
def _resolve(x, v, pinned, i, j, dc):
    d0 = x[j, 0] - x[i, 0]
    d1 = x[j, 1] - x[i, 1]
    d2 = x[j, 2] - x[i, 2]
    dist = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    if dist >= dc or (pinned[i] and pinned[j]):
        return False
    if dist < 1e-12:  # on top of each other: apart along +z
        n0, n1, n2 = 0.0, 0.0, 1.0
    else:
        n0, n1, n2 = d0 / dist, d1 / dist, d2 / dist
    for p, sign in ((i, 1.0), (j, -1.0)):
        along = sign * (v[p, 0] * n0 + v[p, 1] * n1 + v[p, 2] * n2)
        if along > 0.0 and not pinned[p]:  # moving towards the other: reflect that part
            v[p, 0] -= 2.0 * sign * along * n0
            v[p, 1] -= 2.0 * sign * along * n1
            v[p, 2] -= 2.0 * sign * along * n2
    gap = dc - dist
    wi = 0.0 if pinned[i] else (1.0 if pinned[j] else 0.5)
    wj = 1.0 - wi if not pinned[j] else 0.0
    x[i, 0] -= wi * gap * n0
    x[i, 1] -= wi * gap * n1
    x[i, 2] -= wi * gap * n2
    x[j, 0] += wj * gap * n0
    x[j, 1] += wj * gap * n1
    x[j, 2] += wj * gap * n2
    return True


@njit(parallel=True, cache=True, nogil=True)
def energy(x, v, rest, chain_start, k1, kb, mass, length):
    """Kinetic plus elastic energy (springs and the rest-pose pull), per chain summed."""
    n_chains = len(chain_start) - 1
    per = np.zeros(n_chains)
    for c in prange(n_chains):
        e = 0.0
        for i in range(chain_start[c] + 1, chain_start[c + 1]):
            p = i - 1
            e += 0.5 * mass[i] * (v[i, 0] ** 2 + v[i, 1] ** 2 + v[i, 2] ** 2)
            d = np.sqrt((x[i, 0] - x[p, 0]) ** 2 + (x[i, 1] - x[p, 1]) ** 2
                        + (x[i, 2] - x[p, 2]) ** 2)
            e += 0.5 * k1[i] * (d - length[i]) ** 2
            for k in range(3):
                e += 0.5 * kb[i] * (x[p, k] + rest[i, k] - rest[p, k] - x[i, k]) ** 2
        per[c] = e
    return per.sum()


@njit(parallel=True, cache=True, nogil=True)
def xpbd_step(x, v, rest, chain_start, k1, kb, k3, mass, buoy, current, surge_amp,
              surge_phase, omega, t, sources, src_k2, src_radius, contact, length, h,
              iterations):
    """One substep of ``h`` seconds by extended position-based dynamics (XPBD): stable at
    any step, so frames can be steps. The external forces (buoyancy, the flow sources) move
    the velocity; the friction against the water relaxes it towards the water's, by
    min(h k3 / m, 1) of the difference: eq. 3 exactly while h <= m / k3, and never past the
    water's velocity (so never unstable) on longer steps, where a current's steady push is
    then that of m / h instead of k3. The predicted positions are then
    projected ``iterations`` times, root to tip, onto each link's length (compliance 1/k1)
    and rest offset (compliance 1/kb): the same springs as ``step`` in the limit of small
    steps, with XPBD's slight numerical damping."""
    n_chains = len(chain_start) - 1
    for c in prange(n_chains):
        a, b = chain_start[c], chain_start[c + 1]
        if b - a < 2:
            continue
        pred = x[a:b].copy()
        near = sources.shape[0] > 0 and _sources_near(x, a, b, length, sources, src_radius)
        for i in range(a + 1, b):
            f0, f1, f2 = 0.0, 0.0, 0.0
            if near:
                f0, f1, f2 = _source_push(x, i, sources, src_k2, src_radius, contact[i])
            f2 += buoy[i] * mass[i]
            wave = np.sin(omega * t + surge_phase[i])
            relax = min(h * k3[i] / mass[i], 1.0)
            for k in range(3):
                flow = current[k] + surge_amp[i, k] * wave
                fk = f0 if k == 0 else (f1 if k == 1 else f2)
                v[i, k] += h * fk / mass[i] + relax * (flow - v[i, k])
                pred[i - a, k] = x[i, k] + h * v[i, k]
        lam_len = np.zeros(b - a)
        lam_rest = np.zeros((b - a, 3))
        for _it in range(iterations):
            for i in range(a + 1, b):
                q, p = i - a, i - a - 1
                wi = 1.0 / mass[i]
                wp = 0.0 if p == 0 else 1.0 / mass[i - 1]
                # The link's length.
                d0 = pred[q, 0] - pred[p, 0]
                d1 = pred[q, 1] - pred[p, 1]
                d2 = pred[q, 2] - pred[p, 2]
                dist = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
                if dist > 1e-12 and k1[i] > 0:
                    alpha = 1.0 / (k1[i] * h * h)
                    dl = (-(dist - length[i]) - alpha * lam_len[q]) / (wi + wp + alpha)
                    lam_len[q] += dl
                    gi, gp = wi * dl / dist, wp * dl / dist
                    pred[q, 0] += gi * d0
                    pred[q, 1] += gi * d1
                    pred[q, 2] += gi * d2
                    pred[p, 0] -= gp * d0
                    pred[p, 1] -= gp * d1
                    pred[p, 2] -= gp * d2
                # The rest offset from the parent, per axis.
                if kb[i] > 0:
                    alpha = 1.0 / (kb[i] * h * h)
                    for k in range(3):
                        ck = pred[q, k] - pred[p, k] - (rest[i, k] - rest[i - 1, k])
                        dl = (-ck - alpha * lam_rest[q, k]) / (wi + wp + alpha)
                        lam_rest[q, k] += dl
                        pred[q, k] += wi * dl
                        pred[p, k] -= wp * dl
        # Links stretch at most MAX_STRETCH, root to tip (follow the leader): in a strong
        # surge the water drags every point a frame's worth of metres, more than the
        # iterations take back, and a tentacle would grow.
        for i in range(a + 1, b):
            q, p = i - a, i - a - 1
            d0 = pred[q, 0] - pred[p, 0]
            d1 = pred[q, 1] - pred[p, 1]
            d2 = pred[q, 2] - pred[p, 2]
            dist = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            most = length[i] * (1.0 + MAX_STRETCH)
            if dist > most:
                g = most / dist
                pred[q, 0] = pred[p, 0] + g * d0
                pred[q, 1] = pred[p, 1] + g * d1
                pred[q, 2] = pred[p, 2] + g * d2
        for i in range(a + 1, b):
            for k in range(3):
                v[i, k] = (pred[i - a, k] - x[i, k]) / h
                x[i, k] = pred[i - a, k]
