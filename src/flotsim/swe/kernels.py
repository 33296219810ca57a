"""Compiled kernels of the shallow-water solver.

Godunov-type finite volumes on a uniform Cartesian grid for the pre-balanced shallow-water
equations of Liang & Borthwick (2009)::

    d/dt [eta, qx, qy] + d/dx [qx, u qx + g (eta^2 - 2 eta z) / 2, u qy]
                       + d/dy [qy, v qx, v qy + g (eta^2 - 2 eta z) / 2]
        = [0, -g eta dz/dx - tau_x / rho + S_px, -g eta dz/dy - tau_y / rho + S_py]

with ``eta`` the water level (m), ``q = h (u, v)`` the unit discharge (m^2/s), ``z`` the bed
(m) and ``h = eta - z`` the depth.  Second order in space and time by the MUSCL-Hancock
method (limited linear reconstruction of ``eta, h, u, v``; a half-step predictor with the
physical fluxes at the cell's own faces; HLL fluxes at faces from the predicted states).
Wet/dry fronts and emerged bed are handled by the non-negative face reconstruction of
Liang (2010): ``z_f = max(z_L, z_R)``, ``h* = max(0, eta - z_f)`` and the local bed lowering
``dz = max(0, z_f - min(eta_L, eta_R))``; the bed-slope source ``-g eta_bar dz_f/dx`` uses
the same face values, so that a lake at rest stays at rest to round-off, also where the bed
emerges.  Bed friction (Manning) is point-implicit and never reverses the flow.

All arrays are padded with one ghost cell on each side, shape ``(ny + 2, nx + 2)``, indexed
``[j, i]`` (row ``j`` along y, column ``i`` along x); the interior is ``[1:-1, 1:-1]``.
``kind`` marks each cell: 0 fluid, 1 solid wall (domain wall ghost or structure),
2 transmissive ghost (open boundary), 3 prescribed ghost (level or discharge boundary, whose
``h, u, v`` the caller sets before each step).

Face arrays (x faces ``[j, i]`` = the face on the west side of cell ``i``; y faces ``[j, i]``
= the face on the south side of cell ``j``) have the same padded shape.

This module holds the pointwise physics (limiters, the face Riemann solver, wall pressure,
friction); :mod:`flotsim.swe.step` applies them row by row.  The functions are written
without data-dependent branches (``min``/``max`` and selects), so that the row loops calling
them compile to SIMD code.
"""

from __future__ import annotations

import math

from numba import njit

from flotsim._jit import FAST, HOT, INLINE, POINT  # noqa: F401  (re-exported)

FLUID = 0
SOLID = 1
TRANSMISSIVE = 2
PRESCRIBED = 3
#: prescribed discharge: the mass flux through the face is the prescribed one exactly
INFLOW = 4

LIMITERS = {"minmod": 0, "vanleer": 1, "van_leer": 1, "mc": 2, "superbee": 3, "none": 4}
RIEMANN_SOLVERS = {"hll": 0, "hllc": 1}


@njit(**POINT)
def limited_difference(back: float, forward: float, limiter: int) -> float:
    """Slope-limited undivided difference from the backward and forward differences.

    ``limiter``: 0 minmod, 1 van Leer, 2 monotonised central (MC), 3 superbee, 4 none
    (first order, zero slope).  Zero where the differences change sign.
    """
    a = abs(back)
    b = abs(forward)
    m = min(a, b)
    if limiter == 0:
        r = m
    elif limiter == 1:
        big = max(a, b)
        r = 2.0 * m * big / max(m + big, 1e-300)
    elif limiter == 2:
        r = min(0.5 * (a + b), 2.0 * m)
    elif limiter == 3:
        r = min(2.0 * m, max(a, b))
    else:
        r = 0.0
    r = r if back * forward > 0.0 else 0.0
    return r if back > 0.0 else -r


