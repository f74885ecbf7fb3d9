"""Damaged workspaces and odd arguments: exit 2 with one line naming the file or the option,
never an internal error (issue 16's regressions, one test per kind)."""

from __future__ import annotations

import pytest

COMMANDS = (["info"], ["decode"], ["bake"], ["render", "--size", "32x18"], ["animate"],
            ["package", "--out", "pkg"])
DAMAGED = {
    "a JSON list": (b"[1, 2]", "not a reefcli manifest (expected a JSON object"),
    "not UTF-8": (b"\xff\xfe{}", "unreadable manifest ("),
    "not JSON": (b"{\"stages\": ", "unreadable manifest ("),
    "stages a list": (b"{\"stages\": []}", "not a reefcli manifest"),
}


@pytest.mark.parametrize("damage", sorted(DAMAGED))
@pytest.mark.parametrize("command", COMMANDS, ids=lambda c: c[0])
def test_a_damaged_manifest_is_named(tmp_path, runner, command, damage):
    from reefcli.cli.app import app

    ws = tmp_path / "ws"
    ws.mkdir()
    data, message = DAMAGED[damage]
    (ws / "manifest.json").write_bytes(data)
    before = sorted(p.name for p in ws.iterdir())
    args = [command[0], str(ws), *command[1:]]
    if command[0] == "package":
        args[-1] = str(tmp_path / "pkg")
    result = runner.invoke(app, args)
    assert result.exit_code == 2, result.output
    assert f"{ws / 'manifest.json'}: {message}" in result.output
    assert "internal error" not in result.output
    after = sorted(p.name for p in ws.iterdir() if p.name != ".reefcli.lock")
    assert after == before  # nothing written (but the lock, which stays, empty)


def test_package_out_dot_is_the_current_folder(tmp_path, runner, monkeypatch):
    """`--out .` names a folder like any other (it is not empty and not a package here, so
    it is refused as such)."""
    from reefcli.cli.app import app

    (tmp_path / "notes.txt").write_text("mine")
    monkeypatch.chdir(tmp_path)
    ws = tmp_path / "ws"
    ws.mkdir()
    result = runner.invoke(app, ["package", str(ws), "--out", "."])
    assert result.exit_code == 2
    assert "internal error" not in result.output


PARENT = """\
import os, time
from concurrent.futures import ProcessPoolExecutor
from reefcli.io.workers import die_with_parent

def pid(_):
    time.sleep(0.2)
    return os.getpid()

with ProcessPoolExecutor(2, initializer=die_with_parent) as ex:
    print(" ".join(str(p) for p in set(ex.map(pid, range(8)))), flush=True)
    time.sleep(60)
"""


def test_workers_die_with_a_killed_parent(tmp_path):
    """A decode or bake killed by SIGKILL leaves no worker behind."""
    import os
    import signal
    import subprocess
    import sys
    import time

    script = tmp_path / "parent.py"
    script.write_text(PARENT)
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    workers = [int(p) for p in proc.stdout.readline().split()]
    assert workers and all(os.path.exists(f"/proc/{p}") for p in workers)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(_running(p) for p in workers):
        time.sleep(0.1)
    assert not any(_running(p) for p in workers)


