"""Linear wave theory, Nielsen friction and Jonsson shear stress against known values."""

import numpy as np
import pytest

from reefcli.ecology import waves

T = 10.0
OMEGA = 2 * np.pi / T


def test_dispersion_relation_is_satisfied():
    h = np.array([0.3, 1.0, 5.0, 20.0, 80.0, 400.0])
    k = waves.wavenumber(h, T)
    np.testing.assert_allclose(waves.G * k * np.tanh(k * h), OMEGA**2, rtol=1e-12)


def test_deep_water_limit():
    # kh >> 1: tanh(kh) = 1, so k = omega^2 / g (L0 = g T^2 / 2 pi = 156.08 m for T = 10 s)
    k = waves.wavenumber(np.array([1000.0]), T)[0]
    assert k == pytest.approx(OMEGA**2 / waves.G, rel=1e-9)
    assert 2 * np.pi / k == pytest.approx(156.08, abs=0.01)


def test_shallow_water_limit():
    # kh << 1: c = sqrt(g h)
    h = 0.05
    k = waves.wavenumber(np.array([h]), 60.0)[0]
    assert (2 * np.pi / 60.0) / k == pytest.approx(np.sqrt(waves.G * h), rel=1e-4)


def test_mid_depth_table_value():
    # Dean & Dalrymple, Table C-1: h/L0 = 0.10 -> h/L = 0.1410 (kh = 0.8858)
    L0 = waves.G * T**2 / (2 * np.pi)
    h = 0.1 * L0
    k = waves.wavenumber(np.array([h]), T)[0]
    assert h * k / (2 * np.pi) == pytest.approx(0.1410, abs=5e-5)


def test_shoaling_coefficient_known_value():
    # Table C-1 at h/L0 = 0.10: Ks (H/H0') = 0.9327
    L0 = waves.G * T**2 / (2 * np.pi)
    h = np.array([0.1 * L0])
    k = waves.wavenumber(h, T)
    assert waves.shoaling_coefficient(k, h, T)[0] == pytest.approx(0.9327, abs=1e-4)


def test_orbital_velocity_hand_computed():
    # H = 1 m, T = 10 s, h = 10 m: k0 h = 0.40257, so kh tanh kh = 0.40257 gives kh = 0.6803,
    # sinh kh = 0.7340 and u_b = pi / (10 * 0.7340) = 0.4280 m/s
    h = np.array([10.0])
    k = waves.wavenumber(h, T)
    kh = k[0] * 10.0
    assert kh == pytest.approx(0.6803, abs=1e-4)
    u_b = waves.orbital_velocity(np.array([1.0]), k, h, T)[0]
    assert u_b == pytest.approx(np.pi / (T * np.sinh(kh)), rel=1e-12)
    assert u_b == pytest.approx(0.4280, abs=1e-4)


def test_excursion_and_nielsen_friction_hand_computed():
    A = waves.excursion_amplitude(np.array([1.0]), T)[0]
    assert A == pytest.approx(T / (2 * np.pi))
    # r = 0.1 m, A = 1.5915 m: (r/A)^0.2 = 0.5749, fw = exp(5.5 * 0.5749 - 6.3) = 0.04338
    fw = waves.friction_factor(0.1, np.array([A]))[0]
    assert fw == pytest.approx(np.exp(5.5 * (0.1 / A) ** 0.2 - 6.3), rel=1e-12)
    assert fw == pytest.approx(0.04338, abs=2e-5)


def test_friction_factor_is_capped_for_tiny_excursions():
    fw = waves.friction_factor(0.1, np.array([1e-6, 0.0]))
    assert np.all(fw == waves.FRICTION_FACTOR_MAX)


def test_jonsson_shear_stress_hand_computed():
    # tau = 0.5 * 1025 * 0.04 * 1.2^2 = 29.52 Pa
    tau = waves.bed_shear_stress(np.array([1.2]), np.array([0.04]), 1025.0)[0]
    assert tau == pytest.approx(29.52)


def test_depth_limited_breaking():
    h = np.array([0.5, 1.0, 2.0, 50.0])
    k = waves.wavenumber(h, T)
    H = waves.local_wave_height(3.0, k, h, T, 0.78)
    assert np.all(H <= 0.78 * h + 1e-12)
    assert H[0] == pytest.approx(0.39)
    assert H[-1] == pytest.approx(3.0 * waves.shoaling_coefficient(k, h, T)[-1])


@pytest.mark.parametrize("period", [3.0, 8.0, 14.0, 20.0])
def test_tabulated_shoaling_matches_the_dispersion_relation(period):
    """The wave field's table of Ks over k0 h against the Newton solution, from 1 mm to the
    deep ocean: within 1e-8, and exact in the limits (deep: 1; long waves: (4 k0 h)^-1/4)."""
    depth = np.geomspace(1e-3, 3000.0, 200_001)
    exact = waves.shoaling_coefficient(waves.wavenumber(depth, period), depth, period)
    got = waves.shoaling_by_depth(depth, period)
    assert np.max(np.abs(got / exact - 1.0)) < 1e-8
    k0 = (2 * np.pi / period) ** 2 / waves.G
    assert waves.shoaling_by_depth(np.array([1e5]), period)[0] == 1.0
    assert waves.shoaling_by_depth(np.array([1e-12]), period)[0] == pytest.approx(
        (4 * k0 * 1e-12) ** -0.25, rel=1e-12)
    assert waves.shoaling_by_depth(depth.reshape(-1, 1), period).shape == (len(depth), 1)
