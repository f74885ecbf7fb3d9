"""The workspace folder and its manifest.json (schema: docs/workspace.md).

Layout::

    WORK/
      reef.usda            root layer: /Reef, upAxis Z, metres; sublayers every stage's layer
      manifest.json        what ran, on which inputs (content hashes), with which parameters
      layers/<stage>.usdc  one layer per stage
      inputs/              copies of the inputs later stages read (species, site)
      ...                  stage outputs (population.csv, environment.exr, plots/...)
"""

from __future__ import annotations

import datetime as _dt
import json
import shutil
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.formats import consistency
from reefcli.io import atomic
from reefcli.io.hashing import sha256_cached
from reefcli.version import __version__

MANIFEST_SCHEMA = "reefcli.manifest/1"
# The order data flows in. The stages with USD layers (simulate, decode, bake, animate) are
# sublayered in it, strongest last: a later stage's opinions (decoded prototypes) override an
# earlier one's. terrain (the depth map a build made), thumbnails and package write no layer;
# the last two both read the baked reef, so recording one leaves the other standing.
STAGE_ORDER = ("terrain", "simulate", "decode", "bake", "animate", "thumbnails", "package")
LEAF_STAGES = ("thumbnails", "package")


def now_iso() -> str:
    return _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")


def file_record(path: Path, root: Path | None = None) -> dict:
    """A manifest record of a file: its path (relative to ``root`` when inside it) and hash."""
    path = Path(path).resolve()
    shown = str(path)
    if root is not None:
        try:
            shown = str(path.relative_to(Path(root).resolve()))
        except ValueError:
            pass
    return {"path": shown, "sha256": sha256_cached(path), "bytes": path.stat().st_size}


class Workspace:
    def __init__(self, root: str | Path):
        self.root = Path(root)

    # -- paths ------------------------------------------------------------------------------
    @property
    def manifest_path(self) -> Path:
        return self.root / "manifest.json"

    @property
    def root_layer(self) -> Path:
        return self.root / "reef.usda"

    def layer_path(self, stage: str) -> Path:
        return self.root / "layers" / f"{stage}.usdc"

    def path(self, *parts: str) -> Path:
        return self.root.joinpath(*parts)

    def rel(self, path: Path) -> str:
        return str(Path(path).resolve().relative_to(self.root.resolve()))

    # -- manifest ---------------------------------------------------------------------------
    def exists(self) -> bool:
        return self.manifest_path.is_file()

    def manifest(self) -> dict:
        if not self.manifest_path.is_file():
            return {"schema": MANIFEST_SCHEMA, "tool": {"name": "reefcli",
                                                        "version": __version__}, "stages": {}}
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError) as exc:  # not JSON, not UTF-8, too deep
            raise ReefError(f"{self.manifest_path}: unreadable manifest ({exc}); the "
                            f"workspace is damaged: re-run simulate into a new "
                            f"workspace") from None
        if not isinstance(data, dict) or not isinstance(data.get("stages", {}), dict):
            raise ReefError(f"{self.manifest_path}: not a reefcli manifest (expected a JSON "
                            f"object with a \"stages\" object); the workspace is damaged: "
                            f"re-run simulate into a new workspace")
        if data.get("schema") != MANIFEST_SCHEMA:
            raise ReefError(f"{self.manifest_path}: schema {data.get('schema')!r} is not "
                            f"{MANIFEST_SCHEMA!r}; re-run simulate into a new workspace")
        problem = _shape_problem(data)
        if problem:
            raise ReefError(f"{self.manifest_path}: not a reefcli manifest ({problem}); the "
                            f"workspace is damaged: re-run the stage, or simulate into a new "
                            f"workspace")
        return data

    def require(self, stage: str) -> dict:
        """The manifest entry of ``stage``, or a clear error when it has not run here or
        its files are not the ones it recorded (reefcli/formats/consistency.py): every
        command reads an upstream stage through here, so none reads a file the manifest
        does not describe."""
        if not self.root.is_dir():
            raise ReefError(f"{self.root}: no such workspace folder")
        stages = self.manifest().get("stages", {})
        entry = stages.get(stage)
        tiled = isinstance(stages.get("simulate"), dict) and "tiled" in stages["simulate"]
        if tiled:
            raise ReefError(f"{self.root}: a tiled workspace, whose tiles are workspaces of "
                            f"their own: give one of them, {self.root}/tiles/<tile> "
                            f"(`reefcli render` and `reefcli preview` draw the whole reef; "
                            f"docs/cluster.md)")
        if entry is None:
            raise ReefError(f"{self.root}: stage {stage!r} has not run in this workspace "
                            f"(run `reefcli {stage}` first)")
        found = consistency.mismatches(self.root, stage, entry)
        if found:
            raise ReefError(consistency.describe(self.root, found))
        return entry

    def record(self, stage: str, entry: dict) -> None:
        """Store a stage's entry. The entries of the stages downstream of it move to
        ``previous``: their inputs changed, so they no longer describe this reef, but their
        files are still on disk and say what those stages made last time (what a build may
        keep of them: a species whose own inputs did not change)."""
        data = self.manifest()
        data["tool"] = {"name": "reefcli", "version": __version__}
        stages = data.setdefault("stages", {})
        previous = data.setdefault("previous", {})
        previous.pop(stage, None)
        for other in list(stages):
            if _stage_rank(other) > _stage_rank(stage) and not (
                    stage in LEAF_STAGES and other in LEAF_STAGES):
                previous[other] = stages.pop(other)
        # The files as they lie now, all written: what require() later checks them against.
        entry = {**entry, "hashes": consistency.output_hashes(self.root,
                                                             entry.get("outputs", {}))}
        stages[stage] = entry
        data["stages"] = {k: stages[k] for k in sorted(stages, key=_stage_rank)}
        data["previous"] = {k: previous[k] for k in sorted(previous, key=_stage_rank)}
        atomic.write_text(self.manifest_path, json.dumps(data, indent=2, sort_keys=False) + "\n")

    def annotate(self, stage: str, **fields) -> None:
        """Add fields to the current entry of ``stage`` (what a build records beside it)."""
        data = self.manifest()
        data["stages"][stage].update(fields)
        atomic.write_text(self.manifest_path, json.dumps(data, indent=2, sort_keys=False) + "\n")

    def set_entry(self, key: str, value) -> None:
        """A top-level entry of the manifest beside ``stages`` (the build's settings)."""
        data = self.manifest()
        data[key] = value
        atomic.write_text(self.manifest_path, json.dumps(data, indent=2, sort_keys=False) + "\n")

    def last_entry(self, stage: str) -> dict | None:
        """The stage's entry, or the one it had before an upstream stage ran again."""
        data = self.manifest()
        return data.get("stages", {}).get(stage) or data.get("previous", {}).get(stage)

    def species_source(self, sid: str) -> Path:
        """The species file to name in a message about species ``sid``: the one the user
        edits (simulate's recorded input) while it still matches the workspace's copy line
        for line, else the copy the stages read."""
        copy = self.path("inputs", "species", f"{sid}.yaml")
        try:
            record = self.manifest()["stages"]["simulate"]["inputs"]["species"][sid]
            original = Path(record["path"])
            if original.is_file() and sha256_cached(original) == sha256_cached(copy):
                return original
        except (KeyError, TypeError, OSError, ReefError):
            pass
        return copy

    def copy_input(self, source: Path, *dest: str) -> Path:
        target = self.path("inputs", *dest)
        with atomic.atomic_path(target) as tmp:
            shutil.copyfile(source, tmp)
        return target


