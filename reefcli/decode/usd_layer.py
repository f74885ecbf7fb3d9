"""The decode stage's USD layer: every species' prototype variants (base mesh, control
chains, tip anchors) and each individual's prototype index and scale.

It is sublayered above the simulate layer, so it overrides the instancers' ``prototypes``,
``protoIndices`` and ``scales`` and leaves positions, ids and primvars to simulate.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reefcli.formats.decoded import variant_slice
from reefcli.formats.root_layer import ROOT_PRIM, new_layer_stage
from reefcli.io.atomic import atomic_path
from reefcli.io.sdf import attr as _attr
from reefcli.species.schema import Species


def _templates(color, tip_kinds: list[str]):
    """An anonymous layer holding one prototype of each prim kind (/mesh, /controls, /tips)
    with every attribute spec and its metadata: what each variant's prims are made of
    (``_plan``), written once."""
    from pxr import Sdf, Vt

    types = Sdf.ValueTypeNames
    layer = Sdf.Layer.CreateAnonymous()
    mesh = Sdf.CreatePrimInLayer(layer, "/mesh")
    mesh.specifier, mesh.typeName = Sdf.SpecifierDef, "Mesh"
    _attr(mesh, "points", types.Point3fArray, Vt.Vec3fArray())
    _attr(mesh, "faceVertexCounts", types.IntArray, Vt.IntArray())
    _attr(mesh, "faceVertexIndices", types.IntArray, Vt.IntArray())
    _attr(mesh, "normals", types.Normal3fArray, Vt.Vec3fArray(), interpolation="vertex")
    _attr(mesh, "subdivisionScheme", types.Token, "none", uniform=True)
    _attr(mesh, "extent", types.Float3Array, Vt.Vec3fArray())
    _attr(mesh, "primvars:displayColor", types.Color3fArray, Vt.Vec3fArray([color]),
          interpolation="constant")
    _attr(mesh, "primvars:st", types.TexCoord2fArray, Vt.Vec2fArray(),
          interpolation="faceVarying")
    curves = Sdf.CreatePrimInLayer(layer, "/controls")
    curves.specifier, curves.typeName = Sdf.SpecifierDef, "BasisCurves"
    _attr(curves, "type", types.Token, "linear", uniform=True)
    _attr(curves, "points", types.Point3fArray, Vt.Vec3fArray())
    _attr(curves, "curveVertexCounts", types.IntArray, Vt.IntArray())
    _attr(curves, "widths", types.FloatArray, Vt.FloatArray([0.002]), interpolation="constant")
    _attr(curves, "primvars:chainKind", types.IntArray, Vt.IntArray(), interpolation="uniform")
    _attr(curves, "purpose", types.Token, "guide", uniform=True)
    tips = Sdf.CreatePrimInLayer(layer, "/tips")
    tips.specifier, tips.typeName = Sdf.SpecifierDef, "Points"
    _attr(tips, "points", types.Point3fArray, Vt.Vec3fArray())
    _attr(tips, "normals", types.Normal3fArray, Vt.Vec3fArray(), interpolation="vertex")
    _attr(tips, "widths", types.FloatArray, Vt.FloatArray(), interpolation="vertex")
    _attr(tips, "primvars:tipKind", types.IntArray, Vt.IntArray(), interpolation="vertex")
    # read back with GetCustomDataByKey("reefcli:tipKinds")
    tips.customData = {"reefcli": {"tipKinds": ", ".join(tip_kinds)}}
    _attr(tips, "purpose", types.Token, "guide", uniform=True)
    return layer


def _plan(templates) -> dict:
    """kind -> (prim type, [(field, value)], [(attribute, value type, variability,
    [(field, value)])]): the templates read once, so that each variant's prims are authored
    field by field in one fixed order. (Sdf.CopySpec would be one call per prim, but it
    orders a spec's fields by where their names lie in memory, and the crate file keeps
    that order: the same layer came out as other bytes in about one process of three.)"""
    made = ("custom", "typeName", "variability")  # by the AttributeSpec constructor
    plan = {}
    for kind in ("mesh", "controls", "tips"):
        src = templates.GetPrimAtPath(f"/{kind}")
        meta = [(key, src.GetInfo(key)) for key in sorted(src.ListInfoKeys())
                if key not in ("specifier", "typeName")]
        attrs = [(a.name, a.typeName, a.variability,
                  [(key, a.GetInfo(key)) for key in sorted(a.ListInfoKeys()) if key not in made])
                 for a in src.attributes]
        plan[kind] = (src.typeName, meta, attrs)
    return plan


def _author(parent, kind: str, plan: dict):
    """A new ``kind`` prim under ``parent``, with the plan's attributes and metadata."""
    from pxr import Sdf

    type_name, meta, attrs = plan[kind]
    spec = Sdf.PrimSpec(parent, kind, Sdf.SpecifierDef, type_name)
    for key, value in meta:
        spec.SetInfo(key, value)
    for name, value_type, variability, fields in attrs:
        attr = Sdf.AttributeSpec(spec, name, value_type, variability)
        for key, value in fields:
            attr.SetInfo(key, value)
    return spec


def _set(layer, prim: str, values: dict) -> None:
    for name, value in values.items():
        layer.GetAttributeAtPath(f"{prim}.{name}").default = value


