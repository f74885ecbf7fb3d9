"""The turtle: interprets an expanded word into parts, soft-branch control chains and tips.

The operations it runs are registered in ``ops_moves``, ``ops_shapes`` and ``ops_tips``
(importing ``reefcli.grammar`` loads them all).

Turtle frame: local +z is the heading, +x left, +y up. ``F`` draws a branch segment (chained
into one tube per branch), shape operations place closed primitives at the turtle, ``on``
moves the turtle onto a labelled part's surface, ``controls`` marks the current branch as
soft (control points for the dynamics), ``tip``/``scatter``/``ring`` emit tip anchors.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from reefcli.geometry import frames, kernels, primitives
from reefcli.grammar.errors import GrammarError, located
from reefcli.grammar.expand import POP, PUSH, Module

MIN_RADIUS = 1e-3  # m; thinner tubes make needle triangles the checks reject
LARGEST_ARGUMENT = 1e6  # any length, angle or count an operation takes
TEXT_ARGUMENTS = {"part", "kind"}
LIST_ARGUMENTS = {"xs", "ys", "radii", "heights"}  # profiles
# Resolution and count arguments: the GPU rounds base meshes (PN-AEN), so a few dozen
# segments is already smooth; scatter and ring place at most this many tips per call.
COUNT_LIMITS = {"segments": (3, 128), "rings": (1, 64), "steps": (1, 512),
                "count": (0, 10_000), "controls": (2, 64), ("controls", "count"): (2, 64)}
_COUNTED = {key if isinstance(key, str) else key[1] for key in COUNT_LIMITS}


@dataclass
class Tip:
    position: np.ndarray  # (3,)
    direction: np.ndarray  # (3,) unit, outward
    scale: float
    kind: str


@dataclass
class Build:
    parts: list = field(default_factory=list)  # manifold3d.Manifold
    # ((n, 3) points base to tip, "branch" | "tip", index of the tip it belongs to or -1)
    chains: list = field(default_factory=list)
    tips: list[Tip] = field(default_factory=list)
    labelled: dict = field(default_factory=dict)  # label -> (surface function, frame)


@dataclass
class _Branch:
    points: list = field(default_factory=list)
    radii: list = field(default_factory=list)
    controls: int = 0


class Turtle:
    def __init__(self, rng: np.random.Generator, path: str, source: str, segments: int = 8):
        self.rng = rng
        self.path, self.source = path, source
        self.segments = segments
        self.frame = frames.identity()
        self.width = 0.02
        self.branch = _Branch()
        self.stack: list = []
        self.build = Build()
        self.last_axis: tuple | None = None  # (start, end) of the latest cone/blade
        self.module: Module | None = None

    # -- helpers ----------------------------------------------------------------------------
    def error(self, message: str):
        pos = self.module.pos
        return located(self.path, self.source, pos.line, pos.column, message)

    @property
    def position(self) -> np.ndarray:
        return self.frame[:3, 3].copy()

    @property
    def heading(self) -> np.ndarray:
        return self.frame[:3, 2].copy()

    # The frame changes in place: whatever keeps a frame (the branch stack, labelled parts)
    # keeps a copy.
    def rotate(self, local_axis: int, degrees: float) -> None:
        """Turn about one of the turtle's own axes: frame @ R, written as the mix of the two
        other columns it amounts to (the turtle turns thousands of times per individual)."""
        a = math.radians(degrees)
        kernels.turn(self.frame, (local_axis + 1) % 3, (local_axis + 2) % 3, math.cos(a),
                     math.sin(a))

    def advance(self, length: float) -> None:
        kernels.advance(self.frame, float(length))

    def close_branch(self) -> None:
        b = self.branch
        if len(b.points) >= 2:
            pts = np.array(b.points)
            radii = np.maximum(np.array(b.radii), MIN_RADIUS)
            try:
                self.build.parts.append(primitives.tube(pts, radii, segments=self.segments))
            except ValueError as exc:  # zero-length segments, NaN: values the grammar made
                raise self.error(f"the branch ending here: {exc}") from None
            if b.controls:
                self.build.chains.append((_along(pts, b.controls), "branch", -1))
        elif b.controls and self.last_axis is not None:
            self.build.chains.append((_along(np.asarray(self.last_axis), b.controls), "branch",
                                      -1))
        self.branch = _Branch()

    def place(self, part, label, surface=None) -> None:
        self.build.parts.append(part)
        if label is not None:
            if surface is None:
                raise self.error("this operation's parts cannot be used with on() or scatter()")
            self.build.labelled[label] = (surface, self.frame.copy())

    def labelled_surface(self, label: str):
        """(surface function, frame) of a labelled part."""
        if label not in self.build.labelled:
            known = ", ".join(sorted(self.build.labelled)) or "none yet"
            raise self.error(f"no part labelled {label!r} (labelled so far: {known})")
        return self.build.labelled[label]

    def surface_point(self, label: str, azimuth: float, elevation: float):
        surface, frame = self.labelled_surface(label)
        p, n = surface(azimuth, elevation)  # broadcasts over arrays of angles
        normal = n @ frame[:3, :3].T  # labelled frames are rigid: normals map like vectors
        return frames.apply(frame, p), normal / np.linalg.norm(normal, axis=-1, keepdims=True)

    # -- running a word ---------------------------------------------------------------------
    def _check(self, module: Module) -> None:
        """Arguments are numbers in range before an operation builds anything: a tube of a
        million segments, or a NaN length, is the grammar's (or species file's) error."""
        for name, value in module.args.items():
            kind = type(value)
            if (kind is float or kind is int) and name not in _COUNTED and \
                    -LARGEST_ARGUMENT <= value <= LARGEST_ARGUMENT:
                continue  # the common case, cheaply (NaN fails the comparison)
            if value is None or isinstance(value, bool):
                continue  # defaults left out, and flags
            if isinstance(value, str) and name in TEXT_ARGUMENTS:
                continue  # labels and tip kinds: the operation checks those
            if isinstance(value, list | tuple) and name in LIST_ARGUMENTS:
                values = value
            else:
                values = [value]
            for item in values:
                self._check_number(module, name, item)

    def _check_number(self, module: Module, name: str, value) -> None:
        if (isinstance(value, bool) or not isinstance(value, int | float | np.number)
                or not math.isfinite(value)):
            raise self.error(f"{module.symbol}(): {name} must be a finite number "
                             f"(got {value!r:.60})")
        if abs(value) > LARGEST_ARGUMENT:
            raise self.error(f"{module.symbol}(): {name} = {value:g} is out of range "
                             f"(|x| <= {LARGEST_ARGUMENT:g})")
        limits = COUNT_LIMITS.get((module.symbol, name)) or COUNT_LIMITS.get(name)
        if limits is not None:
            lo, hi = limits
            if not float(value).is_integer() or not lo <= value <= hi:
                raise self.error(f"{module.symbol}(): {name} must be a whole number in "
                                 f"{lo}..{hi} (got {value:g})")

    def run(self, word: list) -> Build:
        from reefcli.grammar.operations import OPERATIONS

        for token in word:
            if token is PUSH:
                self.stack.append((self.frame.copy(), self.width, self.branch, self.last_axis))
                self.branch = _Branch()
            elif token is POP:
                self.close_branch()
                self.frame, self.width, self.branch, self.last_axis = self.stack.pop()
            else:
                self.module = token
                self._check(token)
                try:
                    OPERATIONS[token.symbol].run(self, token.args, token.label)
                except GrammarError:
                    raise
                except (TypeError, ValueError, OverflowError, ZeroDivisionError) as exc:
                    # a value of the wrong kind or size that the checks above let through
                    raise self.error(f"{token.symbol}(): {exc}") from None
        self.close_branch()
        return self.build


def _along(points: np.ndarray, count: int) -> np.ndarray:
    """``count`` points evenly spaced by arc length from the first point to the last."""
    return kernels.along(np.ascontiguousarray(points, dtype=np.float64), max(int(count), 2))
