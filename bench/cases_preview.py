"""`reefcli preview` in a window: frames per second on the bundled 128k reef at 1280x720, at
each of the paper's four views, still (full detail) and swimming (the detail while moving:
reefcli/preview/state.py), and the time from launch to the first frame; with the dynamics
on (the square ahead of the camera: its control points, and how far its state lags the
clock at the end of the swim). Needs Xvfb (or a display) on this machine."""

from __future__ import annotations

import contextlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from registry import case

VIEWS = ("seabed-1", "seabed-2", "clownfish", "floating")


def _script(folder: Path, hold_s: float) -> str:
    """Per view: a jump, 2 s still, a stats mark, a swim forward of ``hold_s``, a mark."""
    lines, t = [], 0.0
    for name in VIEWS:
        lines += [f"{t:.1f} view {name}", f"{t + 2:.1f} stats {folder / f'{name}-a.json'}",
                  f"{t + 2:.1f} hold w {hold_s}",
                  f"{t + 2.2 + hold_s:.1f} stats {folder / f'{name}-b.json'}"]
        t += 3.0 + hold_s
    return "\n".join([*lines, f"{t:.1f} quit"]) + "\n"


def _delta(a: dict, b: dict, detail: str) -> float:
    frames = b["frame_totals"][detail][0] - a["frame_totals"][detail][0]
    seconds = b["frame_totals"][detail][1] - a["frame_totals"][detail][1]
    return round(frames / seconds, 2) if seconds > 0 else 0.0


@case
def preview_128k(quick: bool) -> dict:
    """The bundled reef ($REEFCLI_BENCH_WORK, or built here) in a 1280x720 window (quick: a
    small reef, 640x360)."""
    import reefcli

    size = "640x360" if quick else "1280x720"
    tmp = Path(tempfile.mkdtemp(prefix="bench-preview-"))
    screens = contextlib.ExitStack()
    try:
        work = os.environ.get("REEFCLI_BENCH_WORK")
        if work is None:
            work = tmp / "reef"
            settings = {"size": 256, "terrain_pixel": 1.0, "count": 8000} if quick else {}
            reefcli.build(out=work, views=False, **settings)
        env = dict(os.environ)
        if not env.get("DISPLAY"):
            from reefcli.preview.xvfb import virtual_display

            env["DISPLAY"] = screens.enter_context(virtual_display())
        script = tmp / "fps.txt"
        script.write_text(_script(tmp, 2.0 if quick else 5.0))
        t = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "reefcli", "preview", str(work),
                               "--size", size, "--script", str(script), "--json"],
                              env=env, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t
        if proc.returncode != 0:
            raise RuntimeError(proc.stderr.strip().splitlines()[-1:])
        data = json.loads(proc.stdout)
        out = {"size": size, "first_frame_s": round(data["first_frame_s"], 2),
               "session_s": round(wall, 1)}
        previous = {"frame_totals": {"full": [0, 0.0], "moving": [0, 0.0]}}
        for name in VIEWS:
            a = json.loads((tmp / f"{name}-a.json").read_text())
            b = json.loads((tmp / f"{name}-b.json").read_text())
            out[f"{name}_still_fps"] = _delta(previous, a, "full")
            out[f"{name}_moving_fps"] = _delta(a, b, "moving")
            out[f"{name}_still_frame_ms"] = a["frame_ms"]
            dyn = b.get("dynamics") or {}
            out[f"{name}_dynamics_points"] = dyn.get("control_points", 0)
            out[f"{name}_dynamics_behind_s"] = dyn.get("behind_s")
            previous = b
        return out
    finally:
        screens.close()
        shutil.rmtree(tmp, ignore_errors=True)