def _running(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_jobs_beyond_the_cores_are_capped():
    from reefcli.io.workers import cores, worker_count

    class Warned:
        def __init__(self):
            self.lines = []

        def warn(self, text):
            self.lines.append(text)

    report = Warned()
    assert worker_count(0) == cores()
    assert worker_count(10_000, report) == cores()
    assert report.lines == [f"--jobs 10000: this machine has {cores()} cores; using "
                            f"{cores()}"]


HOLDER = """\
import sys, time
from reefcli.formats.lock import workspace_lock
with workspace_lock(sys.argv[1], exclusive=sys.argv[2] == "write"):
    print("held", flush=True)
    time.sleep(60)
"""


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    from tests.conftest import run_cli

    work = tmp_path_factory.mktemp("locked") / "reef"
    run_cli("build", "--region", "184,40,200,56", "--count", "40", "--steps", "0",
            "--out", work, "--until", "simulate", "-q")
    return work


def _hold(tmp_path, work, mode: str):
    import subprocess
    import sys

    script = tmp_path / "hold.py"
    script.write_text(HOLDER)
    proc = subprocess.Popen([sys.executable, str(script), str(work), mode],
                            stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


@pytest.mark.parametrize("mode, command", [("write", ["decode"]), ("write", ["info"]),
                                           ("read", ["decode"])])
def test_a_second_command_on_a_busy_workspace_stops_and_says_who(simulated, tmp_path,
                                                                 runner, mode, command):
    import signal

    from reefcli.cli.app import app

    proc = _hold(tmp_path, simulated, mode)
    try:
        result = runner.invoke(app, [*command, str(simulated)])
    finally:
        proc.send_signal(signal.SIGKILL)  # the lock goes with its process, however it ends
        proc.wait()
    if command == ["info"]:  # info only reads the manifest: it needs no lock
        assert result.exit_code == 0, result.output
        return
    assert result.exit_code == 2, result.output
    assert f"{simulated}: in use by " in result.output
    if mode == "write":
        assert "hold.py" in result.output and f"pid {proc.pid}" in result.output
    # Killed, the holder left the lock free: the same command now runs.
    assert runner.invoke(app, [*command, str(simulated), "--variants", "2"]).exit_code == 0


def test_a_writer_removes_what_a_killed_run_left_behind(simulated, runner):
    from reefcli.cli.app import app

    left = [simulated / ".decode.k2j3.tmp.npz", simulated / "layers" / ".decode.x1.tmp.usdc",
            simulated / ".package.a8d.tmp"]
    for path in left[:2]:
        path.write_bytes(b"half")
    left[2].mkdir()
    (left[2] / "reef.usda").write_text("#usda 1.0\n")
    keep = simulated / ".build-hashes.json"
    existed = keep.exists()
    assert runner.invoke(app, ["decode", str(simulated), "--variants", "2"]).exit_code == 0
    assert not any(p.exists() for p in left)
    assert keep.exists() == existed


@pytest.mark.parametrize("name, data, message", [
    ("text.usdz", b"hello", "not a readable USD stage: Failed to open layer"),
    ("empty.usdz", b"", "not a readable USD stage: Could not retrieve buffer from asset"),
    ("syntax.usda", b'#usda 1.0\ndef Xform "A" {\n  float x = \n}\n',
     "syntax.usda:3:3: Expected } at 'float x = '"),
])
def test_validate_names_a_broken_layer(tmp_path, runner, name, data, message):
    from reefcli.cli.app import app

    path = tmp_path / name
    path.write_bytes(data)
    result = runner.invoke(app, ["validate", str(path)])
    assert result.exit_code == 2
    assert message in result.output and "internal error" not in result.output
    assert len(result.output.strip().splitlines()) == 1


@pytest.mark.parametrize("args, message", [
    (["terrain", "--size", "16384", "-o", "big.exr"],
     "--size 16384: expected 16 to 8192 pixels per side"),
    (["terrain", "--size", "8", "-o", "small.exr"], "--size 8: expected 16 to 8192"),
    (["render", "WORK", "--size", "16384x16384"],
     "--size '16384x16384': 268 Mpx is more than the 67 Mpx a frame may have"),
])
def test_sizes_beyond_the_limits_are_refused_up_front(tmp_path, runner, args, message):
    from reefcli.cli.app import app

    args = [str(tmp_path / "ws") if a == "WORK" else a for a in args]
    args = [str(tmp_path / a) if a.endswith(".exr") else a for a in args]
    result = runner.invoke(app, args)
    assert result.exit_code == 2
    assert message in result.output
    assert not any(tmp_path.glob("*.exr"))


BOMB = "".join(f"{k}: &{k} [{', '.join([f'*{p}'] * 10) if p else ', '.join(['x'] * 10)}]\n"
               for p, k in zip(["", *"abcdef"], "abcdefg", strict=True))


@pytest.mark.parametrize("make, message", [
    (lambda p: p.write_text(BOMB), "bomb.yaml:5: expands to more than 100,000 values"),
    (lambda p: p.write_text("id: a\nname: b\nid: c\n"), "bomb.yaml:3: id: given twice (first "
                                                         "at line 1)"),
    (lambda p: p.write_text("a: " + "[" * 40 + "]" * 40 + "\n"),
     "bomb.yaml:1: nested more than 32 levels deep"),
    (lambda p: p.mkdir(), "bomb.yaml: is a folder; expected a regular file"),
    (lambda p: p.symlink_to("/dev/zero"), "bomb.yaml: is a device; expected a regular file"),
    (lambda p: __import__("os").mkfifo(p), "bomb.yaml: is a FIFO; expected a regular file"),
    (lambda p: p.write_bytes(b"#" * (5 * 2**20)), "bomb.yaml: 5.0 MB; expected a file of at "
                                                  "most 4 MB"),
])
def test_species_files_that_would_bomb_the_parser_are_refused(tmp_path, runner, ramp_exr,
                                                              make, message):
    from reefcli.cli.app import app

    folder = tmp_path / "species"
    folder.mkdir()
    make(folder / "bomb.yaml")
    out = tmp_path / "reef"
    result = runner.invoke(app, ["simulate", str(ramp_exr), "--species", str(folder),
                                 "--out", str(out)])
    assert result.exit_code == 2
    assert message in result.output
    assert "internal error" not in result.output
    assert not out.exists()  # nothing written


@pytest.fixture(scope="module")
def baked_ws(tmp_path_factory):
    from tests.conftest import run_cli

    work = tmp_path_factory.mktemp("baked") / "reef"
    run_cli("build", "--region", "184,40,200,56", "--count", "40", "--steps", "0",
            "--out", work, "--until", "bake", "--jobs", "1", "-q")
    return work


@pytest.mark.parametrize("name, stage", [("population.npz", "simulate"),
                                         ("decode.npz", "decode"),
                                         ("bake/instances.npz", "bake"),
                                         ("bake/tips.npz", "bake")])
@pytest.mark.parametrize("damage", ["truncated", "text"])
def test_a_damaged_archive_is_named_with_the_stage_to_rerun(baked_ws, tmp_path, runner, name,
                                                            stage, damage):
    import json

    from reefcli.cli.app import app
    from tests.conftest import copy_workspace

    ws = copy_workspace(baked_ws, tmp_path / "ws")
    # Without the recorded hashes (a workspace from before them), so that it is the readers'
    # own check that speaks; with them, the file is refused before it is read, as not what
    # manifest.json recorded (tests/test_consistency.py).
    manifest = json.loads((ws / "manifest.json").read_text())
    for entry in manifest["stages"].values():
        entry.pop("hashes", None)
    (ws / "manifest.json").write_text(json.dumps(manifest))
    path = ws / name
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2] if damage == "truncated" else b"not an archive")
    result = runner.invoke(app, ["package", str(ws), "--out", str(tmp_path / "pkg")])
    assert result.exit_code == 2, result.output
    assert f"{path}: damaged or not a reefcli file (" in result.output
    assert f"re-run `reefcli {stage}`" in result.output
    assert not (tmp_path / "pkg").exists()


