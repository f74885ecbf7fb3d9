"""One writer at a time per workspace: `WORK/.reefcli.lock`, an advisory lock (flock) that
the kernel releases when its process exits, however it exits (SIGKILL included).

A command that writes the workspace (simulate, decode, bake, animate, thumbnails, build)
holds it exclusively; one that only reads it (render, sheet, package) holds it shared, so
readers run side by side and never see a half-written stage. A second command finds it
taken and stops at once with the holder's name (exit 2) rather than mixing its files with
the other's. Nested uses in one process (build runs the stages) share the first one.

Holding it exclusively also means no other reefcli is writing here, so the temporary files
a killed run left behind (``.<name>.*.tmp*``, ``.<name>.old.*``) are removed then (an old
one whose replacement never arrived, ``.package.old.N`` without ``package``, goes back).

A workspace that does not exist yet has no lock to take: the command checks its inputs
first (a bad one leaves the disk untouched). The lock is then taken where the workspace is
made, by ``begin_workspace(root)`` before the first file is written: it makes the folder,
takes the lock (or stops, as above, when another command began it first) and writes a
manifest of no stages, so a run killed at any point after leaves a workspace that the next
one takes up rather than refusing as a stranger's folder. A folder holding nothing but
reefcli's own lock and temporary files (a run killed in that instant) counts as new too.
"""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from reefcli.errors import ReefError

LOCK_FILE = ".reefcli.lock"
_HELD: dict[str, int] = {}  # resolved workspace -> depth of nested uses in this process
_PENDING: dict[str, dict] = {}  # a workspace this process may make -> {"fd": its lock}
SCANNED = (".", "inputs", "inputs/species", "layers", "bake", "bake/maps", "thumbnails",
           "cache/geometry", "screenshots", "plots")


@contextlib.contextmanager
def workspace_lock(root: str | Path, exclusive: bool = True) -> Iterator[None]:
    root = Path(root).absolute()
    key = str(root.resolve())
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    workspace = (root / "manifest.json").is_file()
    new = not root.exists() or (root.is_dir() and not workspace and fresh_folder(root))
    if workspace or (new and exclusive and root.is_dir()):
        fd = _acquire(root, exclusive)
        if exclusive:
            remove_leftovers(root)
        _HELD[key] = 1
        try:
            yield
        finally:
            _release(key, fd, exclusive)
    elif new and exclusive and key not in _PENDING:
        # No workspace yet: the command makes it once its inputs are valid (a bad input
        # leaves the disk untouched), and locks it then (begin_workspace).
        _PENDING[key] = {}
        try:
            yield
        finally:
            _release(key, _PENDING.pop(key).get("fd"), True)
    else:
        # Nothing of reefcli's to lock: a folder of someone else's that the command
        # refuses, or a missing workspace that a reader names.
        yield


def begin_workspace(root: str | Path) -> None:
    """Before a command writes the first file of a workspace: make the folder, lock it when
    a ``workspace_lock`` of this process is waiting for it, and write a manifest of no
    stages when it has none."""
    from reefcli.formats.manifest import Workspace
    from reefcli.io.atomic import write_text

    root = Path(root).absolute()
    key = str(root.resolve())
    root.mkdir(parents=True, exist_ok=True)
    pending = _PENDING.get(key)
    if pending is not None and "fd" not in pending and key not in _HELD:
        pending["fd"] = _acquire(root, True)
        _HELD[key] = 1
        remove_leftovers(root)
    ws = Workspace(root)
    if not ws.exists():
        write_text(ws.manifest_path, json.dumps(ws.manifest(), indent=2) + "\n")


def _acquire(root: Path, exclusive: bool) -> int:
    import fcntl

    path = root / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        fcntl.flock(fd, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH) | fcntl.LOCK_NB)
    except BlockingIOError:
        holder = _holder(fd)
        os.close(fd)
        raise ReefError(f"{root}: in use by {holder}; wait for it to finish (its lock, "
                        f"{path.name}, goes when it exits)") from None
    except BaseException:
        os.close(fd)
        raise
    if exclusive:
        os.ftruncate(fd, 0)
        os.write(fd, json.dumps({"pid": os.getpid(), "command": _command(),
                                 "since": time.strftime("%Y-%m-%d %H:%M:%S")}).encode())
    return fd


def _release(key: str, fd: int | None, exclusive: bool) -> None:
    if fd is None:
        return
    import fcntl

    _HELD.pop(key, None)
    try:
        if exclusive:
            os.ftruncate(fd, 0)  # a reader after it is not named as this command
        fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def fresh_folder(root: Path) -> bool:
    """A folder holding nothing but reefcli's own lock and temporary files: a workspace a
    run was beginning when it was killed, not somebody else's folder."""
    return all(p.name == LOCK_FILE or _leftover(p.name) for p in Path(root).iterdir())


def _leftover(name: str) -> bool:
    return name.startswith(".") and (".tmp" in name or ".old." in name)


def remove_leftovers(root: Path) -> list[Path]:
    """Remove the temporary files and folders of interrupted writes in the workspace's
    folders (put back an old copy set aside for a replacement that never came)."""
    removed = []
    for sub in SCANNED:
        folder = root / sub
        if not folder.is_dir():
            continue
        for entry in sorted(folder.iterdir()):
            name = entry.name
            if not _leftover(name):
                continue
            if ".old." in name and ".tmp" not in name:
                # .<name>.old.<pid>: the old copy moved aside for its replacement; killed
                # before the replacement was moved in, it is still the one there is.
                original = folder / name[1:name.index(".old.")]
                if not original.exists() and not original.is_symlink():
                    os.replace(entry, original)
                    continue
            if entry.is_dir() and not entry.is_symlink():
                shutil.rmtree(entry, ignore_errors=True)
            else:
                entry.unlink(missing_ok=True)
            removed.append(entry)
    return removed


def _holder(fd: int) -> str:
    try:
        os.lseek(fd, 0, os.SEEK_SET)
        info = json.loads(os.read(fd, 4096).decode() or "{}")
    except (OSError, ValueError):
        info = {}
    if not info:
        return "another reefcli command (reading it)"
    return f"`{info.get('command', 'reefcli')}` (pid {info.get('pid')}, since {info.get('since')})"


def _command() -> str:
    """What the holder is called: ``reefcli build`` (also run as ``python -m reefcli``), or
    a script's name and its first argument."""
    prog = os.path.basename(sys.argv[0]) if sys.argv and sys.argv[0] else "reefcli"
    if prog == "__main__.py":
        prog = "reefcli"
    args = [prog, *sys.argv[1:2]]
    return " ".join(a for a in args if a and not a.startswith("-")) or "reefcli"
