"""One writer at a time per workspace: `WORK/.reefcli.lock`, an advisory lock (flock) that
the kernel releases when its process exits, however it exits (SIGKILL included).

A command that writes the workspace (simulate, decode, bake, animate, thumbnails, build)
holds it exclusively; one that only reads it (render, sheet, package) holds it shared, so
readers run side by side and never see a half-written stage. A second command finds it
taken and stops at once with the holder's name (exit 2) rather than mixing its files with
the other's. Nested uses in one process (build runs the stages) share the first one.

Holding it exclusively also means no other reefcli is writing here, so the temporary files
a killed run left behind (``.<name>.*.tmp*``, ``.<name>.old.*``) are removed then.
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
SCANNED = (".", "layers", "bake", "bake/maps", "thumbnails", "cache/geometry", "screenshots")


@contextlib.contextmanager
def workspace_lock(root: str | Path, exclusive: bool = True) -> Iterator[None]:
    import fcntl

    root = Path(root).absolute()
    workspace = (root / "manifest.json").is_file()
    foreign = root.is_dir() and not workspace and any(
        p.name != LOCK_FILE for p in root.iterdir())
    if not root.is_dir() or foreign:
        # No workspace yet (the command makes it once its inputs are valid, and a bad input
        # leaves the disk untouched; or it names the missing one), or a folder of someone
        # else's that the command refuses: nothing of reefcli's to lock.
        yield
        return
    key = str(root.resolve())
    if key in _HELD:
        _HELD[key] += 1
        try:
            yield
        finally:
            _HELD[key] -= 1
        return
    path = root / LOCK_FILE
    fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
    try:
        try:
            fcntl.flock(fd, (fcntl.LOCK_EX if exclusive else fcntl.LOCK_SH) | fcntl.LOCK_NB)
        except BlockingIOError:
            raise ReefError(f"{root}: in use by {_holder(fd)}; wait for it to finish (its "
                            f"lock, {path.name}, goes when it exits)") from None
        if exclusive:
            os.ftruncate(fd, 0)
            os.write(fd, json.dumps({"pid": os.getpid(), "command": _command(),
                                     "since": time.strftime("%Y-%m-%d %H:%M:%S")}).encode())
            if workspace:
                remove_leftovers(root)
        _HELD[key] = 1
        try:
            yield
        finally:
            del _HELD[key]
            if exclusive:
                os.ftruncate(fd, 0)  # a reader after it is not named as this command
            fcntl.flock(fd, fcntl.LOCK_UN)
    finally:
        os.close(fd)


def remove_leftovers(root: Path) -> list[Path]:
    """The temporary files and folders of interrupted writes in the workspace's folders."""
    removed = []
    for sub in SCANNED:
        folder = root / sub
        if not folder.is_dir():
            continue
        for entry in folder.iterdir():
            name = entry.name
            if name.startswith(".") and (".tmp" in name or ".old." in name):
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
    args = [os.path.basename(sys.argv[0]) if sys.argv else "reefcli", *sys.argv[1:3]]
    return " ".join(a for a in args if a) or "reefcli"
