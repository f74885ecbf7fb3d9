"""decode.npz: the decoded prototypes in numpy form for the bake and render stages.

Per species ``S`` (keys prefixed ``S/``), variants concatenated with offset tables:
  points (P,3) f32, normals (P,3) f32, triangles (T,3) i32 (indices local to the variant),
  uv (T,3,2) f32, point_offsets (k+1,), triangle_offsets (k+1,),
  chain_points (C,3) f32, chain_offsets (c+1,), chain_variant (c,), chain_kind (c,) u8
  (0 branch, 1 tip), tip_position (K,3), tip_direction (K,3), tip_scale (K,), tip_kind (K,)
  u16 index into ``tip_kinds``, tip_offsets (k+1,), representative_id (k,),
  individual_id (n,), variant (n,), scale (n,).
Plus ``species`` (names) and ``tip_kinds`` (names). No pickles: plain arrays only.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reefcli.io.npz import write_npz

CHAIN_KINDS = ("branch", "tip")


def pack_species(decoded: list, tip_kinds: list[str]) -> dict[str, np.ndarray]:
    def offsets(counts):
        return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)

    meshes = [d.mesh for d in decoded]
    chains = [(v, c, k) for v, d in enumerate(decoded) for c, k in zip(d.chains, d.chain_kinds,
                                                                       strict=True)]
    for d in decoded:
        for kind in d.tip_kind:
            if kind not in tip_kinds:
                tip_kinds.append(kind)
    return {
        "points": _cat([m.points for m in meshes], (0, 3), np.float32),
        "normals": _cat([m.normals for m in meshes], (0, 3), np.float32),
        "triangles": _cat([m.triangles for m in meshes], (0, 3), np.int32),
        "uv": _cat([m.uv for m in meshes], (0, 3, 2), np.float32),
        "point_offsets": offsets([len(m.points) for m in meshes]),
        "triangle_offsets": offsets([len(m.triangles) for m in meshes]),
        "chain_points": _cat([c for _v, c, _k in chains], (0, 3), np.float32),
        "chain_offsets": offsets([len(c) for _v, c, _k in chains]),
        "chain_variant": np.array([v for v, _c, _k in chains], dtype=np.int32),
        "chain_kind": np.array([CHAIN_KINDS.index(k) for _v, _c, k in chains], dtype=np.uint8),
        "tip_position": _cat([d.tip_position for d in decoded], (0, 3), np.float32),
        "tip_direction": _cat([d.tip_direction for d in decoded], (0, 3), np.float32),
        "tip_scale": _cat([d.tip_scale for d in decoded], (0,), np.float32),
        "tip_kind": np.array([tip_kinds.index(k) for d in decoded for k in d.tip_kind],
                             dtype=np.uint16),
        "tip_offsets": offsets([len(d.tip_scale) for d in decoded]),
    }


def renumber_tip_kinds(arrays: dict[str, np.ndarray], old_kinds: list[str],
                       tip_kinds: list[str]) -> dict[str, np.ndarray]:
    """A species' arrays from another file with its ``tip_kind`` indices into
    ``tip_kinds`` (kinds it brings are appended in order of first appearance, as
    pack_species does)."""
    names = [old_kinds[k] for k in arrays["tip_kind"].tolist()]
    for kind in names:
        if kind not in tip_kinds:
            tip_kinds.append(kind)
    return {**arrays, "tip_kind": np.array([tip_kinds.index(k) for k in names],
                                           dtype=np.uint16)}


def _cat(arrays, empty_shape, dtype):
    arrays = [np.asarray(a, dtype=dtype) for a in arrays if len(a)]
    return np.concatenate(arrays) if arrays else np.zeros(empty_shape, dtype=dtype)


def write(path: Path, species: dict[str, dict[str, np.ndarray]], tip_kinds: list[str]) -> None:
    flat = {f"{sid}/{key}": value for sid, arrays in species.items()
            for key, value in arrays.items()}
    flat["species"] = np.array(sorted(species), dtype="U64")
    flat["tip_kinds"] = np.array(tip_kinds, dtype="U64")
    write_npz(path, flat)


def read(path: Path) -> tuple[dict[str, dict[str, np.ndarray]], list[str]]:
    from reefcli.io.npz import damaged_as

    with damaged_as(path, "decode"), np.load(path, allow_pickle=False) as data:
        species = {str(s): {} for s in data["species"]}
        for key in data.files:
            if "/" in key:
                sid, name = key.split("/", 1)
                species[sid][name] = data[key]
        return species, [str(k) for k in data["tip_kinds"]]


def variant_slice(arrays: dict, v: int, what: str) -> slice:
    off = arrays[f"{what}_offsets"]
    return slice(int(off[v]), int(off[v + 1]))
