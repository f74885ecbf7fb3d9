"""The animate stage's USD layer, layers/animate.usdc: the dynamics as time samples that DCC
tools play back (time code k is frame k, at the layer's frames per second).

    /Reef/Population/<fish>          over: positions and orientations per frame (the agents)
    /Reef/Population/<soft>          over: orientations per frame: each individual that sways
                                     as a whole tilts about its base by its sway (outside
                                     the region; inside it, its chains move instead)
    /Reef/Dynamics/Chains/<sid>      BasisCurves (Catmull-Rom through the control points):
                                     points per frame, one curve per control chain of the
                                     region's individuals; primvars:individual its owner's id

Self-contained (no reference to any other file), so `package` carries it as it is.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from reefcli.formats.root_layer import ROOT_PRIM, new_layer_stage
from reefcli.io import sdf
from reefcli.io.atomic import atomic_path

DYNAMICS = f"{ROOT_PRIM}/Dynamics"
CHAINS = f"{DYNAMICS}/Chains"
CURVE_WIDTH_M = 0.004


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a then b applied as b first: the Hamilton product a * b of (x, y, z, w) rows."""
    ax, ay, az, aw = a.T
    bx, by, bz, bw = b.T
    return np.stack([aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw,
                     aw * bw - ax * bx - ay * by - az * bz], 1)


def write_animate_layer(path: Path, frames: int, fps: float, fish: dict, sway: dict,
                        chains: dict) -> None:
    """``fish``: sid -> (positions (frames, n, 3), orientations (frames, n, 4)) of all the
    species' individuals; ``sway``: sid -> orientations (frames, n, 4); ``chains``: sid ->
    (points (frames, P, 3), counts (c,), individual ids (c,))."""
    from pxr import Sdf, UsdGeom, Vt

    with atomic_path(path) as tmp:
        stage = new_layer_stage(tmp)
        stage.SetStartTimeCode(0)
        stage.SetEndTimeCode(max(frames - 1, 0))
        stage.SetTimeCodesPerSecond(fps)
        stage.SetFramesPerSecond(fps)
        # Usd API calls, not Sdf: no change block (the stage's prims must be valid).
        for sid, (pos, orient) in sorted(fish.items()):
            inst = UsdGeom.PointInstancer(stage.OverridePrim(f"{ROOT_PRIM}/Population/{sid}"))
            p_attr, o_attr = inst.CreatePositionsAttr(), inst.CreateOrientationsAttr()
            for k in range(frames):
                p_attr.Set(Vt.Vec3fArray.FromNumpy(pos[k].astype(np.float32)), k)
                o_attr.Set(sdf.quath(orient[k]), k)
        for sid, orient in sorted(sway.items()):
            inst = UsdGeom.PointInstancer(stage.OverridePrim(f"{ROOT_PRIM}/Population/{sid}"))
            o_attr = inst.CreateOrientationsAttr()
            for k in range(frames):
                o_attr.Set(sdf.quath(orient[k]), k)
        if chains:
            UsdGeom.Scope.Define(stage, DYNAMICS)
            UsdGeom.Scope.Define(stage, CHAINS)
        for sid, (points, counts, ids) in sorted(chains.items()):
            curves = UsdGeom.BasisCurves.Define(stage, f"{CHAINS}/{sid}")
            curves.CreateTypeAttr(UsdGeom.Tokens.cubic)
            curves.CreateBasisAttr(UsdGeom.Tokens.catmullRom)
            curves.CreateWrapAttr(UsdGeom.Tokens.pinned)
            curves.CreateCurveVertexCountsAttr(Vt.IntArray.FromNumpy(
                np.asarray(counts, np.int32)))
            curves.CreateWidthsAttr(Vt.FloatArray([CURVE_WIDTH_M]))
            curves.SetWidthsInterpolation(UsdGeom.Tokens.constant)
            pv = UsdGeom.PrimvarsAPI(curves).CreatePrimvar(
                "individual", Sdf.ValueTypeNames.Int64Array, UsdGeom.Tokens.uniform)
            pv.Set(Vt.Int64Array.FromNumpy(np.asarray(ids, np.int64)))
            p_attr = curves.CreatePointsAttr()
            e_attr = curves.CreateExtentAttr()
            for k in range(frames):
                pts = points[k].astype(np.float32)
                p_attr.Set(Vt.Vec3fArray.FromNumpy(pts), k)
                e_attr.Set(Vt.Vec3fArray.FromNumpy(np.stack([
                    pts.min(0) - CURVE_WIDTH_M, pts.max(0) + CURVE_WIDTH_M])), k)
        stage.GetRootLayer().Save()
