"""The species-ID pass of a tiled workspace (reefcli/render/ids.py): the tiles near the camera
drawn with the ID programs, each in its own frame, into one target with one depth buffer, as
the colour frame draws them (reefcli/render/tiled_view.py).

A tile's pixels are those whose depth it brought nearer (the depth test is strict, so no two
tiles bring one pixel to the same depth). There, ``species`` becomes the index in the reef's
legend (the tile's own order differs), ``individual`` stays the row of the tile's population
and ``tile`` says which tile that is.

    ids = render_tiled_ids(view, camera, look)   # IdImage with tile, tiles, population_ids
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from reefcli.render.camera import Camera
from reefcli.render.ids import NOBODY, OPEN_WATER, IdImage, IdTarget, draw_ids
from reefcli.render.look import Look
from reefcli.render.tiled_view import TiledView, tile_camera


def render_tiled_ids(view: TiledView, camera: Camera, look: Look | None = None,
                     t: float = 0.0, species: np.ndarray | None = None, tips: bool = True,
                     terrain: bool = True) -> IdImage:
    """``species``: a bool per the reef's species (``view.index.species``), shown only."""
    look = look or Look()
    legend = list(view.index.species)
    size = (camera.height, camera.width)
    shows = np.full(size, OPEN_WATER, np.int32)
    individual = np.full(size, NOBODY, np.int64)
    tile_of = np.full(size, -1, np.int32)
    near = view.index.near(camera)
    ids: dict[tuple[int, int], int] = {}
    with IdTarget(view.ctx, (camera.width, camera.height)) as target:
        nearest = np.ones(size, np.float32)
        for k, tile in enumerate(near):
            r = view.renderer(tile)
            target.bind()
            mask = None if species is None else view.species_mask(r, species)
            draw_ids(r, tile_camera(camera, tile), replace(look, origin=tile.corner), t, mask,
                     tips, terrain)
            depth = target.read_depth()
            won = depth < nearest
            nearest = np.where(won, depth, nearest)
            data = target.read()
            local = np.rint(data[..., 0][won]).astype(np.int64)
            to_reef = np.array([legend.index(s) for s in r.reef.species_ids], np.int64)
            shows[won] = np.where(local >= 0, to_reef[np.maximum(local, 0)], local)
            rows = np.rint(data[..., 1][won]).astype(np.int64)
            individual[won] = rows
            tile_of[won] = np.where(rows >= 0, k, -1)
            for row in np.unique(rows[rows >= 0]).tolist():
                ids[(k, row)] = int(r.reef.pop.id[row])
    shown = individual >= 0
    pairs = np.unique(np.stack([tile_of[shown], individual[shown]], 1), axis=0)
    kept = {(int(k), int(row)): ids[(int(k), int(row))] for k, row in pairs.tolist()}
    return IdImage(shows, individual, legend, tile=tile_of,
                   tiles=[tile.name for tile in near], population_ids=kept)
