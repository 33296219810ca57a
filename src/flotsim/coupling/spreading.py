"""The counter-force of the bodies on the flow: the momentum source S_p of Eq. (7).

Each body's fluid force ``F`` (N) is given back to the flow, with the opposite sign, as the
per-cell momentum source ``S_p = -F w_c / (W rho A)`` (m^2/s^2) on the cells under its plan-view
footprint: the footprint (circle or rectangle) is sampled by a regular grid of points about a
cell apart, each point shares its weight among the surrounding cell centres bilinearly
(cloud-in-cell; linearly along x in 1D), and only *wet fluid* cells (depth above ``h_wet``, not
a structure) receive any.  ``W`` is the total weight received, so the weights ``w_c / W`` sum to
one and the momentum the flow gains over a step,
``rho sum_c S_p,c A dt = -F dt`` (``A = dx dy``; in 1D ``dy`` is the flume width), is exactly
what the bodies lose, to round-off.  The shallow-water corrector adds ``dt S_p`` to ``h u`` of
every wet fluid cell (and zeroes the momentum of cells that dry out, hence ``h_wet`` well above
the dry depth).

A body whose footprint covers no wet cell while a force acts on it (possible only at a wet/dry
front) gives its counter-force to nobody; that impulse is returned so the coupled model can
report it.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flotsim.coupling.sampling import axis_weights, bilinear_corner
from flotsim.dem import SHAPE_DISC
from flotsim.dem.shapes import footprint_scalar as _footprint
from flotsim.swe.kernels import FLUID
from flotsim.swe.kernels import HOT as COMPILE

__all__ = ["clear_sources", "footprint_counts", "spread_counter_forces"]


@njit(**COMPILE)
def _points_per_axis(extent, h, cap):
    n = int(math.ceil(extent / h)) + 1
    if n < 1:
        n = 1
    return min(n, cap)


@njit(**COMPILE)
def footprint_counts(shape, dims, active, h, cap):
    """Number of footprint sample points per axis of each body, shape (n, 2) int64.

    About one point per cell size ``h`` (m) along each footprint axis, at most ``cap``.
    """
    n = shape.shape[0]
    out = np.zeros((n, 2), dtype=np.int64)
    for i in range(n):
        if not active[i]:
            continue
        length, width = _footprint(shape[i], dims[i, 0], dims[i, 1], dims[i, 2])
        out[i, 0] = _points_per_axis(length, h, cap)
        out[i, 1] = _points_per_axis(width, h, cap)
    return out


@njit(**COMPILE)
def _point(code, d0, length, width, a, b, na, nb, ch, sh, xc, yc):
    """World coordinates of footprint sample (a, b) and whether it lies in the footprint."""
    xi = ((a + 0.5) / na - 0.5) * length
    zeta = ((b + 0.5) / nb - 0.5) * width
    inside = True
    if code == SHAPE_DISC and (na > 1 or nb > 1):
        inside = xi * xi + zeta * zeta <= d0 * d0
    return xc + xi * ch - zeta * sh, yc + xi * sh + zeta * ch, inside


@njit(**COMPILE)
def spread_counter_forces(eta, z, kind, x0, y0, dx, dy, nx, ny, one_d, h_wet,
                          shape, dims, x, y, heading, active, force, counts, rho,
                          source_x, source_y, touched):
    """Add the counter-force of every body to the momentum source arrays.

    Parameters
    ----------
    eta, z, kind : ndarray, shape (ny + 2, nx + 2)
        Padded level, bed (m, relative to the datum) and cell kinds.
    x0, y0, dx, dy : float
        Grid origin and cell sizes (m); ``dy`` is the flume width in 1D.
    nx, ny : int
    one_d : bool
        1D run: only ``source_x`` is written.
    h_wet : float
        Depth (m) a cell needs to receive momentum.
    shape, dims, x, y, heading, active :
        Body arrays, shape (n,) or (n, 3).
    force : ndarray, shape (n, 2)
        Fluid force on each body (N); the flow receives its opposite.
    counts : ndarray of int64, shape (n, 2)
        Footprint sample points per axis (:func:`footprint_counts`).
    rho : float
        Water density (kg/m^3).
    source_x, source_y : ndarray, shape (ny + 2, nx + 2)
        Momentum sources (m^2/s^2), incremented in place.
    touched : ndarray of int64
        Out: flat padded indices of the cells written (capacity >= 4 sum(counts[:,0]*counts[:,1])).

    Returns
    -------
    (n_touched, lost_x, lost_y) : (int, float, float)
        Cells written, and the force (N) that found no wet cell.
    """
    nx2 = nx + 2
    area = dx * dy
    n_t = 0
    lost_x = 0.0
    lost_y = 0.0
    weight = np.empty(touched.shape[0])
    sx_flat = source_x.ravel()
    sy_flat = source_y.ravel()
    for i in range(shape.shape[0]):
        if not active[i]:
            continue
        fxi = force[i, 0]
        fyi = 0.0 if one_d else force[i, 1]
        if fxi == 0.0 and fyi == 0.0:
            continue
        code = shape[i]
        length, width = _footprint(code, dims[i, 0], dims[i, 1], dims[i, 2])
        na = counts[i, 0]
        nb = counts[i, 1]
        ch = math.cos(heading[i])
        sh = math.sin(heading[i])
        # the wet fluid cells under the footprint and their weights, then the shares
        start = n_t
        total = 0.0
        for a in range(na):
            for b in range(nb):
                px, py, inside = _point(code, dims[i, 0], length, width, a, b, na, nb,
                                        ch, sh, x[i], y[i])
                if not inside:
                    continue
                ia, ib, wa, wb = axis_weights(px, x0, dx, nx)
                if one_d:
                    ja, jb, va, vb = 0, 0, 1.0, 0.0
                else:
                    ja, jb, va, vb = axis_weights(py, y0, dy, ny)
                for c in range(4):
                    j, ii, w = bilinear_corner(c, ia, ib, ja, jb, wa, wb, va, vb)
                    if w == 0.0:
                        continue
                    jj = j + 1
                    ic = ii + 1
                    if kind[jj, ic] != FLUID or eta[jj, ic] - z[jj, ic] <= h_wet:
                        continue
                    total += w
                    touched[n_t] = jj * nx2 + ic
                    weight[n_t] = w
                    n_t += 1
        if total <= 0.0:
            lost_x += fxi
            lost_y += fyi
            n_t = start
            continue
        sx = -fxi / (total * rho * area)
        sy = -fyi / (total * rho * area)
        for k in range(start, n_t):
            sx_flat[touched[k]] += sx * weight[k]
            if not one_d:
                sy_flat[touched[k]] += sy * weight[k]
    return n_t, lost_x, lost_y


@njit(**COMPILE)
def clear_sources(source_x, source_y, touched, n):
    """Zero the source arrays at the first ``n`` flat indices of ``touched``."""
    sx = source_x.ravel()
    sy = source_y.ravel()
    for k in range(n):
        sx[touched[k]] = 0.0
        sy[touched[k]] = 0.0
