"""Input files and output folders checked by name before anything is read or written: a
directory, device or FIFO given as a file, a file too large to be what it claims, or an
output whose folder would have to be made inside an existing file."""

from __future__ import annotations

import os
import stat
from pathlib import Path

from reefcli.errors import ReefError


def regular_file(path: str | os.PathLike, max_bytes: int | None = None) -> int:
    """The size of ``path``, a regular file (symlinks followed) of at most ``max_bytes``."""
    path = Path(path)
    try:
        info = path.stat()
    except FileNotFoundError:
        raise ReefError(f"{path}: no such file") from None
    except OSError as exc:
        raise ReefError(f"{path}: cannot read ({exc.strerror or exc})") from None
    mode = info.st_mode
    if not stat.S_ISREG(mode):
        kind = ("a folder" if stat.S_ISDIR(mode) else "a FIFO" if stat.S_ISFIFO(mode)
                else "a device" if stat.S_ISCHR(mode) or stat.S_ISBLK(mode) else "not a file")
        raise ReefError(f"{path}: is {kind}; expected a regular file")
    if max_bytes is not None and info.st_size > max_bytes:
        raise ReefError(f"{path}: {info.st_size / 2**20:,.1f} MB; expected a file of at most "
                        f"{max_bytes / 2**20:,.0f} MB")
    return info.st_size


def check_parents(target: str | os.PathLike) -> None:
    """The folders above ``target`` exist or can be made: none of them is a file."""
    for parent in Path(target).absolute().parents:
        if parent.exists():
            if not parent.is_dir():
                raise ReefError(f"{target}: {parent} is a file, not a folder")
            return
