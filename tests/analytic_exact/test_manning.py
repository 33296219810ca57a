"""Manning normal depth: friction slope equals bed slope; consistency of the helpers."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.analytic import manning_friction_slope, manning_normal_depth, manning_velocity

G = 9.81


def test_normal_depth_balances_gravity_and_friction():
    q = np.array([0.05, 0.5, 2.0, 10.0])[:, None, None]
    slope = np.array([1e-4, 1e-3, 0.02])[None, :, None]
    n = np.array([0.012, 0.033, 0.08])[None, None, :]
    h = manning_normal_depth(q, slope, n)
    assert h.shape == (4, 3, 3)
    # momentum source terms: g h S0 (gravity) = g n^2 q^2 / h^(7/3) (Manning friction)
    gravity = G * h * slope
    friction = G * n**2 * q**2 / h ** (7 / 3)
    np.testing.assert_allclose(friction, gravity, rtol=1e-13)
    np.testing.assert_allclose(manning_friction_slope(q, h, n), slope + 0 * h, rtol=1e-13)
    np.testing.assert_allclose(manning_velocity(h, slope, n) * h, q + 0 * h, rtol=1e-13)


def test_normal_depth_value_and_scaling():
    # n = 0.03, S0 = 1e-3, q = 1 m^2/s: h = (0.03 / 0.0316228)^0.6 = 0.96889 m
    assert manning_normal_depth(1.0, 1e-3, 0.03) == pytest.approx(0.96889, abs=1e-5)
    h1 = manning_normal_depth(1.0, 1e-3, 0.03)
    assert manning_normal_depth(2.0, 1e-3, 0.03) == pytest.approx(h1 * 2**0.6, rel=1e-14)
    assert manning_normal_depth(1.0, 4e-3, 0.03) == pytest.approx(h1 * 0.25**0.3, rel=1e-14)
    # a 1 % error in the depth breaks the balance by ~3 % (S_f ~ h^(-10/3))
    s_f = manning_friction_slope(1.0, 1.01 * h1, 0.03)
    assert abs(s_f / 1e-3 - 1) > 0.03


def test_friction_slope_sign_follows_flow():
    assert manning_friction_slope(-1.0, 1.0, 0.03) == pytest.approx(-(0.03**2))


@pytest.mark.parametrize("args", [(0.0, 1e-3, 0.03), (1.0, 0.0, 0.03), (1.0, 1e-3, -0.03),
                                  (float("nan"), 1e-3, 0.03)])
def test_normal_depth_rejects_bad_input(args):
    with pytest.raises(ValueError, match="must be finite and > 0"):
        manning_normal_depth(*args)
