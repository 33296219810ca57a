"""MUSCL-Hancock step 3: the conservative update of a row from the fluxes of its faces.

For each fluid cell::

    U^{n+1} = U^n - dt [ (F_E - F_W) / dx + (G_N - G_S) / dy ] + dt S_b

with the bed-slope source ``S_b`` of the face values (:func:`~flotsim.swe.kernels.sources.
bed_slope_source`) and depths kept non-negative, then the implicit Manning friction and the
external source ``dt S_p``, and the wave-speed ratio of the new state for the next step.
Last, the per-cell maxima of ``maxima.nc`` are raised with the new row while it is in cache
(:func:`raise_maxima_row`).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from flotsim._jit import INLINE, MAX, ROW
from flotsim.swe.kernels.bundles import FLUID
from flotsim.swe.kernels.sources import bed_slope_source, friction_factor


@njit(**INLINE)
def _update_cells(j, i0, i1, state, X, S, N, num, area, clip):
    """``U^{n+1} = U^n - dt (dF/dx + dG/dy) + dt S_b`` for cells ``i0 .. i1 - 1`` of row
    ``j`` (fluid cells only), with non-negative depths; friction and the external source
    follow in :func:`_finish_cells`.  ``X`` are the x faces of the row, ``S`` and ``N`` the y
    faces south and north of it.  The volume each cell's clipping adds (m^3) into
    ``clip[i]``.  Returns (volume added by clipping (m^3), number of non-finite cells).

    No sum runs through the loop: under IEEE arithmetic (:data:`flotsim._jit.ROW`) a
    floating-point sum in it would keep the loop from being vectorised; the clipped volume
    is summed from ``clip`` after it (:func:`_row_sum`)."""
    dt = num.dt
    g = num.g
    h_dry = num.h_dry
    e = state.eta[j, i0:i1]
    qxr = state.qx[j, i0:i1]
    qyr = state.qy[j, i0:i1]
    zc = state.z[j, i0:i1]
    kc = state.kind[j, i0:i1]
    # the faces west (w) and east (e) of the cells, south (s) and north (n) of them
    w0 = X[0][i0:i1]
    w1 = X[1][i0:i1]
    w2 = X[2][i0:i1]
    w4 = X[4][i0:i1]
    w5 = X[5][i0:i1]
    e0 = X[0][i0 + 1:i1 + 1]
    e1 = X[1][i0 + 1:i1 + 1]
    e2 = X[2][i0 + 1:i1 + 1]
    e3 = X[3][i0 + 1:i1 + 1]
    e5 = X[5][i0 + 1:i1 + 1]
    s0 = S[0][i0:i1]
    s1 = S[1][i0:i1]
    s2 = S[2][i0:i1]
    s4 = S[4][i0:i1]
    s5 = S[5][i0:i1]
    n0 = N[0][i0:i1]
    n1 = N[1][i0:i1]
    n2 = N[2][i0:i1]
    n3 = N[3][i0:i1]
    n5 = N[5][i0:i1]
    cl = clip[i0:i1]
    rdx = 1.0 / num.dx
    rdy = 1.0 / num.dy
    n_bad = 0
    for i in range(i1 - i0):
        fluid = kc[i] == FLUID
        d_eta = (e0[i] - w0[i]) * rdx + (n0[i] - s0[i]) * rdy
        d_qx = (e1[i] - w1[i]) * rdx + (n1[i] - s1[i]) * rdy
        d_qy = (e2[i] - w2[i]) * rdx + (n2[i] - s2[i]) * rdy
        s_x = bed_slope_source(w4[i], e3[i], w5[i], e5[i], g, rdx)
        s_y = bed_slope_source(s4[i], n3[i], s5[i], n5[i], g, rdy)
        e_new = e[i] - dt * d_eta
        qx_new = qxr[i] - dt * d_qx + dt * s_x
        qy_new = qyr[i] - dt * d_qy + dt * s_y
        h_new = e_new - zc[i]
        finite = ((h_new == h_new) & (qx_new == qx_new) & (qy_new == qy_new)
                  & (abs(h_new) < 1e30) & (abs(qx_new) < 1e30) & (abs(qy_new) < 1e30))
        n_bad += fluid & (not finite)
        negative = h_new < 0.0
        added = -h_new * area if fluid & finite & negative else 0.0
        cl[i] = added
        wet = h_new > h_dry
        # non-finite cells keep what was computed, so the blow-up is reported where it is
        e_out = zc[i] if finite & negative else e_new
        qx_out = qx_new if wet or not finite else 0.0
        qy_out = qy_new if wet or not finite else 0.0
        e[i] = e_out if fluid else e[i]
        qxr[i] = qx_out if fluid else qxr[i]
        qyr[i] = qy_out if fluid else qyr[i]
    return _row_sum(clip, i0, i1), n_bad


@njit(**INLINE)
def _finish_cells(j, i0, i1, state, num, friction, with_friction, per_cell, area, speed):
    """``q <- q f(q, h, dt) + dt S_p``: implicit Manning friction (if ``with_friction``,
    :func:`friction_factor`) and the external source on the wet fluid cells ``i0 .. i1 - 1``
    of row ``j``, after :func:`_update_cells`; the wave-speed ratio ``(|u| + c) / dx`` (max
    with y in 2D, 1/s) of each cell into ``speed[i]`` (0 for dry and non-fluid cells).  Each
    cell's n is ``friction.manning[j, i]`` if ``per_cell`` (a literal), else the uniform
    ``friction.n_uniform``.  Returns the water volume of the cells (m^3, :func:`_row_volume`:
    no sum runs through the loop, as in :func:`_update_cells`)."""
    dt = num.dt
    g = num.g
    h_dry = num.h_dry
    two_d = num.two_d
    n0 = friction.n_uniform
    e = state.eta[j, i0:i1]
    qxr = state.qx[j, i0:i1]
    qyr = state.qy[j, i0:i1]
    zc = state.z[j, i0:i1]
    kc = state.kind[j, i0:i1]
    sx = state.source_x[j, i0:i1]
    sy = state.source_y[j, i0:i1]
    nc = friction.manning[j, i0:i1]
    sp = speed[i0:i1]
    rdx = 1.0 / num.dx
    rdy = 1.0 / num.dy
    for i in range(i1 - i0):
        h = e[i] - zc[i]
        fluid = kc[i] == FLUID
        wet = fluid & (h > h_dry)
        a = qxr[i]
        b = qyr[i]
        if with_friction:
            n = nc[i] if per_cell else n0
            factor = friction_factor(a, b, h, dt, g, n) if wet else 1.0
            a *= factor
            b *= factor
        # the external source after friction: the flow gains exactly dt * S_p
        a += dt * sx[i]
        b += dt * sy[i]
        qxr[i] = a if wet else qxr[i]
        qyr[i] = b if wet else qyr[i]
        hw = max(h, h_dry)
        c = math.sqrt(g * hw)
        rh = 1.0 / hw
        s = (abs(a) * rh + c) * rdx
        if two_d:
            s = max(s, (abs(b) * rh + c) * rdy)
        sp[i] = s if wet else 0.0
    return _row_volume(e, zc, kc, area)


#: cells per chunk of :func:`raise_maxima_row` (32-64 were the fastest of 8-1000, measured)
MAXIMA_CHUNK = 32
#: ``|q|^2`` is inflated by this factor in the test of :func:`raise_maxima_row`, so that the
#: test, free of divisions, holds wherever the exact comparison of its raising pass does
#: (they differ by a few rounding errors, 1e-15 relative)
_MARGIN = 1.0 + 1e-12
#: depth (m) by which a cell's depth must rise above the depth at its recorded time of the
#: maximum to move that time: round-off in still water (one unit in the last place of the
#: level, 1e-16 to 1e-13 m) does not move it, any physical rise does.  The time of the
#: maximum depth is so the time at which the depth came within this of its maximum.
DEPTH_RESOLUTION = 1e-9


@njit(**ROW)
def raise_maxima_row(e, zr, a, b, mh, ms2, mf, tm, htm, ar, t, h_dry, arrival_depth):
    """``M <- max(M, m(U))`` with ``m = h, |u|^2, h |u|^2`` (``u = q / h`` where ``h > h_dry``,
    else 0); where the depth rose more than :data:`DEPTH_RESOLUTION` above the depth ``htm``
    at the time of the maximum, that time ``tm <- t`` and ``htm <- h``; on the depth's first
    rise above ``arrival_depth``, the arrival time ``<- t``.  One row: 1D views of equal
    length of level ``e`` and bed ``zr`` (m, over the datum), discharges ``a, b`` (m^2/s) and
    the maxima ``mh, ms2, mf, tm, htm, ar`` (see :class:`~flotsim.swe.kernels.bundles.Maxima`).

    The row is taken in chunks of :data:`MAXIMA_CHUNK` cells.  A branch-free (SIMD) test
    that only reads, and has no division (``h > M_h``, ``|q|^2 > M_s h^2``,
    ``|q|^2 > M_f h``), counts the chunk's cells where a maximum may rise; only in chunks
    where some may does :func:`_raise_chunk` compare exactly and write, and only the
    maxima that rose.  In most steps most chunks raise nothing, so their lines of the
    maxima arrays are read but not dirtied: writing every cell (``M = max(M, m)``) cost
    11-12 % of a 10^6-cell step, this 7-10 % (``benchmarks/bench_maxima.py``).
    """
    n = e.shape[0]
    for lo in range(0, n, MAXIMA_CHUNK):
        hi = min(n, lo + MAXIMA_CHUNK)
        n_up = 0
        for i in range(lo, hi):
            h = e[i] - zr[i]
            q2 = (a[i] * a[i] + b[i] * b[i]) * _MARGIN
            wet = h > h_dry
            n_up += (np.int64(h > mh[i]) + np.int64(wet & (q2 > ms2[i] * h * h))
                     + np.int64(wet & (q2 > mf[i] * h)))
        if n_up > 0:
            _raise_chunk(e, zr, a, b, mh, ms2, mf, tm, htm, ar, t, h_dry, arrival_depth, lo,
                         hi)


@njit(**ROW)
def _raise_chunk(e, zr, a, b, mh, ms2, mf, tm, htm, ar, t, h_dry, arrival_depth, lo, hi):
    """The raising pass of :func:`raise_maxima_row` over cells ``lo .. hi - 1``: exact
    comparisons, and a write only where a maximum rose."""
    for i in range(lo, hi):
        h = e[i] - zr[i]
        rh = 1.0 / max(h, h_dry)
        q2 = a[i] * a[i] + b[i] * b[i]
        f = q2 * rh if h > h_dry else 0.0
        s2 = f * rh
        if s2 > ms2[i]:
            ms2[i] = s2
        if f > mf[i]:
            mf[i] = f
        old = mh[i]
        if h > old:
            mh[i] = h
            if h > htm[i] + DEPTH_RESOLUTION:
                tm[i] = t
                htm[i] = h
            if h > arrival_depth and old <= arrival_depth:
                ar[i] = t


@njit(**INLINE)
def _raise_maxima(j, i0, i1, state, num, maxima):
    """:func:`raise_maxima_row` on columns ``i0 .. i1 - 1`` of padded row ``j``."""
    k = j - 1
    raise_maxima_row(state.eta[j, i0:i1], state.z[j, i0:i1], state.qx[j, i0:i1],
                     state.qy[j, i0:i1], maxima.max_h[k, i0 - 1:i1 - 1],
                     maxima.max_speed2[k, i0 - 1:i1 - 1], maxima.max_flux[k, i0 - 1:i1 - 1],
                     maxima.t_max[k, i0 - 1:i1 - 1], maxima.h_t_max[k, i0 - 1:i1 - 1],
                     maxima.arrival[k, i0 - 1:i1 - 1],
                     maxima.t, num.h_dry, maxima.arrival_depth)


@njit(**MAX)
def _row_max(a, i0, i1):
    """``max(0, a[i0:i1])``."""
    v = a[i0:i1]
    m = 0.0
    for i in range(v.shape[0]):
        m = max(m, v[i])
    return m


@njit(**ROW)
def _row_sum(a, i0, i1):
    """``sum(a[i0:i1])`` (0 for an empty range) as eight partial sums, ``s_k`` over the
    cells ``i0 + k + 8m`` (the rest into ``s_0``), added pairwise at the end.  Independent
    partial sums vectorise under IEEE arithmetic; a range gives the same bits in every
    compile context, but ranges starting at other cells group the cells otherwise."""
    v = a[i0:i1]
    n = v.shape[0]
    m = n - n % 8
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for i in range(0, m, 8):
        s0 += v[i]
        s1 += v[i + 1]
        s2 += v[i + 2]
        s3 += v[i + 3]
        s4 += v[i + 4]
        s5 += v[i + 5]
        s6 += v[i + 6]
        s7 += v[i + 7]
    for i in range(m, n):
        s0 += v[i]
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))


@njit(**ROW)
def _cell_volume(e, z, kind, area):
    """``(eta - z) A`` of a fluid cell with a finite depth (m^3), else 0."""
    h = e - z
    return h * area if (kind == FLUID) & (h == h) & (abs(h) < 1e30) else 0.0


@njit(**ROW)
def _row_volume(e, z, kind, area):
    """``sum_i (eta_i - z_i) A`` over the fluid cells of a row with a finite depth (m^3):
    1D views of equal length of level ``e``, bed ``z`` and cell kinds ``kind``; cell area
    ``area`` (m^2).  Eight partial sums, as :func:`_row_sum`."""
    n = e.shape[0]
    m = n - n % 8
    s0 = s1 = s2 = s3 = s4 = s5 = s6 = s7 = 0.0
    for i in range(0, m, 8):
        s0 += _cell_volume(e[i], z[i], kind[i], area)
        s1 += _cell_volume(e[i + 1], z[i + 1], kind[i + 1], area)
        s2 += _cell_volume(e[i + 2], z[i + 2], kind[i + 2], area)
        s3 += _cell_volume(e[i + 3], z[i + 3], kind[i + 3], area)
        s4 += _cell_volume(e[i + 4], z[i + 4], kind[i + 4], area)
        s5 += _cell_volume(e[i + 5], z[i + 5], kind[i + 5], area)
        s6 += _cell_volume(e[i + 6], z[i + 6], kind[i + 6], area)
        s7 += _cell_volume(e[i + 7], z[i + 7], kind[i + 7], area)
    for i in range(m, n):
        s0 += _cell_volume(e[i], z[i], kind[i], area)
    return ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7))


@njit(cache=True)
def _first_bad(j, i0, i1, state):
    """Flat index of the first non-finite fluid cell among columns ``i0 .. i1 - 1`` of row
    ``j`` (-1 if none)."""
    eta = state.eta
    qx = state.qx
    qy = state.qy
    kind = state.kind
    nx2 = eta.shape[1]
    for i in range(i0, i1):
        if kind[j, i] == FLUID and not (math.isfinite(eta[j, i]) and math.isfinite(qx[j, i])
                                        and math.isfinite(qy[j, i])):
            return j * nx2 + i
    return -1


@njit(**ROW)
def update_row(j, a, c, state, num, friction, X, S, N, speed, clip, maxima):
    """``U^{n+1} = U^n - dt (dF/dx + dG/dy - S)``: update cells ``a .. c`` of row ``j`` from
    the fluxes of its faces: ``X`` (x faces, face ``i`` west of cell ``i``), ``S`` and ``N``
    (y faces south and north of the row); ``speed`` and ``clip`` are work rows of length
    nx+2 (each cell's wave-speed ratio and clipped volume, :func:`_update_cells`).  Friction
    and the external source are applied only if ``num.sources`` (not in the first sweep of a
    split step); then, if ``maxima.on``, the maxima are raised with the new row.

    Returns ``(max wave-speed ratio (1/s), volume (m^3), volume added by clipping (m^3),
    number of non-finite cells, flat index of the first of them or -1)``; the first two are
    0 without ``num.sources``.
    """
    if c < a:
        return 0.0, 0.0, 0.0, 0, -1
    area = num.dx * num.dy
    clipped, n_bad = _update_cells(j, a, c + 1, state, X, S, N, num, area, clip)
    first = -1
    if n_bad > 0:
        first = _first_bad(j, a, c + 1, state)
    if not num.sources:
        # first sweep of a split step: no friction, no source; its speed and volume unused
        return 0.0, 0.0, clipped, n_bad, first
    # uniform n, n per cell, no friction: each a loop of its own (n a constant in the first)
    n_uniform = friction.n_uniform
    if n_uniform > 0.0:
        volume = _finish_cells(j, a, c + 1, state, num, friction, True, False, area, speed)
    elif n_uniform < 0.0:
        volume = _finish_cells(j, a, c + 1, state, num, friction, True, True, area, speed)
    else:
        volume = _finish_cells(j, a, c + 1, state, num, friction, False, False, area, speed)
    if maxima.on:
        _raise_maxima(j, a, c + 1, state, num, maxima)
    return _row_max(speed, a, c + 1), volume, clipped, n_bad, first
