"""What a build was asked for, kept in the workspace's manifest (its ``build`` entry), so a
later tool can build the same reef again with one input changed: the preview's ``--watch``
rebuilds an edited species with the settings of the build that made the workspace.

    record_args(work, args)                 # by the build, after it ran
    args = recorded_args(work, species=...) # the same build, these fields replaced
    simulation_stale(args)                  # would that build simulate again?
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.formats.manifest import Workspace

# Fields that say where to write or how hard to work, not what reef to build.
_NOT_RECORDED = ("out", "jobs", "force", "until", "scheduler")
_PATHS = ("depth", "species", "grammars", "package", "usdz", "initial")


def record_args(work: Path, args) -> None:
    fields = {f.name: getattr(args, f.name) for f in dataclasses.fields(args)
              if f.name not in _NOT_RECORDED}
    for name in _PATHS:
        if fields.get(name) is not None:
            fields[name] = str(Path(fields[name]).resolve())
    if fields.get("region") is not None:
        fields["region"] = list(fields["region"])
    ws = Workspace(work)
    fields = json.loads(json.dumps(fields))
    if ws.manifest().get("build") != fields:  # a build with nothing to do writes nothing
        ws.set_entry("build", fields)


def recorded_args(work: Path, **changes):
    """The BuildArgs of the build that made ``work``, with ``changes``."""
    from reefcli.builder.run import BuildArgs

    entry = Workspace(work).manifest().get("build")
    if not isinstance(entry, dict):
        raise ReefError(f"{work}: no build recorded in its manifest (this workspace was made "
                        f"stage by stage); run `reefcli build --out {work}` once")
    known = {f.name for f in dataclasses.fields(BuildArgs)}
    values = {k: v for k, v in entry.items() if k in known}
    for name in _PATHS:
        if values.get(name) is not None:
            values[name] = Path(values[name])
    if values.get("region") is not None:
        values["region"] = tuple(values["region"])
    values.update(changes)
    return BuildArgs(out=Path(work), **values)


def simulation_stale(args) -> bool:
    """Whether a build with ``args`` would simulate again (an ecology edit, a new terrain
    or seed), by the build's own key."""
    from reefcli.builder.run import _simulate_args
    from reefcli.simulate.args import fingerprint

    work = Path(args.out)
    entry = Workspace(work).manifest().get("stages", {}).get("simulate") or {}
    return entry.get("build_key") != fingerprint(_simulate_args(args, work))
