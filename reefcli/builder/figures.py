"""The figures a build reports, read from the manifest (no stage output is loaded), and the
table that shows them."""

from __future__ import annotations

from reefcli.formats.manifest import Workspace

# "Potential" triangles: every individual's base mesh at the GPU fine level's finest
# tessellation (each triangle becomes POTENTIAL_LEVEL^2) and every tip at LOD 0, as a
# full-detail export would hold them (the paper's "potential triangles").
POTENTIAL_LEVEL = 8


def reef_figures(ws: Workspace) -> dict:
    stages = ws.manifest().get("stages", {})
    tiled = stages.get("simulate", {}).get("tiled")
    if tiled:
        return _tiled_figures(ws, stages, tiled)
    sim = stages.get("simulate", {}).get("stats", {})
    dec = stages.get("decode", {}).get("stats", {})
    bake = stages.get("bake", {}).get("stats", {})
    package = stages.get("package", {}).get("stats", {})
    per_species = dec.get("per_species", {})
    base = int(dec.get("base_triangles", 0))
    return {
        "individuals": {sid: v["count"] for sid, v in sim.get("per_species", {}).items()},
        "estimate": stages.get("simulate", {}).get("estimate"),
        "unique_meshes": {sid: v["variants"] for sid, v in per_species.items()},
        "triangles": {"base": base,
                      "potential": base * POTENTIAL_LEVEL ** 2
                      + int(bake.get("tip_triangles_lod0", 0)),
                      "tip_instances": int(bake.get("instances", 0))},
        "package_bytes": package.get("bytes"),
    }


def _tiled_figures(ws: Workspace, stages: dict, tiled: dict) -> dict:
    """The sums over a tiled build's tile workspaces."""
    out = {"individuals": {}, "estimate": stages["simulate"].get("estimate"),
           "unique_meshes": {}, "triangles": {"base": 0, "potential": 0, "tip_instances": 0},
           "package_bytes": None, "tiles": len(tiled.get("tiles", {}))}
    size = 0
    for name in sorted(tiled.get("tiles", {})):
        tile = Workspace(ws.root / "tiles" / name)
        if not tile.exists():
            continue
        got = reef_figures(tile)
        for key in ("individuals", "unique_meshes"):
            for sid, n in got[key].items():
                out[key][sid] = out[key].get(sid, 0) + n
        for key, n in got["triangles"].items():
            out["triangles"][key] += n
        size += got["package_bytes"] or 0
    out["package_bytes"] = size or None
    return out


def summary_table(data: dict):
    from rich.console import Group
    from rich.table import Table
    from rich.text import Text

    if data["nothing_changed"]:
        head = Text(f"nothing changed: {data['workspace']} is up to date "
                    f"({data['seconds']:.2f} s)")
    else:
        ran = [n for n, s in data["stages"].items() if s["ran"]]
        head = Text(f"built {data['workspace']} in {data['seconds']:.1f} s "
                    f"(ran {', '.join(ran)})")
    species = Table(box=None, pad_edge=False)
    for column in ("species", "individuals", "unique meshes"):
        species.add_column(column, justify="left" if column == "species" else "right")
    individuals, meshes = data["individuals"], data["unique_meshes"]
    for sid in sorted(individuals, key=lambda s: -individuals[s]):
        species.add_row(sid, f"{individuals[sid]:,}", f"{meshes.get(sid, 0):,}")
    species.add_row("all", f"{sum(individuals.values()):,}", f"{sum(meshes.values()):,}")
    stages = Table(box=None, pad_edge=False)
    for column in ("stage", "ran", "seconds", "species recomputed"):
        stages.add_column(column, justify="right" if column == "seconds" else "left")
    for name, s in data["stages"].items():
        redone = s.get("species")
        stages.add_row(name, "yes" if s["ran"] else "kept", f"{s['seconds']:.2f}",
                       "" if redone is None else (", ".join(redone) or "none"))
    tri = data["triangles"]
    size = data["package_bytes"]
    lines = [f"triangles: {tri['base']:,} base, {tri['potential']:,} potential "
             f"(base meshes at level {POTENTIAL_LEVEL}, {tri['tip_instances']:,} tips at "
             f"LOD 0)"]
    estimate = data.get("estimate")
    if estimate:
        lines.append(f"estimated before simulating: {estimate['final']:,} individuals "
                     f"(peak {estimate['peak']:,}, about "
                     f"{estimate['memory_bytes'] / 2**30:.1f} GiB)")
    if size is not None:
        lines.append(f"package {data['package']}: {size / 1e6:,.1f} MB")
    if data.get("thumbnails"):
        lines.append(f"thumbnails in {data['thumbnails']}")
    return Group(head, species, Text(""), stages, Text("\n".join(lines)))
