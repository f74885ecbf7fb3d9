"""Interrupted and concurrent builds: `reefcli build` killed with SIGKILL at fixed points
leaves a workspace every command can read, and the next build finishes it with the bytes of
an uninterrupted one; two writers on one workspace never mix their files.

The reef: the bundled terrain cropped to 16 m, four species, 40 individuals, no growth,
``--jobs 1``, about 10 s a build. A kill point is an event in the workspace, not a time, so
each lands in the same place on a fast or a slow machine: a stage recorded in manifest.json
(after that stage), or the temporary file of a large output appearing (in the middle of
writing it; on a busy machine the kill may come after the rename, or after the build ended:
the checks hold all the same). A build runs from nothing ("fresh") or over a complete build
of another seed ("over": the previous state a kill must not lose).

CI runs a fixed sample of four points (about a minute); every point, from both starts, runs
with ``REEFCLI_FUZZ_ALL=1`` or ``-m slow`` (40 builds killed and resumed: about 12 minutes on
two cores).
"""

from __future__ import annotations

import fnmatch
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SPECIES = ("annella_mollis", "diadema_setosum", "halimeda_opuntia", "xenia_umbellata")
NOT_OUTPUTS = {"manifest.json", ".reefcli.lock", ".build-hashes.json"}
STAGES = ("terrain", "simulate", "decode", "bake", "thumbnails", "package")
# name -> (folder, pattern): the temporary file of an output being written.
WRITES = {
    "depth.exr": ("inputs", ".depth.*.tmp.exr"),
    "environment.exr": (".", ".environment.*.tmp.exr"),
    "population.npz": (".", ".population.*.tmp.npz"),
    "simulate.usdc": ("layers", ".simulate.*.tmp.usdc*"),
    "reef.usda": (".", ".reef.*.tmp.usda"),
    "decode.npz": (".", ".decode.*.tmp.npz"),
    "decode.usdc": ("layers", ".decode.*.tmp.usdc*"),
    "bake maps": ("bake/maps", ".*.tmp.*"),
    "tips.npz": ("bake", ".tips.*.tmp.npz"),
    "bake.usdc": ("layers", ".bake.*.tmp.usdc*"),
    "geometry cache": ("cache/geometry", ".*.tmp.npz"),
    "thumbnail": ("thumbnails", ".*.tmp.png"),
    "package folder": (".", ".package.*.tmp"),
    "manifest.json": (".", ".manifest.*.tmp.json"),
}
POINTS = [f"after {s}" for s in STAGES] + [f"writing {w}" for w in WRITES]


# -- running builds ------------------------------------------------------------------------
@pytest.fixture(scope="module")
def species(tmp_path_factory) -> Path:
    from reefcli.data import data_dir

    folder = tmp_path_factory.mktemp("species")
    for sid in SPECIES:
        shutil.copy(data_dir("species") / f"{sid}.yaml", folder)
    return folder


def start(species: Path, work: Path, seed: int = 0, *extra: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "reefcli", "build", "--species", str(species), "--region",
         "184,40,200,56", "--count", "40", "--steps", "0", "--jobs", "1", "--seed", str(seed),
         "--out", str(work), "-q", *extra],
        cwd=work.parent, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def finish(proc: subprocess.Popen, timeout: float = 600) -> str:
    _, err = proc.communicate(timeout=timeout)
    assert proc.returncode == 0, err
    return err


@pytest.fixture(scope="module")
def reference(species, tmp_path_factory) -> dict:
    """One uninterrupted build (the bytes every resumed build must reach)."""
    work = tmp_path_factory.mktemp("reference") / "reef"
    finish(start(species, work))
    return {"work": work, "digests": digests(work), "recorded": recorded(work)}


@pytest.fixture(scope="module")
def previous(species, tmp_path_factory) -> Path:
    """A complete build of seed 1: every file differs from seed 0's."""
    work = tmp_path_factory.mktemp("previous") / "reef"
    finish(start(species, work, 1))
    return work


def kill_at(proc: subprocess.Popen, work: Path, point: str) -> dict:
    """SIGKILL ``proc`` when ``point`` happens in ``work`` (or let it finish)."""
    before = _stage_entries(work)
    t0 = time.monotonic()
    while proc.poll() is None and time.monotonic() - t0 < 600:
        if _happened(work, point, before):
            holders = lock_holders(work)
            proc.send_signal(signal.SIGKILL)
            proc.wait()
            return {"killed": True, "at_s": time.monotonic() - t0, "held": holders}
        time.sleep(0.002)
    finish(proc)
    return {"killed": False, "at_s": time.monotonic() - t0, "held": set()}


