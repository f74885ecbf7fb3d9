"""`reefcli preview` without a window: the swim camera, scripts, keys, the species filter, the
build's recorded settings the live loop rebuilds with, and the command's errors."""

from __future__ import annotations

import json

import numpy as np
import pytest

from reefcli.errors import ReefError
from reefcli.preview.keys import BINDINGS, help_lines, known_keys
from reefcli.preview.rig import BED_CLEARANCE_M, FLIGHT_S, SURFACE_CLEARANCE_M, SwimRig
from reefcli.preview.script import ScriptPlayer, parse_script
from reefcli.preview.state import SpeciesFilter


def slope(x, y):
    return -2.0 - 0.1 * x  # the bed falls away towards +x


def test_the_rig_swims_where_it_looks_and_stays_in_the_water():
    rig = SwimRig([10.0, 10.0, -3.0], yaw=0.0, pitch=0.0, fov=60.0, bed=slope,
                  extent=(0.0, 0.0, 50.0, 50.0))
    rig.update(1.0, {"w"})
    assert rig.position == pytest.approx([11.5, 10.0, -3.0])  # 1.5 m/s along +x
    rig.update(1.0, {"w", "left_shift"})
    assert rig.position[0] == pytest.approx(17.5)  # shift: four times faster
    rig.update(1.0, {"d"})
    assert rig.position[1] == pytest.approx(8.5)  # right of +x is -y
    for _ in range(20):
        rig.update(1.0, {"q"})  # down into the bed: held over it
    assert rig.position[2] == pytest.approx(slope(17.5, 8.5) + BED_CLEARANCE_M)
    for _ in range(40):
        rig.update(1.0, {"e"})  # up through the surface: held under it
    assert rig.position[2] == pytest.approx(-SURFACE_CLEARANCE_M)
    for _ in range(100):
        rig.update(1.0, {"w"})
    assert rig.position[0] == pytest.approx(50.0)  # the reef's edge
    rig.update(0.1, set(), scroll=2)
    assert rig.speed == pytest.approx(1.5 * 1.25 ** 2)
    rig.update(0.1, set(), look=(100.0, -40.0))
    assert (rig.yaw, rig.pitch) == pytest.approx((-15.0, 6.0))
    rig.update(0.1, set(), look=(0.0, -10_000.0))
    assert rig.pitch == pytest.approx(89.0)


def test_a_flight_eases_to_the_view_the_short_way_round():
    rig = SwimRig([0.0, 0.0, -3.0], yaw=170.0, pitch=0.0, fov=60.0, bed=slope)
    target = {"position": [10.0, 0.0, -5.0], "yaw": -170.0, "pitch": -20.0, "fov": 50.0}
    rig.fly_to(target)
    rig.update(FLIGHT_S / 2, set())
    assert rig.position[0] == pytest.approx(5.0)  # smoothstep: half way at half time
    assert rig.yaw == pytest.approx(180.0)  # through 180, not back through 0
    rig.update(FLIGHT_S, set())
    assert rig.flight is None and rig.view() == {**target, "position": [10.0, 0.0, -5.0]}
    assert rig.moved  # the last update flew
    rig.update(0.1, set())
    assert not rig.moved  # standing still


def test_scripts_parse_and_play_in_order(tmp_path):
    script = tmp_path / "review.txt"
    script.write_text("# a review\n0 view seabed-1\n0 screenshot a.png\n0 key f\n"
                      "0.5 hold w 1.0   # swim\n2 click 10 20\n2 stats s.json\n3 quit\n")
    actions = parse_script(script, known_keys())
    assert [a.name for a in actions] == ["view", "screenshot", "key", "hold", "click", "stats",
                                         "quit"]
    assert actions[1].args == (tmp_path / "a.png",) and actions[3].line == 5
    player = ScriptPlayer(actions)
    before, after, _released = player.due(0.0)
    # The screenshot reads the frame after the view; the key waits for the next frame.
    assert [a.name for a in before] == ["view"] and [a.name for a in after] == ["screenshot"]
    before, after, _ = player.due(0.0)
    assert [a.name for a in before] == ["key"] and after == []
    before, _, _ = player.due(0.6)
    assert [a.name for a in before] == ["hold"]
    assert player.due(1.5)[2] == []  # held 1.0 s from the frame that pressed it (0.6)
    assert player.due(1.6)[2] == ["w"]
    before, after, _ = player.due(2.0)
    assert [a.name for a in after] == ["click", "stats"]
    assert [a.name for a in player.due(3.0)[0]] == ["quit"] and player.finished


@pytest.mark.parametrize("line, message", [
    ("x view a", r"s.txt:2: 'x': expected the seconds from the first frame"),
    ("1 jump", r"s.txt:2: unknown action 'jump'; expected one of key, hold"),
    ("1 hold w", r"s.txt:2: hold takes 2 argument\(s\): hold <name> <seconds>"),
    ("1 mouse 1 left", r"s.txt:2: mouse dy 'left': expected a number"),
    ("1 key zz", r"s.txt:2: key 'zz': no such key; expected one of"),
    ("-1 quit", r"s.txt:2: time -1: expected finite seconds >= 0"),
    ("0.5 quit", r"s.txt:2: time 0.5 s is before the previous line's 1 s"),
    ("1 hold w -2", r"s.txt:2: hold seconds -2: expected >= 0"),
    ("1 view 'open", r"s.txt:2: No closing quotation"),
])
def test_script_errors_name_the_line(tmp_path, line, message):
    script = tmp_path / "s.txt"
    script.write_text(f"1 key f\n{line}\n")
    with pytest.raises(ReefError, match=message):
        parse_script(script, known_keys())