def _variant(layer, path: str, arrays: dict, v: int, plan: dict) -> None:
    """One prototype, authored straight into the layer with the Sdf API (thousands of
    variants go in per decode; the UsdGeom schema calls cost several times more)."""
    from pxr import Sdf, Vt

    root = Sdf.CreatePrimInLayer(layer, path)
    root.specifier, root.typeName = Sdf.SpecifierDef, "Xform"
    ps, ts = variant_slice(arrays, v, "point"), variant_slice(arrays, v, "triangle")
    points = np.ascontiguousarray(arrays["points"][ps])
    tris = arrays["triangles"][ts]
    _author(root, "mesh", plan)
    _set(layer, f"{path}/mesh", {
        "points": Vt.Vec3fArray.FromNumpy(points),
        "faceVertexCounts": Vt.IntArray.FromNumpy(np.full(len(tris), 3, np.int32)),
        "faceVertexIndices": Vt.IntArray.FromNumpy(
            np.ascontiguousarray(tris.reshape(-1), dtype=np.int32)),
        "normals": Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(arrays["normals"][ps])),
        "extent": Vt.Vec3fArray.FromNumpy(np.stack([points.min(0), points.max(0)])),
        "primvars:st": Vt.Vec2fArray.FromNumpy(
            np.ascontiguousarray(arrays["uv"][ts].reshape(-1, 2)))})

    c0, c1 = np.searchsorted(arrays["chain_variant"], [v, v + 1])  # chains are by variant
    if c1 > c0:
        off = arrays["chain_offsets"]
        _author(root, "controls", plan)
        _set(layer, f"{path}/controls", {
            "points": Vt.Vec3fArray.FromNumpy(
                np.ascontiguousarray(arrays["chain_points"][off[c0]:off[c1]])),
            "curveVertexCounts": Vt.IntArray.FromNumpy(
                np.diff(off[c0:c1 + 1]).astype(np.int32)),
            "primvars:chainKind": Vt.IntArray.FromNumpy(
                arrays["chain_kind"][c0:c1].astype(np.int32))})

    tp = variant_slice(arrays, v, "tip")
    if tp.stop > tp.start:
        _author(root, "tips", plan)
        _set(layer, f"{path}/tips", {
            "points": Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(arrays["tip_position"][tp])),
            "normals": Vt.Vec3fArray.FromNumpy(
                np.ascontiguousarray(arrays["tip_direction"][tp])),
            "widths": Vt.FloatArray.FromNumpy(np.ascontiguousarray(arrays["tip_scale"][tp])),
            "primvars:tipKind": Vt.IntArray.FromNumpy(arrays["tip_kind"][tp].astype(np.int32))})


def instance_extent(arrays: dict, positions: np.ndarray) -> np.ndarray:
    """Bounds of every instance (any yaw): the variant's reach in x/y, its z range, scaled."""
    k = len(arrays["point_offsets"]) - 1
    reach, zlo, zhi = np.zeros(k), np.zeros(k), np.zeros(k)
    for v in range(k):
        pts = arrays["points"][variant_slice(arrays, v, "point")]
        reach[v] = np.linalg.norm(pts[:, :2], axis=1).max()
        zlo[v], zhi[v] = pts[:, 2].min(), pts[:, 2].max()
    s, var = arrays["scale"].astype(np.float64), arrays["variant"]
    r = (s * reach[var])[:, None]
    lo = np.concatenate([positions[:, :2] - r, positions[:, 2:] + (s * zlo[var])[:, None]], 1)
    hi = np.concatenate([positions[:, :2] + r, positions[:, 2:] + (s * zhi[var])[:, None]], 1)
    return np.stack([lo.min(0), hi.max(0)]).astype(np.float32)


def write_decode_layer(path: Path, species: list[Species], data: dict[str, dict],
                       tip_kinds: list[str], positions: dict[str, np.ndarray]) -> None:
    from pxr import Sdf, UsdGeom, Vt

    with atomic_path(path) as tmp:
        stage = new_layer_stage(tmp)
        for sp in species:
            if sp.id not in data:
                continue
            arrays = data[sp.id]
            base = f"{ROOT_PRIM}/Population/{sp.id}"
            inst = UsdGeom.PointInstancer(stage.OverridePrim(base))
            k = len(arrays["point_offsets"]) - 1
            layer = stage.GetRootLayer()
            plan = _plan(_templates(sp.material.rgb, tip_kinds))
            with Sdf.ChangeBlock():
                for v in range(k):
                    _variant(layer, f"{base}/Prototypes/v{v:05d}", arrays, v, plan)
            # CreatePrimInLayer made Prototypes an `over`: plain traversals skip it.
            targets = [Sdf.Path(f"{base}/Prototypes/v{v:05d}") for v in range(k)]
            inst.CreatePrototypesRel().SetTargets(targets)
            inst.CreateProtoIndicesAttr(Vt.IntArray.FromNumpy(
                arrays["variant"].astype(np.int32)))
            scales = np.repeat(arrays["scale"].astype(np.float32)[:, None], 3, axis=1)
            inst.CreateScalesAttr(Vt.Vec3fArray.FromNumpy(scales))
            if len(arrays["variant"]):
                inst.CreateExtentAttr(Vt.Vec3fArray.FromNumpy(
                    instance_extent(arrays, positions[sp.id])))
        stage.GetRootLayer().Save()
