"""Compiled kernels of the shallow-water solver (numba), by concern.

Godunov-type finite volumes on a uniform Cartesian grid for the pre-balanced shallow-water
equations of Liang & Borthwick (2009)::

    d/dt [eta, qx, qy] + d/dx [qx, u qx + g (eta^2 - 2 eta z) / 2, u qy]
                       + d/dy [qy, v qx, v qy + g (eta^2 - 2 eta z) / 2]
        = [0, -g eta dz/dx - tau_x / rho + S_px, -g eta dz/dy - tau_y / rho + S_py]

with ``eta`` the water level (m), ``q = h (u, v)`` the unit discharge (m^2/s), ``z`` the bed
(m) and ``h = eta - z`` the depth.  Second order in space and time by the MUSCL-Hancock
method (limited linear reconstruction of ``eta, h, u, v``; a half-step predictor with the
physical fluxes at the cell's own faces; HLL(C) fluxes at faces from the predicted states).
Wet/dry fronts and emerged bed are handled by the non-negative face reconstruction of
Liang (2010): ``z_f = max(z_L, z_R)``, ``h* = max(0, eta - z_f)`` and the local bed lowering
``dz = max(0, z_f - min(eta_L, eta_R))``; the bed-slope source ``-g eta_bar dz_f/dx`` uses
the same face values, so that a lake at rest stays at rest to round-off, also where the bed
emerges.  Bed friction (Manning) is point-implicit and never reverses the flow.

=============  ==========================================================================
``bundles``    argument bundles (``Friction``, ``Numerics``, ``StepWork``; the state is
               :class:`flotsim.swe.state.PaddedState`), cell kinds, predicted-row layout
``riemann``    :func:`hll_face_flux` (HLL, HLLC), :func:`wall_momentum_flux`,
               ``RIEMANN_SOLVERS``
``limiters``   :func:`limited_difference`, ``LIMITERS``
``sources``    :func:`friction_factor` (Manning), :func:`bed_slope_source`, outflow bed
``predictor``  :func:`predict_row`: limited slopes and the half-step predictor, in three
               loops compiled apart (``PREDICTORS``)
``faces``      :func:`x_faces`, :func:`y_faces`: face fluxes of a row (``_face`` for
               walls, open sides, prescribed boundaries and structures)
``update``     :func:`update_row`: flux divergence, sources, friction, wave speeds
``step``       :func:`step`: the block-parallel fused step and its serial twin, compiled per
               variant (1D / 2D, predictor loop: ``STEPS``, ``STEPS_SERIAL``)
``cfl``        :func:`wave_speed_ratio`: the CFL bound of the time step
=============  ==========================================================================

The functions are written without data-dependent branches (``min``/``max`` and selects),
so that the row loops calling them compile to SIMD code (:mod:`flotsim._jit`).  The Numba
cache is keyed by a hash of the kernel sources, so kernels inlined from another file of this
package never run stale.
"""

from flotsim.swe.kernels.bundles import (
    B_BAD,
    B_CLIPPED,
    B_FIRST_BAD,
    B_OUTFLOW,
    B_SPEED,
    B_VOLUME,
    CTU,
    FLUID,
    INFLOW,
    N_FACE,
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
    TRANSMISSIVE,
    UNSPLIT,
    CellKind,
    Friction,
    Maxima,
    Numerics,
    StepWork,
    no_maxima,
    step_work,
    whole_grid,
)
from flotsim.swe.kernels.cfl import wave_speed_ratio, wave_speed_ratio_serial
from flotsim.swe.kernels.faces import x_faces, y_faces
from flotsim.swe.kernels.limiters import LIMITERS, Limiter, limited_difference
from flotsim.swe.kernels.predictor import PREDICTORS, _velocity, predict_row, predictor_loop
from flotsim.swe.kernels.riemann import (
    RIEMANN_SOLVERS,
    Riemann,
    face_flux,
    hll_face_flux,
    roe_face_flux,
    wall_momentum_flux,
)
from flotsim.swe.kernels.sources import _outflow_bed, bed_slope_source, friction_factor
from flotsim.swe.kernels.step import (
    SERIAL_CELLS,
    STEPS,
    STEPS_SERIAL,
    VARIANTS,
    default_blocks,
    step,
    step_serial,
    step_variant,
)
from flotsim.swe.kernels.update import raise_maxima_row, update_row

__all__ = [
    "B_BAD", "B_CLIPPED", "B_FIRST_BAD", "B_OUTFLOW", "B_SPEED", "B_VOLUME", "CTU", "CellKind",
    "FLUID", "Friction", "INFLOW", "LIMITERS", "Limiter", "Maxima", "N_FACE", "N_PRED", "Numerics",
    "PRESCRIBED", "P_H", "P_HY", "P_SXH", "P_SXU", "P_SXV", "P_SXZ", "P_SYH", "P_SYU", "P_SYV",
    "P_SYZ", "P_U", "P_UY", "P_V", "P_VY", "RIEMANN_SOLVERS", "Riemann", "SERIAL_CELLS", "SOLID",
    "SWEEP_X", "SWEEP_Y", "StepWork", "TRANSMISSIVE", "UNSPLIT", "bed_slope_source",
    "default_blocks", "face_flux", "friction_factor", "hll_face_flux", "limited_difference",
    "no_maxima", "roe_face_flux",
    "PREDICTORS", "STEPS", "STEPS_SERIAL", "VARIANTS", "predict_row", "predictor_loop",
    "raise_maxima_row", "step", "step_serial", "step_variant", "step_work", "update_row",
    "wall_momentum_flux", "wave_speed_ratio", "wave_speed_ratio_serial", "whole_grid", "x_faces",
    "y_faces",
    "_outflow_bed", "_velocity",
]
