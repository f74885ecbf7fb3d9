"""What the preview shows and how: the toggles, the species filter, the detail while moving,
and the HUD's numbers. Plain data, no GL: the session turns it into renderer arguments.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from reefcli.render.look import Look

# While the camera moves, frames are drawn at this share of the window's pixels (scaled up
# into the window), with tessellated edges this many times longer and individuals under this
# many pixels across left out; the still frame after the move is drawn at full detail.
MOVING_SCALE = 0.5
MOVING_QUALITY = 2.5
MOVING_DETAIL_PIXELS = 4.0
FILTER_MODES = ("all", "only", "hide", "none")  # none: the bare seabed
# auto: the lower detail while the camera moves; interactive: always; full: never.
DETAIL_MODES = ("auto", "interactive", "full")
STEP_S = 1.0 / 30.0


@dataclass
class Toggles:
    hud: bool = True
    help: bool = False
    wireframe: bool = False
    lod_colors: bool = False
    base_only: bool = False
    tips: bool = True
    impostors: bool = True
    terrain: bool = True
    fog: bool = True
    caustics: bool = True
    god_rays: bool = True
    snow: bool = True
    shadows: bool = True
    contact: bool = True
    paused: bool = False
    dynamics: bool = True

    def flip(self, name: str) -> bool:
        setattr(self, name, not getattr(self, name))
        return getattr(self, name)


@dataclass
class SpeciesFilter:
    species: list[str]  # the reef's decoded species, in the renderer's order
    mode: str = "all"
    index: int = 0

    def cycle_mode(self) -> None:
        self.mode = FILTER_MODES[(FILTER_MODES.index(self.mode) + 1) % len(FILTER_MODES)]

    def step(self, by: int) -> None:
        if self.species:
            self.index = (self.index + by) % len(self.species)

    def set(self, mode: str, sid: str) -> None:
        self.mode, self.index = mode, self.species.index(sid)

    @property
    def current(self) -> str | None:
        return self.species[self.index] if self.species else None

    def mask(self) -> np.ndarray | None:
        """Bool per species, None when all are shown."""
        if self.mode == "all" or not self.species:
            return None
        mask = np.zeros(len(self.species), bool)
        if self.mode == "none":
            return mask
        mask[self.index] = True
        return mask if self.mode == "only" else ~mask

    def describe(self) -> str:
        if self.mode in ("all", "none"):
            return {"all": "all species", "none": "no species (the seabed)"}[self.mode]
        return f"{'only' if self.mode == 'only' else 'all but'} {self.current}"


@dataclass
class FrameRate:
    """Frames per second from the time between shown frames (a running mean), and the
    session's totals per detail ("full", "moving"): frames and the seconds they took, each
    frame counted with the time since the one before it."""

    fps: float = 0.0
    frame_ms: float = 0.0
    frames: int = 0
    _last: float | None = None
    totals: dict = field(default_factory=lambda: {"full": [0, 0.0], "moving": [0, 0.0]})

    def tick(self, now: float, frame_ms: float, detail: str = "full") -> None:
        if self._last is not None:
            dt = max(now - self._last, 1e-6)
            self.fps = 1.0 / dt if self.frames < 2 else 0.8 * self.fps + 0.2 / dt
            self.totals[detail][0] += 1
            self.totals[detail][1] += dt
        self._last = now
        self.frame_ms = frame_ms
        self.frames += 1

    @property
    def mean_fps(self) -> float:
        """Frames per second over the whole session."""
        frames = sum(n for n, _s in self.totals.values())
        seconds = sum(s for _n, s in self.totals.values())
        return frames / seconds if seconds > 0 else 0.0


def look_for(toggles: Toggles, moving: bool) -> Look:
    look = Look(fog=toggles.fog, caustics=toggles.caustics, god_rays=toggles.god_rays,
                snow=toggles.snow, lod_colors=toggles.lod_colors,
                wireframe=toggles.wireframe, shadows=toggles.shadows,
                contact=toggles.contact)
    if moving:  # the moving frames leave the shadows out: the still frame has them
        look = replace(look, quality=look.quality * MOVING_QUALITY,
                       detail_pixels=max(look.detail_pixels, MOVING_DETAIL_PIXELS),
                       shadows=False)
    return look


def render_size(window: tuple[int, int], moving: bool) -> tuple[int, int]:
    if not moving:
        return window
    return (max(1, round(window[0] * MOVING_SCALE)), max(1, round(window[1] * MOVING_SCALE)))
