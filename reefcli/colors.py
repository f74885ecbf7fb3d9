"""Colour encodings: sRGB to linear and back, and '#rrggbb' species colours."""

from __future__ import annotations

import numpy as np


def srgb_to_linear(c) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c) -> np.ndarray:
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, 12.92 * c, 1.055 * c ** (1 / 2.4) - 0.055)


def hex_rgb(color: str) -> np.ndarray:
    """'#rrggbb' -> sRGB (3,) in [0, 1]."""
    return np.array([int(color[i:i + 2], 16) / 255.0 for i in (1, 3, 5)])


PALE = np.array([0.93, 0.92, 0.88])  # sRGB of a bleached colony's bare skeleton
YOUNG_STEPS = 10.0  # a recruit's paleness fades over its first steps (e-folding)


def individual_colors(color: str, variation, seed: int, ids, vigor, age) -> np.ndarray:
    """(n, 3) sRGB colours of individuals of a species whose colour is ``color``: hue,
    saturation and value drawn per individual within ``variation``'s ranges (from the seed
    and the id alone), then paler towards a bleached white with stress (vigor under 0.5)
    and youth (docs/species.md#colour)."""
    from matplotlib.colors import hsv_to_rgb, rgb_to_hsv

    from reefcli import rng

    n = len(np.asarray(ids))
    u = rng.keyed_uniform(seed, "render.colour", ids, 3) * 2.0 - 1.0
    hsv = np.repeat(rgb_to_hsv(hex_rgb(color))[None, :], n, axis=0)
    hsv[:, 0] = np.mod(hsv[:, 0] + u[:, 0] * variation.hue_deg / 360.0, 1.0)
    hsv[:, 1] = np.clip(hsv[:, 1] * (1.0 + u[:, 1] * variation.saturation), 0.0, 1.0)
    hsv[:, 2] = np.clip(hsv[:, 2] * (1.0 + u[:, 2] * variation.value), 0.0, 1.0)
    rgb = hsv_to_rgb(hsv)
    stress = np.clip((0.5 - np.asarray(vigor, np.float64)) / 0.5, 0.0, 1.0)
    young = np.exp(-np.maximum(np.asarray(age, np.float64), 0.0) / YOUNG_STEPS)
    pale = 1.0 - (1.0 - variation.stress_pale * stress) * (1.0 - variation.young_pale * young)
    return rgb + (PALE - rgb) * pale[:, None]


def individual_tints(color: str, variation, seed: int, ids, vigor, age) -> np.ndarray:
    """(n, 3) float32 linear multipliers of the species' own colour (and of its baked albedo
    map, painted in it): individual_colors over the species colour, in linear light."""
    base = np.maximum(srgb_to_linear(hex_rgb(color)), 1e-3)
    colors = srgb_to_linear(individual_colors(color, variation, seed, ids, vigor, age))
    return (colors / base).astype(np.float32)
