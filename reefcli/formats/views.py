"""views.json: the named cameras of a workspace (docs/workspace.md).

{"population_sha256": ..., "views": {"<name>": {"position": [x, y, z], "yaw": deg,
"pitch": deg, "fov": deg, "auto": true?}, ...}}: yaw from +x towards +y, pitch above the
horizon, fov vertical. ``auto`` marks a view reefcli chose itself, for the population whose
hash is stored beside the views; a view without it is the user's.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from reefcli.errors import ReefError
from reefcli.io.atomic import write_text
from reefcli.io.files import regular_file

VIEWS_FILE = "views.json"
MAX_BYTES = 4 * 2**20  # a few thousand cameras


def views_path(work: Path) -> Path:
    return Path(work) / VIEWS_FILE


def read_views(work: Path) -> dict[str, dict]:
    """The views, each checked (an error names the file and the view's field)."""
    path = views_path(work)
    if not path.exists():
        return {}
    regular_file(path, MAX_BYTES)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError) as exc:  # ValueError: not UTF-8, too deep
        raise ReefError(f"{path}: unreadable views file ({exc})") from None
    views = data.get("views") if isinstance(data, dict) else None
    if not isinstance(views, dict):
        raise ReefError(f"{path}: expected {{\"views\": {{name: view}}}}")
    for name, view in views.items():
        _check_view(path, name, view)
    return views


def stored_population(work: Path) -> str | None:
    """The population hash the auto views were chosen for (None when there is none)."""
    try:
        return json.loads(views_path(work).read_text(encoding="utf-8")).get(
            "population_sha256")
    except (OSError, ValueError, AttributeError):
        return None


def write_views(work: Path, population_sha256: str | None, views: dict[str, dict]) -> None:
    write_text(views_path(work), json.dumps({"population_sha256": population_sha256,
                                             "views": views}, indent=2) + "\n")


def _number(value, limit: float) -> bool:
    return (isinstance(value, int | float) and not isinstance(value, bool)
            and math.isfinite(value) and abs(value) <= limit)


def _check_view(path: Path, name: str, view) -> None:
    where = f"{path}: views.{name}"
    if not isinstance(view, dict):
        raise ReefError(f"{where}: expected an object with position, yaw, pitch, fov")
    pos = view.get("position")
    if not isinstance(pos, list) or len(pos) != 3 or not all(_number(v, 1e7) for v in pos):
        raise ReefError(f"{where}.position: expected [x, y, z], finite metres (got "
                        f"{pos!r:.60})")
    for key in ("yaw", "pitch"):
        if not _number(view.get(key), 1e6):
            raise ReefError(f"{where}.{key}: expected a finite number of degrees (got "
                            f"{view.get(key)!r:.40})")
    fov = view.get("fov", 60.0)
    if not _number(fov, 170.0) or not 1.0 <= fov <= 170.0:
        raise ReefError(f"{where}.fov: expected 1 to 170 degrees")
