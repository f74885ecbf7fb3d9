"""`reefcli info`: a workspace's manifest, summarised."""

from __future__ import annotations

from pathlib import Path

from reefcli.errors import ReefError
from reefcli.formats.consistency import listed_paths, mismatches, rerun
from reefcli.formats.manifest import Workspace


def describe(root: Path) -> tuple[dict, str]:
    """The manifest, with ``mismatches`` added (stage -> the files that are not what it
    recorded: path, problem, the command to rerun; reefcli/formats/consistency.py), and its
    summary. Unlike the stages, info reports a mismatch and goes on: it is how one looks."""
    ws = Workspace(root)
    if not ws.exists():
        raise ReefError(f"{root}: not a reefcli workspace (no manifest.json)")
    data = ws.manifest()
    lines = [f"workspace {root} (reefcli {data.get('tool', {}).get('version', '?')})",
             f"root layer: {ws.root_layer}"]
    found = {}
    for name, entry in data.get("stages", {}).items():
        stats = entry.get("stats", {})
        figures = ", ".join(f"{k} {v:,}" if isinstance(v, int) else f"{k} {v}"
                            for k, v in stats.items() if isinstance(v, int | str))
        total = entry.get("timings", {}).get("total_s", 0)
        took = f"{total:.1f} s" if isinstance(total, int | float) else "? s"
        lines.append(f"- {name}: finished {entry.get('finished')}, seed {entry.get('seed')}, "
                     f"{took}; {figures}")
        missing = [p for p in listed_paths(entry.get("outputs", {}))
                   if not ws.path(p).exists()]
        if missing:
            lines.append(f"  missing outputs: {', '.join(missing)}")
        stale = mismatches(ws.root, name, entry)
        if stale:
            found[name] = [m.as_dict() for m in stale]
        changed = [m for m in stale if m.problem != "missing"]  # those are listed above
        if changed:
            verb = "does" if len(changed) == 1 else "do"
            lines.append(f"  stale: {', '.join(f'{m.path} ({m.problem})' for m in changed)} "
                         f"{verb} not match the manifest; re-run `{rerun(name)}`")
    return {**data, "mismatches": found}, "\n".join(lines)
