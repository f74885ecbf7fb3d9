"""Random streams. Every random choice in reefcli comes from a numpy Generator made here from
the user's seed plus a key that names what it is for, never from global state.

- ``stream(seed, purpose, *key)``: one Generator per (purpose, key), e.g. one per growth step.
- ``individual(seed, purpose, ident)``: one Generator per individual id, so an individual's
  draws (its prototype variant, its branches) do not depend on who else is in the reef.
- ``keyed_uniform(seed, purpose, idents, count)``: the same independence for a few numbers
  per individual over a whole population at once (its colour): a counter-based SplitMix64
  hash of (seed, purpose, id, counter), vectorised; a Generator per individual would cost
  some 30 us each.
"""

from __future__ import annotations

import zlib

import numpy as np

GOLDEN = np.uint64(0x9E3779B97F4A7C15)  # 2^64 / the golden ratio: SplitMix64's increment


def tag(purpose: str) -> int:
    """A stable 32-bit integer per purpose name (Python's hash() is salted per process)."""
    return zlib.crc32(purpose.encode("utf-8"))


def splitmix64(z):
    """SplitMix64's finaliser of uint64 ``z`` (a numpy scalar or array; wrapping arithmetic).
    The one definition of the hash: keyed_uniform runs it on arrays, and the ecosystem
    model's counter-based draws compile it with numba (reefcli/simulate/draws.py)."""
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return z ^ (z >> np.uint64(31))


def stream(seed: int, purpose: str, *key: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(int(seed),
                                                        spawn_key=(tag(purpose), *map(int, key))))


def individual(seed: int, purpose: str, ident: int) -> np.random.Generator:
    return stream(seed, purpose, int(ident))


def keyed_uniform(seed: int, purpose: str, idents, count: int) -> np.ndarray:
    """(n, count) uniforms in [0, 1): row i a function of (seed, purpose, idents[i]) alone."""
    ids = np.asarray(idents, dtype=np.int64).astype(np.uint64)
    with np.errstate(over="ignore"):
        h = splitmix64(np.uint64(int(seed) & 0xFFFFFFFFFFFFFFFF) * GOLDEN
                       + np.uint64(tag(purpose)))
        h = splitmix64(ids ^ h)
        out = np.empty((len(ids), int(count)), dtype=np.float64)
        for k in range(int(count)):
            z = splitmix64(h + np.uint64(k + 1) * GOLDEN)
            out[:, k] = (z >> np.uint64(11)).astype(np.float64) * (1.0 / 2**53)
    return out
