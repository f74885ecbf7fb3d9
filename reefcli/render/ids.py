"""The species-ID pass: which species and which individual every pixel of a frame shows
(`reefcli render ... --ids FILE.exr`, a cryptomatte-like matte for compositing, and the
measure of what a view shows).

    ids = render_ids(renderer, camera, look)    # IdImage: species, individual, legend
    write_ids(path, ids, reef)                  # FILE.exr + FILE.json

The frame's scene drawn again with the ID variants of its programs (``ID_PASS`` in
shaders/base.glsl, tips.glsl and terrain.glsl) into a float target cleared to open water:
every surface writes its species' index in the legend and its individual's population index,
the seabed writes -1, -1. The geometry is the colour frame's (the same tessellation,
displacement, detail culling and tips), except that no batch becomes an impostor: every
pixel names its individual, out to the far plane. Indices travel as float32, exact below
2^24 individuals, which is checked.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.render.camera import Camera
from reefcli.render.look import Look

SEABED = -1
OPEN_WATER = -2
NOBODY = -1
EXACT = 2**24  # float32 holds every integer below this


@dataclass
class IdImage:
    species: np.ndarray  # (H, W) int32: index into ``legend``; -1 seabed, -2 open water
    individual: np.ndarray  # (H, W) int64: row of population.npz; -1 none
    legend: list[str]  # species ids (the population's order)
    # A tiled workspace (reefcli/render/tiled_ids.py): per pixel the index into ``tiles``
    # of the tile whose population ``individual`` is a row of (-1 none), and the population
    # id of each (tile index, row) shown.
    tile: np.ndarray | None = None
    tiles: list[str] | None = None
    population_ids: dict[tuple[int, int], int] | None = None

    def covered(self) -> np.ndarray:
        """Pixels that show sealife."""
        return self.species >= 0


def _tip_species(renderer) -> np.ndarray:
    legend = renderer.reef.species_ids
    names = [str(n).split(":", 1)[0] for n in renderer.reef.atlas["tip_types"]]
    return np.array([legend.index(n) if n in legend else SEABED for n in names], np.float32)


def render_ids(renderer, camera: Camera, look: Look | None = None, t: float = 0.0,
               species: np.ndarray | None = None, tips: bool = True,
               terrain: bool = True) -> IdImage:
    """The IDs of ``renderer``'s frame from ``camera`` (a reefcli.render.frame.Renderer):
    ``species`` (bool per ``reef.species``) shows only those species, as in render()."""
    reef = renderer.reef
    look = look or Look()
    with IdTarget(renderer.ctx, (camera.width, camera.height)) as target:
        draw_ids(renderer, camera, look, t, species, tips, terrain)
        data = target.read()
    return IdImage(np.rint(data[..., 0]).astype(np.int32),
                   np.rint(data[..., 1]).astype(np.int64), list(reef.species_ids))


class IdTarget:
    """A float target cleared to open water, with its depth, bound while in use."""

    def __init__(self, ctx, size: tuple[int, int]):
        self.ctx, self.size = ctx, size

    def __enter__(self) -> IdTarget:
        ctx, size = self.ctx, self.size
        self.target, self.depth = ctx.texture(size, 4, dtype="f4"), ctx.depth_texture(size)
        self.fbo = ctx.framebuffer([self.target], self.depth)
        self.bind()
        self.fbo.clear(float(OPEN_WATER), float(NOBODY), 0.0, 0.0, depth=1.0)
        return self

    def bind(self) -> None:
        self.fbo.use()
        self.ctx.viewport = (0, 0, *self.size)

    def read(self) -> np.ndarray:
        """(H, W, 4) float32, top row first."""
        w, h = self.size
        return np.frombuffer(self.target.read(), np.float32).reshape(h, w, 4)[::-1]

    def read_depth(self) -> np.ndarray:
        w, h = self.size
        return np.frombuffer(self.depth.read(), np.float32).reshape(h, w)[::-1]

    def __exit__(self, *exc) -> None:
        from reefcli.gl.context import release_framebuffers, scratch_framebuffer

        scratch_framebuffer(self.ctx).use()
        release_framebuffers(self.ctx, self.fbo, self.target, self.depth)


def draw_ids(renderer, camera: Camera, look: Look, t: float = 0.0,
             species: np.ndarray | None = None, tips: bool = True,
             terrain: bool = True) -> None:
    """``renderer``'s scene with the ID programs into the bound target."""
    reef = renderer.reef
    if len(reef.pop.x) >= EXACT:
        raise ReefError(f"--ids: the ID pass holds population indices below {EXACT:,}; this "
                        f"reef has {len(reef.pop.x):,} individuals (render a part of it: "
                        f"--region, or build it in tiles: --tile-size)")
    ctx = renderer.ctx
    renderer.block.bind(camera, t, look)
    ctx.wireframe = False
    ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
    visible = renderer.visible_batches(camera)
    if species is not None:
        species = np.asarray(species, bool)
        visible &= species[renderer.batch_species]
    renderer.base_pass.draw(np.flatnonzero(visible), True, camera, look, None, ids=True)
    if tips and renderer.tips is not None:
        types = renderer.tip_species_mask(species) if species is not None else None
        renderer.tips.cull(camera, ranges=renderer.tip_ranges(camera, species))
        renderer.tips.draw_ids(camera, t, look, _tip_species(renderer),
                               reef.instances["individual"], types)
    if terrain and renderer.terrain is not None:
        renderer.block.bind(camera, t, look)
        ctx.enable_only(ctx.DEPTH_TEST | ctx.CULL_FACE)
        renderer.terrain.draw(False, look.quality / Look().quality, ids=True)


