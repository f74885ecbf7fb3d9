"""`render` and `preview` of a tiled workspace (reefcli/render/tiled_view.py): only the tiles
near the camera are read, a tile draws in the whole reef as in its own workspace, the seabed
runs across a tile border as in one piece, and the preview picks in the reef's frame.

The reef: conftest's tiled build, 512 m x 256 m in two tiles (t000_000 west of x = 256 m,
t000_001 east of it).
"""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from reefcli.render.camera import Camera
from reefcli.render.look import Look
from reefcli.render.tiled_view import TiledView, tile_camera
from reefcli.render.tiles import TileIndex, TileInfo
from tests.conftest import run_cli

SIZE = (320, 180)
FAR = 78.0  # the default look's visibility (render.run.visibility_m)


@pytest.fixture(scope="module")
def index(serial_build) -> TileIndex:
    found = TileIndex.of_workspace(serial_build)
    assert found is not None and [t.name for t in found.tiles] == ["t000_000", "t000_001"]
    return found


def _subject(index: TileIndex):
    """The largest individual of the east tile far enough from the border that a camera
    behind it, looking north, sees nothing of the west tile; and that camera."""
    from reefcli.formats.population import read_population

    tile = index.named("t000_001")
    pop = read_population(tile.folder / "population.npz").pop
    ok = np.flatnonzero((pop.x > 100.0) & (pop.x < 240.0) & (pop.y > 20.0))
    i = int(ok[np.argmax(pop.radius[ok])])
    x, y = float(pop.x[i]) + tile.box[0], float(pop.y[i]) + tile.box[1]
    r = float(pop.radius[i])
    bed = index.seabed_z(x, y - 2.5 * r - 1.0)
    camera = Camera((x, y - 2.5 * r - 1.0, min(bed + 1.2 * r + 0.8, -0.3)), 90.0, -25.0, 60.0,
                    *SIZE, far=FAR)
    return tile, i, int(pop.id[i]), (x, y, r), camera


def test_a_tile_draws_as_in_its_own_workspace(gl_ctx, index):
    """Over the east tile, looking away from the border: the frame reads that tile alone
    and is, pixel for pixel, its own workspace's frame from the same place (its camera and
    pattern origin moved to the tile's corner)."""
    from reefcli.render.frame import Renderer
    from reefcli.render.scene import load_reef

    tile, _i, _id, _where, camera = _subject(index)
    # Snow and god rays are drawn once over the whole frame from the reef-frame camera; the
    # tile's own frame would put them elsewhere.
    look = Look(snow=False, god_rays=False)
    view = TiledView(gl_ctx, index)
    frame = view.render(camera, 0.0, look)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert frame.stats["tiles"] == {"drawn": ["t000_001"], "loaded": ["t000_001"], "read": 1,
                                    "total": 2}
    bare = view.render(camera, 0.0, look, species=np.zeros(len(index.species), bool))
    alone = Renderer(gl_ctx, load_reef(tile.folder))
    own = alone.render(tile_camera(camera, tile), 0.0, replace(look, origin=tile.corner))
    alone.release()
    view.release()
    assert frame.stats["base_instances_drawn"] > 0
    covered = np.abs(frame.image.astype(int) - bare.image.astype(int)).max(axis=2) > 8
    assert covered.mean() > 0.02  # the colonies are there
    assert np.abs(frame.image.astype(int) - own.image.astype(int)).max() <= 1


def test_the_seabed_runs_across_a_tile_border(gl_ctx, index):
    """Looking along x across the border at x = 256 m, the seabed of the two tiles is the
    seabed of the map in one piece (no crack, no seam in the grain or the caustics)."""
    z = index.seabed_z(236.0, 128.0)
    camera = Camera((236.0, 128.0, z + 4.0), 0.0, -35.0, 60.0, *SIZE, far=FAR)
    whole = TileInfo("whole", index.tiles[0].folder, (0.0, 0.0, *index.extent[2:]),
                     (-20.0, 0.0), 0, slice(0, index.shape[0]), slice(0, index.shape[1]))
    one = TileIndex(index.work, [whole], index.pixel_size, index.shape, index.species, None)
    none = np.zeros(len(index.species), bool)
    two_view, one_view = TiledView(gl_ctx, index), TiledView(gl_ctx, one)
    tiled = two_view.render(camera, 0.0, Look(), species=none)
    single = one_view.render(camera, 0.0, Look(), species=none)
    assert gl_ctx.error == "GL_NO_ERROR"
    assert tiled.stats["tiles"]["drawn"] == ["t000_000", "t000_001"]
    two_view.release()
    one_view.release()
    assert tiled.image.std() > 5  # a lit, patterned seabed, not open water
    assert np.abs(tiled.image.astype(int) - single.image.astype(int)).max() <= 1


def test_the_tile_ring_stays_bounded(gl_ctx, index):
    """With room for one tile, moving from one tile to the other releases the first."""
    west = Camera((60.0, 128.0, index.seabed_z(60.0, 128.0) + 2.0), 180.0, -20.0, 60.0,
                  *SIZE, far=FAR)
    east = Camera((450.0, 128.0, index.seabed_z(450.0, 128.0) + 2.0), 0.0, -20.0, 60.0,
                  *SIZE, far=FAR)
    view = TiledView(gl_ctx, index, keep=1)
    assert view.render(west).stats["tiles"]["drawn"] == ["t000_000"]
    stats = view.render(east).stats["tiles"]
    assert stats == {"drawn": ["t000_001"], "loaded": ["t000_001"], "read": 2, "total": 2}
    view.release()
    assert gl_ctx.error == "GL_NO_ERROR"


