"""Sdf authoring helpers. The decode, bake and package layers author thousands of prims straight
into layers with the Sdf API inside one Sdf.ChangeBlock: the UsdGeom schema calls cost several
times more."""

from __future__ import annotations

import numpy as np


def new_layer(path, default_prim: str | None = None, doc: str | None = None):
    """A new layer with the stage metadata every reefcli layer carries (Z up, metres), so any
    of them opens on its own the right way up."""
    from pxr import Sdf

    layer = Sdf.Layer.CreateNew(str(path))
    root = layer.pseudoRoot
    root.SetInfo("upAxis", "Z")
    root.SetInfo("metersPerUnit", 1.0)
    if default_prim:
        layer.defaultPrim = default_prim
    if doc:
        layer.documentation = doc
    return layer


def prim(parent, name: str, type_name: str = "", over: bool = False, kind: str | None = None):
    """A child prim spec of ``parent`` (a layer's pseudo-root or a prim spec)."""
    from pxr import Sdf

    spec = Sdf.PrimSpec(parent, name, Sdf.SpecifierOver if over else Sdf.SpecifierDef,
                        type_name)
    if kind:
        spec.kind = kind
    return spec


def prim_at(layer, path: str, type_name: str = "", over: bool = False):
    """The spec at ``path``, created with its ancestors as overs when missing."""
    from pxr import Sdf

    spec = layer.GetPrimAtPath(path)
    if spec is None:
        spec = Sdf.CreatePrimInLayer(layer, path)  # ancestors come out as `over`
    spec.specifier = Sdf.SpecifierOver if over else Sdf.SpecifierDef
    if type_name:
        spec.typeName = type_name
    return spec


def attr(spec, name: str, type_name, value=None, uniform: bool = False,
         interpolation: str | None = None, connect: str | None = None):
    """An attribute spec on ``spec``: its default ``value`` (None: none), ``interpolation``
    for primvars, and ``connect``, a shading connection source path."""
    from pxr import Sdf

    a = Sdf.AttributeSpec(spec, name, type_name,
                          Sdf.VariabilityUniform if uniform else Sdf.VariabilityVarying)
    if value is not None:
        a.default = value
    if interpolation is not None:
        a.SetInfo("interpolation", interpolation)
    if connect is not None:
        a.connectionPathList.explicitItems = [Sdf.Path(connect)]
    return a


def rel(spec, name: str, targets: list[str]):
    from pxr import Sdf

    r = Sdf.RelationshipSpec(spec, name, custom=False)
    for t in targets:
        r.targetPathList.explicitItems.append(Sdf.Path(t))
    return r


def api_schemas(spec, *names: str) -> None:
    from pxr import Sdf

    spec.SetInfo("apiSchemas", Sdf.TokenListOp.Create(prependedItems=list(names)))


def bind_material(spec, material: str) -> None:
    """MaterialBindingAPI applied (validators require it) and the direct binding."""
    api_schemas(spec, "MaterialBindingAPI")
    rel(spec, "material:binding", [material])


def payload(spec, asset: str) -> None:
    from pxr import Sdf

    spec.payloadList.prependedItems.append(Sdf.Payload(asset))


def reference(spec, prim_path: str) -> None:
    """An internal reference (same layer stack) to ``prim_path``."""
    from pxr import Sdf

    spec.referenceList.prependedItems.append(Sdf.Reference("", Sdf.Path(prim_path)))


# -- typed values -----------------------------------------------------------------------------
def vec3f(a: np.ndarray):
    from pxr import Vt

    return Vt.Vec3fArray.FromNumpy(np.ascontiguousarray(a, dtype=np.float32).reshape(-1, 3))


def vec2f(a: np.ndarray):
    from pxr import Vt

    return Vt.Vec2fArray.FromNumpy(np.ascontiguousarray(a, dtype=np.float32).reshape(-1, 2))


def ints(a: np.ndarray):
    from pxr import Vt

    return Vt.IntArray.FromNumpy(np.ascontiguousarray(a, dtype=np.int32).reshape(-1))


def floats(a: np.ndarray):
    from pxr import Vt

    return Vt.FloatArray.FromNumpy(np.ascontiguousarray(a, dtype=np.float32).reshape(-1))


def int64s(a: np.ndarray):
    from pxr import Vt

    return Vt.Int64Array.FromNumpy(np.ascontiguousarray(a, dtype=np.int64).reshape(-1))


def yaw_quaternions(yaw: np.ndarray) -> np.ndarray:
    """(n, 4) (x, y, z, w) turns of ``yaw`` radians about +z: an instancer's orientations."""
    half = 0.5 * np.asarray(yaw, dtype=np.float64)
    q = np.zeros((len(half), 4))
    q[:, 2], q[:, 3] = np.sin(half), np.cos(half)
    return q


def quath(xyzw: np.ndarray):
    """Unit quaternions given as (x, y, z, w) rows. Vt.QuathArray.FromNumpy reads each row as
    (i, j, k, real), the same order (checked in tests against Gf.Quath(real, imaginary))."""
    from pxr import Vt

    return Vt.QuathArray.FromNumpy(np.ascontiguousarray(xyzw, dtype=np.float16).reshape(-1, 4))


def extent(points: np.ndarray):
    p = np.asarray(points, dtype=np.float32).reshape(-1, 3)
    if len(p) == 0:
        return vec3f(np.zeros((2, 3)))
    return vec3f(np.stack([p.min(0), p.max(0)]))


def mesh(spec, points, triangles, normals, uv, uv_interpolation: str, color=None) -> None:
    """A triangle Mesh: points, vertex normals, primvars:st, extent, no subdivision."""
    from pxr import Sdf

    types = Sdf.ValueTypeNames
    attr(spec, "points", types.Point3fArray, vec3f(points))
    attr(spec, "faceVertexCounts", types.IntArray, ints(np.full(len(triangles), 3)))
    attr(spec, "faceVertexIndices", types.IntArray, ints(triangles))
    attr(spec, "normals", types.Normal3fArray, vec3f(normals), interpolation="vertex")
    attr(spec, "primvars:st", types.TexCoord2fArray, vec2f(uv), interpolation=uv_interpolation)
    attr(spec, "subdivisionScheme", types.Token, "none", uniform=True)
    attr(spec, "extent", types.Float3Array, extent(points))
    if color is not None:
        attr(spec, "primvars:displayColor", types.Color3fArray, vec3f(np.asarray(color)),
             interpolation="constant")
