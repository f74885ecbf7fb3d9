"""layers/scene.usdc: /Reef/Seabed and one PointInstancer per species under /Reef/Population.

The instancers hold the per-individual arrays (light: a few numbers each); the prototypes
come in through a payload arc per species, so ``Usd.Stage.Open(root, Usd.Stage.LoadNone)``
opens a 128k-individual reef without reading a single mesh. Material bindings are authored
here, on the payloads' prims: a payload cannot target a prim outside its own namespace."""

from __future__ import annotations

import numpy as np

from reefcli.io import sdf
from reefcli.package import layout
from reefcli.package.prototypes import SpeciesGeometry


def population_extent(bounds: np.ndarray, variant: np.ndarray, scale: np.ndarray,
                      positions: np.ndarray) -> np.ndarray:
    """Bounds of every instance under any yaw: per variant (xy reach, z min, z max), scaled."""
    if not len(variant):
        return np.zeros((2, 3), dtype=np.float32)
    s = scale.astype(np.float64)
    b = bounds[variant]
    r = (s * b[:, 0])[:, None]
    lo = np.concatenate([positions[:, :2] - r, positions[:, 2:] + (s * b[:, 1])[:, None]], 1)
    hi = np.concatenate([positions[:, :2] + r, positions[:, 2:] + (s * b[:, 2])[:, None]], 1)
    return np.stack([lo.min(0), hi.max(0)]).astype(np.float32)


def write_scene_layer(path, sources, geometry: dict[str, SpeciesGeometry],
                      materials: dict[str, dict[str, str]], seabed_material: str) -> None:
    from pxr import Sdf

    from reefcli.package.seabed import seabed_prims

    types = Sdf.ValueTypeNames
    layer = sdf.new_layer(path, "Reef", "reefcli package: the seabed and the population")
    pop = sources.pop
    with Sdf.ChangeBlock():
        root = sdf.prim_at(layer, layout.REEF, "Xform")
        root.kind = "assembly"
        seabed_prims(layer, seabed_material)
        group = sdf.prim(root, layout.POPULATION.rsplit("/", 1)[1], "Xform", kind="group")
        for sp, sid in zip(sources.species, sources.species_ids, strict=True):
            sel = sources.individuals(sid)
            arrays = sources.decoded[sid]
            geo = geometry.get(sid, SpeciesGeometry())
            inst = sdf.prim(group, sid, "PointInstancer", kind="component")
            inst.documentation = (f"{sp.name} ({sp.common_name})" if sp.common_name
                                  else sp.name)
            positions = np.stack([pop.x[sel], pop.y[sel], sources.z[sel]], 1)
            sdf.attr(inst, "positions", types.Point3fArray, sdf.vec3f(positions))
            sdf.attr(inst, "orientations", types.QuathArray,
                     sdf.quath(sdf.yaw_quaternions(pop.yaw[sel])))
            sdf.attr(inst, "scales", types.Float3Array, sdf.vec3f(
                np.repeat(arrays["scale"].astype(np.float32)[:, None], 3, axis=1)))
            sdf.attr(inst, "ids", types.Int64Array, sdf.int64s(pop.id[sel]))
            sdf.attr(inst, "protoIndices", types.IntArray, sdf.ints(arrays["variant"]))
            names = [layout.variant_name(v) for v in range(geo.variants)]
            base = f"{layout.instancer(sid)}/{layout.PROTOTYPES}"
            sdf.rel(inst, "prototypes", [f"{base}/{n}" for n in names])
            if geo.bounds is not None:
                sdf.attr(inst, "extent", types.Float3Array, sdf.vec3f(population_extent(
                    geo.bounds, arrays["variant"], arrays["scale"], positions)))
            for name, values, vtype in (("vigor", pop.vigor[sel], types.FloatArray),
                                        ("growth", pop.growth[sel], types.FloatArray),
                                        ("age", pop.age[sel], types.IntArray),
                                        ("radius", pop.radius[sel], types.FloatArray)):
                value = sdf.ints(values) if vtype == types.IntArray else sdf.floats(values)
                sdf.attr(inst, f"primvars:{name}", vtype, value, interpolation="vertex")
            if not geo.variants:
                continue
            protos = sdf.prim(inst, layout.PROTOTYPES, over=True)
            sdf.payload(protos, layout.from_layer(layout.SCENE_LAYER,
                                                  layout.species_payload(sid)))
            looks = materials[sid]
            for n, tipped in zip(names, geo.has_tips, strict=True):
                variant = sdf.prim(protos, n, over=True)
                sdf.bind_material(sdf.prim(variant, "mesh", over=True), looks["body"])
                if tipped:
                    sdf.bind_material(sdf.prim(variant, "tips", over=True), looks["tips"])
            if any(geo.has_tips):
                meshes = sdf.prim(protos, layout.TIP_MESHES, over=True)
                for kind in geo.tip_kinds:
                    sdf.bind_material(sdf.prim(sdf.prim(meshes, kind, over=True), "mesh",
                                               over=True), looks["tips"])
    layer.Save()
