"""Boundary conditions on the four sides of the domain.

``wall`` (reflecting), ``open`` (transmissive, zero gradient), ``level`` (prescribed water
level, velocity extrapolated) and ``discharge`` (prescribed unit discharge into the domain,
depth from the outgoing Riemann invariant).  Values may be constant or hydrographs
``[[t, value], ...]`` interpolated linearly in time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from flotsim.swe.kernels import INFLOW, PRESCRIBED, SOLID, TRANSMISSIVE

SIDES = ("west", "east", "south", "north")


@dataclass(frozen=True)
class Boundary:
    """One side's condition.

    Parameters
    ----------
    type : {"wall", "open", "level", "discharge"}
        The condition.
    times, values : (n,) arrays
        The prescribed level (m) or unit discharge into the domain (m^2/s) against time (s);
        a single pair for a constant value.  Unused for walls and open sides.
    """

    type: str = "wall"
    times: np.ndarray = field(default_factory=lambda: np.zeros(1))
    values: np.ndarray = field(default_factory=lambda: np.zeros(1))

    @property
    def kind(self) -> int:
        """Ghost-cell kind code of the solver kernels."""
        return {"wall": SOLID, "open": TRANSMISSIVE, "discharge": INFLOW}.get(self.type, PRESCRIBED)

    def value_at(self, t: float) -> float:
        """Prescribed value at time ``t`` (s), held constant beyond the table's ends."""
        return float(np.interp(t, self.times, self.values))


def ghost_slices(side: str) -> tuple[tuple, tuple, int, int]:
    """Index expressions of a side's ghost and first interior cells in padded arrays.

    Returns ``(ghost, inside, axis, direction)`` where ``axis`` is 1 for x-normal sides and
    0 for y-normal sides and ``direction`` is +1 when "into the domain" is the positive axis
    direction.
    """
    if side == "west":
        return (slice(1, -1), 0), (slice(1, -1), 1), 1, +1
    if side == "east":
        return (slice(1, -1), -1), (slice(1, -1), -2), 1, -1
    if side == "south":
        return (0, slice(1, -1)), (1, slice(1, -1)), 0, +1
    if side == "north":
        return (-1, slice(1, -1)), (-2, slice(1, -1)), 0, -1
    raise ValueError(f"unknown side {side!r}")


def inflow_depth(q_in: np.ndarray | float, h_inside: np.ndarray, w_inside: np.ndarray,
                 g: float) -> np.ndarray:
    """Depth of an inflow boundary from the outgoing Riemann invariant.

    Solves ``q_in / h - 2 sqrt(g h) = w_i - 2 sqrt(g h_i)`` for ``h`` (subcritical inflow),
    with ``w`` the velocity component into the domain; the depth is never below the critical
    depth ``(q_in^2 / g)^(1/3)`` (supercritical inflow enters at critical depth).

    Parameters
    ----------
    q_in : float or (n,) array
        Unit discharge into the domain (m^2/s), >= 0.
    h_inside, w_inside : (n,) arrays
        Depth (m) and into-domain velocity (m/s) of the first interior cells.
    """
    q = np.ascontiguousarray(np.broadcast_to(np.asarray(q_in, dtype=float), h_inside.shape))
    return _inflow_depth_kernel(q, np.ascontiguousarray(h_inside, dtype=float),
                                np.ascontiguousarray(w_inside, dtype=float), float(g))


@njit(cache=True)
def _inflow_depth_kernel(q, h_inside, w_inside, g):
    """Newton iterations of :func:`inflow_depth`, one boundary cell at a time."""
    out = np.empty_like(h_inside)
    for k in range(q.size):
        qk = q[k]
        if qk <= 0.0:
            out[k] = max(h_inside[k], 0.0)
            continue
        h_crit = (qk * qk / g) ** (1.0 / 3.0)
        invariant = w_inside[k] - 2.0 * math.sqrt(g * max(h_inside[k], 0.0))
        h = max(1e-3 * h_crit, 1e-9)
        # f(h) = q/h - 2 sqrt(g h) - R is convex and decreasing: Newton from the left
        # increases monotonically to the root
        for _ in range(100):
            f = qk / h - 2.0 * math.sqrt(g * h) - invariant
            df = -qk / (h * h) - math.sqrt(g / h)
            step = -f / df
            if step <= 0.0:
                break
            h += step
            if step < 1e-14 * h:
                break
        out[k] = max(h, h_crit)
    return out


def fill_prescribed_ghosts(side: str, bc: Boundary, t: float, eta: np.ndarray,
                           qx: np.ndarray, qy: np.ndarray, z: np.ndarray, g: float,
                           h_dry: float, datum: float = 0.0) -> None:
    """Set level and discharge of a prescribed side's ghost cells at time ``t`` (in place).

    ``eta`` and ``z`` are relative to ``datum`` (m), the prescribed level is absolute."""
    ghost, inside, axis, direction = ghost_slices(side)
    z_in = z[inside]
    z[ghost] = z_in
    h_in = np.maximum(eta[inside] - z_in, 0.0)
    wet = h_in > h_dry
    u_in = np.where(wet, qx[inside] / np.where(wet, h_in, 1.0), 0.0)
    v_in = np.where(wet, qy[inside] / np.where(wet, h_in, 1.0), 0.0)
    normal_in, tangent_in = (u_in, v_in) if axis == 1 else (v_in, u_in)
    value = bc.value_at(t)
    if bc.type == "level":
        h_g = np.maximum(value - datum - z_in, 0.0)
        qn = h_g * normal_in
        qt = h_g * tangent_in
    else:  # discharge into the domain
        h_g = inflow_depth(value, h_in, direction * normal_in, g)
        qn = np.full_like(h_g, direction * value)
        qt = np.zeros_like(h_g)
    eta[ghost] = z_in + h_g
    if axis == 1:
        qx[ghost], qy[ghost] = qn, qt
    else:
        qy[ghost], qx[ghost] = qn, qt
