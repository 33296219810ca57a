"""Steady flows over the SWASHES bump: Bernoulli, Froude regimes, jump conditions, momentum."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.analytic import (
    BUMP_CASES,
    BUMP_CHANNEL_LENGTH,
    bump_bed,
    bump_bernoulli_head,
    bump_jump_position,
    bump_steady,
)

G = 9.81
X = np.linspace(0.0, BUMP_CHANNEL_LENGTH, 5001)


def _froude(h, q):
    return q / (h * np.sqrt(G * h))


def test_bump_bed():
    z = bump_bed(np.array([0.0, 8.0, 9.0, 10.0, 11.5, 12.0, 25.0]))
    np.testing.assert_allclose(z, [0.0, 0.0, 0.15, 0.2, 0.0875, 0.0, 0.0], atol=1e-15)
    # continuous at the bump's feet
    np.testing.assert_allclose(bump_bed(np.array([8 + 1e-9, 12 - 1e-9])), 0.0, atol=1e-9)


def test_subcritical_case():
    q, h_out = BUMP_CASES["subcritical"]
    h = bump_steady(X, kind="subcritical")
    head = bump_bernoulli_head(h, X, q=q)
    np.testing.assert_allclose(head, head[-1], rtol=1e-14)
    assert h[-1] == pytest.approx(h_out, rel=1e-14)
    assert np.all(_froude(h, q) < 1.0)
    # the surface dips over the bump (subcritical flow)
    i_crest = np.argmin(np.abs(X - 10.0))
    assert h[i_crest] + 0.2 < h_out


def test_transcritical_case():
    q, _ = BUMP_CASES["transcritical"]
    h = bump_steady(X, kind="transcritical")
    head = bump_bernoulli_head(h, X, q=q)
    h_c = (q * q / G) ** (1 / 3)
    np.testing.assert_allclose(head, 0.2 + 1.5 * h_c, rtol=1e-14)
    fr = _froude(h, q)
    assert np.all(fr[X < 9.99] < 1.0) and np.all(fr[X > 10.01] > 1.0)
    assert bump_steady(10.0, kind="transcritical") == pytest.approx(h_c, rel=1e-7)
    # h_out plays no part: the outflow is supercritical
    np.testing.assert_array_equal(bump_steady(X, kind="transcritical", h_out=5.0), h)


def test_transcritical_shock_case():
    q, h_out = BUMP_CASES["transcritical_shock"]
    x_s = bump_jump_position()
    assert 11.6 < x_s < 11.7  # SWASHES: the jump stands on the lee side near x = 11.7 m
    h = bump_steady(X)  # default kind and data
    np.testing.assert_array_equal(h, bump_steady(X, q=q, h_out=h_out, kind="transcritical_shock"))
    head = bump_bernoulli_head(h, X, q=q)
    h_c = (q * q / G) ** (1 / 3)
    up, down = X < x_s, X >= x_s
    np.testing.assert_allclose(head[up], 0.2 + 1.5 * h_c, rtol=1e-14)  # critical at the crest
    np.testing.assert_allclose(head[down], q * q / (2 * G * h_out**2) + h_out, rtol=1e-14)
    assert h[-1] == pytest.approx(h_out, rel=1e-14)
    fr = _froude(h, q)
    assert np.all(fr[X < 9.99] < 1) and np.all(fr[(X > 10.01) & up] > 1) and np.all(fr[down] < 1)


def test_jump_conjugate_depths_and_head_loss():
    q, _ = BUMP_CASES["transcritical_shock"]
    x_s = bump_jump_position()
    h1, h2 = bump_steady(np.array([x_s - 1e-10, x_s]))
    assert h1 < h2
    fr1 = _froude(h1, q)
    # Belanger's conjugate-depth relation (zero-speed Rankine-Hugoniot)
    assert h2 == pytest.approx(0.5 * h1 * (np.sqrt(1 + 8 * fr1**2) - 1), rel=1e-8)
    momentum = [q * q / h + 0.5 * G * h * h for h in (h1, h2)]
    assert momentum[1] == pytest.approx(momentum[0], rel=1e-8)
    # head lost in the jump: (h2 - h1)^3 / (4 h1 h2)
    loss = bump_bernoulli_head(h1, x_s, q=q) - bump_bernoulli_head(h2, x_s, q=q)
    assert loss == pytest.approx((h2 - h1) ** 3 / (4 * h1 * h2), rel=1e-7)
    # a position 1 cm off gives depths that are clearly not conjugate
    g1, g2 = bump_steady(np.array([x_s + 0.01 - 1e-10, x_s + 0.01]))
    off = 0.5 * g1 * (np.sqrt(1 + 8 * _froude(g1, q) ** 2) - 1)
    assert abs(off / g2 - 1) > 1e-3


@pytest.mark.parametrize("kind", sorted(BUMP_CASES))
def test_steady_momentum_balance(kind):
    """Bernoulli must imply d/dx(q^2/h + g h^2/2) + g h dz/dx = 0 on smooth parts."""
    q, _ = BUMP_CASES[kind]
    x = np.concatenate([np.linspace(0.5, 7.9, 40), np.linspace(8.1, 9.95, 40),
                        np.linspace(10.05, 11.9, 40), np.linspace(12.1, 24.5, 40)])
    if kind == "transcritical_shock":
        x_s = bump_jump_position()
        x = x[np.abs(x - x_s) > 0.01]
    dx = 1e-5

    def residual(g_solution: float) -> np.ndarray:
        def flux(xx):
            h = bump_steady(xx, kind=kind, g=g_solution)
            return q * q / h + 0.5 * G * h * h

        h = bump_steady(x, kind=kind, g=g_solution)
        dz = np.where(np.abs(x - 10) < 2, -0.1 * (x - 10), 0.0)
        return (flux(x + dx) - flux(x - dx)) / (2 * dx) + G * h * dz

    scale = G * np.max(bump_steady(x, kind=kind)) * 0.2 / 2.0  # g h times a typical bed slope
    assert np.max(np.abs(residual(G))) / scale < 1e-6
    # the check fails for a profile computed with a 5 % wrong gravity
    assert np.max(np.abs(residual(1.05 * G))) / scale > 1e-3


def test_infeasible_data_raise():
    # SWASHES transcritical-shock data cannot give a subcritical flow: the bump chokes it
    with pytest.raises(ValueError, match="chokes"):
        bump_steady(X, kind="subcritical", q=0.18, h_out=0.33)
    # a very deep outlet drowns the jump; a shallow one sweeps it off the bump
    with pytest.raises(ValueError, match="drowns"):
        bump_jump_position(q=0.18, h_out=0.45)
    with pytest.raises(ValueError, match="drowns"):
        bump_jump_position(q=0.18, h_out=0.418)  # outlet head just below the crest head
    with pytest.raises(ValueError, match="swept"):
        bump_jump_position(q=0.18, h_out=0.2)
    with pytest.raises(ValueError, match="kind"):
        bump_steady(X, kind="supercritical")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="q must"):
        bump_steady(X, q=-1.0)


def test_jump_moves_downstream_as_outlet_drops():
    positions = [bump_jump_position(h_out=h) for h in (0.36, 0.33, 0.30)]
    assert positions[0] < positions[1] < positions[2]
