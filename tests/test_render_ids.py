"""The species-ID pass (reefcli/render/ids.py, `reefcli render --ids`): a known individual at
a known pixel, the seabed and open water where the colour frame shows them, the species
filter, the files and the errors.

The reef: conftest's small baked reef (a 16 m crop of the bundled reef, 40 individuals).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from reefcli.render.camera import Camera
from reefcli.render.look import Look

SIZE = (240, 160)


@pytest.fixture(scope="module")
def scene(gl_ctx, small_baked_reef):
    from reefcli.render.frame import Renderer
    from reefcli.render.scene import load_reef

    reef = load_reef(small_baked_reef)
    renderer = Renderer(gl_ctx, reef)
    yield reef, renderer
    renderer.release()


def _above(reef, i: int, height: float = 2.5) -> Camera:
    """Looking straight down at individual ``i`` from ``height`` m over its base."""
    x, y, z = float(reef.pop.x[i]), float(reef.pop.y[i]), float(reef.z[i])
    return Camera((x, y, min(z + height, -0.2)), 0.0, -90.0, 50.0, *SIZE, far=60.0)


def test_a_known_individual_at_a_known_pixel(gl_ctx, scene):
    """The largest individual seen from straight above: the centre pixel names it and its
    species; the pass leaves no GL error."""
    from reefcli.render.ids import render_ids

    reef, renderer = scene
    i = int(np.argmax(reef.pop.radius))
    ids = render_ids(renderer, _above(reef, i), Look())
    assert gl_ctx.error == "GL_NO_ERROR"
    h, w = ids.species.shape
    assert (h, w) == (SIZE[1], SIZE[0])
    assert ids.individual[h // 2, w // 2] == i
    assert ids.legend[ids.species[h // 2, w // 2]] == reef.species_ids[int(reef.pop.species[i])]
    # Every pixel's pair agrees: an individual's pixels carry its own species.
    who = ids.individual >= 0
    assert np.array_equal(ids.species[who], reef.pop.species[ids.individual[who]])
    assert np.all(ids.species[~who] < 0)


def test_seabed_and_open_water_where_the_frame_shows_them(gl_ctx, scene):
    """Looking across the reef to the horizon: open water exactly where the colour frame
    (impostors off, as the ID pass) has no surface, the seabed where it has no sealife."""
    from reefcli.render.ids import OPEN_WATER, SEABED, ids_figures, render_ids

    _reef, renderer = scene
    camera = Camera((2.0, 2.0, -1.0), 45.0, -8.0, 60.0, *SIZE, far=60.0)
    frame = renderer.render(camera, 0.0, Look(), keep_hdr=True, impostors=False)
    ids = render_ids(renderer, camera, Look())
    water = ids.species == OPEN_WATER
    assert 0.05 < water.mean() < 0.95 and (ids.species == SEABED).any()
    agree = water == (frame.depth >= 1.0)
    assert agree.mean() > 0.995
    figures = ids_figures(ids)
    assert figures["species_seen"] >= 1 and 0.0 < figures["cover"] < 1.0
    assert sum(figures["pixels_by_species"].values()) == int(ids.covered().sum())


def test_the_species_filter_shows_one_species(gl_ctx, scene):
    from reefcli.render.ids import render_ids

    reef, renderer = scene
    camera = Camera((2.0, 2.0, -1.0), 45.0, -20.0, 60.0, *SIZE, far=60.0)
    every = render_ids(renderer, camera, Look())
    k = int(np.bincount(every.species[every.covered()]).argmax())
    shown = np.array([sid == every.legend[k] for sid in reef.species])
    only = render_ids(renderer, camera, Look(), species=shown)
    assert set(np.unique(only.species[only.covered()]).tolist()) == {k}
    assert only.covered().sum() >= (every.species == k).sum() * 0.99


def test_render_writes_the_ids_and_their_legend(small_baked_reef, tmp_path):
    from reefcli.formats.population import read_population
    from reefcli.io.exr import read_exr
    from tests.conftest import run_cli

    run_cli("render", small_baked_reef, "--camera", "2,2,-1,45,-20", "--size", "160x100",
            "--no-dynamics", "--out", tmp_path / "f.png", "--ids", tmp_path / "ids.exr",
            "--stats", tmp_path / "stats.json")
    image = read_exr(tmp_path / "ids.exr")
    species, individual = image.channels["species"], image.channels["individual"]
    assert species.shape == (100, 160) and individual.dtype == np.float32
    legend = json.loads((tmp_path / "ids.json").read_text())
    pop = read_population(small_baked_reef / "population.npz")
    assert legend["species"] == {str(k): s for k, s in enumerate(pop.species_ids)}
    seen = np.unique(individual[individual >= 0]).astype(np.int64)
    assert len(seen) and legend["ids"] == {str(i): int(pop.pop.id[i]) for i in seen}
    stats = json.loads((tmp_path / "stats.json").read_text())["ids"]
    assert stats["individuals_seen"] == len(seen)


@pytest.mark.parametrize(("extra", "message"), [
    (["--ids", "ids.png"], "--ids ids.png: expected an .exr file"),
    (["--ids", "ids.exr", "--frames", "3"], "the ID pass is of one frame; give --frames 1"),
    (["--ids", "ids.exr", "--stats", "ids.json"], "--ids writes its legend there"),
])
def test_ids_errors(small_baked_reef, tmp_path, monkeypatch, extra, message):
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["render", str(small_baked_reef), "--out", "f.png",
                                      *extra])
    assert result.exit_code == 2
    assert message in " ".join(result.output.split())


def test_ids_of_a_tiled_workspace_name_the_tile(serial_build, tmp_path):
    """`render --ids` of a tiled reef: a known individual of the east tile at the middle
    pixel, its species in the reef's legend, its row of that tile's population and the tile
    in the third channel; a camera over the border sees both tiles' individuals."""
    from reefcli.io.exr import read_exr
    from reefcli.render.tiles import TileIndex
    from tests.conftest import run_cli
    from tests.test_tiled_render import _subject

    index = TileIndex.of_workspace(serial_build)
    tile, row, ident, (x, y, r), _camera = _subject(index)
    back, up = 2.0 * r + 0.5, 2.0 * r + 1.0  # the middle ray at the colony's lower half
    pitch = -math.degrees(math.atan2(up - 0.4 * r, back))
    aim = f"{x},{y - back},{index.seabed_z(x, y) + up},90,{pitch:.3f},40"
    run_cli("render", serial_build, "--camera", aim, "--size", "160x90", "--out",
            tmp_path / "f.png", "--ids", tmp_path / "i.exr", "--stats", tmp_path / "s.json")
    channels = read_exr(tmp_path / "i.exr").channels
    legend = json.loads((tmp_path / "i.json").read_text())
    k = int(channels["tile"][45, 80])
    assert legend["tiles"][str(k)] == tile.name
    assert int(channels["individual"][45, 80]) == row
    assert legend["ids"][f"{k}/{row}"] == ident
    from reefcli.formats.population import read_population

    pop, species_ids, _z = read_population(tile.folder / "population.npz")
    sid = species_ids[int(pop.species[row])]
    assert legend["species"][str(int(channels["species"][45, 80]))] == sid
    assert sorted(legend["species"].values()) == sorted(index.species)
    # Across the border (x = 256 m): the largest colony of each tile near it, both in view
    # from a camera standing back from the midpoint between them.
    west = read_population(index.named("t000_000").folder / "population.npz").pop
    east = read_population(tile.folder / "population.npz").pop
    w = int(np.argmax(np.where(west.x > 196.0, west.radius, 0.0)))
    e = int(np.argmax(np.where(east.x < 60.0, east.radius, 0.0)))
    a, b = np.array([west.x[w], west.y[w]]), np.array([east.x[e] + 256.0, east.y[e]])
    mid, gap = (a + b) / 2, float(np.linalg.norm(b - a))
    normal = np.array([-(b - a)[1], (b - a)[0]]) / gap
    eye = mid + 0.6 * gap * normal
    if not 0 < eye[1] < 256:
        eye = mid - 0.6 * gap * normal
    look = mid - eye
    yaw = math.degrees(math.atan2(look[1], look[0]))
    z = index.seabed_z(*eye) + 4.0
    pitch = -math.degrees(math.atan2(z - index.seabed_z(*mid), float(np.linalg.norm(look))))
    run_cli("render", serial_build, "--camera", f"{eye[0]},{eye[1]},{min(z, -0.3)},{yaw},"
            f"{pitch},70", "--size", "480x270", "--out", tmp_path / "b.png", "--ids",
            tmp_path / "b.exr")
    channels = read_exr(tmp_path / "b.exr").channels
    shown = channels["individual"] >= 0
    assert set(np.unique(channels["tile"][shown]).tolist()) == {0.0, 1.0}
    assert (channels["tile"][~shown] == -1).all()
    stats = json.loads((tmp_path / "s.json").read_text())
    assert stats["ids"]["individuals_seen"] >= 1 and stats["ids"]["cover"] > 0