def _happened(work: Path, point: str, before: dict) -> bool:
    kind, name = point.split(" ", 1)
    if kind == "after":
        entry = _stage_entries(work).get(name)
        return entry is not None and entry != before.get(name)
    folder, pattern = WRITES[name]
    try:
        return any(fnmatch.fnmatch(e.name, pattern) for e in os.scandir(work / folder))
    except FileNotFoundError:
        return False


def _stage_entries(work: Path) -> dict:
    try:
        return json.loads((work / "manifest.json").read_text())["stages"]
    except (OSError, ValueError, KeyError):
        return {}


def lock_holders(work: Path) -> set[int]:
    """The pids holding WORK/.reefcli.lock, from /proc/locks (looking takes no lock)."""
    try:
        inode = (work / ".reefcli.lock").stat().st_ino
    except FileNotFoundError:
        return set()
    found = set()
    for line in Path("/proc/locks").read_text().splitlines():
        fields = line.split()
        if "FLOCK" in fields:
            at = fields.index("FLOCK")
            pid, where = fields[at + 3], fields[at + 4]
            if int(where.rsplit(":", 1)[1]) == inode:
                found.add(int(pid))
    return found


# -- what must hold --------------------------------------------------------------------------
def digests(work: Path) -> dict[str, str]:
    return {p.relative_to(work).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(work.rglob("*")) if p.is_file() and p.name not in NOT_OUTPUTS}


def leftovers(work: Path) -> list[str]:
    """Temporary files and folders of interrupted writes (``.<name>.*.tmp*``,
    ``.<name>.old.*``)."""
    return sorted(p.relative_to(work).as_posix() for p in work.rglob(".*") if _leftover(p.name))


def _leftover(name: str) -> bool:
    return name.startswith(".") and (".tmp" in name or ".old." in name)


def recorded(work: Path, *origins: Path) -> dict[str, str]:
    """Every hash the manifest's current stages record of a file in the workspace: their
    inputs read from it, their ``written`` hashes and their ``hashes``, as
    ``"stage path" -> sha256`` (paths relative to the workspace; ``origins``: folders the
    workspace was copied from, whose absolute paths its manifest still names)."""
    stages = json.loads((work / "manifest.json").read_text())["stages"]
    roots = [str(r.resolve()) for r in (work, *origins)]
    found = {}

    def rel(path: str) -> str | None:
        for root in roots:
            if path.startswith(root + "/"):
                return path[len(root) + 1:]
        return None if os.path.isabs(path) else path

    def pairs(written, outputs):
        if isinstance(written, str):
            if isinstance(outputs, dict) and len(outputs) == 1:
                outputs = next(iter(outputs.values()))
            if isinstance(outputs, str):
                yield outputs, written
        elif isinstance(written, dict) and isinstance(outputs, dict):
            for key, value in written.items():
                yield from pairs(value, outputs.get(key))

    for name, entry in stages.items():
        for record in _file_records(entry.get("inputs")):
            if rel(record["path"]) is not None:
                found[f"{name} {rel(record['path'])}"] = record["sha256"]
        for path, sha in pairs(entry.get("written"), entry.get("outputs", {})):
            found[f"{name} {rel(path)}"] = sha
        for path, record in (entry.get("hashes") or {}).items():
            found[f"{name} {path}"] = record["sha256"]
    return found


def check_readable(work: Path, *origins: Path, hashes_match: bool = True) -> None:
    """What a kill must leave: nothing but reefcli's own files, or a workspace whose
    manifest parses, whose recorded outputs exist (and, with ``hashes_match``, are the
    files it recorded), whose root layer opens with every sublayer it names, and that
    `reefcli info` reads."""
    from pxr import Usd
    from typer.testing import CliRunner

    from reefcli.cli.app import app

    if not (work / "manifest.json").exists():  # killed before its first write
        assert all(p.name == ".reefcli.lock" or any(_leftover(part) for part in p.parts)
                   for p in work.rglob("*") if p.is_file()), sorted(work.rglob("*"))
        return
    manifest = json.loads((work / "manifest.json").read_text())
    rebase = {str(o.resolve()): str(work.resolve()) for o in origins}
    for name, entry in manifest["stages"].items():
        for listed in _paths(entry.get("outputs", {})):
            for old, new in rebase.items():
                listed = listed.replace(old, new, 1)
            assert (work / listed).exists(), f"{name} lists {listed}, which is missing"
    if hashes_match:
        for key, sha in recorded(work, *origins).items():
            path = work / key.split(" ", 1)[1]
            assert hashlib.sha256(path.read_bytes()).hexdigest() == sha, f"{key} changed"
    if (work / "reef.usda").exists():
        stage = Usd.Stage.Open(str(work / "reef.usda"))
        assert stage is not None and stage.GetPrimAtPath("/Reef")
        for sub in stage.GetRootLayer().subLayerPaths:
            assert (work / sub).is_file(), f"reef.usda names {sub}, which is missing"
    result = CliRunner().invoke(app, ["info", str(work)])
    assert result.exit_code == 0, result.output


