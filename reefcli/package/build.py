"""The `reefcli package` command: a workspace in, a self-contained scene package out.

Everything is written into a temporary folder beside the target and renamed into place at the
end, so an interrupted run leaves the old package (or nothing). Every file's bytes depend on
the workspace and the options only: no times, no absolute paths, layers authored in a fixed
order (a test packages twice and compares every file).
"""

from __future__ import annotations

import os
import shutil
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.package import layout
from reefcli.report import Reporter, Result

DEFAULT_LEVEL = 4


@dataclass
class PackageArgs:
    work: Path
    out: Path | None = None
    usdz: Path | None = None
    detail: str = "base"
    lod: int = 0
    level: int = DEFAULT_LEVEL


def run(args: PackageArgs, report: Reporter) -> Result:
    from reefcli.formats.baked import load_baked
    from reefcli.package.detail import DETAILS
    from reefcli.package.usdz import write_usdz

    t0 = time.perf_counter()
    if (args.out is None) == (args.usdz is None):
        raise ReefError("give exactly one of --out DIR and --usdz FILE")
    if args.detail not in DETAILS:
        raise ReefError(f"--detail {args.detail!r}: expected one of {', '.join(DETAILS)}")
    target = Path(args.out or args.usdz).absolute()  # "." names a folder too
    from reefcli.io.files import check_parents

    check_parents(target)
    if args.usdz is not None and target.suffix != ".usdz":
        raise ReefError(f"--usdz {target}: the file name must end in .usdz")
    if args.out is not None:
        _check_out(target)
    elif target.is_dir():
        raise ReefError(f"--usdz {target}: is a folder")
    src = load_baked(args.work)
    check_inputs(src, args)
    target.parent.mkdir(parents=True, exist_ok=True)
    timings = {"read_s": time.perf_counter() - t0}
    tmp = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent))
    try:
        stats = build(tmp, src, args, report, timings)
        t = time.perf_counter()
        if args.usdz is not None:
            size = write_usdz(tmp, target)
        else:
            size = sum(p.stat().st_size for p in tmp.rglob("*") if p.is_file())
            _replace_dir(tmp, target)
        timings["finish_s"] = time.perf_counter() - t
    finally:
        if tmp.exists():
            shutil.rmtree(tmp)
    timings["total_s"] = time.perf_counter() - t0
    return Result({"package": str(target), "root_layer": str(target / layout.ROOT_LAYER)
                   if args.out is not None else str(target), "detail": args.detail,
                   "lod": args.lod, "level": args.level if args.detail == "baked" else None,
                   "bytes": size, **stats, "timings": timings}, summary)


def summary(data: dict) -> str:
    return (f"packaged {data['individuals']:,} individuals of {data['species']} species "
            f"({data['prototypes']:,} prototypes, {data['triangles']:,} triangles, "
            f"{data['tip_instances']:,} tips, detail {data['detail']}) into "
            f"{data['package']} ({data['bytes'] / 1e6:,.1f} MB); open {data['root_layer']}")


