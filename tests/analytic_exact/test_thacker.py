"""Thacker's paraboloid-bowl solutions: SWE residuals, volume, shoreline, SWASHES formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim.analytic import (
    thacker_bed,
    thacker_planar,
    thacker_planar_omega,
    thacker_radial,
    thacker_radial_omega,
    thacker_volume,
)

from ._swe_fd import min_over_stencil_2d, residual_2d

G = 9.81
A, H0 = 1.0, 0.1  # SWASHES geometry
ETA, R0 = 0.5, 0.8  # SWASHES amplitudes
XC, YC = 2.0, 2.0  # SWASHES puts the axis at (L/2, L/2), L = 4 m


def _bed_gradient(x, y):
    return 2 * H0 * (x - XC) / A**2, 2 * H0 * (y - YC) / A**2


def _planar(x, y, t, g=G):
    return thacker_planar(x, y, t, a=A, h0=H0, eta=ETA, g=g, xc=XC, yc=YC)


def _radial(x, y, t, g=G):
    return thacker_radial(x, y, t, a=A, h0=H0, r0=R0, g=g, xc=XC, yc=YC)


SOLUTIONS = {
    "planar": (_planar, thacker_planar_omega(a=A, h0=H0)),
    "radial": (_radial, thacker_radial_omega(a=A, h0=H0)),
}


def _wet_sample(solution, omega, *, delta, dt, n=4000, seed=1):
    """Random space-time points whose whole FD stencil is well inside the wet region."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(XC - 1.6 * A, XC + 1.6 * A, n)
    y = rng.uniform(YC - 1.6 * A, YC + 1.6 * A, n)
    t = rng.uniform(0.0, 2 * math.pi / omega, n)

    def depth(xx, yy, tt):
        return solution(xx, yy, tt)[1]

    keep = min_over_stencil_2d(depth, x, y, t, delta=delta, dt=dt) > 0.05 * H0
    assert keep.sum() > n // 5
    return x[keep], y[keep], t[keep]


@pytest.mark.parametrize("name", sorted(SOLUTIONS))
def test_thacker_satisfies_swe(name):
    solution, omega = SOLUTIONS[name]
    delta, dt = 1e-4 * A, 1e-4 / omega
    x, y, t = _wet_sample(solution, omega, delta=delta, dt=dt)

    def shallow(xx, yy, tt, g=G):
        _, h, u, v = solution(xx, yy, tt, g=g)
        return h, u, v

    mass, mom_x, mom_y = residual_2d(shallow, x, y, t, delta=delta, dt=dt, g=G,
                                     bed_gradient=_bed_gradient)
    mass_scale = H0 * omega  # size of h_t
    momentum_scale = G * H0 * H0 / A  # size of g h z_x
    assert np.max(np.abs(mass)) / mass_scale < 1e-6
    assert np.max(np.abs(mom_x)) / momentum_scale < 1e-6
    assert np.max(np.abs(mom_y)) / momentum_scale < 1e-6

    # the same check rejects the solution evaluated with a 2 % wrong gravity (wrong omega)
    def wrong(xx, yy, tt):
        return shallow(xx, yy, tt, g=1.02 * G)

    _, bad_x, bad_y = residual_2d(wrong, x, y, t, delta=delta, dt=dt, g=G,
                                  bed_gradient=_bed_gradient)
    assert max(np.max(np.abs(bad_x)), np.max(np.abs(bad_y))) / momentum_scale > 1e-3


