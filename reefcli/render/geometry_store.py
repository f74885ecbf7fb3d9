"""A workspace's cache of the renderer's per-species geometry (WORK/cache/geometry/): the
PN-AEN patches, instance rows and draw commands that building a Renderer otherwise computes
from decode.npz and the batches each time (most of the seconds before a first frame).

One file per species, ``<species>.npz``, holding its SpeciesGeometry and the key of what it
was built from (reefcli.render.species_draw.geometry_key); a file whose key differs is built
again and replaced. Deleting the folder costs nothing but that time.

    store = GeometryStore(work / "cache" / "geometry")
    geom = store.get(sid, key)      # None: not there, or stale
    store.put(sid, key, geom)
"""

from __future__ import annotations

from dataclasses import fields
from pathlib import Path

import numpy as np

from reefcli.render.meshes import SpeciesGeometry

_DICTS = ("batch_commands", "batch_edge_max", "batch_rows")
FOLDER = ("cache", "geometry")


class GeometryStore:
    def __init__(self, folder: Path):
        self.folder = Path(folder)

    @classmethod
    def of_workspace(cls, work: Path) -> GeometryStore:
        return cls(Path(work).joinpath(*FOLDER))

    def path(self, sid: str) -> Path:
        return self.folder / f"{sid}.npz"

    def get(self, sid: str, key: str) -> SpeciesGeometry | None:
        path = self.path(sid)
        if not path.is_file():
            return None
        try:
            with np.load(path, allow_pickle=False) as f:
                if str(f["key"].reshape(-1)[0]) != key:
                    return None
                arrays = {k: f[k] for k in f.files}
        except (OSError, ValueError, KeyError):  # unreadable: built again
            return None
        values = {}
        for field in fields(SpeciesGeometry):
            name = field.name
            if name == "sid":
                values[name] = sid
            elif name in _DICTS:
                keys, vals = arrays[f"{name}.keys"], arrays[f"{name}.values"]
                values[name] = {int(k): (tuple(int(x) for x in v) if vals.ndim == 2
                                         else float(v)) for k, v in zip(keys, vals,
                                                                        strict=True)}
            else:
                values[name] = arrays[name]
        return SpeciesGeometry(**values)

    def put(self, sid: str, key: str, geom: SpeciesGeometry) -> None:
        """Write the species' geometry (atomically; a failure to write only costs the next
        start its time)."""
        from reefcli.io.npz import write_npz

        arrays: dict[str, np.ndarray] = {"key": np.array(key)}
        for field in fields(SpeciesGeometry):
            name = field.name
            value = getattr(geom, name)
            if name == "sid":
                continue
            if name in _DICTS:
                keys = sorted(value)
                arrays[f"{name}.keys"] = np.array(keys, np.int64)
                arrays[f"{name}.values"] = np.array([value[k] for k in keys],
                                                    np.float64 if name == "batch_edge_max"
                                                    else np.int64)
            else:
                arrays[name] = np.asarray(value)
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
            write_npz(self.path(sid), arrays)
        except OSError:
            pass
