"""The fused MUSCL-Hancock step of the shallow-water solver, made row by row.

Arrays are padded and indexed as described in :mod:`flotsim.swe.kernels`.  One step goes up
the grid in blocks of rows (in parallel); in a block, for each row ``j``:

1. the predicted state of row ``j + 1`` (limited slopes and the half-step predictor,
   :func:`predict_row`) is made into a three-row ring of row buffers;
2. the fluxes through the y faces between rows ``j`` and ``j + 1`` and through the x faces of
   row ``j`` are made into face-row buffers (:func:`_y_faces`, :func:`_x_faces`);
3. row ``j`` is updated (:func:`_update_cells`, :func:`_finish_cells`).

Every pass is a loop along a row without data-dependent branches, over distinct
one-dimensional buffers, which LLVM compiles to SIMD code: the faces of fluid cells are
made by the branch-free Riemann solver of :mod:`flotsim.swe.kernels`, and the few faces
touching a wall, an open side, a prescribed boundary or a structure are then made again by
the general scalar functions :func:`_x_face` / :func:`_y_face`.  Cells more than one cell away
from water are skipped.  Compile options and the vectoriser settings these loops need are
explained in :mod:`flotsim._jit`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import get_num_threads, njit, prange

from flotsim._jit import MAX, serial_twin
from flotsim.swe.kernels import (
    FAST,
    FLUID,
    HOT,
    INFLOW,
    INLINE,
    N_PRED,
    P_H,
    P_SXH,
    P_SXU,
    P_SXV,
    P_SXZ,
    P_SYH,
    P_SYU,
    P_SYV,
    P_SYZ,
    P_U,
    P_V,
    PRESCRIBED,
    SOLID,
    TRANSMISSIVE,
    _outflow_bed,
    _velocity,
    friction_factor,
    hll_face_flux,
    limited_difference,
    wall_momentum_flux,
)


# --------------------------------------------------------------------------- row buffers
@njit(**INLINE)
def _pred_rows(n):
    """A predicted-state row: ``N_PRED`` distinct buffers of length ``n`` (rows ``P_*``)."""
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
            np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))


@njit(**INLINE)
def _face_rows(n):
    """A face row: ``N_FACE`` distinct buffers (fluxes f0, f1, f2; levels left and right of
    the face; face bed)."""
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n))


@njit(**HOT)
def _store_pred(src, dst, k, lo, hi):
    """Copy columns ``lo..hi`` of the predicted row ``src`` (tuple) into ``dst[k]``
    (array of shape (n, N_PRED, nx+2))."""
    for v in range(N_PRED):
        dst[k, v, lo:hi + 1] = src[v][lo:hi + 1]


@njit(**HOT)
def _load_pred(src, k, dst, lo, hi):
    """Copy columns ``lo..hi`` of ``src[k]`` into the predicted row ``dst`` (tuple)."""
    for v in range(N_PRED):
        dst[v][lo:hi + 1] = src[k, v, lo:hi + 1]


# --------------------------------------------------------------------------- extents
@njit(cache=True)
def _scan_row(j, eta, z, kind, lo, hi, special):
    """First and last column of row ``j`` holding water (``lo > hi`` when the row is dry), and
    whether the row has a non-fluid interior cell (a structure; ghost rows count as such)."""
    nx2 = eta.shape[1]
    first = nx2
    for i in range(nx2):
        if _has_water(kind[j, i], eta[j, i] - z[j, i]):
            first = i
            break
    last = -1
    for i in range(nx2 - 1, first - 1, -1):
        if _has_water(kind[j, i], eta[j, i] - z[j, i]):
            last = i
            break
    lo[j] = first
    hi[j] = last
    count = 0
    for i in range(1, nx2 - 1):
        count += kind[j, i] != FLUID
    special[j] = count > 0 or j == 0 or j == eta.shape[0] - 1


@njit(**INLINE)
def _has_water(kind, h):
    """Whether a cell holds water that can flow: a wet fluid or prescribed-boundary cell."""
    return h > 0.0 and (kind == FLUID or kind == PRESCRIBED or kind == INFLOW)


@njit(**INLINE)
def _active_columns(j, lo, hi, nx):
    """Interior columns of row ``j`` that can change in this step: those within one cell of
    water in rows ``j-1 .. j+1`` (elsewhere every face is dry and nothing moves)."""
    a = min(lo[j - 1], min(lo[j], lo[j + 1]))
    b = max(hi[j - 1], max(hi[j], hi[j + 1]))
    if b < a:
        return 1, 0
    return max(1, a - 1), min(nx, b + 1)


@njit(**INLINE)
def _predicted_columns(r, lo, hi):
    """Columns of row ``r`` whose predicted state the faces can read: within two cells of
    water in rows ``r-2 .. r+2`` (a superset of the active columns of rows ``r-1 .. r+1``,
    widened by one)."""
    ny2 = lo.shape[0]
    a = 1 << 40
    b = -1
    for k in range(max(0, r - 2), min(ny2, r + 3)):
        a = min(a, lo[k])
        b = max(b, hi[k])
    if b < a:
        return 1, 0
    return a - 2, b + 2


# --------------------------------------------------------------------------- predictor
@njit(**INLINE)
def _predict_cells(j, i0, i1, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter, source_x,
                   source_y, out):
    """Predictor of interior cells ``i0 .. i1 - 1`` of row ``j`` (see :func:`predict_row`),
    without friction.  Written as one branch-free loop over row views."""
    n = i1 - i0
    ec = eta[j, i0:i1]
    ew = eta[j, i0 - 1:i1 - 1]
    ee = eta[j, i0 + 1:i1 + 1]
    es = eta[j - 1, i0:i1]
    en = eta[j + 1, i0:i1]
    zc = z[j, i0:i1]
    zw = z[j, i0 - 1:i1 - 1]
    ze = z[j, i0 + 1:i1 + 1]
    zs = z[j - 1, i0:i1]
    zn = z[j + 1, i0:i1]
    xc = qx[j, i0:i1]
    xw = qx[j, i0 - 1:i1 - 1]
    xe = qx[j, i0 + 1:i1 + 1]
    xs = qx[j - 1, i0:i1]
    xn = qx[j + 1, i0:i1]
    yc = qy[j, i0:i1]
    yw = qy[j, i0 - 1:i1 - 1]
    ye = qy[j, i0 + 1:i1 + 1]
    ys = qy[j - 1, i0:i1]
    yn = qy[j + 1, i0:i1]
    kc = kind[j, i0:i1]
    kw = kind[j, i0 - 1:i1 - 1]
    ke = kind[j, i0 + 1:i1 + 1]
    ks = kind[j - 1, i0:i1]
    kn = kind[j + 1, i0:i1]
    sx = source_x[j, i0:i1]
    sy = source_y[j, i0:i1]
    o_h = out[P_H][i0:i1]
    o_u = out[P_U][i0:i1]
    o_v = out[P_V][i0:i1]
    o_sxh = out[P_SXH][i0:i1]
    o_sxz = out[P_SXZ][i0:i1]
    o_sxu = out[P_SXU][i0:i1]
    o_sxv = out[P_SXV][i0:i1]
    o_syh = out[P_SYH][i0:i1]
    o_syz = out[P_SYZ][i0:i1]
    o_syu = out[P_SYU][i0:i1]
    o_syv = out[P_SYV][i0:i1]
    half = 0.5 * dt
    rdx = 1.0 / dx
    rdy = 1.0 / dy
    for i in range(n):
        h = max(ec[i] - zc[i], 0.0)
        hw = ew[i] - zw[i]
        he = ee[i] - ze[i]
        hs = es[i] - zs[i]
        hn = en[i] - zn[i]
        wet = (kc[i] == FLUID) & (h > h_dry)
        okx = wet & (kw[i] == FLUID) & (ke[i] == FLUID) & (hw > h_dry) & (he > h_dry)
        oky = wet & (ks[i] == FLUID) & (kn[i] == FLUID) & (hs > h_dry) & (hn > h_dry)
        rh = 1.0 / max(h, h_dry)
        u = xc[i] * rh if h > h_dry else 0.0
        v = yc[i] * rh if h > h_dry else 0.0
        rw = 1.0 / max(hw, h_dry)
        re = 1.0 / max(he, h_dry)
        rs = 1.0 / max(hs, h_dry)
        rn = 1.0 / max(hn, h_dry)
        # slopes in x and y, only between wet fluid neighbours
        dh = limited_difference(h - hw, he - h, limiter)
        de = limited_difference(ec[i] - ew[i], ee[i] - ec[i], limiter)
        du = limited_difference(u - xw[i] * rw, xe[i] * re - u, limiter)
        dv = limited_difference(v - yw[i] * rw, ye[i] * re - v, limiter)
        sxh = 0.5 * dh if okx else 0.0
        sxz = 0.5 * (de - dh) if okx else 0.0
        sxu = 0.5 * du if okx else 0.0
        sxv = 0.5 * dv if okx else 0.0
        dh = limited_difference(h - hs, hn - h, limiter)
        de = limited_difference(ec[i] - es[i], en[i] - ec[i], limiter)
        du = limited_difference(u - xs[i] * rs, xn[i] * rn - u, limiter)
        dv = limited_difference(v - ys[i] * rs, yn[i] * rn - v, limiter)
        syh = 0.5 * dh if oky else 0.0
        syz = 0.5 * (de - dh) if oky else 0.0
        syu = 0.5 * du if oky else 0.0
        syv = 0.5 * dv if oky else 0.0
        # half-step predictor with the physical fluxes at the cell's own faces
        z0 = zc[i]
        h_e = h + sxh
        h_w = h - sxh
        z_e = z0 + sxz
        z_w = z0 - sxz
        e_e = h_e + z_e
        e_w = h_w + z_w
        u_e = u + sxu
        u_w = u - sxu
        v_e = v + sxv
        v_w = v - sxv
        h_n = h + syh
        h_s = h - syh
        z_n = z0 + syz
        z_s = z0 - syz
        e_n = h_n + z_n
        e_s = h_s + z_s
        u_n = u + syu
        u_s = u - syu
        v_n = v + syv
        v_s = v - syv
        d_eta = (h_e * u_e - h_w * u_w) * rdx + (h_n * v_n - h_s * v_s) * rdy
        d_qx = ((h_e * u_e * u_e + 0.5 * g * (e_e * e_e - 2.0 * e_e * z_e)
                 - h_w * u_w * u_w - 0.5 * g * (e_w * e_w - 2.0 * e_w * z_w)
                 + g * 0.5 * (e_e + e_w) * (z_e - z_w)) * rdx
                + (h_n * v_n * u_n - h_s * v_s * u_s) * rdy)
        d_qy = ((h_e * u_e * v_e - h_w * u_w * v_w) * rdx
                + (h_n * v_n * v_n + 0.5 * g * (e_n * e_n - 2.0 * e_n * z_n)
                   - h_s * v_s * v_s - 0.5 * g * (e_s * e_s - 2.0 * e_s * z_s)
                   + g * 0.5 * (e_n + e_s) * (z_n - z_s)) * rdy)
        hh = h - half * d_eta
        qxh = xc[i] - half * (d_qx - sx[i])
        qyh = yc[i] - half * (d_qy - sy[i])
        rhh = 1.0 / max(hh, h_dry)
        ok = wet & (hh > h_dry)
        # ghosts and dry cells keep their values at time n; a cell drying in the half step
        # keeps its (non-negative) depth and no velocity
        o_h[i] = hh if ok else (max(hh, 0.0) if wet else h)
        o_u[i] = qxh * rhh if ok else (0.0 if wet else u)
        o_v[i] = qyh * rhh if ok else (0.0 if wet else v)
        o_sxh[i] = sxh
        o_sxz[i] = sxz
        o_sxu[i] = sxu
        o_sxv[i] = sxv
        o_syh[i] = syh
        o_syz[i] = syz
        o_syu[i] = syu
        o_syv[i] = syv


@njit(**INLINE)
def _predict_friction(j, i0, i1, kind, dt, g, h_dry, manning, n0, per_cell, out):
    """Implicit Manning friction over the half step, on the predicted velocities of the wet
    fluid cells ``i0 .. i1 - 1`` of row ``j`` (the same friction as the corrector, so a
    steady friction-balanced flow does not depend on the time step).  Each cell's n is
    ``manning[j, i]`` if ``per_cell`` (a literal), else the uniform ``n0``."""
    for i in range(i0, i1):
        hh = out[P_H][i]
        if kind[j, i] == FLUID and hh > h_dry:
            factor = friction_factor(out[P_U][i] * hh, out[P_V][i] * hh, hh, 0.5 * dt, g,
                                     manning[j, i] if per_cell else n0)
            out[P_U][i] *= factor
            out[P_V][i] *= factor


@njit(**INLINE)
def _still_cells(j, i0, i1, eta, qx, qy, z, h_dry, out):
    """Predicted state of cells that do not move in the predictor (ghosts): values at time n,
    no slopes."""
    for i in range(i0, i1):
        h = max(eta[j, i] - z[j, i], 0.0)
        out[P_H][i] = h
        out[P_U][i] = _velocity(qx[j, i], h, h_dry)
        out[P_V][i] = _velocity(qy[j, i], h, h_dry)
        for v in range(P_SXH, N_PRED):
            out[v][i] = 0.0


@njit(**HOT)
def predict_row(j, i_lo, i_hi, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter,
                source_x, source_y, manning, n_uniform, out):
    """MUSCL-Hancock step 1 for columns ``i_lo .. i_hi`` of row ``j``: limited slopes and the
    half-step predictor.

    Parameters
    ----------
    j, i_lo, i_hi : int
        Row of the padded arrays (0 and ny+1 are ghost rows) and its columns to predict
        (clipped to ``0 .. nx+1``).
    eta, qx, qy : (ny+2, nx+2) float64
        Level (m) and unit discharges (m^2/s) at time n (ghost values of prescribed
        boundaries set by the caller); rows ``j-1 .. j+1`` are read.
    z : (ny+2, nx+2) float64
        Bed elevation at cell centres (m).
    kind : (ny+2, nx+2) int8
        Cell kind (see :mod:`flotsim.swe.kernels`).
    dt, dx, dy, g, h_dry : float
        Time step (s), cell sizes (m), gravity (m/s^2), dry threshold (m).
    limiter : int
        Slope limiter code (:data:`flotsim.swe.kernels.LIMITERS`).
    source_x, source_y : (ny+2, nx+2) float64
        External momentum source (m^2/s^2).
    manning : (ny+2, nx+2) float64
        Manning n of each cell (s/m^(1/3)).
    n_uniform : float
        The n of every cell when it is uniform (0: no friction pass), -1 when it varies.
    out : tuple of N_PRED (nx+2,) float64 arrays
        Out, rows ``P_*``: depth (m) and velocities (m/s) at t + dt/2 (ghosts and dry cells:
        values at time n), and the half undivided differences of h, z, u, v in x and y.
        In a 1D run the rows ``j +- 1`` are walls, so the y slopes vanish.
    """
    ny2, nx2 = eta.shape
    i_lo = max(i_lo, 0)
    i_hi = min(i_hi, nx2 - 1)
    if i_hi < i_lo:
        return
    if j == 0 or j == ny2 - 1:
        _still_cells(j, i_lo, i_hi + 1, eta, qx, qy, z, h_dry, out)
        return
    if i_lo == 0:
        _still_cells(j, 0, 1, eta, qx, qy, z, h_dry, out)
        i_lo = 1
    if i_hi == nx2 - 1:
        _still_cells(j, nx2 - 1, nx2, eta, qx, qy, z, h_dry, out)
        i_hi = nx2 - 2
    if i_hi < i_lo:
        return
    i1 = i_hi + 1
    # the default limiter gets its own loop, in which it is a constant
    if limiter == 0:
        _predict_cells(j, i_lo, i1, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, 0, source_x,
                       source_y, out)
    else:
        _predict_cells(j, i_lo, i1, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter,
                       source_x, source_y, out)
    if n_uniform > 0.0:
        _predict_friction(j, i_lo, i1, kind, dt, g, h_dry, manning, n_uniform, False, out)
    elif n_uniform < 0.0:
        _predict_friction(j, i_lo, i1, kind, dt, g, h_dry, manning, n_uniform, True, out)


# --------------------------------------------------------------------------- faces
@njit(**HOT)
def _face(ka, kb, kaa, kbb, za, zb, zaa, zbb, PL, l, PR, r, sh, sz, sn, st, g, tangential,
          viscosity, d):
    """Flux through one face between cells ``a`` (left) and ``b`` (right), for any kinds of
    the two cells, in the face's normal/tangential frame.

    ``ka, kb`` are the kinds and ``za, zb`` the centre beds of the two cells, ``kaa, kbb`` and
    ``zaa, zbb`` those of the next cells outwards (left of ``a``, right of ``b``; used by an
    open side).  ``PL[.][l]`` and ``PR[.][r]`` are the predicted states of ``a`` and ``b``;
    ``sh, sz, sn, st`` the ``P_*`` rows of their half slopes of h, z, and of the normal and
    tangential velocity across the face; ``d`` is the cell size across the face.

    Returns ``(f0, f_normal, f_tangential, eta_ls, eta_rs, z_f, wall_force_per_rho,
    outflow_sign)`` where ``wall_force_per_rho`` (m^3/s^2) is the signed normal force on a
    wall (divided by the water density) and ``outflow_sign`` is +1 / -1 when this is an
    open-boundary face whose fluid side is on the left / right (0 otherwise).
    """
    vn = P_U if sn == P_SXU else P_V
    vt = P_V if sn == P_SXU else P_U
    h_l = max(0.0, PL[P_H][l] + PL[sh][l])
    z_l = za + PL[sz][l]
    u_l = PL[vn][l] + PL[sn][l]
    v_l = PL[vt][l] + PL[st][l]
    h_r = max(0.0, PR[P_H][r] - PR[sh][r])
    z_r = zb - PR[sz][r]
    u_r = PR[vn][r] - PR[sn][r]
    v_r = PR[vt][r] - PR[st][r]
    if ka == FLUID and kb == FLUID:
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, h_l + z_l, u_l, v_l, z_l,
                                               h_r, h_r + z_r, u_r, v_r, z_r, g, tangential)
        hf = 0.5 * (PL[P_H][l] + PR[P_H][r])
        f1 -= viscosity * hf * (PR[vn][r] - PL[vn][l]) / d
        f2 -= viscosity * hf * (PR[vt][r] - PL[vt][l]) / d
        return f0, f1, f2, el, er, zf, 0.0, 0.0
    if ka == FLUID:
        e_l = h_l + z_l
        if kb == SOLID:
            fm = wall_momentum_flux(h_l, u_l, g)
            return 0.0, fm - 0.5 * g * z_l * z_l, 0.0, e_l, e_l, z_l, fm, 0.0
        if kb == TRANSMISSIVE:
            if u_l > 0.0 and kaa == FLUID:
                z_l = _outflow_bed(za, zaa)
                e_l = h_l + z_l
            p = 0.5 * g * (e_l * e_l - 2.0 * e_l * z_l)
            q = h_l * u_l
            return q, u_l * q + p, u_l * h_l * v_l, e_l, e_l, z_l, 0.0, 1.0
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, e_l, u_l, v_l, z_l,
                                               h_r, h_r + z_r, u_r, v_r, z_r, g, tangential)
        if kb == INFLOW:
            f0 = PR[P_H][r] * PR[vn][r]
        return f0, f1, f2, el, er, zf, 0.0, 1.0
    if kb == FLUID:
        e_r = h_r + z_r
        if ka == SOLID:
            fm = wall_momentum_flux(h_r, -u_r, g)
            return 0.0, fm - 0.5 * g * z_r * z_r, 0.0, e_r, e_r, z_r, -fm, 0.0
        if ka == TRANSMISSIVE:
            if u_r < 0.0 and kbb == FLUID:
                z_r = _outflow_bed(zb, zbb)
                e_r = h_r + z_r
            p = 0.5 * g * (e_r * e_r - 2.0 * e_r * z_r)
            q = h_r * u_r
            return q, u_r * q + p, u_r * h_r * v_r, e_r, e_r, z_r, 0.0, -1.0
        f0, f1, f2, el, er, zf = hll_face_flux(h_l, h_l + z_l, u_l, v_l, z_l,
                                               h_r, e_r, u_r, v_r, z_r, g, tangential)
        if ka == INFLOW:
            f0 = PL[P_H][l] * PL[vn][l]
        return f0, f1, f2, el, er, zf, 0.0, -1.0
    return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0


@njit(**INLINE)
def _x_face(j, i, P, z, kind, g, tangential, viscosity, dx):
    """Flux through the x face west of cell ``i`` in row ``j`` (between ``i-1`` and ``i``);
    ``P`` holds the row's predicted state.  Returns :func:`_face`'s tuple, with the momentum
    fluxes in x and y."""
    a = i - 1
    b = min(i + 1, kind.shape[1] - 1)  # only read when cell i is fluid, i.e. i <= nx
    return _face(kind[j, a], kind[j, i], kind[j, a - 1], kind[j, b], z[j, a], z[j, i],
                 z[j, a - 1], z[j, b], P, a, P, i, P_SXH, P_SXZ, P_SXU, P_SXV, g, tangential,
                 viscosity, dx)


@njit(**INLINE)
def _y_face(j, i, Ps, Pn, z, kind, g, tangential, viscosity, dy):
    """Flux through the y face south of cell ``(j, i)``; ``Ps`` and ``Pn`` hold the predicted
    states of rows ``j-1`` and ``j``.  Returns ``(g0, g1, g2, eta_ss, eta_ns, z_f,
    wall_force_per_rho, outflow_sign)`` with ``g1`` the x-momentum and ``g2`` the y-momentum
    flux."""
    a = j - 1
    b = min(j + 1, kind.shape[0] - 1)  # only read when cell j is fluid, i.e. j <= ny
    f0, fn, ft, es, en, zf, fw, osign = _face(
        kind[a, i], kind[j, i], kind[a - 1, i], kind[b, i], z[a, i], z[j, i], z[a - 1, i],
        z[b, i], Ps, i, Pn, i, P_SYH, P_SYZ, P_SYV, P_SYU, g, tangential, viscosity, dy)
    return f0, ft, fn, es, en, zf, fw, osign


@njit(**INLINE)
def _fluid_faces(i0, i1, L, R, zl, zr, sh, sz, sn, st, g, tangential, viscosity, d, F):
    """Branch-free fluxes of the faces ``k = i0 .. i1 - 1`` between fluid cells, whose left
    and right predicted states are ``L[.][k]`` and ``R[.][k]`` (tuples of row views with the
    same indexing), into ``F[.][k]``.

    ``sh, sz, sn, st`` are the ``P_*`` rows of the half slopes of h, z and of the normal and
    tangential velocity in the face's direction; ``d`` is the cell size across the face.  In
    y the flux rows come back as (mass, normal, tangential) = (mass, y, x) and are swapped by
    the caller's choice of ``F``.
    """
    # views from i0 and a loop from 0: the indices are then known to be non-negative, so
    # Numba adds no negative-index wraparound and the loop vectorises
    lh = L[P_H][i0:i1]
    ln = (L[P_U] if sn == P_SXU else L[P_V])[i0:i1]
    lt = (L[P_V] if sn == P_SXU else L[P_U])[i0:i1]
    rh = R[P_H][i0:i1]
    rn = (R[P_U] if sn == P_SXU else R[P_V])[i0:i1]
    rt = (R[P_V] if sn == P_SXU else R[P_U])[i0:i1]
    lsh = L[sh][i0:i1]
    lsz = L[sz][i0:i1]
    lsn = L[sn][i0:i1]
    lst = L[st][i0:i1]
    rsh = R[sh][i0:i1]
    rsz = R[sz][i0:i1]
    rsn = R[sn][i0:i1]
    rst = R[st][i0:i1]
    zl = zl[i0:i1]
    zr = zr[i0:i1]
    f0 = F[0][i0:i1]
    f1 = F[1][i0:i1]
    f2 = F[2][i0:i1]
    f3 = F[3][i0:i1]
    f4 = F[4][i0:i1]
    f5 = F[5][i0:i1]
    nu = viscosity / d
    for k in range(i1 - i0):
        h_l = max(0.0, lh[k] + lsh[k])
        z_l = zl[k] + lsz[k]
        un_l = ln[k] + lsn[k]
        ut_l = lt[k] + lst[k]
        h_r = max(0.0, rh[k] - rsh[k])
        z_r = zr[k] - rsz[k]
        un_r = rn[k] - rsn[k]
        ut_r = rt[k] - rst[k]
        a0, a1, a2, el, er, zf = hll_face_flux(h_l, h_l + z_l, un_l, ut_l, z_l,
                                               h_r, h_r + z_r, un_r, ut_r, z_r, g, tangential)
        hf = nu * 0.5 * (lh[k] + rh[k])
        f0[k] = a0
        f1[k] = a1 - hf * (rn[k] - ln[k])
        f2[k] = a2 - hf * (rt[k] - lt[k])
        f3[k] = el
        f4[k] = er
        f5[k] = zf


@njit(**HOT)
def _fix_x_face(j, i, P, z, kind, g, tangential, viscosity, dx, F, wall_x):
    """Make x face ``i`` of row ``j`` again with :func:`_x_face` if it touches a non-fluid
    cell (into ``F``, and its wall force into ``wall_x``); returns its outflow (m^2/s)."""
    if kind[j, i - 1] == FLUID and kind[j, i] == FLUID:
        return 0.0
    e0, e1, e2, e3, e4, e5, fw, osign = _x_face(j, i, P, z, kind, g, tangential, viscosity,
                                                dx)
    F[0][i] = e0
    F[1][i] = e1
    F[2][i] = e2
    F[3][i] = e3
    F[4][i] = e4
    F[5][i] = e5
    if kind[j, i - 1] == SOLID or kind[j, i] == SOLID:
        wall_x[j, i] = fw
    return osign * e0


@njit(**HOT)
def _x_faces(j, i_lo, i_hi, P, z, kind, g, tangential, viscosity, dx, special, F, wall_x):
    """Fluxes of the x faces ``i_lo .. i_hi`` of row ``j`` into the face row ``F`` (face ``i``
    west of cell ``i``); the x wall forces into ``wall_x``.  Returns the net volume flux
    (m^2/s, per unit length in y) leaving through open boundaries.

    ``special`` says whether row ``j`` has structure cells (else only the two end faces can
    touch a non-fluid cell).
    """
    if i_hi < i_lo:
        return 0.0
    n = P[P_H].shape[0]
    L = (P[0][:n - 1], P[1][:n - 1], P[2][:n - 1], P[3][:n - 1], P[4][:n - 1], P[5][:n - 1],
         P[6][:n - 1], P[7][:n - 1], P[8][:n - 1], P[9][:n - 1], P[10][:n - 1])
    Fv = (F[0][1:], F[1][1:], F[2][1:], F[3][1:], F[4][1:], F[5][1:])
    R = (P[0][1:], P[1][1:], P[2][1:], P[3][1:], P[4][1:], P[5][1:], P[6][1:], P[7][1:],
         P[8][1:], P[9][1:], P[10][1:])
    # face i has its left cell at i - 1: index k = i - 1 in the shifted views
    _fluid_faces(i_lo - 1, i_hi, L, R, z[j, :n - 1], z[j, 1:], P_SXH, P_SXZ, P_SXU, P_SXV,
                 g, tangential, viscosity, dx, Fv)
    outflow = 0.0
    if special:
        for i in range(i_lo, i_hi + 1):
            outflow += _fix_x_face(j, i, P, z, kind, g, tangential, viscosity, dx, F, wall_x)
    else:
        # without structures only the faces at the ghost columns touch non-fluid cells
        if i_lo == 1:
            outflow += _fix_x_face(j, 1, P, z, kind, g, tangential, viscosity, dx, F, wall_x)
        if i_hi == n - 1:
            outflow += _fix_x_face(j, i_hi, P, z, kind, g, tangential, viscosity, dx, F,
                                   wall_x)
    return outflow


@njit(**HOT)
def _y_faces(j, i_lo, i_hi, Ps, Pn, z, kind, g, tangential, viscosity, dy, special, F,
             wall_y, write_wall):
    """Fluxes of the y faces south of row ``j`` (between rows ``j-1`` and ``j``), columns
    ``i_lo .. i_hi``, into the face row ``F`` (fluxes of mass, x and y momentum); wall forces
    into ``wall_y`` if ``write_wall``.  ``special``: whether row ``j-1`` or ``j`` is a ghost
    row or has structure cells.  Returns the net volume flux (m^2/s, per unit length in x)
    leaving through open boundaries."""
    if i_hi < i_lo:
        return 0.0
    # (mass, normal, tangential) = (mass, y, x): swap the momentum rows of F
    Fs = (F[0], F[2], F[1], F[3], F[4], F[5])
    _fluid_faces(i_lo, i_hi + 1, Ps, Pn, z[j - 1], z[j], P_SYH, P_SYZ, P_SYV, P_SYU, g,
                 tangential, viscosity, dy, Fs)
    outflow = 0.0
    if special:
        for i in range(i_lo, i_hi + 1):
            if kind[j - 1, i] != FLUID or kind[j, i] != FLUID:
                g0, g1, g2, es, en, zf, fw, osign = _y_face(j, i, Ps, Pn, z, kind, g,
                                                            tangential, viscosity, dy)
                F[0][i] = g0
                F[1][i] = g1
                F[2][i] = g2
                F[3][i] = es
                F[4][i] = en
                F[5][i] = zf
                if write_wall and (kind[j - 1, i] == SOLID or kind[j, i] == SOLID):
                    wall_y[j, i] = fw
                outflow += osign * g0
    return outflow


# --------------------------------------------------------------------------- update
@njit(**INLINE)
def _update_cells(j, i0, i1, eta, qx, qy, z, kind, X, S, N, dt, dx, dy, g, h_dry, area):
    """Flux and bed-slope update of cells ``i0 .. i1 - 1`` of row ``j`` (fluid cells only),
    with non-negative depths; friction and the external source follow in
    :func:`_finish_cells`.  Returns (volume added by clipping (m^3), number of non-finite
    cells)."""
    e = eta[j, i0:i1]
    qxr = qx[j, i0:i1]
    qyr = qy[j, i0:i1]
    zc = z[j, i0:i1]
    kc = kind[j, i0:i1]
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
    rdx = 1.0 / dx
    rdy = 1.0 / dy
    clipped = 0.0
    n_bad = 0
    for i in range(i1 - i0):
        fluid = kc[i] == FLUID
        d_eta = (e0[i] - w0[i]) * rdx + (n0[i] - s0[i]) * rdy
        d_qx = (e1[i] - w1[i]) * rdx + (n1[i] - s1[i]) * rdy
        d_qy = (e2[i] - w2[i]) * rdx + (n2[i] - s2[i]) * rdy
        s_x = -g * 0.5 * (w4[i] + e3[i]) * (e5[i] - w5[i]) * rdx
        s_y = -g * 0.5 * (s4[i] + n3[i]) * (n5[i] - s5[i]) * rdy
        e_new = e[i] - dt * d_eta
        qx_new = qxr[i] - dt * d_qx + dt * s_x
        qy_new = qyr[i] - dt * d_qy + dt * s_y
        h_new = e_new - zc[i]
        finite = ((h_new == h_new) & (qx_new == qx_new) & (qy_new == qy_new)
                  & (abs(h_new) < 1e30) & (abs(qx_new) < 1e30) & (abs(qy_new) < 1e30))
        n_bad += fluid & (not finite)
        negative = h_new < 0.0
        clipped += -h_new * area if fluid & finite & negative else 0.0
        wet = h_new > h_dry
        # non-finite cells keep what was computed, so the blow-up is reported where it is
        e_out = zc[i] if finite & negative else e_new
        qx_out = qx_new if wet or not finite else 0.0
        qy_out = qy_new if wet or not finite else 0.0
        e[i] = e_out if fluid else e[i]
        qxr[i] = qx_out if fluid else qxr[i]
        qyr[i] = qy_out if fluid else qyr[i]
    return clipped, n_bad


@njit(**INLINE)
def _finish_cells(j, i0, i1, eta, qx, qy, z, kind, source_x, source_y, dt, dx, dy, g, h_dry,
                  manning, n0, friction, per_cell, two_d, area, speed):
    """Implicit Manning friction (if ``friction``) and the external source on the wet fluid
    cells ``i0 .. i1 - 1`` of row ``j``, after :func:`_update_cells`; the wave-speed ratio
    ``(|u| + c) / dx`` (max with y in 2D, 1/s) of each cell into ``speed[i]`` (0 for dry and
    non-fluid cells).  Each cell's n is ``manning[j, i]`` (ny+2, nx+2) if ``per_cell`` (a
    literal), else the uniform ``n0``.  Returns the water volume of the cells (m^3)."""
    e = eta[j, i0:i1]
    qxr = qx[j, i0:i1]
    qyr = qy[j, i0:i1]
    zc = z[j, i0:i1]
    kc = kind[j, i0:i1]
    sx = source_x[j, i0:i1]
    sy = source_y[j, i0:i1]
    nc = manning[j, i0:i1]
    sp = speed[i0:i1]
    rdx = 1.0 / dx
    rdy = 1.0 / dy
    volume = 0.0
    for i in range(i1 - i0):
        h = e[i] - zc[i]
        fluid = kc[i] == FLUID
        wet = fluid & (h > h_dry)
        a = qxr[i]
        b = qyr[i]
        if friction:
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
        volume += h * area if fluid & (h == h) & (abs(h) < 1e30) else 0.0
    return volume


@njit(**MAX)
def _row_max(a, i0, i1):
    """Largest of ``a[i0:i1]`` (0 if empty)."""
    v = a[i0:i1]
    m = 0.0
    for i in range(v.shape[0]):
        m = max(m, v[i])
    return m


@njit(cache=True)
def _first_bad(j, i0, i1, eta, qx, qy, kind, nx2):
    """Flat index of the first non-finite fluid cell among columns ``i0 .. i1 - 1`` of row
    ``j`` (-1 if none)."""
    for i in range(i0, i1):
        if kind[j, i] == FLUID and not (math.isfinite(eta[j, i]) and math.isfinite(qx[j, i])
                                        and math.isfinite(qy[j, i])):
            return j * nx2 + i
    return -1


@njit(**HOT)
def update_row(j, a, c, eta, qx, qy, z, kind, source_x, source_y, X, S, N, dt, dx, dy, g,
               h_dry, manning, n_uniform, two_d, speed):
    """Update cells ``a .. c`` of row ``j`` from the fluxes of its faces: ``X`` (x faces,
    face ``i`` west of cell ``i``), ``S`` and ``N`` (y faces south and north of the row).

    Returns ``(max wave-speed ratio (1/s), volume (m^3), volume added by clipping (m^3),
    number of non-finite cells, flat index of the first of them or -1)``.
    """
    if c < a:
        return 0.0, 0.0, 0.0, 0, -1
    area = dx * dy
    clipped, n_bad = _update_cells(j, a, c + 1, eta, qx, qy, z, kind, X, S, N, dt, dx, dy, g,
                                   h_dry, area)
    # uniform n, n per cell, no friction: each a loop of its own (n a constant in the first)
    if n_uniform > 0.0:
        volume = _finish_cells(j, a, c + 1, eta, qx, qy, z, kind, source_x, source_y, dt, dx,
                               dy, g, h_dry, manning, n_uniform, True, False, two_d, area,
                               speed)
    elif n_uniform < 0.0:
        volume = _finish_cells(j, a, c + 1, eta, qx, qy, z, kind, source_x, source_y, dt, dx,
                               dy, g, h_dry, manning, n_uniform, True, True, two_d, area,
                               speed)
    else:
        volume = _finish_cells(j, a, c + 1, eta, qx, qy, z, kind, source_x, source_y, dt, dx,
                               dy, g, h_dry, manning, n_uniform, False, False, two_d, area,
                               speed)
    first = -1
    if n_bad > 0:
        first = _first_bad(j, a, c + 1, eta, qx, qy, kind, eta.shape[1])
    return _row_max(speed, a, c + 1), volume, clipped, n_bad, first


# --------------------------------------------------------------------------- the step
@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
def step(eta, qx, qy, z, kind, source_x, source_y, dt, dx, dy, g, h_dry, limiter, manning,
         n_uniform, tangential, viscosity, two_d, wall_x, wall_y, n_blocks, edges, row_lo,
         row_hi, row_special, block_stats):
    """One MUSCL-Hancock step: predictor rows made on the fly, HLL(C) fluxes, full update.

    Updates ``eta, qx, qy`` in place (interior fluid cells), adds the bed-slope source,
    implicit Manning friction and the external momentum source ``source_x, source_y``
    (m^2/s^2, i.e. force per unit area over the water density), and keeps depths
    non-negative.

    Rows are split into ``n_blocks`` blocks processed in parallel.  The predicted state
    (:func:`predict_row`) of each row is made just before the row below it is updated and kept
    in a three-row ring, so the step never stores whole-grid predictor arrays.  The rows on
    both sides of every block boundary are predicted first, from the old state, into
    ``edges``; every other row a block predicts reads only old rows of its own block.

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
        Slope limiter code and Riemann solver code (:mod:`flotsim.swe.kernels`).
    manning : (ny+2, nx+2) float64
        Manning n of each cell (s/m^(1/3)) (only fluid cells use it; read only when
        ``n_uniform < 0``).
    n_uniform : float
        The n of every cell when it is uniform (0: the friction passes are skipped), -1 when
        it varies from cell to cell.
    viscosity : float
        Eddy viscosity (m^2/s).
    two_d : bool
        False for a 1D run.
    wall_x, wall_y : (ny+2, nx+2) float64
        Out: signed wall pressure force per unit face length over the water density (m^3/s^2)
        at x / y faces touching solid cells (other entries untouched).
    n_blocks : int
        Number of row blocks.
    edges : (2 (n_blocks + 1), N_PRED, nx+2) float64
        Work space for the predicted rows at block boundaries.
    row_lo, row_hi : (ny+2,) int64
        Work space: first and last column of each row holding water at time n.  Cells more
        than one cell away from any water (dry with dry neighbours) are skipped: nothing
        flows there, so the result is the same as updating them.
    row_special : (ny+2,) bool
        Work space: rows with non-fluid interior cells (and the ghost rows).
    block_stats : (n_blocks, 6) float64
        Out per block: max wave-speed/cell-size ratio (1/s), volume (m^3), open-boundary
        outflow rate (m^3/s), volume added by depth clipping (m^3), number of non-finite
        cells, flat index of the first non-finite cell (or -1).
    """
    ny2, nx2 = eta.shape
    ny = ny2 - 2
    nx = nx2 - 2
    rows_per_block = (ny + n_blocks - 1) // n_blocks
    for j in prange(ny2):
        _scan_row(j, eta, z, kind, row_lo, row_hi, row_special)
    for k in prange(2 * (n_blocks + 1)):
        row = min(1 + (k // 2) * rows_per_block, ny + 1) - 1 + k % 2
        pl, ph = _predicted_columns(row, row_lo, row_hi)
        tmp = _pred_rows(nx2)
        predict_row(row, pl, ph, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry, limiter,
                    source_x, source_y, manning, n_uniform, tmp)
        _store_pred(tmp, edges, k, max(pl, 0), min(ph, nx2 - 1))
    for b in prange(n_blocks):
        j0 = 1 + b * rows_per_block
        j1 = min(ny + 1, j0 + rows_per_block)
        smax = 0.0
        volume = 0.0
        outflow = 0.0
        clipped = 0.0
        n_bad = 0.0
        first_bad = -1.0
        if j0 < j1:
            Pp = _pred_rows(nx2)
            Pc = _pred_rows(nx2)
            Pn = _pred_rows(nx2)
            X = _face_rows(nx2)
            S = _face_rows(nx2)
            N = _face_rows(nx2)
            speed = np.zeros(nx2)
            pl, ph = _predicted_columns(j0 - 1, row_lo, row_hi)
            _load_pred(edges, 2 * b, Pp, max(pl, 0), min(ph, nx2 - 1))
            pl, ph = _predicted_columns(j0, row_lo, row_hi)
            _load_pred(edges, 2 * b + 1, Pc, max(pl, 0), min(ph, nx2 - 1))
            a, c = _active_columns(j0, row_lo, row_hi, nx)
            if two_d:
                outflow += dx * _y_faces(j0, a, c, Pp, Pc, z, kind, g, tangential, viscosity,
                                         dy, row_special[j0 - 1] or row_special[j0], S,
                                         wall_y, j0 == 1)
            for j in range(j0, j1):
                # active columns of this row (a..c) and of the next one in the block (an..cn)
                an, cn = a, c
                if j + 1 < j1:
                    an, cn = _active_columns(j + 1, row_lo, row_hi, nx)
                jn = j + 1
                pl, ph = _predicted_columns(jn, row_lo, row_hi)
                if jn >= j1 - 1:
                    _load_pred(edges, 2 * (b + 1) + jn - (j1 - 1), Pn, max(pl, 0),
                               min(ph, nx2 - 1))
                else:
                    predict_row(jn, pl, ph, eta, qx, qy, z, kind, dt, dx, dy, g, h_dry,
                                limiter, source_x, source_y, manning, n_uniform, Pn)
                if two_d:
                    outflow += dx * _y_faces(jn, min(a, an), max(c, cn), Pc, Pn, z, kind, g,
                                             tangential, viscosity, dy,
                                             row_special[j] or row_special[jn], N, wall_y,
                                             True)
                outflow += dy * _x_faces(j, a, c + 1, Pc, z, kind, g, tangential, viscosity,
                                         dx, row_special[j], X, wall_x)
                rs, rv, rc, rb, rf = update_row(j, a, c, eta, qx, qy, z, kind, source_x,
                                                source_y, X, S, N, dt, dx, dy, g, h_dry,
                                                manning, n_uniform, two_d, speed)
                smax = max(smax, rs)
                volume += rv
                clipped += rc
                n_bad += rb
                if rf >= 0 and first_bad < 0.0:
                    first_bad = float(rf)
                Pp, Pc, Pn = Pc, Pn, Pp
                S, N = N, S
                a, c = an, cn
        block_stats[b, 0] = smax
        block_stats[b, 1] = volume
        block_stats[b, 2] = outflow
        block_stats[b, 3] = clipped
        block_stats[b, 4] = n_bad
        block_stats[b, 5] = first_bad


@njit(cache=True, parallel=True, fastmath=FAST, error_model="numpy")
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
    """Number of row blocks: a few per thread for load balance (1 for a grid small enough to
    run serially, see :data:`SERIAL_CELLS`)."""
    if cells is not None and cells < SERIAL_CELLS:
        return 1
    return 4 * get_num_threads()


#: grids with fewer cells than this run the serial kernels: for a flume of a few thousand
#: cells a step takes microseconds and starting the thread pool would dominate it
SERIAL_CELLS = 40_000


step_serial = serial_twin(step, "step_serial")
wave_speed_ratio_serial = serial_twin(wave_speed_ratio, "wave_speed_ratio_serial")