@pytest.mark.parametrize("name", sorted(SOLUTIONS))
def test_thacker_conserves_volume(name):
    solution, omega = SOLUTIONS[name]
    n = 1200
    edges = np.linspace(XC - 2.0, XC + 2.0, n + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    cell = (edges[1] - edges[0]) ** 2
    xx, yy = np.meshgrid(centres, centres, indexing="ij")
    exact = thacker_volume(a=A, h0=H0)
    assert exact == pytest.approx(math.pi * H0 * A**2 / 2)
    volumes = []
    for t in np.linspace(0.0, 2 * math.pi / omega, 9):
        _, h, _, _ = solution(xx, yy, t)
        assert np.all(h >= 0.0)
        assert h[0, :].max() == h[-1, :].max() == 0.0  # the water stays inside the box
        volumes.append(np.sum(h) * cell)
    np.testing.assert_allclose(volumes, exact, rtol=5e-6)


def test_thacker_volume_check_is_sensitive():
    # a lens of radius 1.001 a (0.2 % more volume) would fail the 5e-6 tolerance above
    n = 1200
    edges = np.linspace(XC - 2.0, XC + 2.0, n + 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    xx, yy = np.meshgrid(centres, centres, indexing="ij")
    _, h, _, _ = thacker_planar(xx, yy, 0.3, a=1.001 * A, h0=H0, eta=ETA, xc=XC, yc=YC)
    volume = np.sum(h) * (edges[1] - edges[0]) ** 2
    assert abs(volume / thacker_volume(a=A, h0=H0) - 1) > 1e-3


@pytest.mark.parametrize("name", sorted(SOLUTIONS))
def test_thacker_is_periodic(name):
    solution, omega = SOLUTIONS[name]
    x = np.linspace(XC - 1.5, XC + 1.5, 61)[:, None]
    y = np.linspace(YC - 1.5, YC + 1.5, 61)[None, :]
    period = 2 * math.pi / omega
    for t in (0.0, 0.37 * period):
        z1, h1, u1, v1 = solution(x, y, t)
        z2, h2, u2, v2 = solution(x, y, t + 3 * period)
        np.testing.assert_array_equal(z1, z2)
        # compare momenta: a point on the shoreline may flip wet/dry by round-off
        for a_, b_ in ((h1, h2), (h1 * u1, h2 * u2), (h1 * v1, h2 * v2)):
            np.testing.assert_allclose(a_, b_, rtol=1e-10, atol=1e-12)


def test_planar_matches_swashes_formulas():
    # SWASHES 4.2.2 uses the bed h0 (r^2/a^2 - 1): its free surface is ours minus h0
    omega = thacker_planar_omega(a=A, h0=H0)
    x = np.linspace(0.0, 4.0, 81)[:, None]
    y = np.linspace(0.0, 4.0, 81)[None, :]
    for t in (0.0, 0.4, 1.9, 3.3):
        z, h, u, v = _planar(x, y, t)
        z_sw = H0 * (((x - XC) ** 2 + (y - YC) ** 2) / A**2 - 1)
        c, s = math.cos(omega * t), math.sin(omega * t)
        h_sw = ETA * H0 / A**2 * (2 * (x - XC) * c + 2 * (y - YC) * s - ETA) - z_sw
        h_sw = np.maximum(h_sw, 0.0)
        np.testing.assert_allclose(z - H0, z_sw, atol=1e-15)
        np.testing.assert_allclose(h, h_sw, atol=1e-15)
        wet = h > 0
        np.testing.assert_allclose(u[wet], -ETA * omega * s, rtol=1e-15)
        np.testing.assert_allclose(v[wet], ETA * omega * c, rtol=1e-15)
        assert np.all(u[~wet] == 0.0) and np.all(v[~wet] == 0.0)


def test_radial_matches_swashes_formulas():
    # SWASHES 4.2.1: A = (a^2 - r0^2)/(a^2 + r0^2), omega = sqrt(8 g h0)/a
    omega = thacker_radial_omega(a=A, h0=H0)
    assert omega == pytest.approx(math.sqrt(8 * G * H0) / A)
    amp = (A**2 - R0**2) / (A**2 + R0**2)
    x = np.linspace(0.0, 4.0, 81)[:, None]
    y = np.linspace(0.0, 4.0, 81)[None, :]
    r2 = (x - XC) ** 2 + (y - YC) ** 2
    for t in (0.0, 0.4, 1.1, 2.7):
        z, h, u, v = _radial(x, y, t)
        z_sw = H0 * (r2 / A**2 - 1)
        d = 1 - amp * math.cos(omega * t)
        stage_sw = H0 * (math.sqrt(1 - amp**2) / d - 1 - r2 / A**2 * ((1 - amp**2) / d**2 - 1))
        np.testing.assert_allclose(h, np.maximum(stage_sw - z_sw, 0.0), atol=1e-15)
        wet = h > 0
        rate = 0.5 * omega * amp * math.sin(omega * t) / d
        np.testing.assert_allclose(u[wet], (rate * (x - XC) + 0 * y)[wet], atol=1e-15)
        np.testing.assert_allclose(v[wet], (rate * (y - YC) + 0 * x)[wet], atol=1e-15)


def test_shorelines():
    omega = thacker_planar_omega(a=A, h0=H0)
    theta = np.linspace(0, 2 * math.pi, 50, endpoint=False)
    for t in (0.0, 1.0, 2.5):
        cx = XC + ETA * math.cos(omega * t)
        cy = YC + ETA * math.sin(omega * t)
        for factor, wet in ((1 - 1e-6, True), (1 + 1e-6, False)):
            x = cx + factor * A * np.cos(theta)
            y = cy + factor * A * np.sin(theta)
            assert np.all((_planar(x, y, t)[1] > 0) == wet)
    omega = thacker_radial_omega(a=A, h0=H0)
    amp = (A**2 - R0**2) / (A**2 + R0**2)
    # at t = 0 the water is at rest with its shoreline at sqrt(a r0)
    r_shore = math.sqrt(A * R0)
    for factor, wet in ((1 - 1e-6, True), (1 + 1e-6, False)):
        x = XC + factor * r_shore * np.cos(theta)
        y = YC + factor * r_shore * np.sin(theta)
        _, h, u, v = _radial(x, y, 0.0)
        assert np.all((h > 0) == wet)
        np.testing.assert_array_equal(u, 0.0)
        np.testing.assert_array_equal(v, 0.0)
    # half a period later the shoreline is at its widest, a sqrt((1 + A) / sqrt(1 - A^2))
    r_max = A * math.sqrt((1 + amp) / math.sqrt(1 - amp**2))
    half = math.pi / omega
    assert _radial(XC + r_max * (1 - 1e-6), YC, half)[1] > 0
    assert _radial(XC + r_max * (1 + 1e-6), YC, half)[1] == 0


def test_bed_datum_and_rest_state():
    x = np.linspace(-3, 3, 13)
    z = thacker_bed(x, 0.0, a=2.0, h0=0.5)
    np.testing.assert_allclose(z, 0.5 * x**2 / 4.0)
    assert z.min() == 0.0  # datum: the bottom of the bowl
    # r0 = a is the lake at rest: still level h0, shoreline r = a, no flow
    xx, yy = np.meshgrid(x, x)
    z, h, u, v = thacker_radial(xx, yy, 1.234, a=2.0, h0=0.5, r0=2.0)
    np.testing.assert_allclose(np.where(h > 0, z + h, 0.5), 0.5, rtol=1e-15)
    np.testing.assert_array_equal(h > 0, xx**2 + yy**2 < 4.0)
    assert np.all(u == 0.0) and np.all(v == 0.0)


def test_thacker_rejects_bad_input():
    with pytest.raises(ValueError, match="a must"):
        thacker_planar(0.0, 0.0, 0.0, a=0.0, h0=H0, eta=ETA)
    with pytest.raises(ValueError, match="r0"):
        thacker_radial(0.0, 0.0, 0.0, a=A, h0=H0, r0=-1.0)
    with pytest.raises(ValueError, match="h0"):
        thacker_bed(0.0, 0.0, a=A, h0=float("nan"))