def test_render_command_on_a_tiled_workspace(serial_build, index, tmp_path):
    """`reefcli render` draws a tiled workspace: the paper's views chosen on its busiest
    tile, in the reef's frame, and the tiles it read in the stats."""
    work = tmp_path / "reef"
    import shutil

    shutil.copytree(serial_build, work)
    run_cli("render", work, "--view", "seabed-1", "--size", "160x90", "--out",
            tmp_path / "s.png", "--stats", tmp_path / "s.json")
    views = json.loads((work / "views.json").read_text())["views"]
    assert set(views) >= {"seabed-1", "seabed-2", "clownfish", "floating"}
    busiest = max(index.tiles, key=lambda t: t.individuals)
    for name in ("seabed-1", "seabed-2"):  # over the busiest tile (a few metres back)
        x, y, _z = views[name]["position"]
        x0, y0, x1, y1 = busiest.box
        assert x0 - 6 <= x <= x1 + 6 and y0 - 6 <= y <= y1 + 6, (name, x, y, busiest.box)
    # They are the views that tile's decode gave the individuals near them meshes of their
    # own for, moved into the reef's frame.
    own = json.loads((busiest.folder / "views.json").read_text())["views"]
    for name in ("seabed-1", "seabed-2", "clownfish", "floating"):
        x, y, z = own[name]["position"]
        assert views[name]["position"] == [round(x + busiest.box[0], 3),
                                           round(y + busiest.box[1], 3), z]
    decode = json.loads((busiest.folder / "manifest.json").read_text())["stages"]["decode"]
    assert decode["stats"]["near_views"] > 0
    assert sorted(decode["parameters"]["views"]) == sorted(v["position"][:2]
                                                           for v in own.values())
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["tiles"]["total"] == 2 and 1 <= len(stats["tiles"]["drawn"]) <= 2
    run_cli("render", work, "--camera", "40,128,-3,180,-20", "--size", "160x90", "--out",
            tmp_path / "w.png", "--stats", tmp_path / "w.json")
    stats = json.loads((tmp_path / "w.json").read_text())["tiles"]
    assert stats["drawn"] == ["t000_000"] and stats["read"] == 1


def test_preview_watch_is_refused_on_a_tiled_workspace(serial_build):
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    result = CliRunner().invoke(app, ["preview", str(serial_build), "--watch"])
    assert result.exit_code == 2
    assert "is a tiled workspace, which `reefcli build` rebuilds tile by tile" in result.output


def test_preview_picks_in_the_reef_frame(serial_build, index, x_display, tmp_path):
    """A scripted preview at the subject's camera: the click on it picks it, named by its
    tile, at a position in the reef's frame; the HUD lists the tiles drawn."""
    from tests.test_preview_window import preview

    tile, _i, ident, (x, y, r), camera = _subject(index)
    views = {"subject": {"position": list(camera.position), "yaw": camera.yaw,
                         "pitch": camera.pitch, "fov": camera.fov}}
    work = tmp_path / "reef"
    import shutil

    shutil.copytree(serial_build, work)
    (work / "views.json").write_text(json.dumps({"population_sha256": None,
                                                 "views": views}))
    shown = camera.with_size(640, 360)
    top = np.array([x, y, index.seabed_z(x, y) + 0.3 * r, 1.0])
    clip = shown.view_projection().astype(np.float64) @ top
    px = (clip[0] / clip[3] + 1) / 2 * 640
    py = (1 - clip[1] / clip[3]) / 2 * 360
    script = (f"0 view subject\n0 key space\n0 key n\n0 key g\n0.1 click {px:.1f} {py:.1f}\n"
              "0.2 stats pick.json\n0.3 quit\n")
    preview(work, x_display, script, tmp_path)
    data = json.loads((tmp_path / "pick.json").read_text())
    assert data["tiles"]["drawn"] == ["t000_001"] and data["tiles"]["total"] == 2
    pick = data["pick"]
    assert pick["hit"] == "individual" and pick["tile"] == tile.name, pick
    assert pick["id"] == ident
    assert abs(pick["position"][0] - x) < 3 * r + 0.5 and abs(pick["position"][1] - y) < 3 * r + 0.5


def test_preview_gives_the_tile_under_the_camera_own_meshes(serial_build, index, x_display,
                                                            tmp_path):
    """Resting over a tile, the preview decodes that tile's individuals near the camera
    that share a mesh (reefcli/preview/near.py), in the tile's frame."""
    from reefcli.preview.near import sharing_near
    from reefcli.render.scene import load_reef
    from tests.test_preview_window import preview

    tile, _i, _ident, _xyr, camera = _subject(index)
    local = tile_camera(camera, tile).position
    expected = sum(len(v) for v in sharing_near(load_reef(tile.folder), local, 40.0).values())
    assert expected > 0
    work = tmp_path / "reef"
    import shutil

    shutil.copytree(serial_build, work)
    views = {"subject": {"position": list(camera.position), "yaw": camera.yaw,
                         "pitch": camera.pitch, "fov": camera.fov}}
    (work / "views.json").write_text(json.dumps({"population_sha256": None,
                                                 "views": views}))
    script = "0 view subject\n0 key space\n20 stats near.json\n20 quit\n"
    preview(work, x_display, script, tmp_path, "--unique-within", "40")
    data = json.loads((tmp_path / "near.json").read_text())
    assert data["own_meshes"] == {"within_m": 40.0, "decoded": expected, "decoding": False,
                                  "error": None}
    assert data["tiles"]["drawn"] == ["t000_001"] and data["errors"] == {}
