"""Ritter and Stoker dam-break solutions: conservation, jump conditions, invariants, limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from flotsim.analytic import ritter, stoker, stoker_middle_state

from ._swe_fd import residual_1d

G = 9.81


# ----------------------------------------------------------------------------- Ritter


def test_ritter_initial_step():
    x = np.array([-1.0, 4.999, 5.0, 7.0])
    h, u = ritter(x, 0.0, h0=2.0, x0=5.0)
    np.testing.assert_array_equal(h, [2.0, 2.0, 0.0, 0.0])
    np.testing.assert_array_equal(u, 0.0)


@pytest.mark.parametrize("t", [0.1, 0.7, 2.0])
def test_ritter_conserves_mass(t):
    h0, x0, half = 1.5, 3.0, 30.0  # wave stays inside [x0 - half, x0 + half] for t <= 2 s
    c0 = math.sqrt(G * h0)
    assert 2 * c0 * t < half

    def depth(x: float) -> float:
        return float(ritter(x, t, h0=h0, x0=x0)[0])

    mass, _ = quad(depth, x0 - half, x0 + half, points=[x0 - c0 * t, x0 + 2 * c0 * t],
                   epsabs=1e-13, epsrel=1e-13, limit=200)
    assert mass == pytest.approx(h0 * half, rel=1e-10)


def test_ritter_front_speed_and_head():
    h0, x0, t = 2.0, 0.0, 1.3
    c0 = math.sqrt(G * h0)
    front = x0 + 2 * c0 * t
    head = x0 - c0 * t
    eps = 1e-7
    h, u = ritter(np.array([front - eps, front + eps]), t, h0=h0, x0=x0)
    assert h[0] > 0.0 and h[0] < 1e-12  # h ~ (eps / t)^2 / (9 g) at the front
    assert h[1] == 0.0 and u[1] == 0.0
    assert u[0] == pytest.approx(2 * c0, rel=1e-7)  # fluid at the front moves at 2 c0
    h, u = ritter(np.array([head - eps, head + eps]), t, h0=h0, x0=x0)
    np.testing.assert_allclose(h, h0, rtol=1e-6)  # continuous at the rarefaction head
    np.testing.assert_allclose(u, 0.0, atol=1e-6)
    # the dam site has the self-similar values h = 4/9 h0, u = 2/3 c0 for every t > 0
    h, u = ritter(x0, np.array([0.1, 1.0, 10.0]), h0=h0, x0=x0)
    np.testing.assert_allclose(h, 4 / 9 * h0, rtol=1e-14)
    np.testing.assert_allclose(u, 2 / 3 * c0, rtol=1e-14)


def test_ritter_satisfies_swe_and_riemann_invariant():
    h0, x0 = 1.0, 0.0
    c0 = math.sqrt(G * h0)
    t = np.full(200, 1.0)
    x = np.linspace(x0 - 0.95 * c0, x0 + 1.95 * c0, 200)  # inside the fan, off its edges

    def sol(xx, tt):
        return ritter(xx, tt, h0=h0, x0=x0)

    mass, momentum = residual_1d(sol, x, t, dx=1e-4, dt=1e-4, g=G)
    assert np.max(np.abs(mass)) / (h0 * c0) < 1e-7
    assert np.max(np.abs(momentum)) / (G * h0 * h0) < 1e-7
    # the residual detects a wrong solution: the fan with another gravity
    mass_bad, mom_bad = residual_1d(sol, x, t, dx=1e-4, dt=1e-4, g=1.05 * G)
    assert np.max(np.abs(mom_bad)) / (G * h0 * h0) > 1e-3

    h, u = sol(x, t)
    np.testing.assert_allclose(u + 2 * np.sqrt(G * h), 2 * c0, rtol=1e-13)


def test_ritter_rejects_bad_input():
    with pytest.raises(ValueError, match="h0"):
        ritter(0.0, 1.0, h0=0.0, x0=0.0)
    with pytest.raises(ValueError, match="t must be"):
        ritter(0.0, -1.0, h0=1.0, x0=0.0)


def test_ritter_broadcasts_x_and_t():
    x = np.linspace(-5, 5, 7)[None, :]
    t = np.array([0.0, 0.5, 1.0])[:, None]
    h, u = ritter(x, t, h0=1.0, x0=0.0)
    assert h.shape == u.shape == (3, 7)
    np.testing.assert_array_equal(h[1], ritter(x[0], 0.5, h0=1.0, x0=0.0)[0])


# ----------------------------------------------------------------------------- Stoker


@pytest.mark.parametrize("h_left,h_right", [(1.0, 0.5), (10.0, 1.0), (0.005, 0.001), (1.0, 1e-6)])
def test_stoker_middle_state_rankine_hugoniot(h_left, h_right):
    h_m, u_m, s = stoker_middle_state(h_left, h_right, G)
    assert h_right < h_m < h_left
    # mass: S [h] = [h u];  momentum: S [h u] = [h u^2 + g h^2 / 2]  (right state at rest)
    mass_jump = s * (h_m - h_right) - h_m * u_m
    assert abs(mass_jump) <= 1e-12 * h_m * u_m
    momentum_flux_jump = h_m * u_m**2 + 0.5 * G * (h_m**2 - h_right**2)
    assert s * h_m * u_m == pytest.approx(momentum_flux_jump, rel=1e-12)
    # Riemann invariant of the left-facing rarefaction from still water
    c_l, c_m, c_r = (math.sqrt(G * h) for h in (h_left, h_m, h_right))
    assert u_m + 2 * c_m == pytest.approx(2 * c_l, rel=1e-14)
    # Lax entropy condition: characteristics run into the shock
    assert u_m + c_m > s > c_r
    # the polynomial form of the Stoker relation (SWASHES, eq. for c_m)
    poly_a = -8 * c_r**2 * c_m**2 * (c_l - c_m) ** 2
    poly_b = (c_m**2 - c_r**2) ** 2 * (c_m**2 + c_r**2)
    assert abs(poly_a + poly_b) <= 1e-12 * abs(poly_b)


def test_stoker_middle_state_similarity():
    # h_m / h_l depends only on h_r / h_l; velocities scale with sqrt(g h_l)
    ref = stoker_middle_state(1.0, 0.1, 1.0)
    for h_left, g in ((3.0, 9.81), (0.02, 1.62), (250.0, 9.81)):
        h_m, u_m, s = stoker_middle_state(h_left, 0.1 * h_left, g)
        scale = math.sqrt(g * h_left)
        assert h_m / h_left == pytest.approx(ref[0], rel=1e-13)
        assert u_m / scale == pytest.approx(ref[1], rel=1e-13)
        assert s / scale == pytest.approx(ref[2], rel=1e-13)


def test_stoker_profile_structure_and_continuity():
    h_left, h_right, x0, t = 2.0, 0.4, 10.0, 1.5
    h_m, u_m, s = stoker_middle_state(h_left, h_right, G)
    c_l, c_m = math.sqrt(G * h_left), math.sqrt(G * h_m)
    head, tail, shock = x0 - c_l * t, x0 + (u_m - c_m) * t, x0 + s * t
    eps = 1e-8
    pts = np.array([head - eps, head + eps, tail - eps, tail + eps, shock - eps, shock + eps])
    h, u = stoker(pts, t, h_left=h_left, h_right=h_right, x0=x0)
    np.testing.assert_allclose(h[:2], h_left, rtol=1e-6)
    np.testing.assert_allclose(h[2:4], h_m, rtol=1e-6)  # fan joins the middle state
    np.testing.assert_allclose(u[2:4], u_m, rtol=1e-6)
    assert h[4] == h_m and u[4] == u_m
    assert h[5] == h_right and u[5] == 0.0
    # Riemann invariant u + 2c is constant everywhere left of the shock
    x = np.linspace(head - 1.0, shock - 1e-6, 500)
    h, u = stoker(x, t, h_left=h_left, h_right=h_right, x0=x0)
    np.testing.assert_allclose(u + 2 * np.sqrt(G * h), 2 * c_l, rtol=1e-13)


def test_stoker_satisfies_swe_in_fan():
    h_left, h_right, x0, t = 1.0, 0.1, 0.0, 2.0
    h_m, u_m, _ = stoker_middle_state(h_left, h_right, G)
    c_l, c_m = math.sqrt(G * h_left), math.sqrt(G * h_m)
    x = np.linspace(x0 - 0.98 * c_l * t, x0 + (u_m - c_m) * t * 0.98, 300)
    tt = np.full_like(x, t)

    def sol(xx, ttt):
        return stoker(xx, ttt, h_left=h_left, h_right=h_right, x0=x0)

    mass, momentum = residual_1d(sol, x, tt, dx=1e-4, dt=1e-4, g=G)
    assert np.max(np.abs(mass)) / (h_left * c_l) < 1e-7
    assert np.max(np.abs(momentum)) / (G * h_left**2) < 1e-7


@pytest.mark.parametrize("t", [0.5, 2.0])
def test_stoker_conserves_mass(t):
    h_left, h_right, x0, half = 1.0, 0.2, 0.0, 40.0
    h_m, u_m, s = stoker_middle_state(h_left, h_right, G)
    c_l, c_m = math.sqrt(G * h_left), math.sqrt(G * h_m)

    def depth(x: float) -> float:
        return float(stoker(x, t, h_left=h_left, h_right=h_right, x0=x0)[0])

    breaks = [x0 - c_l * t, x0 + (u_m - c_m) * t, x0 + s * t]
    mass, _ = quad(depth, x0 - half, x0 + half, points=breaks, epsabs=1e-12, epsrel=1e-13,
                   limit=200)
    assert mass == pytest.approx(half * (h_left + h_right), rel=1e-10)


def test_stoker_tends_to_ritter_as_h_right_vanishes():
    h_left, x0, t = 1.0, 0.0, 2.0
    c_l = math.sqrt(G * h_left)
    x = np.linspace(-10.0, 20.0, 300_001)
    dx = x[1] - x[0]
    h_r, u_r = ritter(x, t, h0=h_left, x0=x0)
    mass = np.sum(h_r) * dx
    errors = []
    for ratio in (1e-2, 1e-4, 1e-6, 1e-8):
        h, u = stoker(x, t, h_left=h_left, h_right=ratio * h_left, x0=x0)
        errors.append(np.sum(np.abs(h - h_r)) * dx / mass)
        _, _, s = stoker_middle_state(h_left, ratio * h_left, G)
        assert s < 2 * c_l
    assert all(b < 0.1 * a for a, b in zip(errors[:-1], errors[1:], strict=True))
    assert errors[-1] < 2e-6
    assert errors[0] > 1e-2  # the comparison is not trivially zero
    shock_speed = stoker_middle_state(h_left, 1e-12 * h_left, G)[2]
    assert shock_speed == pytest.approx(2 * c_l, rel=2e-3)
    # exact dry bed: identical to Ritter
    h0, u0 = stoker(x, t, h_left=h_left, h_right=0.0, x0=x0)
    np.testing.assert_array_equal(h0, h_r)
    np.testing.assert_array_equal(u0, u_r)


def test_stoker_middle_state_extreme_ratio_is_finite():
    h_m, u_m, s = stoker_middle_state(1.0, 1e-300, G)
    assert 1e-300 < h_m < 1e-140
    assert s == pytest.approx(2 * math.sqrt(G), rel=1e-12)


def test_stoker_mirror_and_equal_depths():
    x = np.linspace(-8.0, 12.0, 401)
    x0, t = 2.0, 0.8
    h, u = stoker(x, t, h_left=0.3, h_right=1.2, x0=x0)
    h_m, u_m = stoker(2 * x0 - x, t, h_left=1.2, h_right=0.3, x0=x0)
    np.testing.assert_allclose(h, h_m, rtol=0, atol=0)
    np.testing.assert_allclose(u, -u_m, rtol=0, atol=0)
    hm_mirror = stoker_middle_state(0.3, 1.2, G)
    hm_direct = stoker_middle_state(1.2, 0.3, G)
    assert hm_mirror == (hm_direct[0], -hm_direct[1], -hm_direct[2])
    h, u = stoker(x, t, h_left=0.7, h_right=0.7, x0=x0)
    np.testing.assert_array_equal(h, 0.7)
    np.testing.assert_array_equal(u, 0.0)
    h, u = stoker(np.array([x0 - 1e-9, x0]), 0.0, h_left=0.3, h_right=1.2, x0=x0)
    np.testing.assert_array_equal(h, [0.3, 1.2])


def test_stoker_rejects_bad_input():
    with pytest.raises(ValueError, match="h_right"):
        stoker(0.0, 1.0, h_left=1.0, h_right=-0.1, x0=0.0)
    with pytest.raises(ValueError, match="both 0"):
        stoker(0.0, 1.0, h_left=0.0, h_right=0.0, x0=0.0)
    with pytest.raises(ValueError, match="h_right"):
        stoker_middle_state(1.0, 0.0)
