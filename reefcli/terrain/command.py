"""The terrain stage: a preset bathymetry written as a depth EXR (the bundled default input)."""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from reefcli.errors import ReefError
from reefcli.io.exr import PIXEL_SIZE_ATTR, write_exr
from reefcli.report import Reporter, Result


@dataclass
class TerrainArgs:
    out: Path
    preset: str = "fringing"
    size: int = 1024
    pixel_size: float = 0.5
    seed: int = 0
    plot: bool = False


MAX_SIZE = 8192  # pixels per side: 4 km at 0.5 m; bigger reefs come as real depth maps
BYTES_PER_PIXEL = 40  # what generate holds at its peak (float64 noise octaves, masks)


def check_size(size: int) -> None:
    """Refused before anything is made: a size out of range, or one whose working arrays
    would not fit in the memory this machine has free."""
    import os

    if not 16 <= size <= MAX_SIZE:
        raise ReefError(f"--size {size}: expected 16 to {MAX_SIZE} pixels per side")
    need = BYTES_PER_PIXEL * size * size
    have = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")
    if need > 0.8 * have:
        raise ReefError(f"--size {size}: making it takes about {need / 2**30:.1f} GiB, more "
                        f"than the {have / 2**30:.1f} GiB free; use a smaller --size (or a "
                        f"coarser --pixel-size for the same extent)")


def run(args: TerrainArgs, report: Reporter) -> Result:
    from reefcli.terrain import generate

    out = Path(args.out)
    check_size(args.size)
    if out.suffix.lower() != ".exr":
        raise ReefError(f"--out: {out}: expected a file name ending in .exr")
    t = time.perf_counter()
    depth = generate(args.preset, args.size, args.pixel_size, args.seed)
    seconds = time.perf_counter() - t
    attrs = {PIXEL_SIZE_ATTR: float(args.pixel_size), "reef:preset": args.preset,
             "reef:seed": str(args.seed)}  # EXR ints are 32-bit
    write_exr(out, {"depth": np.where(np.isfinite(depth), depth, 0.0)}, attrs)
    result = {"out": str(out), "preset": args.preset, "size": args.size,
              "pixel_size_m": args.pixel_size, "seed": args.seed,
              "extent_m": args.size * args.pixel_size, "seconds": round(seconds, 3)}
    wet = np.isfinite(depth)
    result["wet_fraction"] = float(wet.mean())
    result["depth_m"] = {"min": float(depth[wet].min()), "median": float(np.median(depth[wet])),
                         "max": float(depth[wet].max())}
    if args.plot:
        from reefcli.terrain.plot import plot_depth

        png = out.with_suffix(".png")
        plot_depth(depth, args.pixel_size, png, f"{args.preset} reef, seed {args.seed}, "
                                                f"{args.size * args.pixel_size:g} m across")
        result["plot"] = str(png)
    result["message"] = (f"wrote {out}: {args.preset} reef {args.size}x{args.size} px at "
                         f"{args.pixel_size:g} m, depth {result['depth_m']['min']:.1f}-"
                         f"{result['depth_m']['max']:.1f} m, "
                         f"{100 * result['wet_fraction']:.0f}% wet")
    return Result(result, summary)


def summary(data: dict) -> str:
    return data["message"]
