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
"""

from __future__ import annotations

import math
import types

import numpy as np
from numba import get_num_threads, njit, prange

FLUID = 0
SOLID = 1
#: fast-math flags of the hot kernels: reassociation, contraction, reciprocal and fast
#: functions, but not no-NaN / no-Inf, so the blow-up checks keep working
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
TRANSMISSIVE = 2
PRESCRIBED = 3
#: prescribed discharge: the mass flux through the face is the prescribed one exactly
INFLOW = 4

LIMITERS = {"minmod": 0, "vanleer": 1, "van_leer": 1, "mc": 2, "superbee": 3, "none": 4}
RIEMANN_SOLVERS = {"hll": 0, "hllc": 1}


@njit(cache=True, inline="always")
def limited_difference(back: float, forward: float, limiter: int) -> float:
    """Slope-limited undivided difference from the backward and forward differences.

    ``limiter``: 0 minmod, 1 van Leer, 2 monotonised central (MC), 3 superbee, 4 none
    (first order, zero slope).
    """
    if back * forward <= 0.0 or limiter == 4:
        return 0.0
    a = abs(back)
    b = abs(forward)
    s = 1.0 if back > 0.0 else -1.0
    if limiter == 0:
        return s * min(a, b)
    if limiter == 1:
        return 2.0 * back * forward / (back + forward)
    if limiter == 2:
        return s * min(0.5 * (a + b), 2.0 * a, 2.0 * b)
    return s * max(min(2.0 * a, b), min(a, 2.0 * b))


@njit(cache=True, inline="always")
def hll_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g, tangential):
    """Pre-balanced HLL flux across one face, in the face's normal/tangential frame.

    Inputs are the reconstructed depth ``h`` (m), level ``eta`` (m), normal and tangential
    velocities (m/s) and bed ``z`` (m) on the left and right of the face.  The states are first
    made non-negative and well balanced (Liang 2010), then the HLL flux is taken, with the
    tangential momentum either by HLL (``tangential=0``) or upwinded by the mass flux
    (``tangential=1``, the HLLC contact wave).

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
    if hs_l <= 0.0 and hs_r <= 0.0:
        return 0.0, 0.5 * g * (eta_ls * eta_ls - 2.0 * eta_ls * z_f), 0.0, eta_ls, eta_rs, z_f
    c_l = math.sqrt(g * hs_l)
    c_r = math.sqrt(g * hs_r)
    if hs_l <= 0.0:
        s_l = un_r - 2.0 * c_r
        s_r = un_r + c_r
    elif hs_r <= 0.0:
        s_l = un_l - c_l
        s_r = un_l + 2.0 * c_l
    else:
        u_star = 0.5 * (un_l + un_r) + c_l - c_r
        c_star = 0.5 * (c_l + c_r) + 0.25 * (un_l - un_r)
        s_l = min(un_l - c_l, u_star - c_star)
        s_r = max(un_r + c_r, u_star + c_star)
    qn_l = un_l * hs_l
    qn_r = un_r * hs_r
    qt_l = ut_l * hs_l
    qt_r = ut_r * hs_r
    p_l = 0.5 * g * (eta_ls * eta_ls - 2.0 * eta_ls * z_f)
    p_r = 0.5 * g * (eta_rs * eta_rs - 2.0 * eta_rs * z_f)
    if s_l >= 0.0:
        f0 = qn_l
        f1 = un_l * qn_l + p_l
        f2 = un_l * qt_l
    elif s_r <= 0.0:
        f0 = qn_r
        f1 = un_r * qn_r + p_r
        f2 = un_r * qt_r
    else:
        inv = 1.0 / (s_r - s_l)
        f0 = (s_r * qn_l - s_l * qn_r + s_l * s_r * (eta_rs - eta_ls)) * inv
        f1 = (s_r * (un_l * qn_l + p_l) - s_l * (un_r * qn_r + p_r)
              + s_l * s_r * (qn_r - qn_l)) * inv
        if tangential == 1:
            f2 = f0 * (ut_l if f0 >= 0.0 else ut_r)
        else:
            f2 = (s_r * un_l * qt_l - s_l * un_r * qt_r + s_l * s_r * (qt_r - qt_l)) * inv
    return f0, f1, f2, eta_ls, eta_rs, z_f


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
def _velocity(q, h, h_dry):
    return q / h if h > h_dry else 0.0


