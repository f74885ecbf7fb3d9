"""The reef in motion end to end: ReefMotion's frames, the renderer playing them (tips bent
along their chains, pixels), `render --time`, and `animate`'s USD time samples."""

from __future__ import annotations

import filecmp
import json

import numpy as np
import pytest

from tests.conftest import copy_workspace, run_cli, slope_inputs

SPECIES = ("heteractis_magnifica", "annella_mollis", "amphiprion_ocellaris")


@pytest.fixture(scope="module")
def work(tmp_path_factory):
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter

    # Two anemones (shallow and deep), a sea fan beside each, a clown fish at each anemone.
    rows = ["x,y,species,radius,age",
            "5.0,4.0,heteractis_magnifica,0.35,6", "5.0,15.0,heteractis_magnifica,0.35,6",
            "8.0,4.0,annella_mollis,0.25,4", "8.0,15.0,annella_mollis,0.25,4",
            "5.2,4.0,amphiprion_ocellaris,0.04,2", "5.0,15.2,amphiprion_ocellaris,0.04,2"]
    root = slope_inputs(tmp_path_factory.mktemp("animate"), SPECIES, rows, (2.0, 8.0),
                        cells=40)
    ws = root / "reef"
    run_until(Reef(work=ws, depth=root / "depth.exr", species=root / "species", steps=0,
                   initial=root / "initial.csv", variants=2, jobs=1), "bake",
              Reporter(quiet=True))
    return ws


@pytest.fixture(scope="module")
def baked(work):
    from reefcli.formats.baked import load_baked

    return load_baked(work)


def test_every_tip_chain_drives_the_tip_instance_it_starts_at(baked):
    """The GPU table sends each tentacle's chain to its own tip instance: the instance's
    base is the chain's rest root, and it points along the chain."""
    from reefcli.dynamics.motion import ReefMotion
    from reefcli.render.motion_gpu import NO_SLOT, tip_tables

    motion = ReefMotion(baked, fish=False)
    lay = motion.layout
    sway_slot = np.full(len(baked.pop.x), -1)
    sway_slot[lay.sway_individual] = np.arange(len(lay.sway_individual))
    slots, table = tip_tables(baked.instances["individual"], lay, sway_slot)
    chained = np.flatnonzero(slots != NO_SLOT)
    entries = table[slots[chained]]
    along = chained[entries[:, 0] >= 0]
    first = table[slots[along], 0]
    assert len(along) == int((lay.chain_anchor >= 0).sum()) > 100
    pos = np.asarray(baked.instances["position"], np.float64)[along]
    assert np.abs(pos - lay.rest[first]).max() < 1e-4
    direction = lay.rest[first + 1] - lay.rest[first]
    q = np.asarray(baked.instances["orientation"], np.float64)[along]
    axis = np.stack([2 * (q[:, 0] * q[:, 2] + q[:, 3] * q[:, 1]),
                     2 * (q[:, 1] * q[:, 2] - q[:, 3] * q[:, 0]),
                     1 - 2 * (q[:, 0] ** 2 + q[:, 1] ** 2)], 1)
    cos = (axis * direction).sum(1) / np.linalg.norm(direction, axis=1)
    assert cos.min() > 0.99
    # The sea fan sways as a whole: each of its polyps has a sway slot and no chain.
    weed = np.flatnonzero(np.isin(baked.instances["individual"], lay.sway_individual))
    assert len(weed) and (table[slots[weed], 2] >= 0).all()


def test_frames_are_a_function_of_time_only(baked):
    from reefcli.dynamics.motion import ReefMotion

    a, b = ReefMotion(baked, seed=3), ReefMotion(baked, seed=3)
    late = a.frame(1.0)
    b.frame(0.5)
    b.frame(0.25)  # back in time: from a checkpoint or t = 0
    again = b.frame(1.0)
    assert np.array_equal(late.displacement, again.displacement)
    assert np.array_equal(late.fish_position, again.fish_position)
    assert np.abs(late.displacement).max() > 1e-4  # it moved
    assert np.abs(a.frame(0.0).displacement).max() == 0.0