def test_decode_names_the_species_file_the_user_edits(tmp_path, runner):
    """A shape error found by decode names the user's file and its line, not the workspace's
    copy, while the two are the same; once the user edits theirs, the copy is named."""
    from reefcli.cli.app import app
    from tests.conftest import slope_inputs

    root = slope_inputs(tmp_path, ("porites_lobata",), ["x,y,species,radius",
                                                        "10,10,porites_lobata,0.3"],
                        (2.0, 12.0), cells=24, pixel=1.0)
    species = root / "species" / "porites_lobata.yaml"
    text = species.read_text()
    species.write_text(text.replace('lobes: "= integer(2, 4) + floor(2 * vigor)"',
                                    'lobes: "= integer(2, 4) / 0"'))
    ws = tmp_path / "ws"
    ok = runner.invoke(app, ["simulate", str(root / "depth.exr"), "--out", str(ws),
                             "--species", str(root / "species"), "--initial",
                             str(root / "initial.csv"), "--steps", "0", "-q"])
    assert ok.exit_code == 0, ok.output
    result = runner.invoke(app, ["decode", str(ws), "-q"])
    assert result.exit_code == 2
    line = 1 + next(k for k, t in enumerate(species.read_text().splitlines())
                    if t.strip().startswith("lobes:"))
    assert result.output.startswith(f"error: {species}:{line}: shape.lobes: division by zero")
    species.write_text(species.read_text() + "\n# edited since\n")
    result = runner.invoke(app, ["decode", str(ws), "-q"])
    copy = ws / "inputs" / "species" / "porites_lobata.yaml"
    assert result.output.startswith(f"error: {copy}:{line}: shape.lobes: division by zero")
