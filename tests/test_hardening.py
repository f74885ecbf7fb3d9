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
    assert sorted(p.name for p in ws.iterdir()) == before  # nothing written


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