def _clownfish_frames(work, baked, gl_ctx):
    from reefcli.pipeline import motion_source
    from reefcli.render.frame import Renderer
    from reefcli.render.look import Look
    from reefcli.render.scene import load_reef
    from reefcli.render.views import camera_from_view, ensure_views

    reef = load_reef(work)
    view = ensure_views(work, reef)["clownfish"]
    camera = camera_from_view(view, 240, 160, 60.0)
    look = Look(caustics=False, snow=False, god_rays=False)
    source = motion_source(baked, camera.position, camera.yaw)
    renderer = Renderer(gl_ctx, reef, snow_flakes=0)
    images = {}
    for t in (0.0, 1.0):
        renderer.set_motion(source.frame(t))
        images[t] = renderer.render(camera, t, look).image.astype(np.int16)
    assert gl_ctx.error == "GL_NO_ERROR"
    renderer.set_motion(None)
    shown = np.array([sid == "heteractis_magnifica" for sid in renderer.reef.species])
    anemone = renderer.render(camera, 0.0, look, species=shown, terrain=False).image
    nothing = renderer.render(camera, 0.0, look, species=~np.ones_like(shown),
                              terrain=False).image
    renderer.release()
    return images, np.abs(anemone.astype(np.int16) - nothing).sum(2) > 0


def test_a_render_at_one_second_moves_the_tentacles(work, baked, gl_ctx):
    """Water effects off, the frames at t = 0 and t = 1 differ where the anemone is: its
    tentacles sway in the surge."""
    images, anemone = _clownfish_frames(work, baked, gl_ctx)
    changed = np.abs(images[1.0] - images[0.0]).sum(2) > 6
    assert anemone.mean() > 0.05  # the view looks at the anemone
    assert changed[anemone].mean() > 0.05  # a good share of its pixels moved
    assert changed[anemone].sum() > 0.6 * changed.sum()  # most changes are on it


def test_render_time_runs_the_dynamics(work, tmp_path):
    out = tmp_path / "f.png"
    result = run_cli("render", str(work), "--view", "clownfish", "--size", "96x64",
                     "--time", "0.5", "-o", str(out), "--json")
    dyn = json.loads(result.stdout)["dynamics"]
    assert dyn["control_points"] > 1000 and dyn["fish"] == 2
    still = run_cli("render", str(work), "--view", "clownfish", "--size", "96x64",
                    "--time", "0.5", "--no-dynamics", "-o", str(out), "--json")
    assert json.loads(still.stdout)["dynamics"] is None


def test_animate_writes_time_samples_that_replay_the_simulation(work, baked, tmp_path):
    from pxr import Usd, UsdGeom

    from reefcli.dynamics.motion import ReefMotion

    ws = copy_workspace(work, tmp_path / "a")
    result = run_cli("animate", str(ws), "--frames", "6", "--fps", "12", "--region",
                     "0,0,20,20", "--json")
    data = json.loads(result.stdout)
    assert data["frames"] == 6 and data["fish"] == 2 and data["curves"] > 100
    stage = Usd.Stage.Open(str(ws / "reef.usda"))
    assert (stage.GetStartTimeCode(), stage.GetEndTimeCode()) == (0, 5)
    assert stage.GetTimeCodesPerSecond() == 12
    motion = ReefMotion(baked, region=(0, 0, 20, 20), seed=int(json.loads(
        (ws / "manifest.json").read_text())["stages"]["simulate"]["seed"]))
    curves = UsdGeom.BasisCurves(stage.GetPrimAtPath(
        "/Reef/Dynamics/Chains/heteractis_magnifica"))
    fish = UsdGeom.PointInstancer(stage.GetPrimAtPath(
        "/Reef/Population/amphiprion_ocellaris"))
    lay = motion.layout
    mine = np.isin(lay.chain_owner, baked.individuals("heteractis_magnifica"))
    p0 = lay.chain_start[np.flatnonzero(mine)[0]]
    p1 = lay.chain_start[np.flatnonzero(mine)[-1] + 1]
    order = np.argsort(motion.fish)  # the instancer lists its individuals in decode order
    for k in range(6):
        frame = motion.frame(k / 12)
        usd_points = np.array(curves.GetPointsAttr().Get(k))
        assert np.abs(usd_points - frame.points[p0:p1]).max() < 1e-5
        usd_fish = np.array(fish.GetPositionsAttr().Get(k))
        assert np.abs(usd_fish - frame.fish_position[order]).max() < 1e-5
    moved = np.array(curves.GetPointsAttr().Get(5)) - np.array(curves.GetPointsAttr().Get(0))
    assert np.abs(moved).max() > 1e-4


