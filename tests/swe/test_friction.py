"""Manning friction, pointwise: the vectorisable ``h^(-1/3)`` and the implicit friction factor.

``friction_factor`` solves ``q_new (1 + a |q_new|) = q*``, ``a = dt g n^2 / h^(7/3)``; with
``h^(-7/3)`` from :func:`inverse_cube_root` it must agree with the same formula through
``pow`` to round-off, over every depth a run can meet (thin films to deep water).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flotsim.swe.kernels.sources import friction_factor, inverse_cube_root


@njit(cache=False)
def _all(x):
    out = np.empty_like(x)
    for i in range(x.size):
        out[i] = inverse_cube_root(x[i])
    return out


def _reference_factor(qx, qy, h, dt, g, n):
    a = dt * g * n * n / h ** (7.0 / 3.0)
    return 2.0 / (1.0 + np.sqrt(1.0 + 4.0 * a * np.hypot(qx, qy)))


def test_inverse_cube_root_to_round_off_over_sixteen_decades():
    x = np.geomspace(1e-9, 1e7, 400_001)
    w = _all(x)
    rel = np.abs(w * np.cbrt(x) - 1.0)
    assert rel.max() < 2e-15  # a few ulp
    # exact cubes and powers of two (the first guess is exact only by luck there)
    exact = np.array([1.0, 8.0, 27.0, 0.125, 1e-6, 1e6, 2.0 ** -30, 2.0 ** 30])
    np.testing.assert_allclose(_all(exact) ** -3.0, exact, rtol=6e-15, atol=0)


def test_the_friction_factor_equals_the_pow_formula():
    rng = np.random.default_rng(5)
    h = 10.0 ** rng.uniform(-5.0, 2.0, 2000)  # 10 um to 100 m
    qx = rng.normal(0.0, 2.0, h.size) * h
    qy = rng.normal(0.0, 2.0, h.size) * h
    n = rng.uniform(0.008, 0.08, h.size)
    got = np.array([friction_factor(a, b, c, 0.05, 9.81, m)
                    for a, b, c, m in zip(qx, qy, h, n, strict=True)])
    ref = _reference_factor(qx, qy, h, 0.05, 9.81, n)
    np.testing.assert_allclose(got, ref, rtol=1e-14, atol=0)
    assert np.all((got > 0.0) & (got <= 1.0))  # friction never reverses the flow


def test_the_factor_solves_the_backward_euler_equation():
    qx, qy, h, dt, g, n = 1.3, -0.4, 0.37, 0.02, 9.81, 0.025
    f = friction_factor(qx, qy, h, dt, g, n)
    q_star = np.hypot(qx, qy)
    q_new = f * q_star
    a = dt * g * n * n / h ** (7.0 / 3.0)
    assert abs(q_new * (1.0 + a * q_new) - q_star) < 1e-14 * q_star
