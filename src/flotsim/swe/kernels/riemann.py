"""Riemann solvers at a face, and the registry of their codes.

Pre-balanced HLL flux of Liang & Borthwick (2009) in the face's normal/tangential frame::

    F = (s_R F_L - s_L F_R + s_L s_R (U_R - U_L)) / (s_R - s_L),
    U = [eta, q_n, q_t],   F(U) = [q_n, u_n q_n + g (eta^2 - 2 eta z_f) / 2, u_n q_t]

with ``s_L = min(S_L, 0)``, ``s_R = max(S_R, 0)`` (so the formula is also the upwind flux of
supersonic faces) and the states first made non-negative and well balanced by the face
reconstruction of Liang (2010).  The solvers differ in the tangential momentum:

==========  ===================================================================
``hll``     by the HLL formula above
``hllc``    upwinded by the mass flux (the contact wave of HLLC): ``F_t = F_0 u_t,up``
``roe``     Roe's flux on the same reconstructed states (:func:`roe_face_flux`):
            each of the three waves dissipated at its own speed; HLLC where it
            is not safe (a dry side, a transonic rarefaction, a middle depth
            that is not positive)
==========  ===================================================================

A new solver is a new code in :class:`Riemann` and a branch in :func:`face_flux`; the
tests of ``tests/swe/test_riemann.py`` run over :data:`RIEMANN_SOLVERS`.
"""

from __future__ import annotations

import math
from enum import IntEnum

from numba import njit

from flotsim._jit import INLINE

__all__ = ["HLL", "HLLC", "RIEMANN_SOLVERS", "ROE", "Riemann", "face_flux", "hll_face_flux",
           "roe_face_flux", "wall_momentum_flux"]


class Riemann(IntEnum):
    """Riemann-solver codes (the kernels take the int value)."""

    HLL = 0
    HLLC = 1
    ROE = 2


HLL = int(Riemann.HLL)
HLLC = int(Riemann.HLLC)
ROE = int(Riemann.ROE)

#: solver names of the case file and :class:`flotsim.swe.model.SWEParameters` -> code
RIEMANN_SOLVERS = {"hll": HLL, "hllc": HLLC, "roe": ROE}