# The types every reader of a stage entry relies on (the values are checked where read).
_ENTRY_FIELDS = {"inputs": dict, "parameters": dict, "outputs": dict, "stats": dict,
                 "timings": dict, "hashes": dict, "started": str, "finished": str,
                 "tool_version": str}


def _shape_problem(data: dict) -> str | None:
    """What makes a parsed manifest other than reefcli writes it, or None."""
    tool = data.get("tool", {})
    if not isinstance(tool, dict) or not isinstance(tool.get("version", ""), str):
        return "tool: expected {\"name\": ..., \"version\": text}"
    for group in ("stages", "previous"):
        stages = data.get(group, {})
        if not isinstance(stages, dict):
            return f"{group}: expected an object of stages"
        for name, entry in stages.items():
            if not isinstance(entry, dict):
                return f"{group}.{name}: expected an object"
            for key, kind in _ENTRY_FIELDS.items():
                if key in entry and not isinstance(entry[key], kind):
                    return (f"{group}.{name}.{key}: expected "
                            f"{'an object' if kind is dict else 'text'}")
            seed = entry.get("seed", 0)
            if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed < 2**63:
                return f"{group}.{name}.seed: expected a whole number in 0..2^63-1"
    return None


def check_out_dir(out: Path) -> Workspace:
    """The workspace at ``out``: a folder that is missing, empty or a workspace already."""
    from reefcli.formats.lock import fresh_folder
    from reefcli.io.files import check_parents

    ws = Workspace(out)
    check_parents(out)
    if out.exists() and not out.is_dir():
        raise ReefError(f"--out: {out} exists and is not a folder")
    if out.is_dir() and not ws.exists() and not fresh_folder(out):
        raise ReefError(f"--out: {out} is a non-empty folder that is not a reefcli workspace "
                        f"(no manifest.json); refusing to write into it")
    if ws.exists():
        ws.manifest()  # an unreadable manifest fails here, before anything is overwritten
    return ws


def _stage_rank(name: str) -> int:
    return STAGE_ORDER.index(name) if name in STAGE_ORDER else len(STAGE_ORDER)
