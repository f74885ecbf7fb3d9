"""Counter-based random draws for the ecosystem model.

Every draw of a growth step is a pure function of (the user's seed, what it is for, the
step, the individual's id or the block's index, and a counter), hashed with SplitMix64's
finaliser. An individual's fate then depends on no one else's draws: the same individual
gets the same draws whether its tile of the reef ran alone, beside its neighbours, or as
part of the whole map, and however many workers ran it (docs/model.md#tiles). Transcendental
functions run in compiled scalar loops, so a value never depends on its place in an array
(numpy's vectorised exp and log may round SIMD lanes differently from the tail).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from reefcli.rng import GOLDEN as _GOLDEN
from reefcli.rng import splitmix64, tag

POISSON_INVERSION_MAX = 30.0  # larger means: the normal approximation, rounded
_mix = njit(cache=True)(splitmix64)


@njit(cache=True)
def _hash(seed, purpose, step, key, k):
    h = _mix(np.uint64(seed) + _GOLDEN)
    h = _mix(h ^ (np.uint64(purpose) + _GOLDEN))
    h = _mix(h ^ (np.uint64(step) + _GOLDEN))
    h = _mix(h ^ (np.uint64(key) + _GOLDEN))
    return _mix(h ^ (np.uint64(k) + _GOLDEN))


@njit(cache=True)
def _unit(h):
    # 53 random bits, centred in their interval: strictly inside (0, 1).
    return (np.float64(h >> np.uint64(11)) + 0.5) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def _uniforms(seed, purpose, step, keys, ks):
    out = np.empty(keys.shape[0])
    for i in range(keys.shape[0]):
        out[i] = _unit(_hash(seed, purpose, step, keys[i], ks[i]))
    return out


@njit(cache=True)
def _hash64(seed, purpose, step, keys, ks):
    out = np.empty(keys.shape[0], dtype=np.uint64)
    for i in range(keys.shape[0]):
        out[i] = _hash(seed, purpose, step, keys[i], ks[i])
    return out


@njit(cache=True)
def _poissons(seed, purpose, step, keys, lam):
    out = np.zeros(keys.shape[0], dtype=np.int64)
    for i in range(keys.shape[0]):
        mean = lam[i]
        if not mean > 0.0:
            continue
        u = _unit(_hash(seed, purpose, step, keys[i], 0))
        if mean <= POISSON_INVERSION_MAX:
            p = np.exp(-mean)
            s = p
            n = 0
            while u > s and n < 1000:
                n += 1
                p *= mean / n
                s += p
            out[i] = n
        else:
            v = _unit(_hash(seed, purpose, step, keys[i], 1))
            z = np.sqrt(-2.0 * np.log(u)) * np.cos(2.0 * np.pi * v)
            out[i] = max(0, int(np.floor(mean + np.sqrt(mean) * z + 0.5)))
    return out


@njit(cache=True)
def _scaled_log(u, scale):
    out = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        out[i] = -np.log(u[i]) * scale[i]
    return out


@njit(cache=True)
def _polar(x0, y0, dist, turn):
    x = np.empty(x0.shape[0])
    y = np.empty(x0.shape[0])
    for i in range(x0.shape[0]):
        a = 2.0 * np.pi * turn[i]
        x[i] = x0[i] + dist[i] * np.cos(a)
        y[i] = y0[i] + dist[i] * np.sin(a)
    return x, y


@njit(cache=True)
def _powers(base, exponent):
    out = np.empty(base.shape[0])
    for i in range(base.shape[0]):
        out[i] = base[i] ** exponent
    return out


@njit(cache=True)
def _log_uniform(u, lo, hi):
    out = np.empty(u.shape[0])
    for i in range(u.shape[0]):
        a = np.log(lo[i])
        out[i] = np.exp(a + u[i] * (np.log(hi[i]) - a))
    return out


def _keys(keys, ks=0):
    keys = np.ascontiguousarray(keys, dtype=np.int64).view(np.uint64)
    ks = np.broadcast_to(np.asarray(ks, dtype=np.int64), keys.shape)
    return keys, np.ascontiguousarray(ks).view(np.uint64)


def uniform(seed: int, purpose: str, step: int, keys, ks=0) -> np.ndarray:
    """One uniform number in (0, 1) per key (and counter ``ks``)."""
    keys, ks = _keys(keys, ks)
    return _uniforms(np.uint64(seed), np.uint64(tag(purpose)), np.uint64(step), keys, ks)


def bits(seed: int, purpose: str, step: int, keys, ks=0) -> np.ndarray:
    """64 random bits per key: an order of priority that no tiling can change."""
    keys, ks = _keys(keys, ks)
    return _hash64(np.uint64(seed), np.uint64(tag(purpose)), np.uint64(step), keys, ks)


def poisson(seed: int, purpose: str, step: int, keys, lam) -> np.ndarray:
    """A Poisson count per key: exact inversion for means up to POISSON_INVERSION_MAX, the
    rounded normal approximation above."""
    keys, _ = _keys(keys)
    lam = np.ascontiguousarray(lam, dtype=np.float64)
    return _poissons(np.uint64(seed), np.uint64(tag(purpose)), np.uint64(step), keys, lam)


def exponential(u: np.ndarray, mean) -> np.ndarray:
    mean = np.broadcast_to(np.asarray(mean, dtype=np.float64), u.shape)
    return _scaled_log(np.ascontiguousarray(u), np.ascontiguousarray(mean))


def polar(x0, y0, dist, turn) -> tuple[np.ndarray, np.ndarray]:
    """Points ``dist`` from (x0, y0) at angle 2 pi ``turn``."""
    c = np.ascontiguousarray
    return _polar(c(x0, dtype=np.float64), c(y0, dtype=np.float64),
                  c(dist, dtype=np.float64), c(turn, dtype=np.float64))


def power(base, exponent: float) -> np.ndarray:
    return _powers(np.ascontiguousarray(base, dtype=np.float64), float(exponent))


def log_uniform(u, lo, hi) -> np.ndarray:
    """``u`` in (0, 1) mapped log-uniformly onto [lo, hi]."""
    c = np.ascontiguousarray
    return _log_uniform(c(u, dtype=np.float64), c(lo, dtype=np.float64),
                        c(hi, dtype=np.float64))
