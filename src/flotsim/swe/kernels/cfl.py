"""The wave-speed ratio that bounds the time step (CFL condition).

    dt <= CFL / max( max_cells (|u| + sqrt(g h)) / dx,  max_faces max(-S_L, S_R) / dx )

and the same in y.  The step kernel returns the cell term of the new state, which bounds the
next step.  When the speeds are not known from a step -- the first step of a run, or after the
state was set -- :func:`wave_speed_ratio` also takes the wave speeds ``S_L, S_R`` of the
Riemann problem at every face between wet fluid cells (Toro's two-rarefaction estimate, the
one of the HLL solver; a dry side takes the dry-bed front speed ``u + 2c``).  An initial
discontinuity moves faster than either of its states: a dam break of 10 m into 1 m has
``u* + c* = 13.3 m/s`` at the face against ``c = 9.9 m/s`` in the column, so a first step
sized from the cells alone would run at 1.2 times the requested Courant number.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from flotsim._jit import EXACT, INLINE, ROW, serial_twin
from flotsim.swe.kernels.bundles import FLUID

__all__ = ["face_wave_speed", "wave_speed_ratio", "wave_speed_ratio_serial"]


@njit(**INLINE)
def face_wave_speed(h_l, u_l, h_r, u_r, g):
    """``max(-S_L, S_R, 0)`` (m/s) of the Riemann problem ``(h_l, u_l) | (h_r, u_r)`` (normal
    velocities): ``S_L = min(u_l - c_l, u* - c*)``, ``S_R = max(u_r + c_r, u* + c*)`` with the
    two-rarefaction estimate ``u* = (u_l + u_r) / 2 + c_l - c_r``, ``c* = (c_l + c_r) / 2 +
    (u_l - u_r) / 4``; a dry side (``h <= 0``) takes the front speed ``u + 2c`` of the wet
    one.  These are the HLL solver's wave speeds."""
    c_l = math.sqrt(g * max(h_l, 0.0))
    c_r = math.sqrt(g * max(h_r, 0.0))
    u_star = 0.5 * (u_l + u_r) + c_l - c_r
    c_star = 0.5 * (c_l + c_r) + 0.25 * (u_l - u_r)
    s_l = min(u_l - c_l, u_star - c_star)
    s_r = max(u_r + c_r, u_star + c_star)
    if h_l <= 0.0:
        s_l = u_r - 2.0 * c_r
        s_r = u_r + c_r
    elif h_r <= 0.0:
        s_l = u_l - c_l
        s_r = u_l + 2.0 * c_l
    return max(max(-s_l, s_r), 0.0)


@njit(**INLINE)
def _cell(j, i, state, h_dry):
    """``(h, u, v)`` of cell ``(j, i)`` if it is a wet fluid cell, else ``(0, 0, 0)``."""
    h = state.eta[j, i] - state.z[j, i]
    if state.kind[j, i] != FLUID or h <= h_dry:
        return 0.0, 0.0, 0.0
    return h, state.qx[j, i] / h, state.qy[j, i] / h


@njit(**ROW)
def _row_speed_ratio(j, state, num):
    """``max_i (|u| + sqrt(g h)) / dx`` (and the same in y in 2D) over the wet fluid cells of
    row ``j``, and ``max(-S_L, S_R) / dx`` (:func:`face_wave_speed`) over the faces east and
    north of them that lead to a fluid cell (1/s; 0 if none)."""
    eta = state.eta
    kind = state.kind
    dx = num.dx
    dy = num.dy
    g = num.g
    h_dry = num.h_dry
    two_d = num.two_d
    nx2 = eta.shape[1]
    smax = 0.0
    for i in range(1, nx2 - 1):
        h, u, v = _cell(j, i, state, h_dry)
        if h > 0.0:
            c = math.sqrt(g * h)
            smax = max(smax, (abs(u) + c) / dx)
            if two_d:
                smax = max(smax, (abs(v) + c) / dy)
        if kind[j, i] != FLUID:
            continue
        # the Riemann problems of the faces east and north of the cell (fluid on both sides)
        if kind[j, i + 1] == FLUID:
            he, ue, _ = _cell(j, i + 1, state, h_dry)
            if h > 0.0 or he > 0.0:
                smax = max(smax, face_wave_speed(h, u, he, ue, g) / dx)
        if two_d and kind[j + 1, i] == FLUID:
            hn, _, vn = _cell(j + 1, i, state, h_dry)
            if h > 0.0 or hn > 0.0:
                smax = max(smax, face_wave_speed(h, v, hn, vn, g) / dy)
    return smax


@njit(cache=True, parallel=True, fastmath=EXACT, error_model="numpy")
def wave_speed_ratio(state, num):
    """``max(max_cells (|u| + sqrt(g h)) / dx, max_faces max(-S_L, S_R) / dx)`` (and the same in
    y) over wet fluid cells and the faces between fluid cells (1/s): the bound of a step whose
    speeds are not known from a previous step (see the module).

    ``state`` is a :class:`flotsim.swe.state.PaddedState`; ``num`` a
    :class:`flotsim.swe.kernels.bundles.Numerics` (``dx, dy, g, h_dry, two_d`` are read).
    """
    ny2 = state.ny + 2
    row_max = np.zeros(ny2)
    for j in prange(1, ny2 - 1):
        row_max[j] = _row_speed_ratio(j, state, num)
    return row_max.max()


wave_speed_ratio_serial = serial_twin(wave_speed_ratio, "wave_speed_ratio_serial")
