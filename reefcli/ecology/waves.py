"""Linear (Airy) wave theory on a sloping bed, and the bed shear stress waves exert.

References: the dispersion relation and shoaling as in Dean & Dalrymple, *Water Wave
Mechanics for Engineers and Scientists* (1991); Nielsen (1992) wave friction factor; Jonsson
(1966) peak bed shear stress under oscillatory flow. All functions are vectorised over depth.
"""

from __future__ import annotations

import functools

import numpy as np

G = 9.80665  # standard gravity, m/s^2
FRICTION_FACTOR_MAX = 0.3  # Nielsen's formula diverges as A -> r; 0.3 is the usual rough-bed cap


def wavenumber(depth, period: float) -> np.ndarray:
    """k solving omega^2 = g k tanh(k h) for each depth h (m) and wave period T (s).

    Guo's (2002) explicit approximation (error < 0.75%) seeds Newton's method, which reaches
    machine precision in three steps.
    """
    h = np.asarray(depth, dtype=np.float64)
    omega = 2.0 * np.pi / period
    k0h = omega**2 * h / G
    x = omega * np.sqrt(np.maximum(h, 0.0) / G)
    with np.errstate(divide="ignore", invalid="ignore"):
        kh = k0h * (1.0 - np.exp(-(x**2.5))) ** (-0.4)
        for _ in range(4):
            t = np.tanh(kh)
            f = kh * t - k0h
            df = t + kh * (1.0 - t * t)
            kh = kh - f / df
        k = kh / h
    return k


def group_velocity(k, depth, period: float) -> np.ndarray:
    """Cg = c/2 (1 + 2kh / sinh 2kh), the speed at which wave energy travels."""
    omega = 2.0 * np.pi / period
    kh = np.minimum(np.asarray(k) * np.asarray(depth), 50.0)
    c = omega / k
    return 0.5 * c * (1.0 + 2.0 * kh / np.sinh(2.0 * kh))


def shoaling_coefficient(k, depth, period: float) -> np.ndarray:
    """Ks = sqrt(Cg0 / Cg): height change of a wave entering depth h from deep water."""
    cg0 = G * period / (4.0 * np.pi)
    return np.sqrt(cg0 / group_velocity(k, depth, period))


# Ks depends on the depth only through k0 h = omega^2 h / g (kh solves kh tanh kh = k0 h, and
# Ks^2 = kh / (k0 h (1 + 2 kh / sinh 2 kh))): one table over k0 h serves every period.
SHOALING_TABLE = (1e-9, 60.0, 2**16)  # k0 h from, to, points (log-spaced)


@functools.cache
def _shoaling_table() -> tuple[np.ndarray, float, float]:
    """Ks at log-spaced k0 h, exact by the Newton solution of the dispersion relation; the
    log of the first k0 h, and points per unit of log k0 h."""
    lo, hi, n = SHOALING_TABLE
    a, b = np.log(lo), np.log(hi)
    k0h = np.exp(np.linspace(a, b, n))
    kh = wavenumber(k0h * G, 2.0 * np.pi) * k0h * G  # omega = 1, h = k0h g: k h
    ks2 = kh / (k0h * (1.0 + 2.0 * kh / np.sinh(np.minimum(2.0 * kh, 700.0))))
    return np.sqrt(ks2), float(a), (n - 1) / (b - a)


def shoaling_by_depth(depth, period: float) -> np.ndarray:
    """shoaling_coefficient from the depth alone, read from a table of Ks over log k0 h
    (linear between 65,536 points: within 1e-8 of the Newton solution, some fifty times
    faster). Deep water (k0 h past the table) has Ks = 1; the shallowest end follows the
    long-wave limit Ks = (4 k0 h)^(-1/4). The wave field of a whole map reads it."""
    from reefcli.ecology.wave_table import shoaling_lookup

    table, a, per = _shoaling_table()
    omega = 2.0 * np.pi / period
    h = np.ascontiguousarray(depth, dtype=np.float64)
    out = np.empty_like(h)
    shoaling_lookup(h.ravel(), omega * omega / G, table, a, per, out.ravel())
    return out


def orbital_velocity(height, k, depth, period: float) -> np.ndarray:
    """Peak near-bed orbital velocity u_b = pi H / (T sinh k h)  (m/s)."""
    kh = np.minimum(np.asarray(k) * np.asarray(depth), 50.0)
    return np.pi * np.asarray(height) / (period * np.sinh(kh))


def excursion_amplitude(u_b, period: float) -> np.ndarray:
    """Near-bed orbital excursion A = u_b T / (2 pi)  (m)."""
    return np.asarray(u_b) * period / (2.0 * np.pi)


def friction_factor(roughness: float, excursion) -> np.ndarray:
    """Nielsen (1992): f_w = exp(5.5 (r/A)^0.2 - 6.3), capped at FRICTION_FACTOR_MAX."""
    a = np.asarray(excursion, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        fw = np.exp(5.5 * (roughness / a) ** 0.2 - 6.3)
    return np.where(a > 0, np.minimum(fw, FRICTION_FACTOR_MAX), FRICTION_FACTOR_MAX)


def bed_shear_stress(u_b, friction, density: float) -> np.ndarray:
    """Jonsson (1966): peak bed shear stress tau = 0.5 rho f_w u_b^2  (Pa)."""
    return 0.5 * density * np.asarray(friction) * np.asarray(u_b) ** 2


def local_wave_height(offshore_height: float, k, depth, period: float, breaking_index: float,
                      shoaling: bool = True) -> np.ndarray:
    """Shoaled height, limited by depth-induced breaking H <= gamma h."""
    h = np.asarray(depth, dtype=np.float64)
    height = offshore_height * (shoaling_coefficient(k, h, period) if shoaling else 1.0)
    return np.minimum(height, breaking_index * h)