def _file_records(value):
    """The file records (``{"path", "sha256", "bytes"}``) in a stage's ``inputs``."""
    if isinstance(value, dict):
        if isinstance(value.get("path"), str) and isinstance(value.get("sha256"), str):
            yield value
        else:
            for one in value.values():
                yield from _file_records(one)


def _paths(value) -> list[str]:
    """Every path in a stage's ``outputs`` (strings in objects and lists)."""
    if isinstance(value, str):
        return [value]
    items = value.values() if isinstance(value, dict) else value if isinstance(value, list) else []
    return [p for v in items for p in _paths(v)]


def check_complete(work: Path, reference: dict) -> None:
    """A finished build: no temporary file left, the reference's bytes and recorded hashes."""
    assert leftovers(work) == []
    check_readable(work)
    found, expected = digests(work), reference["digests"]
    assert found == expected, {k: (found.get(k, "missing"), expected.get(k, "missing"))
                               for k in set(found) | set(expected)
                               if found.get(k) != expected.get(k)}
    assert recorded(work) == reference["recorded"]


# -- killed builds ---------------------------------------------------------------------------
def interrupt_and_resume(species, reference, previous, tmp_path, points, begin) -> list:
    """Build, SIGKILLed at ``points[0]``; build again, killed at ``points[1]``, and so on;
    then build to the end. After each kill: the lock is free, the workspace readable."""
    work = tmp_path / "reef"
    origins = ()
    if begin == "over":
        shutil.copytree(previous, work)
        origins = (previous,)
    else:
        work.parent.mkdir(parents=True, exist_ok=True)
    outcomes = []
    for point in points:
        proc = start(species, work)
        outcome = {"point": point, **kill_at(proc, work, point)}
        outcomes.append(outcome)
        if not outcome["killed"]:
            continue
        if point != "after package":  # its last record: the lock goes right after it
            assert proc.pid in outcome["held"], "a build writing its workspace held no lock"
        deadline = time.monotonic() + 10  # its workers die with it (PR_SET_PDEATHSIG)
        while lock_holders(work) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not lock_holders(work), "the killed build's lock outlived it"
        outcome["left"] = leftovers(work)
        # Over a build of another seed, a kill between a stage's files and its entry leaves
        # files the old entry does not describe (the next build reruns that stage); from
        # nothing, no file is ever replaced, so every recorded hash still holds.
        check_readable(work, *origins, hashes_match=begin == "fresh")
    t = time.monotonic()
    finish(start(species, work))  # the lock of the last kill is free: this one proceeds
    outcomes.append({"point": "resumed", "seconds": time.monotonic() - t})
    check_complete(work, reference)
    print(f"{begin}: {outcomes}")
    return outcomes


@pytest.mark.parametrize("begin, points", [
    ("fresh", ["writing depth.exr", "writing decode.npz"]),
    ("over", ["after simulate", "writing package folder"]),
])
def test_a_killed_build_resumes_to_the_bytes_of_an_uninterrupted_one(
        species, reference, request, tmp_path, begin, points):
    """CI's sample of four points, two per start, each kill in the build that resumes the
    one killed before: a SIGKILL leaves a readable workspace and frees the lock at once (the
    next build proceeds), and the last build leaves no temporary file and the bytes of the
    uninterrupted build."""
    previous = request.getfixturevalue("previous") if begin == "over" else None
    outcomes = interrupt_and_resume(species, reference, previous, tmp_path, points, begin)
    assert outcomes[0]["killed"], "the first point never came"