def test_animate_is_deterministic_and_packaged(work, tmp_path):
    from pxr import Usd, UsdGeom

    layers = []
    for name in ("a", "b"):
        ws = copy_workspace(work, tmp_path / name)
        run_cli("animate", str(ws), "--frames", "4", "--region", "0,0,20,20")
        layers.append(ws / "layers" / "animate.usdc")
    assert filecmp.cmp(*layers, shallow=False)
    out = tmp_path / "pkg"
    result = run_cli("package", str(layers[0].parent.parent), "--out", str(out), "--json")
    assert json.loads(result.stdout)["animated"]
    stage = Usd.Stage.Open(str(out / "reef.usda"))
    fish = UsdGeom.PointInstancer(stage.GetPrimAtPath("/Reef/Population/amphiprion_ocellaris"))
    assert fish.GetPositionsAttr().GetNumTimeSamples() == 4


@pytest.mark.parametrize("args, message", [
    (["--frames", "0"], "--frames 0: expected 1 to 100,000"),
    (["--region", "1,2,3"], "--region '1,2,3': expected x0,y0,x1,y1 in metres or the name"),
    (["--region", "5,5,1,9"], "--region '5,5,1,9': expected x0 < x1 and y0 < y1"),
])
def test_animate_rejects_bad_arguments(work, runner, args, message):
    from reefcli.cli.app import app

    result = runner.invoke(app, ["animate", str(work), *args])
    assert result.exit_code == 2
    assert message in result.output


def test_render_frames_make_a_clip(work, tmp_path):
    from PIL import Image

    gif = tmp_path / "clip.gif"
    data = json.loads(run_cli("render", str(work), "--view", "clownfish", "--size", "80x48",
                              "--frames", "4", "--fps", "8", "-o", str(gif), "--json").stdout)
    assert data["frames"] == 4 and data["written"] == [str(gif)]
    with Image.open(gif) as clip:
        assert clip.n_frames == 4 and abs(clip.info["duration"] - 125) <= 10  # GIF: 10 ms
    png = tmp_path / "f.png"
    data = json.loads(run_cli("render", str(work), "--view", "clownfish", "--size", "80x48",
                              "--frames", "2", "--time", "0.5", "-o", str(png),
                              "--json").stdout)
    assert data["written"] == [str(tmp_path / "f-0000.png"), str(tmp_path / "f-0001.png")]
    assert not png.exists()


@pytest.mark.parametrize("args, message", [
    (["--frames", "0"], "--frames 0: expected 1 to 10,000"),
    (["--fps", "0", "--frames", "2"], "--fps 0.0: expected frames per second > 0"),
    (["-o", "x.jpg"], "--out x.jpg: expected a .png file"),
    (["-o", "x.gif"], "--out x.gif: a GIF needs --frames 2 or more"),
])
def test_render_rejects_bad_clips(work, runner, args, message):
    from reefcli.cli.app import app

    result = runner.invoke(app, ["render", str(work), *args])
    assert result.exit_code == 2
    assert message in result.output
