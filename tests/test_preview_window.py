"""`reefcli preview` in a real window on an X server (Xvfb), driven by scripts: what it shows,
what it picks, that its HUD agrees with `reefcli render --stats`, and the live loop.

The reef: four bundled species placed from an initial CSV on a gentle slope (no growth),
built with `reefcli build` so that the live loop can rebuild it. Windows are 640x360.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import run_cli, slope_inputs

SPECIES = ("porites_lobata", "montipora_capitata", "xenia_umbellata", "diadema_setosum")
ORDER = sorted(SPECIES)  # the renderer's (and the filter's) order
SIZE = (640, 360)
RADIUS = {"porites_lobata": 0.6, "montipora_capitata": 0.5, "xenia_umbellata": 0.15,
          "diadema_setosum": 0.12}
# Over the middle of the reef from its shallow edge, looking along the slope and down.
REVIEW = {"position": [12.0, 1.0, -1.6], "yaw": 90.0, "pitch": -28.0, "fov": 60.0}
# The clock paused, no marine snow and no god rays: two frames of the same camera and reef
# are then the same pixels, and an edit changes only the pixels of what it changed.
def still(t: float = 0.0) -> str:
    return f"{t} key space\n{t} key n\n{t} key g\n"


@pytest.fixture(scope="module")
def reef(tmp_path_factory) -> Path:
    gen = np.random.default_rng(11)
    rows = ["x,y,species,radius,age"] + [
        f"{gen.uniform(2, 22):.3f},{gen.uniform(4, 22):.3f},{SPECIES[i % 4]},"
        f"{RADIUS[SPECIES[i % 4]] * gen.uniform(0.6, 1.0):.3f},6" for i in range(120)]
    root = slope_inputs(tmp_path_factory.mktemp("preview"), SPECIES, rows, (3.0, 7.0))
    work = root / "reef"
    run_cli("build", root / "depth.exr", "--species", root / "species", "--initial",
            root / "initial.csv", "--steps", "0", "--out", work, "--no-views", "--until",
            "bake", "--jobs", "2", "-q")
    from reefcli.formats.views import read_views, stored_population, write_views

    views = read_views(work)  # none yet: the preview adds the paper's four beside it
    views["review"] = REVIEW
    write_views(work, stored_population(work), views)
    return work


def preview(work: Path, display: str, script: str, folder: Path, *extra: str,
            wait: bool = True):
    """The preview as a user runs it (its own process), driven by ``script``."""
    path = folder / "script.txt"
    path.write_text(script)
    env = {**os.environ, "DISPLAY": display}
    cmd = [sys.executable, "-m", "reefcli", "preview", str(work), "--script", str(path),
           "--size", f"{SIZE[0]}x{SIZE[1]}", "--json", *map(str, extra)]
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    if not wait:
        return proc
    return finished(proc)


def finished(proc, timeout: float = 240):
    out, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err
    assert "Traceback" not in err, err
    return json.loads(out)


def image(path: Path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB")).astype(np.int16)


def differs(a: np.ndarray, b: np.ndarray, tolerance: int = 6) -> np.ndarray:
    return np.abs(a - b).max(axis=2) > tolerance


def select(sid: str, t: float = 0.0) -> str:
    """Script keys, at ``t`` seconds, from "all species" to "only <sid>"."""
    return f"{t} key y\n" + f"{t} key right_bracket\n" * ORDER.index(sid)


@pytest.fixture(scope="module")
def session(reef, x_display, tmp_path_factory):
    """One scripted review: the HUD at a named view, shaded / wireframe / moved
    screenshots, then the still frames of one species alone and of none."""
    out = tmp_path_factory.mktemp("session")
    script = ("0 view review\n0 stats view.json\n0 screenshot shaded.png\n0 key f\n"
              "0 screenshot wire.png\n0 key f\n0.2 hold w 1.0\n2.5 screenshot moved.png\n"
              "2.5 stats moved.json\n2.6 view review\n" + still(2.6)
              + select("porites_lobata", 2.6) + "2.7 screenshot only.png\n2.7 stats only.json\n"
              "2.8 key y\n2.8 key y\n2.9 screenshot none.png\n3 quit\n")
    data = preview(reef, x_display, script, out)
    return out, data


def test_the_window_shows_the_reef(session):
    out, data = session
    shaded, wire, moved = (image(out / f"{n}.png") for n in ("shaded", "wire", "moved"))
    assert shaded.shape == (SIZE[1], SIZE[0], 3)
    assert shaded.std() > 10 and len(np.unique(shaded.reshape(-1, 3), axis=0)) > 500
    assert differs(shaded, wire).mean() > 0.05  # wireframe is not the shaded frame
    assert differs(shaded, moved).mean() > 0.05  # swimming forward changes the view
    stats = json.loads((out / "moved.json").read_text())
    assert stats["detail"] == "full" and stats["camera"]["position"] != \
        json.loads((out / "view.json").read_text())["camera"]["position"]
    assert data["frames"] >= 5 and data["first_frame_s"] > 0


def test_the_hud_of_a_named_view_is_what_render_counts(session, reef, tmp_path):
    out, _data = session
    hud = json.loads((out / "view.json").read_text())
    run_cli("render", reef, "--view", "review", "--size", f"{SIZE[0]}x{SIZE[1]}",
            "--out", tmp_path / "r.png", "--stats", tmp_path / "r.json", "-q")
    render = json.loads((tmp_path / "r.json").read_text())
    assert hud["detail"] == "full" and hud["render_size"] == list(SIZE)
    for key in ("primitives", "batches_drawn", "batches_culled", "tip_instances_per_lod",
                "impostors_drawn"):
        assert hud[key] == render[key], key
    assert hud["primitives"] > 10_000


def test_the_species_filter_leaves_that_species_alone(session, reef, x_display, tmp_path):
    out, _data = session
    only, none = image(out / "only.png"), image(out / "none.png")
    mask = differs(only, none)
    assert 0.002 < mask.mean() < 0.9
    assert json.loads((out / "only.json").read_text())["species_filter"] == \
        "only porites_lobata"
    # Every pixel the filtered frame adds to the bare seabed is that species: pick a sample.
    ys, xs = np.nonzero(mask)
    picks = np.random.default_rng(0).choice(len(xs), size=min(8, len(xs)), replace=False)
    lines = [f"1 click {xs[i] + 0.5} {ys[i] + 0.5}\n1 stats pick{k}.json\n"
             for k, i in enumerate(picks)]
    preview(reef, x_display, "0 view review\n" + still() + select("porites_lobata")
            + "".join(lines) + "2 quit\n", tmp_path)
    for k in range(len(picks)):
        pick = json.loads((tmp_path / f"pick{k}.json").read_text())["pick"]
        assert pick["hit"] == "individual" and pick["species"] == "porites_lobata", pick


def test_a_click_picks_the_individual_under_it(reef, x_display, tmp_path):
    from reefcli.formats.views import read_views, stored_population, write_views
    from reefcli.render.scene import load_reef

    work = shutil.copytree(reef, tmp_path / "reef")
    loaded = load_reef(work)
    sel = loaded.species_members("porites_lobata")
    i = int(sel[np.argmax(loaded.pop.radius[sel])])
    x, y, z, r = (float(loaded.pop.x[i]), float(loaded.pop.y[i]), float(loaded.z[i]),
                  float(loaded.pop.radius[i]))
    # From 3 radii south of it and 2 radii up, looking at a point a third of a radius up.
    eye = (x, y - 3 * r, z + 2 * r)
    pitch = float(np.degrees(np.arctan2(z + r / 3 - eye[2], 3 * r)))
    views = read_views(work)
    views["target"] = {"position": list(eye), "yaw": 90.0, "pitch": pitch, "fov": 50.0}
    write_views(work, stored_population(work), views)
    preview(work, x_display, f"0 view target\n0 click {SIZE[0] / 2} {SIZE[1] / 2}\n"
            "0 stats pick.json\n0.5 key v\n1 click 5 5\n1 stats sky.json\n1.5 key 1\n"
            "3.5 stats flown.json\n4 quit\n", tmp_path)
    # V saved the camera as a new view; 1 flew to the first view of views.json.
    saved = read_views(work)["view-1"]
    assert saved["position"] == pytest.approx(list(eye), abs=1e-3)
    assert saved["pitch"] == pytest.approx(pitch, abs=1e-3) and "auto" not in saved
    flown = json.loads((tmp_path / "flown.json").read_text())
    first = next(iter(read_views(work).values()))
    assert flown["view"] == next(iter(read_views(work)))
    assert flown["camera"]["position"] == pytest.approx(first["position"], abs=1e-3)
    assert flown["camera"]["yaw"] == pytest.approx(first["yaw"], abs=1e-3)
    pick = json.loads((tmp_path / "pick.json").read_text())["pick"]
    assert pick["hit"] == "individual" and pick["id"] == int(loaded.pop.id[i])
    assert pick["species"] == "porites_lobata"
    assert pick["radius_m"] == pytest.approx(r, abs=1e-3)
    assert pick["age"] == int(loaded.pop.age[i])
    env = pick["environment"]
    assert env["depth_m"] == pytest.approx(-z, abs=0.3) and env["light"] > 0
    assert env["growth_factor"] is not None and env["shear_stress_pa"] >= 0
    assert json.loads((tmp_path / "sky.json").read_text())["pick"]["hit"] in ("water",
                                                                             "seabed")


def wait_for(path: Path, proc, timeout: float = 120.0) -> None:
    end = time.monotonic() + timeout
    while not path.exists():
        if proc.poll() is not None:
            raise AssertionError(f"the preview ended early: {proc.stderr.read()}")
        assert time.monotonic() < end, f"{path.name} did not appear"
        time.sleep(0.1)
    time.sleep(0.2)  # written by rename: complete once it exists


def test_the_live_loop_follows_shader_and_species_edits(reef, x_display, tmp_path):
    """A shader painting everything red shows red; a broken one keeps the last good image
    and reports its file:line; an edit to one species' shape changes that species' pixels
    and no others."""
    import reefcli.data

    work = shutil.copytree(reef, tmp_path / "reef")
    shaders = shutil.copytree(reefcli.data.data_dir("shaders"), tmp_path / "shaders")
    species = shutil.copytree(Path(reef).parent / "species", tmp_path / "species")
    post = shaders / "post.glsl"
    original = post.read_text()
    script = ("0 view review\n" + still() + "0.5 screenshot before.png\n"
              "6 screenshot red.png\n12 screenshot broken.png\n12 stats broken.json\n"
              "18 screenshot restored.png\n" + select("porites_lobata", 18)
              + "18.5 screenshot only-before.png\n19 key y\n19 key y\n"
              "19.5 screenshot none.png\n20 key y\n20 key y\n"
              "45 screenshot edited.png\n45 stats edited.json\n" + select(
                  "porites_lobata", 46)
              + "46.5 screenshot only-after.png\n47 quit\n")
    proc = preview(work, x_display, script, tmp_path, "--watch", "--shaders", shaders,
                   "--species", species, wait=False)
    try:
        wait_for(tmp_path / "before.png", proc)
        tone_map = "f_color = vec4(tonemap(color), 1.0);"
        assert tone_map in original
        post.write_text(original.replace(tone_map, "f_color = vec4(1.0, 0.0, 0.0, 1.0);"))
        wait_for(tmp_path / "red.png", proc)
        post.write_text(original.replace(tone_map, "f_color = vec4(undefined_name, 1.0);"))
        wait_for(tmp_path / "broken.png", proc)
        post.write_text(original)
        wait_for(tmp_path / "none.png", proc)
        shape = species / "porites_lobata.yaml"
        text = shape.read_text()
        assert "  height: 0.6\n" in text
        shape.write_text(text.replace("  height: 0.6\n", "  height: 1.4\n", 1))
        data = finished(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    before, red, broken = (image(tmp_path / f"{n}.png") for n in ("before", "red", "broken"))
    assert (red[..., 0] > 200).mean() > 0.99 and (red[..., 1:] < 40).mean() > 0.99
    assert not differs(red, broken).any()  # the last good program stayed
    error = json.loads((tmp_path / "broken.json").read_text())["errors"]["shader"]
    line = original.splitlines().index("    " + "f_color = vec4(tonemap(color), 1.0);") + 1
    assert f"post.glsl:{line}:" in error and "undefined_name" in error
    restored, edited = image(tmp_path / "restored.png"), image(tmp_path / "edited.png")
    assert not differs(before, restored).any()
    stats = json.loads((tmp_path / "edited.json").read_text())
    assert stats["errors"] == {} and [r["species"] for r in stats["rebuilds"]] == [
        ["porites_lobata"]]
    assert stats["rebuilds"][0]["stages"]["decode"]["species"] == ["porites_lobata"]
    none = image(tmp_path / "none.png")
    porites = differs(image(tmp_path / "only-before.png"), none) | differs(
        image(tmp_path / "only-after.png"), none)
    changed = differs(restored, edited)
    assert changed.sum() > 50  # the edited species looks different
    from scipy.ndimage import binary_dilation

    outside = changed & ~binary_dilation(porites, iterations=2)
    assert outside.mean() < 0.001, outside.sum()  # and nothing else does
    assert data["errors"] == {}


def test_ctrl_c_ends_the_preview_cleanly(reef, x_display, tmp_path):
    import signal

    proc = preview(reef, x_display, "0 view review\n0.2 screenshot up.png\n60 quit\n",
                   tmp_path, wait=False)
    try:
        wait_for(tmp_path / "up.png", proc)
        proc.send_signal(signal.SIGINT)
        data = finished(proc, timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert data["frames"] >= 1


def test_an_ecology_edit_waits_for_r_and_a_bad_file_keeps_the_reef(reef, x_display,
                                                                    tmp_path):
    work = shutil.copytree(reef, tmp_path / "reef")
    species = shutil.copytree(Path(reef).parent / "species", tmp_path / "species")
    script = ("0 view review\n" + still() + "0.5 screenshot before.png\n"
              "6 stats ecology.json\n11 stats bad.json\n11 screenshot bad.png\n12 quit\n")
    proc = preview(work, x_display, script, tmp_path, "--watch", "--species", species,
                   wait=False)
    path = species / "xenia_umbellata.yaml"
    text = path.read_text()
    try:
        wait_for(tmp_path / "before.png", proc)
        path.write_text(text.replace("depth_preferred_m: 8.5", "depth_preferred_m: 9.5", 1))
        wait_for(tmp_path / "ecology.json", proc)
        path.write_text(text.replace("depth_preferred_m: 8.5", "depth_preferred_m: deep", 1))
        finished(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
    ecology = json.loads((tmp_path / "ecology.json").read_text())
    assert ecology["note"] == "this edit changes the ecology: press R to simulate again"
    assert ecology["rebuilds"] == [] and ecology["rebuilding"] is None
    bad = json.loads((tmp_path / "bad.json").read_text())
    message = bad["errors"]["species"]
    assert "xenia_umbellata.yaml" in message and "depth_preferred_m" in message, message
    assert not differs(image(tmp_path / "before.png"), image(tmp_path / "bad.png")).any()


def test_fullscreen_at_a_named_view(reef, x_display, tmp_path):
    preview(reef, x_display, "0 stats start.json\n0 screenshot full.png\n0.5 quit\n",
            tmp_path, "--fullscreen", "--view", "review")
    stats = json.loads((tmp_path / "start.json").read_text())
    assert stats["window_size"] == [1920, 1080]  # the X screen's size, not --size
    assert stats["view"] == "review"
    assert stats["camera"]["position"] == pytest.approx(REVIEW["position"])
    assert image(tmp_path / "full.png").shape == (1080, 1920, 3)


def test_space_pauses_the_dynamics_and_period_steps_them(reef, x_display, tmp_path):
    """The reef's soft parts (its Xenia) move with the clock: paused, `.` steps it 1/30 s
    at a time and the frame is drawn anew; K stills the reef."""
    script = ("0 view review\n0 key space\n0 key c\n0 key n\n0 key g\n"
              "0.3 stats a.json\n0.3 screenshot a.png\n"
              + "".join("0.4 key period\n" for _ in range(15))
              + "0.8 stats b.json\n0.8 screenshot b.png\n0.9 key k\n1.1 stats c.json\n"
              "1.2 quit\n")
    script = script.replace("stats ", f"stats {tmp_path}/").replace(
        "screenshot ", f"screenshot {tmp_path}/")
    preview(reef, x_display, script, tmp_path)
    a, b, c = (json.loads((tmp_path / f"{n}.json").read_text()) for n in "abc")
    assert a["paused"] and a["dynamics"]["control_points"] > 100
    assert b["time_s"] - a["time_s"] == pytest.approx(0.5, abs=1e-6)
    assert differs(image(tmp_path / "a.png"), image(tmp_path / "b.png")).any()  # drawn anew
    assert c["dynamics"] is None and c["toggles"]["dynamics"] is False