def build(folder: Path, src, args: PackageArgs, report: Reporter, timings: dict) -> dict:
    from reefcli.formats.baked import CARRIED_STAGES
    from reefcli.package.detail import DETAILS, read_param_maps
    from reefcli.package.looks import write_looks_layer
    from reefcli.package.prototypes import write_species_payload
    from reefcli.package.root import carry_layer, write_package_root
    from reefcli.package.scene import write_scene_layer
    from reefcli.package.seabed import write_seabed_payload
    from reefcli.package.tips import atlas_meshes, variant_tips

    t = time.perf_counter()
    (folder / "payloads").mkdir()
    (folder / "layers").mkdir()
    seabed = write_seabed_payload(folder / layout.SEABED_PAYLOAD, src.depth, src.pixel_size)
    timings["seabed_s"] = time.perf_counter() - t

    t = time.perf_counter()
    geometry = {}
    make = DETAILS[args.detail]
    total = sum(len(src.decoded[s]["point_offsets"]) - 1 for s in src.species_ids)
    with report.progress(total, "packaging") as advance:
        for sp in src.species:
            sid = sp.id
            arrays = src.decoded[sid]
            if not len(arrays["variant"]):
                continue
            bake = src.maps[sid]
            for kind, path in (("param", bake.param), ("albedo", bake.albedo)):
                dest = folder / layout.texture(sid, kind)
                dest.parent.mkdir(exist_ok=True)
                shutil.copyfile(path, dest)
            param = read_param_maps(bake.param, bake.uv_repeat) if make.displaced else None
            meshes, index = atlas_meshes(src.atlas, sid, args.lod)
            tips = variant_tips(src.instances, src, sid, index) if meshes else None
            geometry[sid] = write_species_payload(
                folder / layout.species_payload(sid), sid, make(sid, arrays, param, args.level),
                sp.material.rgb, meshes, tips, report=lambda _v, s=sid: advance(f"{s}"))
    timings["prototypes_s"] = time.perf_counter() - t

    t = time.perf_counter()
    tipped = {sid for sid, g in geometry.items() if any(g.has_tips)}
    looks = write_looks_layer(folder / layout.LOOKS_LAYER, src,
                              displace=not make.displaced, tipped=tipped)
    write_scene_layer(folder / layout.SCENE_LAYER, src, geometry, looks["species"],
                      looks["seabed"])
    times, carried = {}, []
    for stage in CARRIED_STAGES:
        if stage in src.carried:
            times.update(carry_layer(src.carried[stage], folder / layout.carried_layer(stage),
                                     stage))
            carried.append(layout.carried_layer(stage))
    sublayers = [*reversed(carried), layout.LOOKS_LAYER, layout.SCENE_LAYER]
    info = {"detail": args.detail, "tipLod": args.lod, "individuals": len(src.pop),
            "species": len(geometry), "population.npz": src.population_sha256}
    if args.detail == "baked":
        info["level"] = args.level
    write_package_root(folder / layout.ROOT_LAYER, sublayers, info, times)
    timings["layers_s"] = time.perf_counter() - t
    return {"individuals": len(src.pop), "species": len(geometry),
            "prototypes": sum(g.variants for g in geometry.values()),
            "triangles": sum(sum(g.triangles) for g in geometry.values()),
            "tip_instances": sum(g.tip_instances for g in geometry.values()),
            "seabed_faces": seabed["faces"], "animated": bool(carried),
            "per_species": {sid: {"variants": g.variants, "triangles": sum(g.triangles),
                                  "tip_instances": g.tip_instances}
                            for sid, g in geometry.items()}}


def check_inputs(src, args: PackageArgs) -> None:
    """What can be wrong with the inputs is found before anything is written."""
    from reefcli.package.root import check_carried

    levels = src.atlas["ranges"].shape[1]
    if not 0 <= args.lod < levels:
        raise ReefError(f"--lod {args.lod}: the tip atlas bake/tips.npz has {levels} LODs "
                        f"(0 to {levels - 1})")
    for stage, path in src.carried.items():
        check_carried(path, stage)


def _check_out(target: Path) -> None:
    if target.exists() and not target.is_dir():
        raise ReefError(f"--out {target}: exists and is not a folder")
    if target.is_dir() and any(target.iterdir()) and not is_package(target):
        raise ReefError(f"--out {target}: a non-empty folder that is not a reefcli package "
                        f"(no {layout.ROOT_LAYER} written by reefcli package); refusing to "
                        f"replace it")


def is_package(folder: Path) -> bool:
    from pxr import Sdf

    root = folder / layout.ROOT_LAYER
    if not root.is_file():
        return False
    layer = Sdf.Layer.OpenAsAnonymous(str(root))
    return layer is not None and layout.PACKAGE_KEY in layer.customLayerData


def _replace_dir(new: Path, target: Path) -> None:
    """Rename ``new`` onto ``target``: swapped with an old package in one step where the
    system can (then the old one removed), else the old one moved aside first."""
    os.chmod(new, 0o777 & ~_umask())  # mkdtemp makes 0700; a package is shared like any folder
    if target.is_dir() and not target.is_symlink() and _exchange(new, target):
        shutil.rmtree(new)  # the old package, now under the temporary name
        return
    old = None
    if target.exists():
        old = target.with_name(f".{target.name}.old.{os.getpid()}")
        os.replace(target, old)
    try:
        os.replace(new, target)
    except OSError:
        if old is not None:
            os.replace(old, target)
        raise
    if old is not None:
        shutil.rmtree(old)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders in one step (Linux renameat2 RENAME_EXCHANGE), so that a run killed
    at any instant leaves the old package or the new one in place, never none. False where
    the system has no such call (the caller then renames twice)."""
    import ctypes

    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except (OSError, AttributeError):
        return False
    at_fdcwd, rename_exchange = -100, 2
    return renameat2(at_fdcwd, os.fsencode(a), at_fdcwd, os.fsencode(b), rename_exchange) == 0


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