def _every_point_requested(config) -> bool:
    return bool(os.environ.get("REEFCLI_FUZZ_ALL")) or "slow" in (config.option.markexpr or "")


@pytest.mark.slow
@pytest.mark.parametrize("begin", ["fresh", "over"])
@pytest.mark.parametrize("point", POINTS)
def test_every_kill_point(species, request, tmp_path, point, begin):
    """The same, one kill per build, at every point: after each stage is recorded and in
    the middle of writing each large output."""
    if not _every_point_requested(request.config):
        pytest.skip("every kill point: REEFCLI_FUZZ_ALL=1 or -m slow")
    reference = request.getfixturevalue("reference")
    previous = request.getfixturevalue("previous") if begin == "over" else None
    interrupt_and_resume(species, reference, previous, tmp_path, [point], begin)


# -- concurrent use --------------------------------------------------------------------------
def test_a_second_build_into_a_workspace_being_made_refuses(species, reference, tmp_path):
    """Two builds of one folder that did not exist: the first is held (SIGSTOP) while it
    writes the workspace's first file, the depth map, and a second starts meanwhile. The
    second stops with exit 2 naming the first (command and pid); the first, let go, builds
    the workspace, its files exactly those its manifest records."""
    work = tmp_path / "reef"
    first = start(species, work)
    while not list(work.glob("inputs/.depth.*.tmp.exr")):
        assert first.poll() is None, first.communicate()[1]
        time.sleep(0.002)
    first.send_signal(signal.SIGSTOP)
    try:
        second = start(species, work)
        _, error = second.communicate(timeout=300)
    finally:
        first.send_signal(signal.SIGCONT)
    finish(first)
    assert second.returncode == 2, error
    assert f"{work}: in use by `reefcli build` (pid {first.pid}" in error
    assert "wait for it to finish" in error
    check_complete(work, reference)


def test_a_running_build_refuses_decode_and_the_preview_rebuild(species, reference,
                                                                 tmp_path):
    """While a build holds the lock, `reefcli decode` and the preview's live rebuild
    (reefcli/preview/live.py) stop at once, naming the build; `reefcli info` reads the
    workspace meanwhile; the build then finishes with nothing mixed in."""
    from typer.testing import CliRunner

    from reefcli.cli.app import app
    from reefcli.preview.live import rebuild_worker

    work = tmp_path / "reef"
    shutil.copytree(reference["work"], work)
    proc = start(species, work, 0, "--force")
    deadline = time.monotonic() + 120
    while proc.pid not in lock_holders(work) and proc.poll() is None:
        assert time.monotonic() < deadline
        time.sleep(0.01)
    holder = f"{work}: in use by `reefcli build` (pid {proc.pid}"
    decode = CliRunner().invoke(app, ["decode", str(work), "--jobs", "1"])
    rebuild = rebuild_worker(str(work), str(species), None, False)
    info = CliRunner().invoke(app, ["info", str(work)])
    assert proc.poll() is None, "the build ended before the others tried"
    finish(proc)
    assert holder in rebuild.get("error", ""), rebuild
    assert decode.exit_code == 2 and holder in decode.output, decode.output
    assert info.exit_code == 0, info.output
    check_complete(work, reference)


def test_a_writer_puts_back_a_package_moved_aside_and_takes_up_a_bare_folder(tmp_path):
    """Two instants too short to aim a kill at. A package replaced where folders cannot be
    swapped in one step, killed between its two renames (the old one aside, the new one
    not in): the next writer moves the old one back. A first build killed before its
    manifest (nothing but reefcli's lock and temporary files): the next takes it up."""
    from reefcli.formats.lock import begin_workspace, workspace_lock
    from reefcli.formats.manifest import check_out_dir

    work = tmp_path / "reef"
    with workspace_lock(work):
        begin_workspace(work)
    (work / ".package.old.123").mkdir()
    (work / ".package.old.123" / "reef.usda").write_text("#usda 1.0\n")
    (work / ".package.x1.tmp").mkdir()
    with workspace_lock(work):
        assert (work / "package" / "reef.usda").is_file() and leftovers(work) == []
    bare = tmp_path / "bare"
    bare.mkdir()
    (bare / ".reefcli.lock").touch()
    (bare / ".manifest.x2.tmp.json").write_text("{")
    with workspace_lock(bare):
        assert leftovers(bare) == [] and lock_holders(bare) == {os.getpid()}
        check_out_dir(bare)  # not refused as a stranger's folder
