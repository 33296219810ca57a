"""Finite-difference residuals of the shallow-water equations, for checking exact solutions.

Central differences of step ``dx`` / ``dt`` are second-order accurate, so for a smooth exact
solution the residuals are ``O(dx^2 + dt^2)`` plus round-off; a wrong solution gives residuals
of the size of the terms themselves.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Field1D = Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]]
Field2D = Callable[[np.ndarray, np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray]]


def residual_1d(
    solution: Field1D,
    x: np.ndarray,
    t: np.ndarray,
    *,
    dx: float,
    dt: float,
    g: float,
    bed_slope: Callable[[np.ndarray], np.ndarray] | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Mass and momentum residuals of the 1D SWE at points ``(x, t)``.

    ``solution(x, t) -> (h, u)``.  Returns ``(h_t + (hu)_x,
    (hu)_t + (hu^2 + g h^2/2)_x + g h z_x)`` with ``z_x = bed_slope(x)`` (0 if omitted).
    """

    def conserved(xx: np.ndarray, tt: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        h, u = solution(xx, tt)
        return h, h * u, h * u * u + 0.5 * g * h * h

    h_tp, q_tp, _ = conserved(x, t + dt)
    h_tm, q_tm, _ = conserved(x, t - dt)
    _, q_xp, f_xp = conserved(x + dx, t)
    _, q_xm, f_xm = conserved(x - dx, t)
    h, _ = solution(x, t)
    slope = np.zeros_like(h) if bed_slope is None else bed_slope(x)
    mass = (h_tp - h_tm) / (2 * dt) + (q_xp - q_xm) / (2 * dx)
    momentum = (q_tp - q_tm) / (2 * dt) + (f_xp - f_xm) / (2 * dx) + g * h * slope
    return mass, momentum


def residual_2d(
    solution: Field2D,
    x: np.ndarray,
    y: np.ndarray,
    t: np.ndarray,
    *,
    delta: float,
    dt: float,
    g: float,
    bed_gradient: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass, x- and y-momentum residuals of the 2D SWE at points ``(x, y, t)``.

    ``solution(x, y, t) -> (h, u, v)``; ``bed_gradient(x, y) -> (z_x, z_y)``.
    """

    def fluxes(xx, yy, tt):
        h, u, v = solution(xx, yy, tt)
        p = 0.5 * g * h * h
        return h, h * u, h * v, h * u * u + p, h * u * v, h * v * v + p

    h_tp, qx_tp, qy_tp, *_ = fluxes(x, y, t + dt)
    h_tm, qx_tm, qy_tm, *_ = fluxes(x, y, t - dt)
    _, qx_xp, _, fxx_xp, fxy_xp, _ = fluxes(x + delta, y, t)
    _, qx_xm, _, fxx_xm, fxy_xm, _ = fluxes(x - delta, y, t)
    _, _, qy_yp, _, fxy_yp, fyy_yp = fluxes(x, y + delta, t)
    _, _, qy_ym, _, fxy_ym, fyy_ym = fluxes(x, y - delta, t)
    h, _, _ = solution(x, y, t)
    zx, zy = bed_gradient(x, y)
    d2 = 2 * delta
    mass = (h_tp - h_tm) / (2 * dt) + (qx_xp - qx_xm) / d2 + (qy_yp - qy_ym) / d2
    mom_x = (qx_tp - qx_tm) / (2 * dt) + (fxx_xp - fxx_xm) / d2 + (fxy_yp - fxy_ym) / d2
    mom_x = mom_x + g * h * zx
    mom_y = (qy_tp - qy_tm) / (2 * dt) + (fxy_xp - fxy_xm) / d2 + (fyy_yp - fyy_ym) / d2
    mom_y = mom_y + g * h * zy
    return mass, mom_x, mom_y


def min_over_stencil_2d(
    depth: Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray],
    x: np.ndarray,
    y: np.ndarray,
    t: np.ndarray,
    *,
    delta: float,
    dt: float,
) -> np.ndarray:
    """Smallest depth over the 7-point space-time stencil of each point."""
    values = [
        depth(x, y, t),
        depth(x + delta, y, t),
        depth(x - delta, y, t),
        depth(x, y + delta, t),
        depth(x, y - delta, t),
        depth(x, y, t + dt),
        depth(x, y, t - dt),
    ]
    return np.min(np.stack(values), axis=0)