@njit(cache=True, inline="always")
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
        Gravity (m/s^2) and Manning's n (s/m^(1/3)).
    """
    a = dt * g * manning * manning / h ** (7.0 / 3.0)
    q = math.sqrt(qx * qx + qy * qy)
    return 2.0 / (1.0 + math.sqrt(1.0 + 4.0 * a * q))


#: rows of the predicted-state buffers: h, u, v at t + dt/2, then the half undivided
#: differences of h, z, u, v in x and in y (face value = centre +- slope)
P_H, P_U, P_V, P_SXH, P_SXZ, P_SXU, P_SXV, P_SYH, P_SYZ, P_SYU, P_SYV = range(11)
N_PRED = 11


@njit(cache=True, fastmath=FAST)
def predict_row(j, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter, two_d, source_x,
                source_y, manning, out, s):
    """MUSCL-Hancock step 1 for row ``j``: limited slopes and the half-step predictor.

    Parameters
    ----------
    j : int
        Row of the padded arrays (0 and ny+1 are ghost rows).
    eta, qx, qy : (ny+2, nx+2) float64
        Level (m) and unit discharges (m^2/s) at time n (ghost values of prescribed
        boundaries set by the caller); rows ``j-1 .. j+1`` are read.
    z : (ny+2, nx+2) float64
        Bed elevation at cell centres (m).
    kind : (ny+2, nx+2) int8
        Cell kind (see module docstring).
    dt, dx, dy, g, h_dry : float
        Time step (s), cell sizes (m), gravity (m/s^2), dry threshold (m).
    limiter : int
        Slope limiter code (:data:`LIMITERS`).
    two_d : bool
        False for a one-dimensional run (ny = 1, no y fluxes).
    source_x, source_y : (ny+2, nx+2) float64
        External momentum source (m^2/s^2).
    manning : float
        Manning n (s/m^(1/3)).
    out : (n_slots, nx+2, N_PRED) float64
        Out: ``out[s, :, :]`` gets the predicted state of row ``j`` (rows ``P_*``): depth (m)
        and velocities (m/s) at t + dt/2 (ghosts and dry cells: values at time n), and the
        half undivided differences of h, z, u, v in x and y.
    s : int
        Slot of ``out`` to fill.
    """
    nx2 = eta.shape[1]
    for i in range(nx2):
        h = max(eta[j, i] - z[j, i], 0.0)
        u = _velocity(qx[j, i], h, h_dry)
        v = _velocity(qy[j, i], h, h_dry)
        sxh = 0.0
        sxz = 0.0
        sxu = 0.0
        sxv = 0.0
        syh = 0.0
        syz = 0.0
        syu = 0.0
        syv = 0.0
        hh_out = h
        uh_out = u
        vh_out = v
        if kind[j, i] == FLUID and h > h_dry:
            # slopes in x: only between wet fluid neighbours
            hw = eta[j, i - 1] - z[j, i - 1]
            he = eta[j, i + 1] - z[j, i + 1]
            if (kind[j, i - 1] == FLUID and kind[j, i + 1] == FLUID
                    and hw > h_dry and he > h_dry):
                dh = limited_difference(h - hw, he - h, limiter)
                de = limited_difference(eta[j, i] - eta[j, i - 1], eta[j, i + 1] - eta[j, i],
                                        limiter)
                uw = qx[j, i - 1] / hw
                ue = qx[j, i + 1] / he
                vw = qy[j, i - 1] / hw
                ve = qy[j, i + 1] / he
                sxh = 0.5 * dh
                sxz = 0.5 * (de - dh)
                sxu = 0.5 * limited_difference(u - uw, ue - u, limiter)
                sxv = 0.5 * limited_difference(v - vw, ve - v, limiter)
            if two_d:
                hs = eta[j - 1, i] - z[j - 1, i]
                hn = eta[j + 1, i] - z[j + 1, i]
                if (kind[j - 1, i] == FLUID and kind[j + 1, i] == FLUID
                        and hs > h_dry and hn > h_dry):
                    dh = limited_difference(h - hs, hn - h, limiter)
                    de = limited_difference(eta[j, i] - eta[j - 1, i],
                                            eta[j + 1, i] - eta[j, i], limiter)
                    us = qx[j - 1, i] / hs
                    un = qx[j + 1, i] / hn
                    vs = qy[j - 1, i] / hs
                    vn = qy[j + 1, i] / hn
                    syh = 0.5 * dh
                    syz = 0.5 * (de - dh)
                    syu = 0.5 * limited_difference(u - us, un - u, limiter)
                    syv = 0.5 * limited_difference(v - vs, vn - v, limiter)
            # half-step predictor with the physical fluxes at the cell's own faces
            zc = z[j, i]
            h_e = h + sxh
            h_w = h - sxh
            z_e = zc + sxz
            z_w = zc - sxz
            e_e = h_e + z_e
            e_w = h_w + z_w
            u_e = u + sxu
            u_w = u - sxu
            v_e = v + sxv
            v_w = v - sxv
            d_eta = (h_e * u_e - h_w * u_w) / dx
            d_qx = (h_e * u_e * u_e + 0.5 * g * (e_e * e_e - 2.0 * e_e * z_e)
                    - h_w * u_w * u_w - 0.5 * g * (e_w * e_w - 2.0 * e_w * z_w)) / dx
            d_qx += g * 0.5 * (e_e + e_w) * (z_e - z_w) / dx
            d_qy = (h_e * u_e * v_e - h_w * u_w * v_w) / dx
            if two_d:
                h_n = h + syh
                h_s = h - syh
                z_n = zc + syz
                z_s = zc - syz
                e_n = h_n + z_n
                e_s = h_s + z_s
                u_n = u + syu
                u_s = u - syu
                v_n = v + syv
                v_s = v - syv
                d_eta += (h_n * v_n - h_s * v_s) / dy
                d_qx += (h_n * v_n * u_n - h_s * v_s * u_s) / dy
                d_qy += (h_n * v_n * v_n + 0.5 * g * (e_n * e_n - 2.0 * e_n * z_n)
                         - h_s * v_s * v_s - 0.5 * g * (e_s * e_s - 2.0 * e_s * z_s)) / dy
                d_qy += g * 0.5 * (e_n + e_s) * (z_n - z_s) / dy
            hh = h - 0.5 * dt * d_eta
            if hh > h_dry:
                qxh = qx[j, i] - 0.5 * dt * (d_qx - source_x[j, i])
                qyh = qy[j, i] - 0.5 * dt * (d_qy - source_y[j, i])
                if manning > 0.0:
                    # the same implicit friction as the corrector, over the half step, so a
                    # steady friction-balanced flow does not depend on the time step
                    factor = friction_factor(qxh, qyh, hh, 0.5 * dt, g, manning)
                    qxh *= factor
                    qyh *= factor
                hh_out = hh
                uh_out = qxh / hh
                vh_out = qyh / hh
            else:
                hh_out = max(hh, 0.0)
                uh_out = 0.0
                vh_out = 0.0
        out[s, i, P_H] = hh_out
        out[s, i, P_U] = uh_out
        out[s, i, P_V] = vh_out
        out[s, i, P_SXH] = sxh
        out[s, i, P_SXZ] = sxz
        out[s, i, P_SXU] = sxu
        out[s, i, P_SXV] = sxv
        out[s, i, P_SYH] = syh
        out[s, i, P_SYZ] = syz
        out[s, i, P_SYU] = syu
        out[s, i, P_SYV] = syv


@njit(cache=True, inline="always")
def _outflow_bed(z_cell, z_inner):
    """Bed elevation (m) at an open boundary face through which water leaves.

    The bed slope of the last two cells is continued to the face, and the cell's depth is
    carried there (zero depth gradient along the bed): the "normal flow" outlet.  Without it
    the last, first-order cell feels only half the bed slope and a sloping river reach grows
    a spurious backwater at its open end.  Still water keeps the level-based face (the lake
    at rest stays at rest against an open side).
    """
    return z_cell + 0.5 * (z_cell - z_inner)


@njit(cache=True, inline="always")
def _x_face(j, s, i, P, z, kind, g, tangential, viscosity, dx):
    """Flux through the x face west of cell ``i`` in row ``j`` (between ``i-1`` and ``i``);
    ``P[s]`` holds the row's predicted state (:func:`predict_row`).

    Returns ``(f0, f1, f2, eta_ls, eta_rs, z_f, wall_force_per_rho, outflow_sign)`` where
    ``wall_force_per_rho`` (m^3/s^2) is the signed x force on a wall (divided by the water
    density) and ``outflow_sign`` is +1 / -1 when this is an open-boundary face whose fluid
    side is on the left / right (0 otherwise).
    """
    a = i - 1
    ka = kind[j, a]
    kb = kind[j, i]
    h_l = max(0.0, P[s, a, P_H] + P[s, a, P_SXH])
    z_l = z[j, a] + P[s, a, P_SXZ]
    u_l = P[s, a, P_U] + P[s, a, P_SXU]
    v_l = P[s, a, P_V] + P[s, a, P_SXV]
    h_r = max(0.0, P[s, i, P_H] - P[s, i, P_SXH])
    z_r = z[j, i] - P[s, i, P_SXZ]
    u_r = P[s, i, P_U] - P[s, i, P_SXU]
    v_r = P[s, i, P_V] - P[s, i, P_SXV]
    if ka == FLUID and kb == FLUID:
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, h_l + z_l, u_l, v_l, z_l,
                                               h_r, h_r + z_r, u_r, v_r, z_r, g, tangential)
        if viscosity > 0.0:
            hf = 0.5 * (P[s, a, P_H] + P[s, i, P_H])
            f1 -= viscosity * hf * (P[s, i, P_U] - P[s, a, P_U]) / dx
            f2 -= viscosity * hf * (P[s, i, P_V] - P[s, a, P_V]) / dx
        return f0, f1, f2, el, er, zf, 0.0, 0.0
    if ka == FLUID:
        e_l = h_l + z_l
        if kb == SOLID:
            fm = wall_momentum_flux(h_l, u_l, g)
            return 0.0, fm - 0.5 * g * z_l * z_l, 0.0, e_l, e_l, z_l, fm, 0.0
        if kb == TRANSMISSIVE:
            if u_l > 0.0 and kind[j, a - 1] == FLUID:
                z_l = _outflow_bed(z[j, a], z[j, a - 1])
                e_l = h_l + z_l
            p = 0.5 * g * (e_l * e_l - 2.0 * e_l * z_l)
            q = h_l * u_l
            return q, u_l * q + p, u_l * h_l * v_l, e_l, e_l, z_l, 0.0, 1.0
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, e_l, u_l, v_l, z_l,
                                               h_r, h_r + z_r, u_r, v_r, z_r, g, tangential)
        if kb == INFLOW:
            f0 = P[s, i, P_H] * P[s, i, P_U]
        return f0, f1, f2, el, er, zf, 0.0, 1.0
    if kb == FLUID:
        e_r = h_r + z_r
        if ka == SOLID:
            fm = wall_momentum_flux(h_r, -u_r, g)
            return 0.0, fm - 0.5 * g * z_r * z_r, 0.0, e_r, e_r, z_r, -fm, 0.0
        if ka == TRANSMISSIVE:
            if u_r < 0.0 and kind[j, i + 1] == FLUID:
                z_r = _outflow_bed(z[j, i], z[j, i + 1])
                e_r = h_r + z_r
            p = 0.5 * g * (e_r * e_r - 2.0 * e_r * z_r)
            q = h_r * u_r
            return q, u_r * q + p, u_r * h_r * v_r, e_r, e_r, z_r, 0.0, -1.0
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, h_l + z_l, u_l, v_l, z_l,
                                               h_r, e_r, u_r, v_r, z_r, g, tangential)
        if ka == INFLOW:
            f0 = P[s, a, P_H] * P[s, a, P_U]
        return f0, f1, f2, el, er, zf, 0.0, -1.0
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(cache=True, inline="always")
def _y_face(j, ss, sn, i, P, z, kind, g, tangential, viscosity, dy):
    """Flux through the y face south of cell ``(j, i)``; see :func:`_x_face`.  ``P[ss]``
    and ``P[sn]`` hold the predicted states of rows ``j-1`` and ``j``.

    Returns ``(g0, g1, g2, eta_ss, eta_ns, z_f, wall_force_per_rho, outflow_sign)`` with
    ``g1`` the x-momentum and ``g2`` the y-momentum flux.
    """
    a = j - 1
    ka = kind[a, i]
    kb = kind[j, i]
    h_l = max(0.0, P[ss, i, P_H] + P[ss, i, P_SYH])
    z_l = z[a, i] + P[ss, i, P_SYZ]
    u_l = P[ss, i, P_U] + P[ss, i, P_SYU]
    v_l = P[ss, i, P_V] + P[ss, i, P_SYV]
    h_r = max(0.0, P[sn, i, P_H] - P[sn, i, P_SYH])
    z_r = z[j, i] - P[sn, i, P_SYZ]
    u_r = P[sn, i, P_U] - P[sn, i, P_SYU]
    v_r = P[sn, i, P_V] - P[sn, i, P_SYV]
    if ka == FLUID and kb == FLUID:
        f0, f2, f1, el, er, zf = hll_face_flux(h_l, h_l + z_l, v_l, u_l, z_l,
                                               h_r, h_r + z_r, v_r, u_r, z_r, g, tangential)
        if viscosity > 0.0:
            hf = 0.5 * (P[ss, i, P_H] + P[sn, i, P_H])
            f1 -= viscosity * hf * (P[sn, i, P_U] - P[ss, i, P_U]) / dy
            f2 -= viscosity * hf * (P[sn, i, P_V] - P[ss, i, P_V]) / dy
        return f0, f1, f2, el, er, zf, 0.0, 0.0
    if ka == FLUID:
        e_l = h_l + z_l
        if kb == SOLID:
            fm = wall_momentum_flux(h_l, v_l, g)
            return 0.0, 0.0, fm - 0.5 * g * z_l * z_l, e_l, e_l, z_l, fm, 0.0
        if kb == TRANSMISSIVE:
            if v_l > 0.0 and kind[a - 1, i] == FLUID:
                z_l = _outflow_bed(z[a, i], z[a - 1, i])
                e_l = h_l + z_l
            p = 0.5 * g * (e_l * e_l - 2.0 * e_l * z_l)
            q = h_l * v_l
            return q, v_l * h_l * u_l, v_l * q + p, e_l, e_l, z_l, 0.0, 1.0
        f0, f2, f1, el, er, zf = hll_face_flux(h_l, e_l, v_l, u_l, z_l,
                                               h_r, h_r + z_r, v_r, u_r, z_r, g, tangential)
        if kb == INFLOW:
            f0 = P[sn, i, P_H] * P[sn, i, P_V]
        return f0, f1, f2, el, er, zf, 0.0, 1.0
    if kb == FLUID:
        e_r = h_r + z_r
        if ka == SOLID:
            fm = wall_momentum_flux(h_r, -v_r, g)
            return 0.0, 0.0, fm - 0.5 * g * z_r * z_r, e_r, e_r, z_r, -fm, 0.0
        if ka == TRANSMISSIVE:
            if v_r < 0.0 and kind[j + 1, i] == FLUID:
                z_r = _outflow_bed(z[j, i], z[j + 1, i])
                e_r = h_r + z_r
            p = 0.5 * g * (e_r * e_r - 2.0 * e_r * z_r)
            q = h_r * v_r
            return q, v_r * h_r * u_r, v_r * q + p, e_r, e_r, z_r, 0.0, -1.0
        f0, f2, f1, el, er, zf = hll_face_flux(h_l, h_l + z_l, v_l, u_l, z_l,
                                               h_r, e_r, v_r, u_r, z_r, g, tangential)
        if ka == INFLOW:
            f0 = P[ss, i, P_H] * P[ss, i, P_V]
        return f0, f1, f2, el, er, zf, 0.0, -1.0
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(cache=True, fastmath=FAST)
def _y_face_row(j, ss, sn, i_lo, i_hi, P, z, kind, g, tangential, viscosity, dy, out, wall_y,
                write_wall):
    """Fill ``out[0:6, i_lo:i_hi+1]`` with the fluxes and face data of the y faces south of
    row ``j``.

    Returns the net volume flux (m^2/s per unit dx) leaving through open boundaries there.
    """
    outflow = 0.0
    for i in range(i_lo, i_hi + 1):
        g0, g1, g2, es, en, zf, fw, osign = _y_face(j, ss, sn, i, P, z, kind, g, tangential,
                                                    viscosity, dy)
        out[0, i] = g0
        out[1, i] = g1
        out[2, i] = g2
        out[3, i] = es
        out[4, i] = en
        out[5, i] = zf
        if write_wall and (kind[j - 1, i] == SOLID or kind[j, i] == SOLID):
            wall_y[j, i] = fw
        outflow += osign * g0
    return outflow


@njit(cache=True, inline="always")
def _has_water(kind, h):
    """Whether a cell holds water that can flow: a wet fluid or prescribed-boundary cell."""
    return h > 0.0 and (kind == FLUID or kind == PRESCRIBED or kind == INFLOW)


@njit(cache=True)
def _wet_columns(j, eta, z, kind, lo, hi):
    """First and last column of row ``j`` holding water (``lo > hi`` when the row is dry)."""
    nx2 = eta.shape[1]
    first = nx2
    last = -1
    for i in range(nx2):
        if _has_water(kind[j, i], eta[j, i] - z[j, i]):
            if first == nx2:
                first = i
            last = i
    lo[j] = first
    hi[j] = last


@njit(cache=True, inline="always")
def _active_columns(j, lo, hi, nx):
    """Interior columns of row ``j`` that can change in this step: those within one cell of
    water in rows ``j-1 .. j+1`` (elsewhere every face is dry and nothing moves)."""
    a = min(lo[j - 1], min(lo[j], lo[j + 1]))
    b = max(hi[j - 1], max(hi[j], hi[j + 1]))
    if b < a:
        return 1, 0
    return max(1, a - 1), min(nx, b + 1)


@njit(cache=True, parallel=True, fastmath=FAST)
def step(eta, qx, qy, z, kind, source_x, source_y, dt, dx, dy, g, h_dry, limiter, manning,
         tangential, viscosity, two_d, wall_x, wall_y, n_blocks, edges, row_lo, row_hi,
         block_stats):
    """One MUSCL-Hancock step: predictor rows made on the fly, HLL(C) fluxes, full update.

    Updates ``eta, qx, qy`` in place (interior fluid cells), adds the bed-slope source,
    implicit Manning friction and the external momentum source ``source_x, source_y``
    (m^2/s^2, i.e. force per unit area over the water density), and keeps depths
    non-negative.

    Rows are split into ``n_blocks`` blocks processed in parallel.  The predicted state
    (:func:`predict_row`) of each row is made just before the row above it is updated and kept
    in a three-row ring buffer, so the step never stores whole-grid predictor arrays (the
    step is limited by arithmetic, not memory traffic).  The rows on both sides of every
    block boundary are predicted first, from the old state, into ``edges``; every other row a
    block predicts reads only old rows of its own block.

    Parameters
    ----------
    eta, qx, qy : (ny+2, nx+2) float64
        Level (m) and unit discharges (m^2/s); updated in place.
    z, kind : (ny+2, nx+2)
        Bed elevation (m) and cell kinds.
    source_x, source_y : (ny+2, nx+2) float64
        External momentum source S_p (m^2/s^2).
    dt, dx, dy, g, h_dry : float
        Step (s; 0 computes the fluxes and wall forces without changing the state), cell
        sizes (m), gravity (m/s^2), dry threshold (m).
    limiter, tangential : int
        Slope limiter code (:data:`LIMITERS`) and Riemann solver code
        (:data:`RIEMANN_SOLVERS`).
    manning, viscosity : float
        Manning n (s/m^(1/3)) and eddy viscosity (m^2/s).
    two_d : bool
        False for a 1D run.
    wall_x, wall_y : (ny+2, nx+2) float64
        Out: signed wall pressure force per unit face length over the water density (m^3/s^2)
        at x / y faces touching solid cells (other entries untouched).
    n_blocks : int
        Number of row blocks.
    edges : (n_blocks + 1, 2, nx+2, N_PRED) float64
        Work space for the predicted rows at block boundaries.
    row_lo, row_hi : (ny+2,) int64
        Work space: first and last column of each row holding water at time n.  Cells more
        than one cell away from any water (dry with dry neighbours) are skipped: nothing
        flows there, so the result is the same as updating them.
    block_stats : (n_blocks, 6) float64
        Out per block: max wave-speed/cell-size ratio (1/s), volume (m^3), open-boundary
        outflow rate (m^3/s), volume added by depth clipping (m^3), number of non-finite
        cells, flat index of the first non-finite cell (or -1).
    """
    ny2, nx2 = eta.shape
    ny = ny2 - 2
    rows_per_block = (ny + n_blocks - 1) // n_blocks
    area = dx * dy
    nx = nx2 - 2
    for j in prange(ny2):
        _wet_columns(j, eta, z, kind, row_lo, row_hi)
    for k in prange(2 * (n_blocks + 1)):
        edge = k // 2
        row = min(1 + edge * rows_per_block, ny + 1) - 1 + k % 2
        predict_row(row, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter, two_d,
                    source_x, source_y, manning, edges[edge], k % 2)
    for b in prange(n_blocks):
        j0 = 1 + b * rows_per_block
        j1 = min(ny + 1, j0 + rows_per_block)
        smax = 0.0
        volume = 0.0
        outflow = 0.0
        clipped = 0.0
        n_bad = 0.0
        first_bad = -1.0
        if j0 >= j1:
            block_stats[b, 0] = 0.0
            block_stats[b, 1] = 0.0
            block_stats[b, 2] = 0.0
            block_stats[b, 3] = 0.0
            block_stats[b, 4] = 0.0
            block_stats[b, 5] = -1.0
            continue
        ring = np.empty((3, nx2, N_PRED))  # the 11 values of a cell are contiguous
        ring[(j0 - 1) % 3] = edges[b, 0]
        ring[j0 % 3] = edges[b, 1]
        south = np.zeros((6, nx2))
        north = np.zeros((6, nx2))
        a, c = _active_columns(j0, row_lo, row_hi, nx)
        if two_d:
            outflow += dx * _y_face_row(j0, (j0 - 1) % 3, j0 % 3, a, c, ring, z, kind, g,
                                        tangential, viscosity, dy, south, wall_y, j0 == 1)
        for j in range(j0, j1):
            # active columns of this row (a..c) and of the next one in the block (an..cn)
            an, cn = a, c
            if j + 1 < j1:
                an, cn = _active_columns(j + 1, row_lo, row_hi, nx)
            jn = j + 1
            if jn >= j1 - 1:
                ring[jn % 3] = edges[b + 1, jn - (j1 - 1)]
            else:
                predict_row(jn, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter, two_d,
                            source_x, source_y, manning, ring, jn % 3)
            if two_d:
                outflow += dx * _y_face_row(jn, j % 3, jn % 3, min(a, an), max(c, cn), ring, z,
                                            kind, g, tangential, viscosity, dy, north, wall_y,
                                            True)
            sj = j % 3
            # faces are made west to east and the west face of a cell is the east face of
            # the previous one, carried in w* (its level on the left side is not needed)
            w0 = w1 = w2 = w4 = w5 = 0.0
            if c >= a:
                w0, w1, w2, _, w4, w5, fw, osign = _x_face(j, sj, a, ring, z, kind, g,
                                                            tangential, viscosity, dx)
                if kind[j, a - 1] == SOLID or kind[j, a] == SOLID:
                    wall_x[j, a] = fw
                outflow += dy * osign * w0
            for i in range(a, c + 1):
                e0, e1, e2, e3, e4, e5, fw, osign = _x_face(j, sj, i + 1, ring, z, kind, g,
                                                            tangential, viscosity, dx)
                if kind[j, i] == SOLID or kind[j, i + 1] == SOLID:
                    wall_x[j, i + 1] = fw
                outflow += dy * osign * e0
                f0, f1, f2, f4, f5 = w0, w1, w2, w4, w5
                w0, w1, w2, w4, w5 = e0, e1, e2, e4, e5
                if kind[j, i] != FLUID:
                    continue
                d_eta = (e0 - f0) / dx
                d_qx = (e1 - f1) / dx
                d_qy = (e2 - f2) / dx
                s_x = -g * 0.5 * (f4 + e3) * (e5 - f5) / dx
                s_y = 0.0
                if two_d:
                    d_eta += (north[0, i] - south[0, i]) / dy
                    d_qx += (north[1, i] - south[1, i]) / dy
                    d_qy += (north[2, i] - south[2, i]) / dy
                    s_y = -g * 0.5 * (south[4, i] + north[3, i]) * (north[5, i] - south[5, i]) / dy
                e_new = eta[j, i] - dt * d_eta
                qx_new = qx[j, i] - dt * d_qx + dt * s_x
                qy_new = qy[j, i] - dt * d_qy + dt * s_y
                zc = z[j, i]
                h_new = e_new - zc
                if not (h_new == h_new and qx_new == qx_new and qy_new == qy_new
                        and abs(h_new) < 1e30 and abs(qx_new) < 1e30 and abs(qy_new) < 1e30):
                    n_bad += 1.0
                    if first_bad < 0.0:
                        first_bad = float(j * nx2 + i)
                    eta[j, i] = e_new
                    qx[j, i] = qx_new
                    qy[j, i] = qy_new
                    continue
                if h_new < 0.0:
                    clipped -= h_new * area
                    h_new = 0.0
                    e_new = zc
                if h_new <= h_dry:
                    qx_new = 0.0
                    qy_new = 0.0
                elif manning > 0.0:
                    factor = friction_factor(qx_new, qy_new, h_new, dt, g, manning)
                    qx_new *= factor
                    qy_new *= factor
                if h_new > h_dry:
                    # the external source after friction: the flow gains exactly dt * S_p
                    qx_new += dt * source_x[j, i]
                    qy_new += dt * source_y[j, i]
                eta[j, i] = e_new
                qx[j, i] = qx_new
                qy[j, i] = qy_new
                volume += h_new * area
                if h_new > h_dry:
                    c = math.sqrt(g * h_new)
                    sx = (abs(qx_new) / h_new + c) / dx
                    if two_d:
                        sy = (abs(qy_new) / h_new + c) / dy
                        if sy > sx:
                            sx = sy
                    if sx > smax:
                        smax = sx
            if two_d:
                south, north = north, south
            a, c = an, cn
        block_stats[b, 0] = smax
        block_stats[b, 1] = volume
        block_stats[b, 2] = outflow
        block_stats[b, 3] = clipped
        block_stats[b, 4] = n_bad
        block_stats[b, 5] = first_bad


@njit(cache=True, parallel=True)
def wave_speed_ratio(eta, qx, qy, z, kind, dx, dy, g, h_dry, two_d):
    """Largest ``(|u| + sqrt(g h)) / dx`` (and the same in y) over wet fluid cells (1/s)."""
    ny2, nx2 = eta.shape
    row_max = np.zeros(ny2)
    for j in prange(1, ny2 - 1):
        smax = 0.0
        for i in range(1, nx2 - 1):
            h = eta[j, i] - z[j, i]
            if kind[j, i] != FLUID or h <= h_dry:
                continue
            c = math.sqrt(g * h)
            s = (abs(qx[j, i]) / h + c) / dx
            if two_d:
                sy = (abs(qy[j, i]) / h + c) / dy
                if sy > s:
                    s = sy
            if s > smax:
                smax = s
        row_max[j] = smax
    return row_max.max()


def default_blocks(cells: int | None = None) -> int:
    """Number of row blocks for the corrector: a few per thread for load balance (1 for a grid
    small enough to run serially, see :data:`SERIAL_CELLS`)."""
    if cells is not None and cells < SERIAL_CELLS:
        return 1
    return 4 * get_num_threads()


#: grids with fewer cells than this run the serial kernels: for a flume of a few thousand
#: cells a step takes microseconds and starting the thread pool would dominate it
SERIAL_CELLS = 40_000


def _serial_twin(dispatcher, name: str):
    """The same kernel compiled without ``parallel`` (``prange`` runs as ``range``).

    A renamed copy of the Python function, so that the two compiled versions have separate
    on-disk caches.
    """
    f = dispatcher.py_func
    twin = types.FunctionType(f.__code__.replace(co_name=name, co_qualname=name), f.__globals__,
                              name, f.__defaults__, f.__closure__)
    twin.__doc__ = f.__doc__
    return njit(cache=True, fastmath=dispatcher.targetoptions.get("fastmath", False))(twin)


step_serial = _serial_twin(step, "step_serial")
wave_speed_ratio_serial = _serial_twin(wave_speed_ratio, "wave_speed_ratio_serial")
