"""Content hashes recorded in the manifest, so later stages can tell when an input changed."""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path


def sha256_file(path: str | Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(1 << 20), b""):
            digest.update(chunk)
    return digest.hexdigest()


# file version -> its sha256, for this process (sha256_cached). A version is the file's
# device, inode, size and modification and change times in nanoseconds: an edit in place
# changes the times, an atomic write renames a new inode into place, and no user command can
# set a change time back, so a stale hit would need a same-size rewrite in the same clock tick.
_KNOWN: dict[tuple[int, ...], str] = {}
_KNOWN_MAX = 100_000  # versions remembered before the table starts over (bounds its memory)


def sha256_cached(path: str | Path) -> str:
    """``sha256_file``, read once per version of a file in this process: a command (or a
    build running many) that checks the same upstream files several times hashes them once."""
    stamp = _version(path)
    digest = _KNOWN.get(stamp)
    if digest is None:
        digest = sha256_file(path)
        if _version(path) == stamp:  # not remembered if it changed while being read
            if len(_KNOWN) >= _KNOWN_MAX:
                _KNOWN.clear()
            _KNOWN[stamp] = digest
    return digest


def _version(path: str | Path) -> tuple[int, ...]:
    st = os.stat(path)
    return st.st_dev, st.st_ino, st.st_size, st.st_mtime_ns, st.st_ctime_ns


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def sha256_json(value) -> str:
    """The hash of a JSON value in one canonical form (sorted keys, no spaces), so the same
    settings always give the same fingerprint."""
    return sha256_bytes(json.dumps(value, sort_keys=True, separators=(",", ":"),
                                   default=str).encode("utf-8"))