def test_the_help_lists_every_key():
    text = "\n".join(help_lines(["seabed-1", "floating"]))
    for key, (_command, what) in BINDINGS.items():
        assert what in text, key
    assert "1  fly to view seabed-1" in text and "2  fly to view floating" in text
    assert "W A S D" in text


def test_the_species_filter_cycles_only_hide_none():
    f = SpeciesFilter(["a", "b", "c"])
    assert f.mask() is None
    f.cycle_mode()
    f.step(1)
    assert f.mask().tolist() == [False, True, False] and f.describe() == "only b"
    f.cycle_mode()
    assert f.mask().tolist() == [True, False, True] and f.describe() == "all but b"
    f.cycle_mode()
    assert f.mask().tolist() == [False, False, False]
    f.cycle_mode()
    assert f.mask() is None
    f.step(-2)
    assert f.current == "c"


def test_preview_without_a_display_says_so(runner, monkeypatch, tmp_path):
    from reefcli.cli.app import app

    work = tmp_path / "reef"
    (work / "bake").mkdir(parents=True)
    (work / "bake" / "batches.npz").write_bytes(b"")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    result = runner.invoke(app, ["preview", str(work)])
    assert result.exit_code == 2
    assert result.output.strip() == (
        f"error: no display (DISPLAY is not set): the preview needs a window; "
        f"`reefcli render {work} --view NAME` writes stills without one")


@pytest.mark.parametrize("extra, message", [
    ([], "not a baked workspace (no bake/batches.npz); run `reefcli build --out"),
    (["--size", "0x10"], "--size '0x10': width and height must be 1 to"),
])
def test_preview_refuses_bad_arguments_before_opening(runner, tmp_path, extra, message):
    from reefcli.cli.app import app

    work = tmp_path / "reef"
    work.mkdir()
    if extra:
        (work / "bake").mkdir()
        (work / "bake" / "batches.npz").write_bytes(b"")
    result = runner.invoke(app, ["preview", str(work), *extra])
    assert result.exit_code == 2 and message in result.output, result.output


def test_the_build_records_its_settings_for_a_rebuild(tmp_path):
    from reefcli.builder.recorded import record_args, recorded_args
    from reefcli.builder.run import BuildArgs
    from reefcli.formats.manifest import Workspace

    work = tmp_path / "reef"
    work.mkdir()
    args = BuildArgs(out=work, seed=7, count=123, region=(0.0, 0.0, 10.0, 20.0),
                     species=tmp_path / "species", jobs=3, force=True)
    record_args(work, args)
    entry = json.loads((work / "manifest.json").read_text())["build"]
    assert entry["seed"] == 7 and "jobs" not in entry and "out" not in entry
    again = recorded_args(work, grammars=tmp_path / "g", until="bake")
    assert (again.seed, again.count, again.region) == (7, 123, (0.0, 0.0, 10.0, 20.0))
    assert again.species == (tmp_path / "species").resolve() and again.until == "bake"
    assert (again.jobs, again.force, again.out) == (0, False, work)
    Workspace(work).set_entry("build", None)
    with pytest.raises(ReefError, match="no build recorded in its manifest"):
        recorded_args(work)


def test_tip_type_runs():
    from reefcli.render.tips.tip_pass import _runs

    assert _runs(np.array([1, 1, 0, 1, 0, 0, 1], bool)) == [(0, 2), (3, 1), (6, 1)]
    assert _runs(np.zeros(3, bool)) == [] and _runs(np.ones(2, bool)) == [(0, 2)]


def test_the_geometry_store_round_trips_and_refuses_a_stale_key(tmp_path):
    from reefcli.render.geometry_store import GeometryStore
    from reefcli.render.meshes import SpeciesGeometry

    gen = np.random.default_rng(3)
    geom = SpeciesGeometry(
        "porites_lobata", gen.random((12, 14), np.float32),
        gen.integers(0, 12, (4, 9)).astype(np.uint32), np.array([0, 4]), np.array([0, 12]),
        gen.random((3, 5), np.float32), np.array([7, 8, 9]),
        np.array([[36, 3, 0, 0, 0]], np.uint32), {5: (0, 1)}, {5: 0.25}, {5: (0, 3)},
        np.zeros(3, np.int64), np.full(3, 0.25), gen.random((3, 3)), gen.random((3, 3)) + 1)
    store = GeometryStore.of_workspace(tmp_path)
    store.put("porites_lobata", "k1", geom)
    back = store.get("porites_lobata", "k1")
    for name, value in vars(geom).items():
        got = getattr(back, name)
        if isinstance(value, np.ndarray):
            assert got.dtype == value.dtype and np.array_equal(got, value), name
        else:
            assert got == value, name
    assert store.get("porites_lobata", "k2") is None  # built from something else
    store.path("porites_lobata").write_bytes(b"not a zip")
    assert store.get("porites_lobata", "k1") is None