@njit(**INLINE)
def hll_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g, tangential):
    """Pre-balanced HLL flux across one face, in the face's normal/tangential frame.

    Inputs are the reconstructed depth ``h`` (m), level ``eta`` (m), normal and tangential
    velocities (m/s) and bed ``z`` (m) on the left and right of the face.  The states are first
    made non-negative and well balanced (Liang 2010), then the HLL flux is taken, with the
    tangential momentum either by HLL (``tangential=0``) or upwinded by the mass flux
    (``tangential=1``, the HLLC contact wave).  A dry side takes the wave speeds of a dry-bed
    Riemann problem (front speed ``u + 2c`` of the wet side).  Written without branches:
    with ``s_L = min(S_L, 0)`` and ``s_R = max(S_R, 0)`` the HLL formula is also the upwind
    flux of supersonic faces.

    Returns
    -------
    f_mass, f_normal, f_tangential : float
        Fluxes of ``eta`` (m^2/s), normal and tangential momentum (m^3/s^2), pre-balanced
        (the pressure term is ``g (eta*^2 - 2 eta* z_f) / 2``).
    eta_ls, eta_rs, z_f : float
        The reconstructed levels on both sides and the face bed, used by the bed-slope source.
    """
    z_f = max(z_l, z_r)
    hs_l = max(0.0, eta_l - z_f)
    hs_r = max(0.0, eta_r - z_f)
    dz = max(0.0, z_f - min(eta_l, eta_r))
    z_f -= dz
    eta_ls = hs_l + z_f
    eta_rs = hs_r + z_f
    c_l = math.sqrt(g * hs_l)
    c_r = math.sqrt(g * hs_r)
    u_star = 0.5 * (un_l + un_r) + c_l - c_r
    c_star = 0.5 * (c_l + c_r) + 0.25 * (un_l - un_r)
    dry_l = hs_l <= 0.0
    dry_r = hs_r <= 0.0
    s_l = min(un_l - c_l, u_star - c_star)
    s_r = max(un_r + c_r, u_star + c_star)
    s_l = un_r - 2.0 * c_r if dry_l else (un_l - c_l if dry_r else s_l)
    s_r = un_r + c_r if dry_l else (un_l + 2.0 * c_l if dry_r else s_r)
    s_l = min(s_l, 0.0)
    s_r = max(s_r, 0.0)
    qn_l = un_l * hs_l
    qn_r = un_r * hs_r
    qt_l = ut_l * hs_l
    qt_r = ut_r * hs_r
    p_l = 0.5 * g * (eta_ls * eta_ls - 2.0 * eta_ls * z_f)
    p_r = 0.5 * g * (eta_rs * eta_rs - 2.0 * eta_rs * z_f)
    inv = 1.0 / max(s_r - s_l, 1e-300)
    f0 = (s_r * qn_l - s_l * qn_r + s_l * s_r * (eta_rs - eta_ls)) * inv
    f1 = (s_r * (un_l * qn_l + p_l) - s_l * (un_r * qn_r + p_r)
          + s_l * s_r * (qn_r - qn_l)) * inv
    if tangential == 1:
        f2 = f0 * (ut_l if f0 >= 0.0 else ut_r)
    else:
        f2 = (s_r * un_l * qt_l - s_l * un_r * qt_r + s_l * s_r * (qt_r - qt_l)) * inv
    both_dry = dry_l & dry_r
    f0 = 0.0 if both_dry else f0
    f1 = p_l if both_dry else f1
    f2 = 0.0 if both_dry else f2
    return f0, f1, f2, eta_ls, eta_rs, z_f


@njit(**INLINE)
def wall_momentum_flux(h, un, g):
    """Normal momentum flux (m^3/s^2) of the HLL solution against a reflecting wall.

    The wall problem is ``(h, un) | (h, -un)``; its HLL speeds are ``-s, s`` with
    ``s = max(c - un, c + un / 2)``, so the mass flux vanishes exactly and the momentum flux
    is ``h un^2 + g h^2 / 2 + s h un`` (h-form, no bed term).  Times the water density this is
    the pressure force per unit length of wall (N/m), impact included.
    """
    if h <= 0.0:
        return 0.0
    c = math.sqrt(g * h)
    s = max(c - un, c + 0.5 * un)
    return h * un * un + 0.5 * g * h * h + s * h * un


@njit(**INLINE)
def _velocity(q, h, h_dry):
    return q / h if h > h_dry else 0.0


@njit(**INLINE)
def friction_factor(qx, qy, h, dt, g, manning):
    """Factor applying Manning friction implicitly to an updated discharge ``(qx, qy)``.

    Solves ``q_new (1 + a |q_new|) = q*`` with ``a = dt g n^2 / h^(7/3)`` exactly (backward
    Euler of ``dq/dt = -g n^2 |q| q / h^(7/3)``): ``q_new = q* 2 / (1 + sqrt(1 + 4 a |q*|))``.
    The factor lies in (0, 1], so friction never reverses the flow and thin layers stay
    stable, and a steady friction-balanced flow does not depend on the time step.

    Parameters
    ----------
    qx, qy : float
        Discharge after the flux and source update (m^2/s).
    h : float
        Depth (m), > 0.
    dt : float
        Step (s).
    g, manning : float
        Gravity (m/s^2) and Manning's n of the cell (s/m^(1/3)).
    """
    a = dt * g * manning * manning / h ** (7.0 / 3.0)
    q = math.sqrt(qx * qx + qy * qy)
    return 2.0 / (1.0 + math.sqrt(1.0 + 4.0 * a * q))


#: predicted-state rows (:func:`flotsim.swe.step.predict_row`): h, u, v at t + dt/2, then
#: the half undivided differences of h, z, u, v in x and in y (face value = centre +- slope)
P_H, P_U, P_V, P_SXH, P_SXZ, P_SXU, P_SXV, P_SYH, P_SYZ, P_SYU, P_SYV = range(11)
N_PRED = 11


@njit(**INLINE)
def _outflow_bed(z_cell, z_inner):
    """Bed elevation (m) at an open boundary face through which water leaves.

    The bed slope of the last two cells is continued to the face, and the cell's depth is
    carried there (zero depth gradient along the bed): the "normal flow" outlet.  Without it
    the last, first-order cell feels only half the bed slope and a sloping river reach grows
    a spurious backwater at its open end.  Still water keeps the level-based face (the lake
    at rest stays at rest against an open side).
    """
    return z_cell + 0.5 * (z_cell - z_inner)
