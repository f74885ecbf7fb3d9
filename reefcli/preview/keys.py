"""The preview's key bindings: key name -> (command, what the help overlay says). Moving keys
(rig.MOVES and shift) are read while held; these act once per press.
"""

from __future__ import annotations

from reefcli.preview.rig import MOVES

BINDINGS: dict[str, tuple[str, str]] = {
    "h": ("help", "this help"),
    "f1": ("help", "this help"),
    "tab": ("hud", "HUD on/off"),
    "f": ("wireframe", "wireframe"),
    "l": ("lod_colors", "colours by level of detail"),
    "b": ("base_only", "base meshes only (no tessellation, skin or tips)"),
    "t": ("tips", "tips on/off"),
    "i": ("impostors", "impostors on/off"),
    "u": ("terrain", "seabed on/off"),
    "o": ("fog", "water: absorption and scattering (fog)"),
    "c": ("caustics", "water: caustics"),
    "g": ("god_rays", "water: god rays"),
    "n": ("snow", "water: marine snow"),
    "j": ("shadows", "the sun's shadows"),
    "x": ("contact", "the dark ring where each colony meets the bed"),
    "y": ("filter_mode", "species filter: all / only one / all but one / none"),
    "left_bracket": ("filter_previous", "species filter: previous species"),
    "right_bracket": ("filter_next", "species filter: next species"),
    "m": ("detail", "detail: lower while moving (auto) / always lower / always full"),
    "v": ("save_view", "save the camera as a new view in views.json"),
    "space": ("pause", "pause / run the animation clock"),
    "period": ("step", "step the paused clock by one frame (1/30 s)"),
    "k": ("dynamics", "dynamics: soft parts and fish move / the reef stands still"),
    "r": ("simulate", "run the simulation an ecology edit needs"),
    "p": ("screenshot", "screenshot to WORK/screenshots/"),
    "f12": ("screenshot", "screenshot to WORK/screenshots/"),
    "escape": ("quit", "quit"),
}
VIEW_KEYS = tuple(str(k) for k in range(1, 10))  # "1".."9": the named views, in order
HELD_KEYS = (*MOVES, "left_shift", "right_shift")


def known_keys() -> set[str]:
    """Every key name a script may press or hold."""
    return {*BINDINGS, *VIEW_KEYS, *HELD_KEYS}


def help_lines(view_names: list[str]) -> list[str]:
    lines = ["W A S D  swim forward / left / back / right     Q E  down / up",
             "drag with the left button  look    scroll  speed    shift  4x faster",
             "click  pick an individual (species, id, size, environment)"]
    for k, name in zip(VIEW_KEYS, view_names, strict=False):
        lines.append(f"{k}  fly to view {name}")
    by_command: dict[str, list[str]] = {}
    for key, (command, _text) in BINDINGS.items():
        by_command.setdefault(command, []).append(LABELS.get(key, key.upper()))
    texts = {command: text for command, text in BINDINGS.values()}
    lines += [f"{' / '.join(keys)}  {texts[command]}" for command, keys in by_command.items()]
    return lines


LABELS = {"left_bracket": "[", "right_bracket": "]", "period": ".", "escape": "Esc",
          "space": "Space", "tab": "Tab", "f1": "F1", "f12": "F12"}
