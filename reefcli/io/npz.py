"""Plain-array .npz files (no pickles) that are the same bytes for the same arrays.

One writer for population.npz, decode.npz and the bake's archives. It fixes each member's
zip timestamp itself rather than trusting np.savez to (older numpy stamped the time of day,
so two runs on the same inputs wrote different bytes and different manifest hashes). Members
are stored uncompressed: later stages load these files often, and zlib took seconds.
"""

from __future__ import annotations

import contextlib
import zipfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.atomic import atomic_path


def write_npz(path: Path, arrays: dict[str, np.ndarray]) -> None:
    """Write ``arrays`` atomically, members in the dict's order with a fixed timestamp."""
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED) as zf:
        for key, value in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            with zf.open(info, "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.ascontiguousarray(value), allow_pickle=False)


@contextlib.contextmanager
def damaged_as(path: Path, stage: str | None = None) -> Iterator[None]:
    """Reading ``path``: a missing, truncated or foreign file (a kill mid-write, a hand
    edit) is named as damaged, with the stage that writes it, instead of numpy's or
    zipfile's error."""
    rerun = f"; re-run `reefcli {stage}`" if stage else ""
    try:
        yield
    except FileNotFoundError:
        raise ReefError(f"{path}: missing{rerun}") from None
    except (zipfile.BadZipFile, EOFError, OSError, ValueError, KeyError) as exc:
        what = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise ReefError(f"{path}: damaged or not a reefcli file ({what}){rerun}") from None


def read_npz(path: Path, stage: str | None = None) -> dict[str, np.ndarray]:
    """Every array of the file, loaded (no pickles)."""
    with damaged_as(path, stage), np.load(path, allow_pickle=False) as f:
        return {k: f[k] for k in f.files}