def ids_figures(ids: IdImage) -> dict:
    """What a view shows: the share of the seabed's pixels (those not open water) covered
    by sealife, the species seen, the largest species' share of the covered pixels, and the
    individuals seen."""
    life = ids.covered()
    ground = int((ids.species != OPEN_WATER).sum())
    counts = np.bincount(ids.species[life], minlength=len(ids.legend))
    seen = {ids.legend[k]: int(c) for k, c in enumerate(counts.tolist()) if c}
    return {"cover": float(life.sum() / ground) if ground else 0.0,
            "species_seen": len(seen), "pixels_by_species": seen,
            "largest_share": float(counts.max() / life.sum()) if life.any() else 0.0,
            "individuals_seen": _individuals_seen(ids)}


def _individuals_seen(ids: IdImage) -> int:
    shown = ids.individual >= 0
    if ids.tile is None:
        return len(np.unique(ids.individual[shown]))
    return len(np.unique(np.stack([ids.tile[shown], ids.individual[shown]]), axis=1).T)


def legend(ids: IdImage, reef) -> dict:
    """FILE.json: what the channels' values mean, and the population ids of the individuals
    the frame shows (ids are 63-bit: no float channel holds them). A tiled workspace's keys
    are ``TILE/ROW``, the tile named in ``tiles``."""
    out = {"species": {str(k): sid for k, sid in enumerate(ids.legend)},
           "special": {str(SEABED): "seabed", str(OPEN_WATER): "open water"}}
    if ids.tile is None:
        shown = np.unique(ids.individual[ids.individual >= 0])
        out["individual"] = "row of the workspace's population.npz; -1: none"
        out["ids"] = {str(int(i)): int(reef.pop.id[i]) for i in shown.tolist()}
    else:
        out["individual"] = "row of its tile's population.npz (the tile channel); -1: none"
        out["tiles"] = {str(k): name for k, name in enumerate(ids.tiles)}
        out["ids"] = {f"{k}/{row}": ident for (k, row), ident
                      in sorted(ids.population_ids.items())}
    out["size"] = [int(ids.species.shape[1]), int(ids.species.shape[0])]
    return out


def write_ids(path: Path, ids: IdImage, reef) -> Path:
    """The EXR (channels ``species`` and ``individual``, float32, exact integers) and the
    legend beside it, both written atomically."""
    from reefcli.io.atomic import write_text
    from reefcli.io.exr import write_exr

    path = Path(path)
    channels = {"species": ids.species.astype(np.float32),
                "individual": ids.individual.astype(np.float32)}
    about = ("species: legend index (-1 seabed, -2 open water); individual: population row "
             "(-1 none)")
    if ids.tile is not None:
        channels["tile"] = ids.tile.astype(np.float32)
        about += "; tile: index into the legend's tiles (-1 none)"
    write_exr(path, channels, {"reef:idPass": about})
    side = path.with_suffix(".json")
    write_text(side, json.dumps(legend(ids, reef), indent=1) + "\n")
    return side
