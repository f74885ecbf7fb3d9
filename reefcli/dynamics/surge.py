"""The ambient surge: the near-bed orbital velocity of the waves (the simulate stage's
``orbital_velocity`` map, linear wave theory) swaying every soft part in the wave's rhythm.

The water there moves as u(t) = A sin(omega t + phase), A along the wave's direction with
the orbital velocity's amplitude, omega = 2 pi / the site's wave period. A sheltered spot
(``shelter`` 0..1, e.g. inside a colony or behind a reef crest) sees its amplitude scaled by
1 - shelter. Shallow individuals sit where the orbital velocity is larger, so they sway
more than deep ones.
"""

from __future__ import annotations

import math

import numpy as np


def surge_velocity(u_b: float, direction_deg: float, shelter: float = 0.0) -> np.ndarray:
    """(3,) amplitude of the water's velocity, m/s: horizontal, along ``direction_deg``
    (from +x towards +y)."""
    a = float(u_b) * (1.0 - min(max(float(shelter), 0.0), 1.0))
    d = math.radians(direction_deg)
    return np.array([a * math.cos(d), a * math.sin(d), 0.0])
