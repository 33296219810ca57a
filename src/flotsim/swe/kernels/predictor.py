"""MUSCL-Hancock step 1: limited slopes and the half-step predictor, row by row.

For each wet fluid cell, limited undivided differences of ``h, eta, u, v`` in x and y (only
between wet fluid neighbours), then the predicted state at ``t + dt / 2`` from the physical
fluxes at the cell's own faces::

    U* = U^n - dt/2 [ (F(U_E) - F(U_W)) / dx + (G(U_N) - G(U_S)) / dy - S_b - S_p ]

followed by the same implicit Manning friction as the corrector, over the half step.

The ``sweep`` of :class:`~flotsim.swe.kernels.bundles.Numerics` selects the 2D variant:

* ``UNSPLIT``: one predicted state for the x and the y faces, as above (stable up to a 2D
  Courant number of about 0.5);
* ``SWEEP_X`` / ``SWEEP_Y``: only the slopes and fluxes of one direction, the 1D predictor of
  a sweep of the dimensionally split step;
* ``CTU``: corner transport upwind (Colella 1990): the states at the x faces are predicted
  with the cell's own x fluxes and the first-order upwind y fluxes, those at the y faces the
  other way round (:func:`_transverse`)::

      U*_x = U^n - dt/2 [ (F(U_E) - F(U_W)) / dx + (G_N - G_S)^upwind / dy - S ]
      U*_y = U^n - dt/2 [ (F_E - F_W)^upwind / dx + (G(U_N) - G(U_S)) / dy - S ]

  into the rows ``P_H, P_U, P_V`` and ``P_HY, P_UY, P_VY``.  A dry cell takes these
  predicted states too where its transverse fluxes wet it, so that water crosses a dry
  corner within one step, as a front running diagonally to the grid needs.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from flotsim._jit import INLINE, ROW
from flotsim.swe.kernels.bundles import (
    CTU,
    FLUID,
    INFLOW,
    N_PRED,
    P_H,
    P_HY,
    P_SXH,
    P_SXU,
    P_SXV,
    P_SXZ,
    P_SYH,
    P_SYU,
    P_SYV,
    P_SYZ,
    P_U,
    P_UY,
    P_V,
    P_VY,
    PRESCRIBED,
    SOLID,
    SWEEP_X,
    SWEEP_Y,
    UNSPLIT,
)
from flotsim.swe.kernels.limiters import MINMOD, limited_difference
from flotsim.swe.kernels.riemann import hll_face_flux
from flotsim.swe.kernels.sources import friction_factor

#: the predictor loops (:func:`predictor_loop`): minmod in the unsplit or 1D step with its
#: codes as constants (the default); every other limiter of the unsplit step (codes read at
#: run time); the corner-transport-upwind step; the x and the y sweep of the split step (the
#: sweep a constant, so the other direction's slopes are not computed).  Each is compiled
#: only where a case uses it.
PRED_MINMOD, PRED_GENERAL, PRED_CTU, PRED_SWEEP_X, PRED_SWEEP_Y = range(5)


# --------------------------------------------------------------------------- row buffers
@njit(**INLINE)
def _pred_rows(n):
    """A predicted-state row: ``N_PRED`` distinct buffers of length ``n`` (rows ``P_*``)."""
    return (np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
            np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n), np.zeros(n),
            np.zeros(n), np.zeros(n))


@njit(**ROW)
def _store_pred(src, dst, k, lo, hi):
    """Copy columns ``lo..hi`` of the predicted row ``src`` (tuple) into ``dst[k]``
    (array of shape (n, N_PRED, nx+2))."""
    for v in range(N_PRED):
        dst[k, v, lo:hi + 1] = src[v][lo:hi + 1]


@njit(**ROW)
def _load_pred(src, k, dst, lo, hi):
    """Copy columns ``lo..hi`` of ``src[k]`` into the predicted row ``dst`` (tuple)."""
    for v in range(N_PRED):
        dst[v][lo:hi + 1] = src[k, v, lo:hi + 1]


@njit(**INLINE)
def _velocity(q, h, h_dry):
    """``u = q / h`` where ``h > h_dry``, else 0 (m/s)."""
    return q / h if h > h_dry else 0.0


# --------------------------------------------------------------------------- predictor
@njit(**INLINE)
def _predict_cells(j, i0, i1, state, num, limiter, sweep, ctu, one_way, out):
    """``U* = U^n - dt/2 (dF/dx + dG/dy - S_b - S_p)`` with limited slopes, for the interior
    cells ``i0 .. i1 - 1`` of row ``j`` (see :func:`predict_row`), without friction.

    ``limiter`` and ``sweep`` (the module's sweep codes) are passed on their own so that
    literal codes make them constants of the loop.  ``SWEEP_X`` / ``SWEEP_Y`` keep only the
    x / y slopes.  ``ctu`` (a literal, True with ``sweep == CTU``) adds the transverse terms
    and writes the y-face states ``P_*Y`` (see :func:`_transverse`); without it the loop is
    branch-free and vectorises.  ``one_way`` (a literal, True in the loops of the two sweeps,
    whose ``sweep`` is a constant) drops the other direction's part of the flux divergence
    (exactly zero without slopes across the sweep) and leaves its slope rows unwritten (that
    sweep's faces do not read them); the other loops compile as without it.
    """
    eta = state.eta
    qx = state.qx
    qy = state.qy
    z = state.z
    kind = state.kind
    source_x = state.source_x
    source_y = state.source_y
    dt = num.dt
    dx = num.dx
    dy = num.dy
    g = num.g
    h_dry = num.h_dry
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
    o_hy = out[P_HY][i0:i1]
    o_uy = out[P_UY][i0:i1]
    o_vy = out[P_VY][i0:i1]
    half = 0.5 * dt
    rdx = 1.0 / dx
    rdy = 1.0 / dy
    use_x = sweep != SWEEP_Y
    use_y = sweep != SWEEP_X
    # the flux parts and slope rows a sweep drops; every other loop keeps the code it had
    # (constants there, so that its arithmetic is compiled exactly as before)
    if one_way:
        part_x = use_x
        part_y = use_y
    else:
        part_x = True
        part_y = True
    for i in range(n):
        h = max(ec[i] - zc[i], 0.0)
        hw = ew[i] - zw[i]
        he = ee[i] - ze[i]
        hs = es[i] - zs[i]
        hn = en[i] - zn[i]
        wet = (kc[i] == FLUID) & (h > h_dry)
        okx = use_x & wet & (kw[i] == FLUID) & (ke[i] == FLUID) & (hw > h_dry) & (he > h_dry)
        oky = use_y & wet & (ks[i] == FLUID) & (kn[i] == FLUID) & (hs > h_dry) & (hn > h_dry)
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
        # divergence of the physical fluxes at the cell's own faces, x and y parts; a sweep
        # has no slopes across it, so its other direction's part is exactly zero (dropped)
        x_eta = (h_e * u_e - h_w * u_w) * rdx if part_x else 0.0
        y_eta = (h_n * v_n - h_s * v_s) * rdy if part_y else 0.0
        x_qx = ((h_e * u_e * u_e + 0.5 * g * (e_e * e_e - 2.0 * e_e * z_e)
                 - h_w * u_w * u_w - 0.5 * g * (e_w * e_w - 2.0 * e_w * z_w)
                 + g * 0.5 * (e_e + e_w) * (z_e - z_w)) * rdx if part_x else 0.0)
        y_qx = (h_n * v_n * u_n - h_s * v_s * u_s) * rdy if part_y else 0.0
        x_qy = (h_e * u_e * v_e - h_w * u_w * v_w) * rdx if part_x else 0.0
        y_qy = ((h_n * v_n * v_n + 0.5 * g * (e_n * e_n - 2.0 * e_n * z_n)
                 - h_s * v_s * v_s - 0.5 * g * (e_s * e_s - 2.0 * e_s * z_s)
                 + g * 0.5 * (e_n + e_s) * (z_n - z_s)) * rdy if part_y else 0.0)
        if ctu:
            # x faces: own x fluxes and upwind y fluxes; y faces: upwind x, own y
            tx_eta, tx_qx, tx_qy, ty_eta, ty_qx, ty_qy = _transverse(
                (h, ec[i], u, v, zc[i]), (kw[i], ew[i], xw[i], yw[i], zw[i]),
                (ke[i], ee[i], xe[i], ye[i], ze[i]), (ks[i], es[i], xs[i], ys[i], zs[i]),
                (kn[i], en[i], xn[i], yn[i], zn[i]), g, h_dry, rdx, rdy)
            hh = h - half * (x_eta + ty_eta)
            qxh = xc[i] - half * (x_qx + ty_qx - sx[i])
            qyh = yc[i] - half * (x_qy + ty_qy - sy[i])
            hy = h - half * (tx_eta + y_eta)
            qxy = xc[i] - half * (tx_qx + y_qx - sx[i])
            qyy = yc[i] - half * (tx_qy + y_qy - sy[i])
            # a dry fluid cell that the transverse fluxes wet gets their state at its faces:
            # corner transport carries water to the cell diagonal to the wet ones within one
            # step (a dry state there would hold a diagonal front to one cell every two
            # steps, 0.79 of the fastest wave at a Courant number of 0.9)
            rhy = 1.0 / max(hy, h_dry)
            ok_y = (kc[i] == FLUID) & (hy > h_dry)
            o_hy[i] = hy if ok_y else (max(hy, 0.0) if wet else h)
            o_uy[i] = qxy * rhy if ok_y else (0.0 if wet else u)
            o_vy[i] = qyy * rhy if ok_y else (0.0 if wet else v)
        else:
            # one state for the x and the y faces (the rows P_*Y are not written)
            hh = h - half * (x_eta + y_eta)
            qxh = xc[i] - half * (x_qx + y_qx - sx[i])
            qyh = yc[i] - half * (x_qy + y_qy - sy[i])
        rhh = 1.0 / max(hh, h_dry)
        ok = wet & (hh > h_dry)
        if ctu:
            ok = (kc[i] == FLUID) & (hh > h_dry)  # dry cells wetted by the transverse fluxes
        # ghosts and dry cells (but those wetted by CTU's transverse fluxes) keep their
        # values at time n; a cell drying in the half step keeps its (non-negative) depth
        # and no velocity
        o_h[i] = hh if ok else (max(hh, 0.0) if wet else h)
        o_u[i] = qxh * rhh if ok else (0.0 if wet else u)
        o_v[i] = qyh * rhh if ok else (0.0 if wet else v)
        # a sweep's faces read only its own direction's slopes
        if part_x:
            o_sxh[i] = sxh
            o_sxz[i] = sxz
            o_sxu[i] = sxu
            o_sxv[i] = sxv
        if part_y:
            o_syh[i] = syh
            o_syz[i] = syz
            o_syu[i] = syu
            o_syv[i] = syv


@njit(**INLINE)
def _neighbour(cell, kind, e, q_n, q_t, zn, h_dry):
    """``(eta, u_n, u_t, z)`` beside a cell, for its first-order transverse flux: the
    neighbour's own state if it holds water that can flow (fluid or prescribed ghost), the
    mirror image of the cell behind a solid cell, the cell's own state behind an open side.
    ``cell = (eta, u_n, u_t, z)`` of the cell, in the same normal/tangential frame; ``q_n,
    q_t`` the neighbour's discharges (m^2/s)."""
    e_c, un_c, ut_c, z_c = cell
    flows = (kind == FLUID) | (kind == PRESCRIBED) | (kind == INFLOW)
    h = e - zn
    r = 1.0 / max(h, h_dry)
    un = q_n * r if h > h_dry else 0.0
    ut = q_t * r if h > h_dry else 0.0
    return (e if flows else e_c, un if flows else (-un_c if kind == SOLID else un_c),
            ut if flows else ut_c, zn if flows else z_c)


@njit(**INLINE)
def _transverse(c, w, e, s, n, g, h_dry, rdx, rdy):
    """``(F_E - F_W)^upwind / dx`` and ``(G_N - G_S)^upwind / dy``: the first-order upwind flux
    divergences of a cell in x and in y, the transverse terms of the corner-transport-upwind
    predictor (Colella 1990).

    The HLL fluxes of the time-n states at the cell's four faces, with the well-balanced
    bed-slope source of the corrector, so that a lake at rest gives zero.  ``c = (h, eta, u,
    v, z)`` is the cell; ``w, e, s, n = (kind, eta, qx, qy, z)`` its neighbours.  Returns
    ``(x: d_eta, d_qx, d_qy, y: d_eta, d_qx, d_qy)`` (per second).
    """
    h, e0, u, v, z0 = c
    xc = (e0, u, v, z0)
    yc = (e0, v, u, z0)
    ew_, uw_, vw_, zw_ = _neighbour(xc, w[0], w[1], w[2], w[3], w[4], h_dry)
    ee_, ue_, ve_, ze_ = _neighbour(xc, e[0], e[1], e[2], e[3], e[4], h_dry)
    es_, vs_, us_, zs_ = _neighbour(yc, s[0], s[1], s[3], s[2], s[4], h_dry)
    en_, vn_, un_, zn_ = _neighbour(yc, n[0], n[1], n[3], n[2], n[4], h_dry)
    a0, a1, a2, _, a4, a5 = hll_face_flux(0.0, ew_, uw_, vw_, zw_, h, e0, u, v, z0, g, 0)
    b0, b1, b2, b3, _, b5 = hll_face_flux(h, e0, u, v, z0, 0.0, ee_, ue_, ve_, ze_, g, 0)
    c0, c1, c2, _, c4, c5 = hll_face_flux(0.0, es_, vs_, us_, zs_, h, e0, v, u, z0, g, 0)
    d0, d1, d2, d3, _, d5 = hll_face_flux(h, e0, v, u, z0, 0.0, en_, vn_, un_, zn_, g, 0)
    x_eta = (b0 - a0) * rdx
    x_qx = (b1 - a1 + g * 0.5 * (a4 + b3) * (b5 - a5)) * rdx
    x_qy = (b2 - a2) * rdx
    y_eta = (d0 - c0) * rdy
    y_qy = (d1 - c1 + g * 0.5 * (c4 + d3) * (d5 - c5)) * rdy
    y_qx = (d2 - c2) * rdy
    return x_eta, x_qx, x_qy, y_eta, y_qx, y_qy


@njit(**INLINE)
def _predict_friction(j, i0, i1, state, num, friction, per_cell, out):
    """``q* <- q* f(q*, h*, dt / 2)`` (:func:`friction_factor`): implicit Manning friction over
    the half step, on the predicted velocities of the wet fluid cells ``i0 .. i1 - 1`` of row
    ``j`` (the same friction as the corrector, so a steady friction-balanced flow does not
    depend on the time step).  Each cell's n is ``friction.manning[j, i]`` if ``per_cell`` (a
    literal), else the uniform ``friction.n_uniform``."""
    kind = state.kind
    manning = friction.manning
    n0 = friction.n_uniform
    dt = num.dt
    g = num.g
    h_dry = num.h_dry
    for i in range(i0, i1):
        hh = out[P_H][i]
        if kind[j, i] == FLUID and hh > h_dry:
            factor = friction_factor(out[P_U][i] * hh, out[P_V][i] * hh, hh, 0.5 * dt, g,
                                     manning[j, i] if per_cell else n0)
            out[P_U][i] *= factor
            out[P_V][i] *= factor
        hh = out[P_HY][i]
        if num.sweep == CTU and kind[j, i] == FLUID and hh > h_dry:
            factor = friction_factor(out[P_UY][i] * hh, out[P_VY][i] * hh, hh, 0.5 * dt, g,
                                     manning[j, i] if per_cell else n0)
            out[P_UY][i] *= factor
            out[P_VY][i] *= factor


@njit(**INLINE)
def _still_cells(j, i0, i1, state, h_dry, out):
    """``U* = U^n``, no slopes: the predicted state of cells that do not move in the
    predictor (ghosts)."""
    eta = state.eta
    qx = state.qx
    qy = state.qy
    z = state.z
    for i in range(i0, i1):
        h = max(eta[j, i] - z[j, i], 0.0)
        out[P_H][i] = h
        out[P_U][i] = _velocity(qx[j, i], h, h_dry)
        out[P_V][i] = _velocity(qy[j, i], h, h_dry)
        for v in range(P_SXH, P_SYV + 1):
            out[v][i] = 0.0
        out[P_HY][i] = out[P_H][i]
        out[P_UY][i] = out[P_U][i]
        out[P_VY][i] = out[P_V][i]


@njit(**INLINE)
def _interior_columns(j, i_lo, i_hi, state, h_dry, out):
    """Columns ``(i0, i1)`` of row ``j`` among ``i_lo .. i_hi`` (clipped to ``0 .. nx+1``)
    that the predictor loop updates, ``i1 <= i0`` when none; the ghost cells among them get
    their time-n state (:func:`_still_cells`)."""
    ny2, nx2 = state.eta.shape
    i_lo = max(i_lo, 0)
    i_hi = min(i_hi, nx2 - 1)
    if i_hi < i_lo:
        return 0, 0
    if j == 0 or j == ny2 - 1:
        _still_cells(j, i_lo, i_hi + 1, state, h_dry, out)
        return 0, 0
    if i_lo == 0:
        _still_cells(j, 0, 1, state, h_dry, out)
        i_lo = 1
    if i_hi == nx2 - 1:
        _still_cells(j, nx2 - 1, nx2, state, h_dry, out)
        i_hi = nx2 - 2
    return i_lo, i_hi + 1


@njit(**INLINE)
def _half_step_friction(j, i0, i1, state, num, friction, out):
    """:func:`_predict_friction` with a uniform or a per-cell n (none if n = 0)."""
    n_uniform = friction.n_uniform
    if n_uniform > 0.0:
        _predict_friction(j, i0, i1, state, num, friction, False, out)
    elif n_uniform < 0.0:
        _predict_friction(j, i0, i1, state, num, friction, True, out)


# Three predictor loops, each compiled on its own and only where a case uses it (each is
# seconds of compiling; :func:`predictor_loop` says which one a step runs).
@njit(**ROW)
def predict_row_minmod(j, i_lo, i_hi, state, num, friction, out):
    """:func:`predict_row` of the default, the minmod limiter in the unsplit (or 1D) step,
    with the limiter and sweep codes as constants of its loop (:data:`PRED_MINMOD`)."""
    i0, i1 = _interior_columns(j, i_lo, i_hi, state, num.h_dry, out)
    if i0 < i1:
        _predict_cells(j, i0, i1, state, num, MINMOD, UNSPLIT, False, False, out)
        _half_step_friction(j, i0, i1, state, num, friction, out)


@njit(**ROW)
def predict_row_general(j, i_lo, i_hi, state, num, friction, out):
    """:func:`predict_row` of every other limiter of the unsplit step (``num.limiter`` and
    ``num.sweep`` read at run time; :data:`PRED_GENERAL`)."""
    i0, i1 = _interior_columns(j, i_lo, i_hi, state, num.h_dry, out)
    if i0 < i1:
        _predict_cells(j, i0, i1, state, num, num.limiter, num.sweep, False, False, out)
        _half_step_friction(j, i0, i1, state, num, friction, out)


@njit(**ROW)
def predict_row_ctu(j, i_lo, i_hi, state, num, friction, out):
    """:func:`predict_row` of the corner-transport-upwind step: the x- and y-face states with
    their transverse terms (:data:`PRED_CTU`)."""
    i0, i1 = _interior_columns(j, i_lo, i_hi, state, num.h_dry, out)
    if i0 < i1:
        _predict_cells(j, i0, i1, state, num, num.limiter, CTU, True, False, out)
        _half_step_friction(j, i0, i1, state, num, friction, out)


@njit(**ROW)
def predict_row_sweep_x(j, i_lo, i_hi, state, num, friction, out):
    """:func:`predict_row` of the x sweep of the split step: x slopes and fluxes only
    (:data:`PRED_SWEEP_X`)."""
    i0, i1 = _interior_columns(j, i_lo, i_hi, state, num.h_dry, out)
    if i0 < i1:
        _predict_cells(j, i0, i1, state, num, num.limiter, SWEEP_X, False, True, out)
        _half_step_friction(j, i0, i1, state, num, friction, out)


@njit(**ROW)
def predict_row_sweep_y(j, i_lo, i_hi, state, num, friction, out):
    """:func:`predict_row` of the y sweep of the split step: y slopes and fluxes only
    (:data:`PRED_SWEEP_Y`)."""
    i0, i1 = _interior_columns(j, i_lo, i_hi, state, num.h_dry, out)
    if i0 < i1:
        _predict_cells(j, i0, i1, state, num, num.limiter, SWEEP_Y, False, True, out)
        _half_step_friction(j, i0, i1, state, num, friction, out)


def predictor_loop(limiter: int, sweep: int) -> int:
    """The predictor loop (``PRED_*``) of a limiter code and a sweep code
    (:class:`~flotsim.swe.kernels.bundles.Numerics`)."""
    if sweep == CTU:
        return PRED_CTU
    if sweep == SWEEP_X:
        return PRED_SWEEP_X
    if sweep == SWEEP_Y:
        return PRED_SWEEP_Y
    if limiter == MINMOD and sweep == UNSPLIT:
        return PRED_MINMOD
    return PRED_GENERAL


#: the compiled predictor of each loop code
PREDICTORS = (predict_row_minmod, predict_row_general, predict_row_ctu, predict_row_sweep_x,
              predict_row_sweep_y)


def predict_row(j: int, i_lo: int, i_hi: int, state, num, friction, out) -> None:
    """``U* = U^n - dt/2 (dF/dx + dG/dy - S)`` for columns ``i_lo .. i_hi`` of row ``j``: the
    compiled predictor of ``num``'s limiter and sweep (:func:`predictor_loop`), called from
    Python (tests, diagnostics); compiled kernels call :data:`PREDICTORS` entries directly.

    Parameters
    ----------
    j, i_lo, i_hi : int
        Row of the padded arrays (0 and ny+1 are ghost rows) and its columns to predict
        (clipped to ``0 .. nx+1``).
    state : PaddedState
        Level (m) and unit discharges (m^2/s) at time n (ghost values of prescribed
        boundaries set by the caller; rows ``j-1 .. j+1`` are read), bed (m), cell kinds and
        external momentum source (m^2/s^2).
    num : Numerics
        ``dt, dx, dy, g, h_dry`` and the limiter code are read.
    friction : Friction
        Manning n (:class:`flotsim.swe.kernels.bundles.Friction`).
    out : tuple of N_PRED (nx+2,) float64 arrays
        Out, rows ``P_*``: depth (m) and velocities (m/s) at t + dt/2 (ghosts and dry cells:
        values at time n), and the half undivided differences of h, z, u, v in x and y.
        In a 1D run the rows ``j +- 1`` are walls, so the y slopes vanish.
    """
    PREDICTORS[predictor_loop(num.limiter, num.sweep)](j, i_lo, i_hi, state, num, friction,
                                                        out)
