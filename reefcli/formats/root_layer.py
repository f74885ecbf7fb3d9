"""The root USD layer, reef.usda: /Reef (an assembly), Z up, metres, every stage's layer."""

from __future__ import annotations

from reefcli.formats.manifest import STAGE_ORDER, Workspace
from reefcli.io.atomic import atomic_path
from reefcli.version import __version__

ROOT_PRIM = "/Reef"
TIME_FIELDS = ("startTimeCode", "endTimeCode", "timeCodesPerSecond", "framesPerSecond")


def new_layer_stage(path):
    """A new stage on ``path`` set up as every reefcli layer is: /Reef, Z up, metres."""
    from pxr import Kind, Usd, UsdGeom

    stage = Usd.Stage.CreateNew(str(path))
    UsdGeom.SetStageUpAxis(stage, UsdGeom.Tokens.z)
    UsdGeom.SetStageMetersPerUnit(stage, 1.0)
    root = UsdGeom.Xform.Define(stage, ROOT_PRIM)
    Usd.ModelAPI(root.GetPrim()).SetKind(Kind.Tokens.assembly)
    stage.SetDefaultPrim(root.GetPrim())
    return stage


def write_root_layer(ws: Workspace) -> None:
    """Rewrite reef.usda to sublayer the layers of the stages the manifest lists."""
    stages = ws.manifest().get("stages", {})
    present = [s for s in STAGE_ORDER if s in stages and ws.layer_path(s).is_file()]
    with atomic_path(ws.root_layer) as tmp:
        stage = new_layer_stage(tmp)
        layer = stage.GetRootLayer()
        # USD lists sublayers strongest first.
        layer.subLayerPaths = [f"./layers/{s}.usdc" for s in reversed(present)]
        layer.customLayerData = {"reefcli:version": __version__,
                                 "reefcli:stages": " ".join(present)}
        layer.documentation = "reefcli workspace; see manifest.json beside this file"
        # The animation's time codes (a stage layer with time samples: animate), so that
        # DCC tools opening the workspace play it back.
        from pxr import Sdf

        for s in present:
            sub = Sdf.Layer.OpenAsAnonymous(str(ws.layer_path(s)))  # as on disk now
            for name in TIME_FIELDS:
                if sub is not None and sub.pseudoRoot.HasInfo(name):
                    layer.pseudoRoot.SetInfo(name, sub.pseudoRoot.GetInfo(name))
        stage.GetRootLayer().Save()
