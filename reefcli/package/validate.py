"""`reefcli validate PACKAGE`: every validator usd-core's UsdValidation registry has, plus
reefcli's own checks for what those validators leave out (mesh topology, primvar and
instancer array sizes, asset paths that leave the package).

PACKAGE is a package folder, its root layer, or a .usdz file. The stage is opened with every
payload loaded, so the prototypes are checked too.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.package import layout


@dataclass(frozen=True)
class Problem:
    validator: str
    severity: str  # "error" | "warning"
    path: str  # prim or property path, or the layer for layer-level problems
    message: str

    def line(self) -> str:
        return f"{self.severity}: {self.path}: {self.message} [{self.validator}]"


def resolve_root(package: Path) -> Path:
    package = Path(package)
    if package.is_dir():
        package = package / layout.ROOT_LAYER
    if not package.is_file():
        raise ReefError(f"{package}: no such package (expected a package folder, its "
                        f"{layout.ROOT_LAYER}, or a .usdz file)")
    return package


def validate(package: Path) -> tuple[list[Problem], list[str]]:
    """All problems found, and the names of the validators and checks that ran."""
    from pxr import Tf, Usd

    root = resolve_root(package)
    try:
        stage = Usd.Stage.Open(str(root), Usd.Stage.LoadAll)
    except Tf.ErrorException as exc:  # a broken package is a validator's normal input
        raise ReefError(f"{root}: not a readable USD stage: {usd_reason(exc)}") from None
    if stage is None:
        raise ReefError(f"{root}: not a readable USD stage")
    problems, names = usd_validation(stage)
    for name, check in CHECKS.items():
        problems += [Problem(f"reefcli:{name}", "error", p, m) for p, m in check(stage, root)]
        names.append(f"reefcli:{name}")
    return problems, names


def usd_reason(exc) -> str:
    """USD's own words from a Tf error, without its C++ frames: the first problem it
    names (a parser's file:line:column and what it expected, or the layer it could not
    open)."""
    import re

    reasons = re.findall(r" : '(.*?)'\s*$", str(exc), flags=re.MULTILINE | re.DOTALL)
    if not reasons:
        reasons = [line.strip() for line in str(exc).splitlines() if line.strip()]
    first = reasons[0] if reasons else "unreadable"
    return " ".join(first.split())


def usd_validation(stage) -> tuple[list[Problem], list[str]]:
    from pxr import UsdValidation

    validators = UsdValidation.ValidationRegistry().GetOrLoadAllValidators()
    names = sorted(v.GetMetadata().name for v in validators)
    errors = UsdValidation.ValidationContext(validators).Validate(stage)
    severity = {UsdValidation.ValidationErrorType.Error: "error",
                UsdValidation.ValidationErrorType.Warn: "warning",
                UsdValidation.ValidationErrorType.Info: "info"}
    out = []
    for e in errors:
        if e.HasNoError():
            continue
        kind = severity.get(e.GetType(), "error")
        validator = e.GetValidator()
        name = validator.GetMetadata().name if validator else e.GetName()
        sites = [_site_path(s) for s in e.GetSites()] or [str(stage.GetRootLayer().identifier)]
        out += [Problem(name, kind, site, e.GetMessage()) for site in sites]
    return sorted(out, key=lambda p: (p.path, p.validator, p.message)), names


def _site_path(site) -> str:
    if site.IsProperty():
        return str(site.GetProperty().GetPath())
    if site.IsPrim():
        return str(site.GetPrim().GetPath())
    layer = site.GetLayer()
    return layer.identifier if layer else "<stage>"


def _prims(stage) -> Iterator:
    """Every prim, prototypes under `over`s and instance proxies included."""
    from pxr import Usd

    return iter(stage.Traverse(Usd.TraverseInstanceProxies(Usd.PrimAllPrimsPredicate)))


# -- reefcli checks: each yields (path, message) ----------------------------------------------
def check_mesh_topology(stage, _root) -> Iterator[tuple[str, str]]:
    from pxr import UsdGeom

    for prim in _prims(stage):
        if not prim.IsA(UsdGeom.Mesh):
            continue
        mesh = UsdGeom.Mesh(prim)
        points = mesh.GetPointsAttr().Get()
        counts = mesh.GetFaceVertexCountsAttr().Get()
        indices = mesh.GetFaceVertexIndicesAttr().Get()
        if points is None or counts is None or indices is None:
            yield str(prim.GetPath()), "mesh without points, faceVertexCounts or indices"
            continue
        ok, why = UsdGeom.Mesh.ValidateTopology(indices, counts, len(points))
        if not ok:
            yield str(prim.GetPath()), f"bad topology: {why}"
            continue
        if not np.isfinite(np.asarray(points)).all():
            yield str(prim.GetPath()), "points are not all finite"
        extent = mesh.GetExtentAttr().Get()
        if extent is None:
            yield str(prim.GetPath()), "no extent"
        elif len(points):
            p, e = np.asarray(points), np.asarray(extent)
            if (p.min(0) < e[0] - 1e-4).any() or (p.max(0) > e[1] + 1e-4).any():
                yield str(prim.GetPath()), "extent does not contain the points"


def _expected(interp: str, points: int, faces: int, corners: int) -> int | None:
    return {"constant": 1, "uniform": faces, "vertex": points, "varying": points,
            "faceVarying": corners}.get(interp)


def check_primvar_sizes(stage, _root) -> Iterator[tuple[str, str]]:
    from pxr import UsdGeom

    for prim in _prims(stage):
        if not prim.IsA(UsdGeom.Mesh):
            continue
        mesh = UsdGeom.Mesh(prim)
        n_points = len(mesh.GetPointsAttr().Get() or [])
        n_faces = len(mesh.GetFaceVertexCountsAttr().Get() or [])
        n_corners = len(mesh.GetFaceVertexIndicesAttr().Get() or [])
        normals = mesh.GetNormalsAttr()
        if normals.HasAuthoredValue():
            want = _expected(mesh.GetNormalsInterpolation(), n_points, n_faces, n_corners)
            if want is not None and len(normals.Get()) != want:
                yield (str(normals.GetPath()), f"{len(normals.Get())} normals, expected {want} "
                       f"({mesh.GetNormalsInterpolation()})")
        for pv in UsdGeom.PrimvarsAPI(prim).GetPrimvarsWithValues():
            value = pv.ComputeFlattened()
            if value is None or not hasattr(value, "__len__"):
                continue
            want = _expected(pv.GetInterpolation(), n_points, n_faces, n_corners)
            size = len(value) // max(pv.GetElementSize(), 1)
            if want is not None and size != want:
                yield (str(pv.GetAttr().GetPath()), f"{size} values, expected {want} "
                       f"({pv.GetInterpolation()})")


def check_instancers(stage, _root) -> Iterator[tuple[str, str]]:
    from pxr import UsdGeom

    for prim in _prims(stage):
        if not prim.IsA(UsdGeom.PointInstancer):
            continue
        inst = UsdGeom.PointInstancer(prim)
        path = str(prim.GetPath())
        indices = np.asarray(inst.GetProtoIndicesAttr().Get() or [], dtype=np.int64)
        n = len(indices)
        for attr in (inst.GetPositionsAttr(), inst.GetOrientationsAttr(),
                     inst.GetScalesAttr(), inst.GetIdsAttr()):
            value = attr.Get()
            if value is not None and len(value) != n:
                yield str(attr.GetPath()), f"{len(value)} values for {n} instances"
        targets = inst.GetPrototypesRel().GetTargets()
        if n and (indices.min() < 0 or indices.max() >= len(targets)):
            yield path, (f"protoIndices reach {int(indices.max())} but there are "
                         f"{len(targets)} prototypes")
        for t in targets:
            if not stage.GetPrimAtPath(t):
                yield path, f"prototype {t} does not exist"
        for pv in UsdGeom.PrimvarsAPI(prim).GetPrimvarsWithValues():
            value = pv.Get()
            if pv.GetInterpolation() in ("vertex", "varying") and value is not None \
                    and len(value) != n:
                yield str(pv.GetAttr().GetPath()), f"{len(value)} values for {n} instances"


def check_assets_inside(stage, root: Path) -> Iterator[tuple[str, str]]:
    """Every layer and asset the stage uses resolves, and resolves inside the package (its
    folder, or the .usdz archive itself)."""
    from pxr import Sdf

    inside = str(root.resolve()) if root.suffix == ".usdz" else str(root.resolve().parent)

    def within(resolved: str) -> bool:
        if root.suffix == ".usdz":
            return resolved.startswith(inside + "[") or resolved == inside
        return str(Path(resolved).resolve()).startswith(inside + "/")

    for layer in stage.GetUsedLayers():
        if layer.anonymous:
            continue
        if not within(layer.realPath or layer.identifier):
            yield layer.identifier, "layer outside the package"
    for prim in _prims(stage):
        for attr in prim.GetAttributes():
            if attr.GetTypeName() != Sdf.ValueTypeNames.Asset:
                continue
            value = attr.Get()
            if value is None or not value.path:
                continue
            if not value.resolvedPath:
                yield str(attr.GetPath()), f"asset @{value.path}@ does not resolve"
            elif not within(value.resolvedPath):
                yield str(attr.GetPath()), (f"asset @{value.path}@ resolves outside the "
                                            f"package ({value.resolvedPath})")


CHECKS: dict[str, Callable] = {
    "mesh-topology": check_mesh_topology,
    "primvar-sizes": check_primvar_sizes,
    "instancer-arrays": check_instancers,
    "assets-inside": check_assets_inside,
}
