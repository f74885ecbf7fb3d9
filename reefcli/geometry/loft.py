"""The one mesh builder behind every primitive: a stack of rings closed by two caps.

Rows are rings of S points (counter-clockwise seen from the heading), stacked along the
surface; the surface normal is (around) x (along), i.e. outward for that orientation. Each
ring carries S + 1 property vertices (the seam column repeats column 0 with u = 1) and each
cap S more, so UVs may jump while manifold3d's merge vectors keep the topology closed.
v is the distance travelled along each column, in parent-space metres, over ``uv_scale``.

Face ids tell manifold3d which triangles form one polygon it may re-triangulate (after a
boolean cut, or to drop a redundant vertex). Left to itself it groups all coplanar
neighbours, which re-triangulates a flat cap without its centre and smears the u seam
across it; so each cap triangle gets its own id, and only the two triangles of a planar
side quad share one (their UVs are affine over the quad, so any triangulation of it
interpolates them alike, and a cut quad re-triangulates into fewer triangles).
The topology depends only on (rows, segments, cap kinds) and is cached, so building a
primitive costs little more than filling its vertex array.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import manifold3d
import numpy as np

from reefcli.geometry.frames import as_frame
from reefcli.geometry.kernels import OK
from reefcli.geometry.mesh_kernels import loft_vertices
from reefcli.geometry.solid import import_solid

NUM_PROP = 5  # x, y, z, u, v


class GeometryError(ValueError):
    """A primitive's parameters do not describe a closed, non-degenerate solid."""


def _frozen(*arrays: np.ndarray) -> tuple[np.ndarray, ...]:
    for a in arrays:
        a.flags.writeable = False
    return arrays


