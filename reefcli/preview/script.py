"""Scripted preview sessions (``--script FILE``): timed actions, one per line, for reproducible
reviews and for tests.

    # seconds from the first frame shown, an action, its arguments
    0.0  view seabed-1
    0.5  key f                  # a press and release (f: the wireframe toggle)
    1.0  hold w 0.8             # held for 0.8 s
    2.0  mouse 40 -10           # a mouse look of (dx, dy) pixels
    2.5  click 640 360          # a pick at a window pixel (top-left origin)
    3.0  screenshot shot.png    # relative paths: beside the script
    3.0  stats shot.json        # the HUD's numbers and the last pick
    4.0  quit

Blank lines and ``#`` comments are skipped. Times must not go backwards. An error names the
file, the line and what was expected.
"""

from __future__ import annotations

import shlex
from dataclasses import dataclass
from pathlib import Path

from reefcli.errors import ReefError

# action -> (argument names, their types); "path" is a file name resolved beside the script
ACTIONS = {
    "key": (("name",), (str,)),
    "hold": (("name", "seconds"), (str, float)),
    "mouse": (("dx", "dy"), (float, float)),
    "click": (("x", "y"), (float, float)),
    "view": (("name",), (str,)),
    "screenshot": (("file",), ("path",)),
    "stats": (("file",), ("path",)),
    "quit": ((), ()),
}


@dataclass(frozen=True)
class Action:
    at: float  # seconds from the first frame shown
    name: str
    args: tuple
    line: int


def parse_script(path: Path, known_keys: set[str] | None = None) -> list[Action]:
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ReefError(f"{path}: cannot read the script ({exc})") from None
    actions: list[Action] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        where = f"{path}:{number}"
        try:
            words = shlex.split(raw, comments=True)
        except ValueError as exc:
            raise ReefError(f"{where}: {exc}") from None
        if not words:
            continue
        actions.append(_action(where, number, words, path.parent, known_keys))
        if len(actions) > 1 and actions[-1].at < actions[-2].at:
            raise ReefError(f"{where}: time {actions[-1].at:g} s is before the previous "
                            f"line's {actions[-2].at:g} s (times must not go backwards)")
    return actions


def _action(where: str, number: int, words: list[str], base: Path,
            known_keys: set[str] | None) -> Action:
    try:
        at = float(words[0])
    except ValueError:
        raise ReefError(f"{where}: {words[0]!r}: expected the seconds from the first frame "
                        f"(a number), then an action") from None
    if not at >= 0.0 or at == float("inf"):
        raise ReefError(f"{where}: time {words[0]}: expected finite seconds >= 0")
    if len(words) < 2:
        raise ReefError(f"{where}: no action after the time; expected one of "
                        f"{', '.join(ACTIONS)}")
    name, given = words[1], words[2:]
    if name not in ACTIONS:
        raise ReefError(f"{where}: unknown action {name!r}; expected one of "
                        f"{', '.join(ACTIONS)}")
    names, types = ACTIONS[name]
    if len(given) != len(names):
        usage = " ".join(f"<{n}>" for n in names)
        raise ReefError(f"{where}: {name} takes {len(names)} argument(s): "
                        f"{name} {usage}".rstrip())
    args = []
    for arg_name, kind, value in zip(names, types, given, strict=True):
        if kind is float:
            try:
                number_value = float(value)
            except ValueError:
                raise ReefError(f"{where}: {name} {arg_name} {value!r}: expected a "
                                f"number") from None
            if number_value != number_value or abs(number_value) == float("inf"):
                raise ReefError(f"{where}: {name} {arg_name} {value!r}: expected a finite "
                                f"number")
            if arg_name == "seconds" and number_value < 0:
                raise ReefError(f"{where}: hold seconds {value}: expected >= 0")
            args.append(number_value)
        elif kind == "path":
            target = Path(value)
            args.append(target if target.is_absolute() else base / target)
        else:
            args.append(value)
    if name in ("key", "hold") and known_keys is not None and args[0] not in known_keys:
        raise ReefError(f"{where}: {name} {args[0]!r}: no such key; expected one of "
                        f"{', '.join(sorted(known_keys))}")
    return Action(at, name, tuple(args), number)


AFTER_FRAME = ("click", "screenshot", "stats")  # they read the frame drawn after the others


class ScriptPlayer:
    """Hands out the actions whose time has come, in order, as (before, after) the next
    frame: actions that read the frame (click, screenshot, stats) see every action before
    them applied, so a batch ends at the first action before the frame that follows one
    after it. A ``hold`` presses its key at once and releases it when its seconds are up."""

    def __init__(self, actions: list[Action]):
        self.pending = list(actions)
        self.releases: list[tuple[float, str]] = []

    def due(self, elapsed: float) -> tuple[list[Action], list[Action], list[str]]:
        """(actions before the frame, actions after it, keys whose hold has ended). A hold
        lasts its seconds from the frame that pressed it (frames may come late)."""
        released = [k for t, k in self.releases if t <= elapsed]
        self.releases = [(t, k) for t, k in self.releases if t > elapsed]
        before, after = [], []
        while self.pending and self.pending[0].at <= elapsed:
            action = self.pending[0]
            if action.name in AFTER_FRAME:
                after.append(action)
            elif after:
                break
            else:
                before.append(action)
                if action.name == "hold":
                    self.releases.append((elapsed + action.args[1], action.args[0]))
            self.pending.pop(0)
        return before, after, released

    @property
    def finished(self) -> bool:
        return not self.pending and not self.releases
