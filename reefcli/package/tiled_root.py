"""reef.usda of a tiled package: one payloaded prim per tile, with its extent.

    PACKAGE/reef.usda                       /Reef (assembly) > Tiles (group) > tJJJ_III
    PACKAGE/tiles/tJJJ_III/reef.usda        each tile's own package (reefcli/package/build.py)

Each tile prim is an Xform translated to the tile's corner, whose payload is the tile
package's /Reef, and whose ``extentsHint`` bounds the tile (its cells across, from the
deepest seabed to the tallest colony's base). A viewer that opens the stage with payloads
unloaded reads this small layer alone and can load the tiles it shows, by their extents.
"""

from __future__ import annotations

from pathlib import Path

from reefcli.io import sdf
from reefcli.package import layout
from reefcli.version import __version__

TILES = "tiles"
TILES_PRIM = f"{layout.REEF}/Tiles"
COLONY_HEADROOM_M = 10.0  # above the highest base: the tallest colony stands below this


def tile_package(package: Path, name: str) -> Path:
    return Path(package) / TILES / name


def tile_prim(name: str) -> str:
    return f"{TILES_PRIM}/{name}"


def write_tiled_root(package: Path, tiles: dict[str, dict], info: dict) -> Path:
    """``tiles``: name -> {"box": [x0, y0, x1, y1] map metres, "z": [low, high]}."""
    from pxr import Gf, Sdf, Vt

    path = Path(package) / layout.ROOT_LAYER
    tmp = path.with_name(".reef.tmp.usda")  # USD picks the format by the suffix
    if tmp.exists():
        tmp.unlink()
    layer = sdf.new_layer(tmp, "Reef", "reefcli tiled scene package: open this layer; each "
                          "tile's package is a payload under /Reef/Tiles, in tiles/")
    layer.customLayerData = {"reefcli:version": __version__, layout.PACKAGE_KEY: info}
    reef = sdf.prim(layer.pseudoRoot, "Reef", "Xform", kind="assembly")
    reef.documentation = "the reef, tile by tile: load a tile to see its seabed and population"
    group = sdf.prim(reef, "Tiles", "Xform", kind="group")
    with Sdf.ChangeBlock():
        for name in sorted(tiles):
            t = tiles[name]
            x0, y0, x1, y1 = t["box"]
            low, high = t["z"]
            spec = sdf.prim(group, name, "Xform")
            spec.payloadList.prependedItems.append(
                Sdf.Payload(f"./{TILES}/{name}/{layout.ROOT_LAYER}", Sdf.Path(layout.REEF)))
            sdf.attr(spec, "xformOp:translate", Sdf.ValueTypeNames.Double3,
                     Gf.Vec3d(float(x0), float(y0), 0.0))
            sdf.attr(spec, "xformOpOrder", Sdf.ValueTypeNames.TokenArray,
                     Vt.TokenArray(["xformOp:translate"]), uniform=True)
            sdf.api_schemas(spec, "GeomModelAPI")
            sdf.attr(spec, "extentsHint", Sdf.ValueTypeNames.Float3Array, Vt.Vec3fArray([
                Gf.Vec3f(0.0, 0.0, float(low)),
                Gf.Vec3f(float(x1 - x0), float(y1 - y0), float(high) + COLONY_HEADROOM_M)]))
            spec.SetInfo("customData", {"reefcli": {"individuals": int(t["individuals"])}})
    layer.Save()
    tmp.replace(path)
    return path
