"""Do a workspace's files still match manifest.json?

A stage writes its files first and its manifest entry last, and nothing makes the two one
transaction: a run killed in between (a simulate over a decoded workspace), two writers
racing, or a hand edit leave files that the entry does not describe (a new population.npz
under the old decode and bake entries, a truncated layer). A later stage reading them would
crash deep inside (an IndexError in bake) or, worse, succeed on the wrong data.

So ``Workspace.record`` stores beside a stage's ``outputs`` the size and sha256 of every file
they list (``hashes``: relative path -> {"sha256", "bytes"}), hashed as they lie on disk when
the stage finishes, and ``Workspace.require(stage)``, which every command calls for each
stage it reads, checks them: a file that is missing, of another size or of other content is
refused with the file, the stage and the command that rewrites it. Sizes are compared first
(free); the hashes use ``sha256_cached``, so a command, or a build running many, reads each
file once. ``reefcli info`` reports the same per stage without failing.

Two kinds of listed file are not recorded: the copies under ``inputs/`` (the species and
site files that later stages read: they are meant to be edited, and the build refreshes them;
decode and bake record the hashes of the copies they read and compare those themselves), and
``plots/`` (pictures for people; no stage reads them). An entry without ``hashes`` (written
before this check existed) is not checked.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from reefcli.io.hashing import sha256_cached

NOT_RECORDED = ("inputs/", "plots/")
# The stages that have no command of their own are recorded (and rerun) by `reefcli build`.
_COMMANDS = {"terrain": "build", "thumbnails": "build", "package": "build"}


def rerun(stage: str) -> str:
    """The command that writes ``stage``'s files again."""
    return f"reefcli {_COMMANDS.get(stage, stage)}"


def listed_paths(outputs) -> list[str]:
    """Every path in a stage's ``outputs`` (strings, nested in objects and lists), in order."""
    if isinstance(outputs, str):
        return [outputs]
    if isinstance(outputs, dict):
        return [p for v in outputs.values() for p in listed_paths(v)]
    if isinstance(outputs, list):
        return [p for v in outputs for p in listed_paths(v)]
    return []


def output_hashes(root: Path, outputs) -> dict[str, dict]:
    """What ``record`` stores: the size and hash of every file ``outputs`` lists inside
    ``root`` (a relative path), but those under NOT_RECORDED. A listed path that is not a
    file (a package folder elsewhere) is left out."""
    root = Path(root).resolve()
    found = {}
    for rel in listed_paths(outputs):
        if Path(rel).is_absolute() or rel.startswith(NOT_RECORDED) or rel in found:
            continue
        path = root / rel
        if path.is_file() and path.resolve().is_relative_to(root):
            found[rel] = {"sha256": sha256_cached(path), "bytes": path.stat().st_size}
    return found


@dataclass(frozen=True)
class Mismatch:
    stage: str
    path: str  # relative to the workspace, as recorded
    problem: str  # "missing", "67,692 bytes, recorded 135,384", "other content"

    def as_dict(self) -> dict:
        return {"path": self.path, "problem": self.problem, "rerun": rerun(self.stage)}


def mismatches(root: Path, stage: str, entry: dict, sha256=sha256_cached) -> list[Mismatch]:
    """The files of ``stage``'s entry that are not what it recorded, in the entry's order.
    ``sha256`` hashes a file (the build passes its own cache, kept between builds)."""
    recorded = entry.get("hashes") if isinstance(entry, dict) else None
    if not isinstance(recorded, dict):
        return []  # an entry from before the check, or none: nothing to compare
    root = Path(root).resolve()
    found = []
    for rel, record in recorded.items():
        problem = _problem(root, rel, record, sha256)
        if problem is not None:
            found.append(Mismatch(stage, rel, problem))
    return found


def _problem(root: Path, rel: str, record, sha256) -> str | None:
    if not (isinstance(record, dict) and isinstance(record.get("sha256"), str)
            and isinstance(record.get("bytes"), int)):
        return "its record in manifest.json is damaged"
    path = root / rel
    if not path.resolve().is_relative_to(root):
        return "recorded outside the workspace"
    try:
        size = path.stat().st_size
    except FileNotFoundError:
        return "missing"
    except OSError as exc:
        return f"unreadable: {exc.strerror or exc}"
    if not path.is_file():
        return "not a file"
    if size != record["bytes"]:
        return f"{size:,} bytes, recorded {record['bytes']:,}"
    try:
        digest = sha256(path)
    except OSError as exc:
        return f"unreadable: {exc.strerror or exc}"
    return None if digest == record["sha256"] else "same size, other content"


def describe(root: Path, found: list[Mismatch]) -> str:
    """One line for a command that stops: the first file in full, the others by name, why,
    and the command that writes them again."""
    first, others = found[0], found[1:]
    also = f", and neither do {', '.join(m.path for m in others)}; they" if others else "; it"
    return (f"{Path(root) / first.path}: does not match what manifest.json recorded for "
            f"stage {first.stage} ({first.problem}){also} changed after that stage ran (a "
            f"run killed before it recorded itself, or an edit): re-run "
            f"`{rerun(first.stage)}`")
