"""Every output of every stage, byte for byte.

A small reef is built through the whole pipeline (terrain, simulate, decode, bake, render,
sheet, package as a folder and as a usdz). The sha256 of every file it writes must equal the
digests in tests/data/output_digests.json, so a restructuring that changes any output fails
here, naming the files. manifest.json is compared without what varies from run to run: its
start and end times, durations and rates (keys ending in ``_s``), the folder it ran in and
the checkout's (the bundled grammars are recorded by their paths).

A change that is meant to change outputs records new digests::

    REEFCLI_RECORD_DIGESTS=1 .venv/bin/python -m pytest tests/test_outputs.py

and says in its commit message why the outputs changed.
"""

from __future__ import annotations

import hashlib
import json
import os
from pathlib import Path

import numpy as np
import pytest

from tests.conftest import REPO, run_cli, write_depth

DIGESTS = Path(__file__).parent / "data" / "output_digests.json"
VOLATILE = ("started", "finished")


def _normalised_manifest(path: Path, root: Path) -> bytes:
    def clean(value):
        if isinstance(value, dict):
            return {k: clean(v) for k, v in value.items()
                    if k not in VOLATILE and not k.endswith("_s")}
        if isinstance(value, list):
            return [clean(v) for v in value]
        if isinstance(value, str):  # where it ran: this build's folder and the checkout
            return value.replace(str(root), "<root>").replace(str(REPO), "<repo>")
        return value

    return json.dumps(clean(json.loads(path.read_text())), sort_keys=True).encode()


def digests(root: Path) -> dict[str, str]:
    out = {}
    for path in sorted(p for p in root.rglob("*") if p.is_file()):
        name = path.relative_to(root).as_posix()
        if "/cache/" in f"/{name}":  # the renderer's cache: not an output (see below)
            continue
        if path.name == ".reefcli.lock":  # the workspace's lock (reefcli/formats/lock.py)
            continue
        data = (_normalised_manifest(path, root) if path.name == "manifest.json"
                else path.read_bytes())
        out[name] = hashlib.sha256(data).hexdigest()
    return out


@pytest.fixture(scope="module")
def built(tmp_path_factory, gl_ctx) -> Path:
    from reefcli.pipeline import Reef, run_until
    from reefcli.report import Reporter
    from reefcli.terrain import generate

    root = tmp_path_factory.mktemp("outputs")
    exr = write_depth(root / "depth.exr", np.nan_to_num(generate("fringing", 64, 2.0, 3)), 2.0)
    ws = root / "reef"
    run_until(Reef(work=ws, depth=exr, site="fringing", steps=10, count=600, seed=2,
                   variants=3, jobs=2, plot=True), "bake", Reporter(quiet=True))
    run_cli("render", ws, "--view", "seabed-1", "--size", "160x90",
            "--out", root / "frames" / "seabed-1.png", "-q")
    run_cli("sheet", ws, "-o", root / "frames" / "species.png", "-q")
    run_cli("package", ws, "--out", root / "package", "-q")
    run_cli("package", ws, "--usdz", root / "reef.usdz", "-q")
    return root


def test_every_output_file_is_unchanged(built):
    found = digests(built)
    if os.environ.get("REEFCLI_RECORD_DIGESTS"):
        DIGESTS.write_text(json.dumps(found, indent=1, sort_keys=True) + "\n")
    expected = json.loads(DIGESTS.read_text())
    missing = sorted(set(expected) - set(found))
    extra = sorted(set(found) - set(expected))
    changed = sorted(k for k in set(found) & set(expected) if found[k] != expected[k])
    assert (missing, extra, changed) == ([], [], []), (
        f"missing: {missing}; new: {extra}; changed: {changed}")


def test_the_render_cache_changes_no_frame(built, tmp_path):
    """reefcli render keeps the renderer's geometry in WORK/cache/geometry; a frame drawn
    from the cache is the frame drawn without it, byte for byte."""
    work = built / "reef"
    cache = work / "cache" / "geometry"
    assert sorted(cache.glob("*.npz")), "render wrote no geometry cache"
    run_cli("render", work, "--view", "seabed-1", "--size", "160x90", "--out",
            tmp_path / "warm.png", "-q")
    assert (tmp_path / "warm.png").read_bytes() == (built / "frames" / "seabed-1.png").read_bytes()
