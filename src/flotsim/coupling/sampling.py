"""Sampling the shallow-water state at arbitrary points (body centres and face points).

The kernels read the padded state of :class:`flotsim.swe.model.ShallowWaterModel` through its
public handle ``flow.padded`` (:class:`flotsim.swe.state.PaddedState`: arrays of shape
``(ny + 2, nx + 2)``, interior cell ``(j, i)`` at ``[j + 1, i + 1]``, levels and bed
relative to the model's datum) and interpolate bilinearly between the cell centres around a
point (linearly along x in a 1D run, where ``ny = 1``).  Points beyond the outermost cell
centres take the value of the nearest cell (constant extrapolation).

**Wet-only interpolation.**  The level and the velocity are averaged over the *wet fluid*
corners only (depth above the dry threshold, no structure), with their bilinear weights
renormalised.  A point next to a shoreline then sees the lake level exactly, not a mixture of
the lake level and the dry bank's bed, so a body near the shore of a lake at rest feels equal
pressures on all its faces.  The returned wet fraction (sum of the wet corners' weights, in
[0, 1]) is 0 where all corners are dry: there the point is dry.  The bed is interpolated over
all fluid corners.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from flotsim._jit import HOT as COMPILE
from flotsim.swe.kernels import FLUID
from flotsim.swe.state import PaddedState

if TYPE_CHECKING:
    from flotsim.swe.model import ShallowWaterModel

__all__ = ["FlowArrays", "flow_arrays", "sample_points", "sample_point"]


#: the flow bundle the coupling kernels read (the model's public padded handle)
FlowArrays = PaddedState


def flow_arrays(flow: ShallowWaterModel) -> PaddedState:
    """The padded state of a :class:`~flotsim.swe.model.ShallowWaterModel`, without copies
    (``flow.padded``; the public views ``depth``, ``u`` ... allocate on every access)."""
    return flow.padded


@njit(inline="always", **COMPILE)
def axis_weights(p, origin, h, n):
    """Bracketing cells and linear weights along one axis.

    Returns ``(ia, ib, wa, wb)``: interior indices of the two cell centres around coordinate
    ``p`` (m) on an axis of ``n`` cells of size ``h`` starting at ``origin``, and their weights
    (``wa + wb = 1``); beyond the outer centres both indices are the outer cell.
    """
    f = (p - origin) / h - 0.5
    if n <= 1 or f <= 0.0:
        return 0, 0, 1.0, 0.0
    if f >= n - 1:
        return n - 1, n - 1, 1.0, 0.0
    ia = int(math.floor(f))
    t = f - ia
    return ia, ia + 1, 1.0 - t, t


@njit(inline="always", **COMPILE)
def bilinear_stencil(flow, px, py):
    """The bilinear stencil around point ``(px, py)`` (m) on the grid of ``flow``:
    ``(ia, ib, ja, jb, wa, wb, va, vb)``, the interior columns and rows of the surrounding
    cell centres and their weights along x and y (:func:`axis_weights`; one row of weight 1
    in 1D).  Corner ``c`` of it is :func:`bilinear_corner`.  The cells are found on the
    whole grid and returned in ``flow``'s arrays (a window's under MPI: ``flow.col0``,
    ``row0``)."""
    ia, ib, wa, wb = axis_weights(px, flow.x0, flow.dx, flow.nx_all)
    if flow.one_dimensional:
        ja, jb, va, vb = 0, 0, 1.0, 0.0
    else:
        ja, jb, va, vb = axis_weights(py, flow.y0, flow.dy, flow.ny_all)
        ja -= flow.row0
        jb -= flow.row0
    # the whole grid's cells, then the window's (flow.col0, row0: 0 in one process)
    return ia - flow.col0, ib - flow.col0, ja, jb, wa, wb, va, vb


@njit(inline="always", **COMPILE)
def bilinear_corner(c, ia, ib, ja, jb, wa, wb, va, vb):
    """Corner ``c`` (0-3) of a bilinear stencil: interior row, column and weight."""
    if c == 0:
        return ja, ia, va * wa
    if c == 1:
        return ja, ib, va * wb
    if c == 2:
        return jb, ia, vb * wa
    return jb, ib, vb * wb


@njit(inline="always", **COMPILE)
def sample_point(flow, px, py):
    """Flow state at point ``(px, py)`` (m) by wet-only bilinear interpolation.

    ``eta(p) = sum_c w_c eta_c / sum_c w_c`` over the wet fluid corners ``c`` of the bilinear
    stencil (weights ``w_c``), and likewise ``u = q / h``; the bed over all fluid corners.

    Parameters
    ----------
    flow : PaddedState
        The padded flow state.
    px, py : float
        Point (m).

    Returns
    -------
    (level, bed, u, v, wet) : tuple of float
        Level and bed relative to the datum (m), velocity (m/s) and the wet fraction in [0, 1]
        (0: every surrounding cell is dry; level, u and v are then the bed and 0).
    """
    eta = flow.eta
    z = flow.z
    qx = flow.qx
    qy = flow.qy
    kind = flow.kind
    h_dry = flow.dry_depth
    ia, ib, ja, jb, wa, wb, va, vb = bilinear_stencil(flow, px, py)
    wsum = 0.0
    e_acc = 0.0
    u_acc = 0.0
    v_acc = 0.0
    z_acc = 0.0
    z_w = 0.0
    for c in range(4):
        j, i, w = bilinear_corner(c, ia, ib, ja, jb, wa, wb, va, vb)
        if w == 0.0:
            continue
        jj = j + 1
        ii = i + 1
        if kind[jj, ii] != FLUID:
            continue
        zc = z[jj, ii]
        z_acc += w * zc
        z_w += w
        h = eta[jj, ii] - zc
        if h > h_dry:
            wsum += w
            e_acc += w * eta[jj, ii]
            u_acc += w * qx[jj, ii] / h
            v_acc += w * qy[jj, ii] / h
    bed = z_acc / z_w if z_w > 0.0 else 0.0
    if wsum > 0.0:
        return e_acc / wsum, bed, u_acc / wsum, v_acc / wsum, wsum
    return bed, bed, 0.0, 0.0, 0.0


@njit(**COMPILE)
def _sample_into(k, flow, pts, out):
    e, b, u, v, w = sample_point(flow, pts[k, 0], pts[k, 1])
    out[k, 0] = e
    out[k, 1] = b
    out[k, 2] = u
    out[k, 3] = v
    out[k, 4] = w


@njit(parallel=True, **COMPILE)
def _sample_points_kernel(flow, pts, out):
    for k in prange(pts.shape[0]):
        _sample_into(k, flow, pts, out)  # the bundle goes intact to a serial function


def sample_points(flow: ShallowWaterModel, points: NDArray[np.float64]
                  ) -> dict[str, NDArray[np.float64]]:
    """Sample a shallow-water model at points (a convenience for tests and plots).

    Parameters
    ----------
    flow : ShallowWaterModel
    points : array_like, shape (n, 2)
        Point coordinates (m); in 1D the y coordinate is ignored.

    Returns
    -------
    dict of ndarray, each shape (n,)
        ``level`` and ``bed`` (m, absolute), ``depth`` (m), ``u``, ``v`` (m/s), ``wet``
        (wet fraction in [0, 1]).
    """
    a = flow.padded
    pts = np.ascontiguousarray(np.asarray(points, dtype=np.float64).reshape(-1, 2))
    out = np.empty((pts.shape[0], 5))
    _sample_points_kernel(a, pts, out)
    level = out[:, 0] + a.datum
    bed = out[:, 1] + a.datum
    return {"level": level, "bed": bed, "depth": np.maximum(out[:, 0] - out[:, 1], 0.0),
            "u": out[:, 2], "v": out[:, 3], "wet": out[:, 4]}