@njit(**INLINE)
def hll_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g, riemann):
    """``F = (s_R F_L - s_L F_R + s_L s_R (U_R - U_L)) / (s_R - s_L)``: the pre-balanced HLL
    flux across one face, in the face's normal/tangential frame.

    Inputs are the reconstructed depth ``h`` (m), level ``eta`` (m), normal and tangential
    velocities (m/s) and bed ``z`` (m) on the left and right of the face.  The states are first
    made non-negative and well balanced (Liang 2010): ``z_f = max(z_L, z_R)``,
    ``h* = max(0, eta - z_f)``, the face bed lowered by ``max(0, z_f - min(eta_L, eta_R))``.
    The tangential momentum is by HLL (``riemann == HLL``) or upwinded by the mass flux
    (``riemann == HLLC``, the contact wave).  A dry side takes the wave speeds of a dry-bed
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
    if riemann == HLLC:
        f2 = f0 * (ut_l if f0 >= 0.0 else ut_r)
    else:
        f2 = (s_r * un_l * qt_l - s_l * un_r * qt_r + s_l * s_r * (qt_r - qt_l)) * inv
    both_dry = dry_l & dry_r
    f0 = 0.0 if both_dry else f0
    f1 = p_l if both_dry else f1
    f2 = 0.0 if both_dry else f2
    return f0, f1, f2, eta_ls, eta_rs, z_f


@njit(**INLINE)
def roe_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g):
    """``F = (F_L + F_R) / 2 - sum_k |l_k| a_k r_k / 2``: Roe's flux across one face on the
    states of :func:`hll_face_flux`'s well-balanced, non-negative reconstruction, in the
    face's normal/tangential frame.

    With the Roe averages ``u = (sqrt(h_L) u_L + sqrt(h_R) u_R) / (sqrt(h_L) + sqrt(h_R))``
    (and ``v`` likewise), ``h = (h_L + h_R) / 2``, ``c = sqrt(g h)``, the jumps
    ``dh = h*_R - h*_L`` (= the jump of the reconstructed level), ``dq_n``, ``dq_t``:

        l = (u - c, u, u + c),   a_1,3 = ((u +- c) dh -+ dq_n) / (2 c),   a_2 = dq_t - v dh,
        r_1,3 = (1, u -+ c, v),  r_2 = (0, 0, 1).

    Each wave is dissipated at its own speed, where HLL dissipates the slow acoustic wave
    and the shear wave at the speeds of the fastest ones; ``U`` is ``[eta, q_n, q_t]`` and
    ``F(U)`` the pre-balanced flux of :func:`hll_face_flux`, so a lake at rest gives the
    same flux.  Where Roe's flux is not safe it is the HLLC flux: a side dry after the
    reconstruction, the middle depth ``h*_L + a_1`` not positive, or a transonic
    rarefaction (a characteristic speed ``u -+ c`` of the left state below 0 and of the right
    state above, where Roe's linearisation admits an expansion shock).  Written without
    branches (both fluxes computed, one selected).

    Returns the same tuple as :func:`hll_face_flux`.
    """
    f0, f1, f2, eta_ls, eta_rs, z_f = hll_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r,
                                                    un_r, ut_r, z_r, g, HLLC)
    hs_l = eta_ls - z_f
    hs_r = eta_rs - z_f
    r_l = math.sqrt(hs_l)
    r_r = math.sqrt(hs_r)
    w = 1.0 / max(r_l + r_r, 1e-300)
    u = (r_l * un_l + r_r * un_r) * w
    v = (r_l * ut_l + r_r * ut_r) * w
    c = math.sqrt(0.5 * g * (hs_l + hs_r))
    qn_l = hs_l * un_l
    qn_r = hs_r * un_r
    qt_l = hs_l * ut_l
    qt_r = hs_r * ut_r
    dh = hs_r - hs_l
    dqn = qn_r - qn_l
    rc = 0.5 / max(c, 1e-300)
    a1 = ((u + c) * dh - dqn) * rc
    a3 = (dqn - (u - c) * dh) * rc
    a2 = (qt_r - qt_l) - v * dh
    l1 = abs(u - c)
    l2 = abs(u)
    l3 = abs(u + c)
    p_l = 0.5 * g * (eta_ls * eta_ls - 2.0 * eta_ls * z_f)
    p_r = 0.5 * g * (eta_rs * eta_rs - 2.0 * eta_rs * z_f)
    g0 = 0.5 * (qn_l + qn_r - l1 * a1 - l3 * a3)
    g1 = 0.5 * (un_l * qn_l + p_l + un_r * qn_r + p_r
                - l1 * a1 * (u - c) - l3 * a3 * (u + c))
    g2 = 0.5 * (un_l * qt_l + un_r * qt_r - (l1 * a1 + l3 * a3) * v - l2 * a2)
    # the sides' wave speeds from the roots above (no more square roots a face)
    root_g = math.sqrt(g)
    c_l = root_g * r_l
    c_r = root_g * r_r
    transonic = (((un_l - c_l) < 0.0) & ((un_r - c_r) > 0.0)) | (
        ((un_l + c_l) < 0.0) & ((un_r + c_r) > 0.0))
    roe = (hs_l > 0.0) & (hs_r > 0.0) & (hs_l + a1 > 0.0) & ~transonic
    return (g0 if roe else f0, g1 if roe else f1, g2 if roe else f2, eta_ls, eta_rs, z_f)


@njit(**INLINE)
def face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g, riemann):
    """The flux of the solver ``riemann`` (:data:`RIEMANN_SOLVERS`) across one face:
    :func:`roe_face_flux` or :func:`hll_face_flux` (HLL or HLLC); same arguments and
    tuple."""
    if riemann == ROE:
        return roe_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g)
    return hll_face_flux(h_l, eta_l, un_l, ut_l, z_l, h_r, eta_r, un_r, ut_r, z_r, g, riemann)


@njit(**INLINE)
def wall_momentum_flux(h, un, g):
    """``F_n = h u_n^2 + g h^2 / 2 + s h u_n``, ``s = max(c - u_n, c + u_n / 2)``: the normal
    momentum flux (m^3/s^2) of the HLL solution against a reflecting wall.

    The wall problem is ``(h, un) | (h, -un)``; its HLL speeds are ``-s, s``, so the mass flux
    vanishes exactly (h-form, no bed term).  Times the water density this is the pressure
    force per unit length of wall (N/m), impact included.
    """
    if h <= 0.0:
        return 0.0
    c = math.sqrt(g * h)
    s = max(c - un, c + 0.5 * un)
    return h * un * un + 0.5 * g * h * h + s * h * un
