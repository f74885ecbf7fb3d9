"""The HUD's numbers (what ``stats <file.json>`` writes) and its lines on screen."""

from __future__ import annotations


def hud_numbers(session) -> dict:
    """The HUD as data: frame rate, what the last frame drew, the camera, the last pick and
    the live loop's state."""
    s = session.last_stats or {}
    rig = session.rig
    return {
        "fps": round(session.rate.fps, 3),
        "frame_ms": round(session.rate.frame_ms, 3),
        "frames": session.rate.frames,
        "first_frame_s": session.first_frame_s,
        "frame_totals": {k: [n, round(t, 4)] for k, (n, t) in session.rate.totals.items()},
        "primitives": s.get("primitives", 0),
        "batches_drawn": s.get("batches_drawn", 0),
        "batches_culled": s.get("batches_culled", 0),
        "tip_instances_per_lod": s.get("tip_instances_per_lod", []),
        "impostors_drawn": s.get("impostors_drawn", 0),
        "tiles": s.get("tiles"),  # a tiled workspace: drawn, loaded, read so far, total
        "camera": {**rig.view(), "depth_m": round(rig.depth_m, 4)},
        "view": session.view_name,
        "detail": "moving" if session.last_moving else "full",
        "detail_mode": session.detail,
        "render_size": list(s.get("size", [0, 0])),
        "window_size": list(session.window.size),
        "time_s": round(session.clock, 4),
        "paused": session.toggles.paused,
        "dynamics": session.motion.numbers() if session.toggles.dynamics else None,
        "toggles": dict(vars(session.toggles)),
        "species_filter": session.filter.describe(),
        "pick": session.last_pick,
        "errors": dict(session.errors),
        "note": session.note,
        "rebuilding": session.rebuild.what if session.rebuild is not None else None,
        "rebuilds": session.rebuilds,
        "own_meshes": _own_meshes(session.near),
        "frame": s,
    }


def _own_meshes(near) -> dict | None:
    """The near-eye decode (reefcli/preview/near.py): how far it reaches, the meshes it
    made, whether one is under way, its last error."""
    if near is None:
        return None
    return {"within_m": near.within_m, "decoded": near.decoded, "decoding": near.busy,
            "error": near.error}


def hud_lines(numbers: dict) -> list[tuple[str, str]]:
    n = numbers
    cam = n["camera"]
    per_lod = " / ".join(f"{v:,}" for v in n["tip_instances_per_lod"]) or "off"
    lines = [
        (f"{n['fps']:.1f} fps   frame {n['frame_ms']:.0f} ms   {n['detail']} detail "
         f"{n['render_size'][0]}x{n['render_size'][1]}", "text"),
        (f"primitives {n['primitives']:,}   batches {n['batches_drawn']:,} drawn, "
         f"{n['batches_culled']:,} culled   impostors {n['impostors_drawn']:,}", "text"),
        (f"tips per LOD {per_lod}", "text"),
        (f"camera x {cam['position'][0]:.1f}  y {cam['position'][1]:.1f}  depth "
         f"{cam['depth_m']:.1f} m   yaw {cam['yaw']:.0f}  pitch {cam['pitch']:.0f}"
         + (f"   view {n['view']}" if n["view"] else ""), "text"),
        (f"showing {n['species_filter']}   t {n['time_s']:.1f} s"
         + ("  (paused)" if n["paused"] else ""), "text"),
    ]
    lines.append(_dynamics_line(n.get("dynamics")))
    own = n.get("own_meshes")
    if own and own["within_m"]:
        lines.append((f"own meshes within {own['within_m']:.0f} m: {own['decoded']:,}"
                      + ("  (decoding)" if own["decoding"] else ""), "text"))
        if own["error"]:
            lines.append((own["error"], "error"))
    pick = n["pick"]
    if pick:
        lines += pick_lines(pick)
    if n["rebuilding"]:
        lines.append((f"rebuilding {', '.join(n['rebuilding']) or 'the reef'}...", "warn"))
    if n["note"]:
        lines.append((n["note"], "warn"))
    for kind, message in n["errors"].items():
        lines += [(f"{kind} error: {part}", "error") for part in _wrap(message)]
    lines.append(("H / F1: keys", "text"))
    return lines


def _dynamics_line(dyn: dict | None) -> tuple[str, str]:
    if dyn is None:
        return ("dynamics off (K)", "text")
    if dyn["error"]:
        return (f"dynamics error: {dyn['error']}", "error")
    if dyn["time_s"] is None:
        return ("dynamics: making the square ahead of the camera...", "text")
    behind = f", {dyn['behind_s']:.1f} s behind the clock" if dyn["behind_s"] > 0.05 else ""
    making = f"; making {dyn['making']}" if dyn["making"] else ""
    return (f"dynamics {dyn['control_points']:,} control points, {dyn['fish']:,} fish, "
            f"{dyn['step_ms']:.1f} ms a step{behind}{making}", "text")


def pick_lines(pick: dict) -> list[tuple[str, str]]:
    env = pick.get("environment") or {}
    where = ""
    if env:
        where = (f"depth {_num(env.get('depth_m'))} m, light {_num(env.get('light'))}, "
                 f"shear {_num(env.get('shear_stress_pa'))} Pa")
    if pick.get("hit") != "individual":
        return [(f"pick: {pick.get('hit')}" + (f" ({where})" if where else ""), "text")]
    return [(f"pick: {pick['name']} ({pick['species']}) id {pick['id']}", "text"),
            (f"  radius {pick['radius_m']:.3f} m, age {pick['age']}, vigor "
             f"{pick['vigor']:.2f}, growth factor {_num(env.get('growth_factor'))}", "text"),
            (f"  {where}", "text")]


def _num(v) -> str:
    return "?" if v is None else f"{v:.3g}"


def _wrap(text: str, width: int = 110) -> list[str]:
    out, line = [], ""
    for word in text.split(" "):
        if line and len(line) + 1 + len(word) > width:
            out.append(line)
            line = word
        else:
            line = f"{line} {word}" if line else word
    return out + ([line] if line else [])