@lru_cache(maxsize=512)
def _side(n_rows: int, s: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Triangles between consecutive rings and the seam merges (column S -> column 0)."""
    ids = np.arange(n_rows * (s + 1), dtype=np.uint64).reshape(n_rows, s + 1)
    a, b = ids[:-1, :-1].ravel(), ids[:-1, 1:].ravel()
    c, d = ids[1:, 1:].ravel(), ids[1:, :-1].ravel()
    tris = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return _frozen(tris, ids[:, -1].copy(), ids[:, 0].copy())


@lru_cache(maxsize=512)
def _fan(s: int, ring: int, base: int, start: bool) -> tuple[np.ndarray, ...]:
    """Fan from S pole copies (base ..) to the ring starting at property vertex ``ring``."""
    p = base + np.arange(s, dtype=np.uint64)
    a = ring + np.arange(s, dtype=np.uint64)
    tris = np.stack([p, a + 1, a] if start else [a, a + 1, p], axis=1)
    return _frozen(tris, p[1:].copy(), np.full(s - 1, base, dtype=np.uint64))


@dataclass(frozen=True)
class FanCap:
    """Close an end with a fan to one point: a pole (sphere, cone tip) or the centre of a
    flat cap (the ring must be star-shaped about it). v runs on from the ring to the point,
    so the texture flows over the rim without a seam. ``point`` is in parent space."""

    point: np.ndarray
    topology_key = "fan"  # the topology depends only on the counts: cacheable

    def moved(self, f: np.ndarray) -> FanCap:
        return FanCap(f[:3, :3] @ self.point + f[:3, 3])

    def topology(self, s: int, ring: int, base: int, start: bool):
        return _fan(s, ring, base, start)


@dataclass(frozen=True)
class PolygonCap:
    """Close an end with a flat polygon triangulated by manifold3d, for rings that are not
    star-shaped (a strongly curled plate). ``coords`` is the ring in its own plane,
    counter-clockwise seen from the heading. v grows with the distance from the ring's mean
    so no cap triangle is degenerate in UV."""

    coords: np.ndarray  # (S, 2)
    topology_key = None  # depends on the coordinates

    def moved(self, f: np.ndarray) -> PolygonCap:
        return self  # plane-local coordinates: only the triangulation is needed

    def topology(self, s: int, ring: int, base: int, start: bool):
        tri = np.asarray(manifold3d.triangulate([np.ascontiguousarray(self.coords)]))
        if len(tri) != s - 2:
            raise GeometryError("a cap polygon does not triangulate (self-intersecting ring?)")
        tris = (tri[:, ::-1] if start else tri).astype(np.uint64) + np.uint64(base)
        return (tris, base + np.arange(s, dtype=np.uint64),
                ring + np.arange(s, dtype=np.uint64))


Cap = FanCap | PolygonCap


def _assemble(*pieces) -> tuple[np.ndarray, ...]:
    """Concatenate (triangles, merge_from, merge_to) pieces; number every face."""
    tris = np.concatenate([p[0] for p in pieces])
    return (tris, np.concatenate([p[1] for p in pieces]), np.concatenate([p[2] for p in pieces]),
            np.arange(len(tris), dtype=np.uint64))


@lru_cache(maxsize=512)
def _cached_topology(n_rows: int, s: int, start_key: str, end_key: str):
    """The whole topology when both caps' depends only on the counts (fans). Left writable:
    manifold3d's bindings refuse read-only arrays (it copies them, never writes)."""
    n_side = n_rows * (s + 1)
    head = _CAP_TOPOLOGY[start_key](s, 0, n_side, True)
    tail = _CAP_TOPOLOGY[end_key](s, n_side - s - 1, n_side + s, False)
    return _assemble(_side(n_rows, s), head, tail)


_CAP_TOPOLOGY = {"fan": _fan}


def loft(rows: np.ndarray, u: np.ndarray, start: Cap, end: Cap, frame=None,
         uv_scale: float = 1.0, name: str = "loft") -> manifold3d.Manifold:
    """Build a closed Manifold (5 properties) from (R, S, 3) rings, per-column u (S + 1,)
    and two caps. Rings and cap points are local to ``frame`` (identity when None)."""
    if not uv_scale > 0:
        raise GeometryError(f"{name}: uv_scale must be > 0, got {uv_scale}")
    n_rows, s = rows.shape[:2]
    if frame is None:
        f = _IDENTITY
    else:
        f = as_frame(frame)
        start, end = start.moved(f), end.moved(f)
    key = (start.topology_key, end.topology_key)
    n_side = n_rows * (s + 1)
    if None in key:
        tris, merge_from, merge_to, face_id = _assemble(
            _side(n_rows, s), start.topology(s, 0, n_side, True),
            end.topology(s, n_side - s - 1, n_side + s, False))
    else:
        tris, merge_from, merge_to, face_id = _cached_topology(n_rows, s, *key)
    props, face_id, status = loft_vertices(
        np.ascontiguousarray(rows, dtype=np.float64), np.ascontiguousarray(u, dtype=np.float64),
        f, _cap_point(start), isinstance(start, FanCap), _cap_point(end),
        isinstance(end, FanCap), float(uv_scale), face_id)
    if status != OK:
        raise GeometryError(f"{name}: non-finite parameters")
    (a, b, c), (d, e, g), (h, i, j) = f[:3, :3].tolist()
    if a * (e * j - g * i) - b * (d * j - g * h) + c * (d * i - e * h) < 0:
        tris = np.ascontiguousarray(tris[:, ::-1])  # a mirroring frame turns it inside out
    solid, status = import_solid(manifold3d.Mesh64(
        vert_properties=props, tri_verts=tris, merge_from_vert=merge_from,
        merge_to_vert=merge_to, face_id=face_id))
    if status != manifold3d.Error.NoError or solid.is_empty():
        raise GeometryError(f"{name}: not a closed solid ({status.name})")
    if not solid.volume() > 0:  # a profile that runs the wrong way round: a grammar's error
        raise GeometryError(f"{name}: inside-out (volume {solid.volume():.3g}); its profile "
                            f"must run the other way round")
    return solid


_IDENTITY = np.eye(4)
_IDENTITY.flags.writeable = False
_NO_POINT = np.zeros(3)


def _cap_point(cap: Cap) -> np.ndarray:
    return np.asarray(cap.point, dtype=np.float64) if isinstance(cap, FanCap) else _NO_POINT
