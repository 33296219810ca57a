"""Fluid forces on the bodies: buoyancy, hydrostatic and hydrodynamic pressure (Eqs. 4-6).

For every active body (compiled loop over bodies, no Python per body):

**Buoyancy and grounding (Eq. 4).**  The depth ``h_c`` at the body centre decides: a body
lighter than water floats where ``h_c >= d`` (``d`` its equilibrium draft, Archimedes); there
the buoyancy ``rho g V_sub`` carries its weight and its bottom lies at ``eta_c - d``.  Otherwise
it is grounded: its bottom is on the bed and the bed carries
``N = m g - rho g V_sub(h_c) >= 0`` (the formula of :func:`flotsim.dem.bed_normal_load`),
which sets the Coulomb bed friction in the DEM.

**Pressure on the faces (Eqs. 5-6).**  ``p = rho g z + rho (beta u - w)^2`` with ``z`` the
depth below the local surface:

* *hydrostatic part*: the footprint is cut into ``n`` strips along x (and, in 2D, along y);
  the ray of each strip enters the footprint at a back point and leaves at a front point
  (the geometry of :func:`flotsim.dem.face_points`, evaluated inside the kernel).  The wetted
  height there is ``s = eta(point) - z_bottom`` (clipped to [0, body height]; 0 where the
  point is dry), and the strip carries ``rho g (s_B^2 - s_F^2) / 2`` per unit width.  Summed
  over the strips this is the x (y) component of the integral of ``rho g z`` over the wetted
  surface, so a depth gradient pushes the body (for a floating body
  ``-rho g V_sub grad(eta)``), and a lake at rest gives exactly equal back and front
  pressures;
* *dynamic part*: along the direction ``e`` of the relative flow ``beta u_c - w`` at the body
  centre, strips with the relative velocity ``q = (beta u(point) - w(point)) . e`` sampled on
  the exposed (back) face push with ``c rho q^2 s b``, and a reversed flow (``q < 0``) on the
  front face pushes back.  ``w(point)`` includes the yaw rate, so a turning log is damped.
  ``c = 1`` for Eq. (5) (``force_model = "pressure"``) and ``c = C_d / 2`` for the drag law
  ``C_d rho |u_r| u_r A / 2`` (``force_model = "drag"``).  A body at rest in a uniform stream
  is thus dragged by ``m dw/dt = c rho (beta u - w)|beta u - w| S`` with ``S`` its submerged
  projected area;
* *yaw torque* from the same strip forces at their points.

For a log (cylinder) the strip areas are scaled so that their sum is the exact projected area
of the wetted log (side rectangle and circular end segment,
:func:`flotsim.dem.submerged_face_area`).

**Integration over a flow step.**  The DEM holds the fluid force constant over the flow step
``dt``.  The dynamic force is the one that, under a frozen flow, gives the impulse of the
exact solution of ``m dw/dt = k |r| r`` (``r = beta u - w``):
``F_eff = F(w) / (1 + k |r| dt / m)`` with ``k |r| = (dF/dw) / 2`` summed over the strips;
this is exact for the quadratic law, unconditionally stable for light bodies in fast flows,
and never makes a body overtake the flow.  In two-way coupling the water under the body
(exchange mass ``M``, :func:`flotsim.coupling.spreading.footprint_water`) is decelerated by
the same force, so ``1 / m`` becomes ``1 / m + 1 / M``: the exact solution of the two masses
relaxing towards each other, which can never reverse their relative velocity however little
water there is.  The yaw part is treated the same way with the moment of inertia.  The
force is then bounded as a whole by :func:`flotsim.coupling.exchange.limit_exchange`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit, prange
from numpy.typing import NDArray

from flotsim._jit import HOT as COMPILE
from flotsim._jit import serial_twin
from flotsim.coupling.bundles import ForceLaw, ForceOut, body_arrays
from flotsim.coupling.sampling import FlowArrays, sample_point
from flotsim.dem import SHAPE_CYLINDER, SHAPE_DISC, BodyState
from flotsim.dem.shapes import footprint_scalar as _footprint
from flotsim.dem.shapes import height_scalar as _height
from flotsim.dem.shapes import ray_through_box
from flotsim.dem.shapes import segment_area_scalar as _segment_area
from flotsim.dem.shapes import volume_below_scalar as _volume_below

__all__ = ["FluidForces", "as_fluid_forces", "body_centre", "body_height", "face_geometry",
           "face_ray", "fluid_forces", "force_kernel", "force_law", "force_outputs"]


@dataclass
class FluidForces:
    """Fluid forces on the bodies for one flow step (arrays of shape (n,) unless noted).

    Attributes
    ----------
    force : ndarray, shape (n, 2)
        Horizontal fluid force (N) held constant over the step (0 for inactive bodies).
    torque : ndarray
        Yaw torque (N m).
    bed_load : ndarray
        Normal load on the bed (N), > 0 for grounded bodies.
    grounded : ndarray of bool
        Resting on the bed (the local depth is below the floating draft).
    immersion : ndarray
        Immersed height of the body at its centre (m): the draft when floating, the depth when
        grounded (reported as ``draft`` in the outputs).
    depth : ndarray
        Water depth at the body centre (m).
    dynamic : ndarray, shape (n, 2)
        Dynamic (velocity) part of ``force`` (N), after the step factor.
    """

    force: NDArray[np.float64]
    torque: NDArray[np.float64]
    bed_load: NDArray[np.float64]
    grounded: NDArray[np.bool_]
    immersion: NDArray[np.float64]
    depth: NDArray[np.float64]
    dynamic: NDArray[np.float64]


@njit(**COMPILE)
def _area_factor(code, d0, d1, heading, ex, ey, s):
    """Exact wetted projected area of a log over (projected width x wetted height), 1 else."""
    if code != SHAPE_CYLINDER or s <= 0.0:
        return 1.0
    alpha = math.atan2(ey, ex) - heading
    sa = abs(math.sin(alpha))
    ca = abs(math.cos(alpha))
    b = d0 * sa + 2.0 * d1 * ca
    if b <= 0.0:
        return 1.0
    s = min(s, 2.0 * d1)
    return (d0 * sa * s + _segment_area(d1, s) * ca) / (b * s)


@njit(**COMPILE)
def face_geometry(code, d0, d1, d2, heading, ex, ey, n_pts):
    """Strip layout of a footprint seen along the unit direction ``(ex, ey)``.

    Returns ``(strip, dbx, dby, nbx, nby)``: the strip width B/n (m) and the direction and
    its normal ``(-ey, ex)`` in the body frame (axis 0 along the heading).  Same geometry as
    :func:`flotsim.dem.face_points` (the test suite checks they agree).
    """
    length, width = _footprint(code, d0, d1, d2)
    if code == SHAPE_DISC:
        return 2.0 * d0 / n_pts, 1.0, 0.0, 0.0, 1.0
    ch = math.cos(heading)
    sh = math.sin(heading)
    nx = -ey
    ny = ex
    dbx = ex * ch + ey * sh
    dby = -ex * sh + ey * ch
    nbx = nx * ch + ny * sh
    nby = -nx * sh + ny * ch
    b = length * abs(dby) + width * abs(dbx)
    return b / n_pts, dbx, dby, nbx, nby


@njit(**COMPILE)
def face_ray(code, d0, d1, d2, strip, dbx, dby, nbx, nby, k, n_pts):
    """Lateral offset (m) of strip ``k`` and where its ray enters and leaves the footprint.

    Returns ``(offset, t_in, t_out)``: the strip centre line is ``c + offset n + t e``; the
    back (upstream) face point is at ``t_in``, the front point at ``t_out`` (m).
    """
    b = strip * n_pts
    s = -0.5 * b + (k + 0.5) * strip
    if code == SHAPE_DISC:
        t_out = math.sqrt(max(d0 * d0 - s * s, 0.0))
        return s, -t_out, t_out
    length, width = _footprint(code, d0, d1, d2)
    hl = 0.5 * length
    hw = 0.5 * width
    t_in, t_out = ray_through_box(hl, hw, s * nbx, s * nby, dbx, dby)
    if t_in > t_out:
        t_in = 0.0
        t_out = 0.0
    return s, t_in, t_out


@njit(inline="always", **COMPILE)
def _wetted(flow, px, py, z_bottom, top):
    """Wetted height ``s = clip(eta(p) - z_bottom, 0, top)`` (m) of a face at point ``p`` and
    the flow velocity there (0 where the point is dry)."""
    e, b, uu, vv, w = sample_point(flow, px, py)
    if w <= 0.0:
        return 0.0, 0.0, 0.0
    s = e - z_bottom
    if s < 0.0:
        s = 0.0
    elif s > top:
        s = top
    return s, uu, vv


@njit(**COMPILE)
def _hydrostatic(flow, code, d0, d1, d2, xc, yc, th, ex, ey, n_pts, z_bottom, top, s_c,
                 half_rg):
    """Hydrostatic force along ``(ex, ey)``, ``sum_k rho g (s_B^2 - s_F^2) b_k / 2`` (N) over
    the strip rays ``k``, and its yaw torque (N m)."""
    strip, dbx, dby, nbx, nby = face_geometry(code, d0, d1, d2, th, ex, ey, n_pts)
    fac = _area_factor(code, d0, d1, th, ex, ey, s_c) * strip * half_rg
    nx_ = -ey
    ny_ = ex
    f = 0.0
    tq = 0.0
    for k in range(n_pts):
        off, t_in, t_out = face_ray(code, d0, d1, d2, strip, dbx, dby, nbx, nby, k, n_pts)
        px = xc + off * nx_
        py = yc + off * ny_
        sb, _, _ = _wetted(flow, px + t_in * ex, py + t_in * ey, z_bottom, top)
        sf, _, _ = _wetted(flow, px + t_out * ex, py + t_out * ey, z_bottom, top)
        df = (sb - sf) * (sb + sf) * fac
        f += df
        tq += off * df
    return f, tq


@njit(**COMPILE)
def body_centre(i, flow, bodies, law, out):
    """Zero the force outputs of body ``i`` and write its centre state (Eq. 4): the depth
    ``h_c`` at its centre, whether it floats (``rho_b < rho`` and ``h_c >= d``), else its bed
    load ``N = g (m - rho V_sub(min(h_c, d)))``, and its immersion.

    Returns ``(eta_c, u_c, v_c, z_bottom, top, s_c)``: the level and velocity sampled at the
    centre, the level of its bottom, its height and its immersed height (m, m/s); all 0 for
    an inactive body.
    """
    force = out.force
    dynamic = out.dynamic
    force[i, 0] = 0.0
    force[i, 1] = 0.0
    dynamic[i, 0] = 0.0
    dynamic[i, 1] = 0.0
    out.torque[i] = 0.0
    out.bed_load[i] = 0.0
    out.grounded[i] = False
    out.immersion[i] = 0.0
    out.depth[i] = 0.0
    if not bodies.active[i]:
        return 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    rho = law.rho
    dims = bodies.dims
    code = bodies.shape[i]
    d0 = dims[i, 0]
    d1 = dims[i, 1]
    d2 = dims[i, 2]
    top = _height(code, d0, d1, d2)
    draft = bodies.draft[i]
    eta_c, bed_c, uc, vc, wet_c = sample_point(flow, bodies.x[i], bodies.y[i])
    h_c = eta_c - bed_c if wet_c > 0.0 else 0.0
    if h_c < 0.0:
        h_c = 0.0
    out.depth[i] = h_c
    floats = bodies.density[i] < rho and h_c >= draft
    if floats:
        z_bottom = eta_c - draft
    else:
        z_bottom = bed_c
        out.grounded[i] = True
        load = law.g * (bodies.mass[i]
                        - rho * _volume_below(code, d0, d1, d2, min(h_c, draft)))
        out.bed_load[i] = load if load > 0.0 else 0.0
    s_c = min(max(eta_c - z_bottom, 0.0), top) if wet_c > 0.0 else 0.0
    out.immersion[i] = s_c
    return eta_c, uc, vc, z_bottom, top, s_c


@njit(**COMPILE)
def _body_force(i, flow, bodies, inv_water, law, asleep, out):
    """Fluid force, torque, bed load and grounding of body ``i`` (see the module docstring):
    ``F = sum_faces rho g (s_B^2 - s_F^2) b / 2 + a_t sum_strips c rho q |q| s b``.  A
    sleeping body (``asleep[i]``, :mod:`flotsim.coupling.sleep`) is left as it is: its
    outputs are written by the pass that found it asleep (zero force, :func:`body_centre`)."""
    if asleep[i]:
        return
    eta_c, uc, vc, z_bottom, top, s_c = body_centre(i, flow, bodies, law, out)
    if not bodies.active[i]:
        return
    one_d = flow.one_dimensional
    force = out.force
    dynamic = out.dynamic
    rho = law.rho
    g = law.g
    beta = law.beta
    n_pts = law.n_pts
    dt = law.dt
    mass = bodies.mass[i]
    dims = bodies.dims
    code = bodies.shape[i]
    d0 = dims[i, 0]
    d1 = dims[i, 1]
    d2 = dims[i, 2]
    xc = bodies.x[i]
    yc = bodies.y[i]
    th = bodies.heading[i]
    half_rg = 0.5 * rho * g
    # ---- hydrostatic part: x rays (and y rays in 2D)
    fx, tqx = _hydrostatic(flow, code, d0, d1, d2, xc, yc, th, 1.0, 0.0, n_pts, z_bottom, top,
                           s_c, half_rg)
    fy = 0.0
    tqy = 0.0
    if not one_d:
        fy, tqy = _hydrostatic(flow, code, d0, d1, d2, xc, yc, th, 0.0, 1.0, n_pts, z_bottom,
                               top, s_c, half_rg)
    # a force F e at c + o n + t e (n = (-e_y, e_x)) has the torque o (n x e) F = -o F
    tq = -tqx - tqy
    # ---- dynamic part along the relative flow at the centre
    wu = bodies.u[i]
    wv = 0.0 if one_d else bodies.v[i]
    om = 0.0 if one_d else bodies.omega[i]
    rx = beta * uc - wu
    ry = 0.0 if one_d else beta * vc - wv
    rn = math.sqrt(rx * rx + ry * ry)
    if rn > 0.0:
        ex = rx / rn
        ey = ry / rn
    else:
        ex = 1.0
        ey = 0.0
    if one_d:
        ex = -1.0 if rx < 0.0 else 1.0
        ey = 0.0
    strip, dbx, dby, nbx, nby = face_geometry(code, d0, d1, d2, th, ex, ey, n_pts)
    fac = _area_factor(code, d0, d1, th, ex, ey, s_c) * strip * law.c_dyn * rho
    pd = 0.0  # dynamic force along e
    td = 0.0  # dynamic torque
    gain = 0.0  # sum over strips of d(force)/d(velocity)
    gain_rot = 0.0
    for k in range(n_pts):
        off, t_in, t_out = face_ray(code, d0, d1, d2, strip, dbx, dby, nbx, nby, k, n_pts)
        for side in range(2):
            t = t_in if side == 0 else t_out
            px = xc - off * ey + t * ex
            py = yc + off * ex + t * ey
            s, uu, vv = _wetted(flow, px, py, z_bottom, top)
            if s <= 0.0:
                continue
            qrx = beta * uu - (wu - om * (py - yc))
            qry = 0.0 if one_d else beta * vv - (wv + om * (px - xc))
            q = qrx * ex + qry * ey
            if (side == 0 and q <= 0.0) or (side == 1 and q >= 0.0):
                continue
            df = fac * s * q * abs(q)
            lever = (px - xc) * ey - (py - yc) * ex
            pd += df
            td += lever * df
            slope = 2.0 * fac * s * abs(q)
            gain += slope
            gain_rot += slope * lever * lever
    # two bodies relax towards each other: the body (mass m) and, in two-way coupling, the
    # water it exchanges momentum with (inv_water = 1 / M, 0 in one-way coupling)
    a_t = 1.0 / (1.0 + 0.5 * gain * dt * (1.0 / mass + inv_water[i]))
    a_r = 1.0 / (1.0 + 0.5 * gain_rot * dt / bodies.inertia[i])
    dyn_x = a_t * pd * ex
    dyn_y = a_t * pd * ey
    if one_d:
        dynamic[i, 0] = dyn_x
        force[i, 0] = fx + dyn_x
        return
    dynamic[i, 0] = dyn_x
    dynamic[i, 1] = dyn_y
    force[i, 0] = fx + dyn_x
    force[i, 1] = fy + dyn_y
    out.torque[i] = tq + a_r * td


@njit(parallel=True, **COMPILE)
def force_kernel(flow, bodies, inv_water, law, asleep, out):
    """Fluid force and torque on every active body for a flow step ``law.dt`` (module doc).

    Parameters
    ----------
    flow : PaddedState
        The padded flow state (``ShallowWaterModel.padded``).
    bodies : BodyArrays
        The bodies (:func:`body_arrays`).
    inv_water : ndarray, shape (n,)
        Inverse exchange mass 1 / M (1/kg) of the water under each body
        (:func:`flotsim.coupling.spreading.footprint_water`); 0 in one-way coupling.
    law : ForceLaw
        Scalars of the force law.
    asleep : ndarray of bool, shape (n,)
        Sleeping bodies (:mod:`flotsim.coupling.sleep`), skipped: their outputs are already
        in ``out``.
    out : ForceOut
        Written: forces, torques, bed loads, grounding, immersion and depth of every body.
    """
    for i in prange(bodies.x.shape[0]):
        # the bundles go intact to a serial kernel
        _body_force(i, flow, bodies, inv_water, law, asleep, out)


force_kernel_serial = serial_twin(force_kernel, "force_kernel_serial")


#: bodies from which the parallel kernel pays for its thread start-up (below, one thread
#: is as fast and does not wait for a second thread on a busy machine)
PARALLEL_BODIES = 256


def body_height(state: BodyState) -> NDArray[np.float64]:
    """Vertical extent of each body (m), shape (n,): disc thickness, log 2R, box height."""
    d = state.dims
    return np.where(state.shape == SHAPE_DISC, d[:, 1],
                    np.where(state.shape == SHAPE_CYLINDER, 2.0 * d[:, 1], d[:, 2]))


def force_outputs(n: int) -> ForceOut:
    """New (uninitialised) output arrays of the force kernel for ``n`` bodies."""
    return ForceOut(force=np.empty((n, 2)), torque=np.empty(n), dynamic=np.empty((n, 2)),
                    bed_load=np.empty(n), grounded=np.empty(n, dtype=np.bool_),
                    immersion=np.empty(n), depth=np.empty(n))


def force_law(samples: int, water_density: float, gravity: float, beta: float,
              dynamic_coefficient: float, dt: float) -> ForceLaw:
    """The force kernel's scalars (:class:`~flotsim.coupling.bundles.ForceLaw`)."""
    return ForceLaw(int(samples), float(water_density), float(gravity), float(beta),
                    float(dynamic_coefficient), float(dt))


def fluid_forces(state: BodyState, flow: FlowArrays, *, water_density: float, gravity: float,
                 beta: float, dynamic_coefficient: float, dt: float, samples: int,
                 inv_water_mass: NDArray[np.float64] | None = None) -> FluidForces:
    """Fluid forces and bed loads of all bodies for a flow step of ``dt`` seconds.

    Parameters
    ----------
    state : BodyState
        The bodies (read only).
    flow : FlowArrays
        The flow (see :func:`flotsim.coupling.sampling.flow_arrays`).
    water_density, gravity : float
        kg/m^3, m/s^2.
    beta : float
        Surface-velocity factor of Eq. (5).
    dynamic_coefficient : float
        1 for Eq. (5), C_d / 2 for the drag law.
    dt : float
        Step (s) the force is held over (sets the step factor of the dynamic force; 0 gives
        the instantaneous force).
    samples : int
        Points per face (``debris_model.face_samples``).
    inv_water_mass : ndarray, shape (n,), optional
        1 / M (1/kg) of the water each body exchanges momentum with (two-way coupling): the
        step factor of the dynamic force then relaxes body and water towards each other.
        Omitted: 0 (the flow is not changed by the bodies).

    Returns
    -------
    FluidForces
    """
    n = state.n
    out = force_outputs(n)
    inv_water = np.zeros(n) if inv_water_mass is None else inv_water_mass
    law = force_law(samples, water_density, gravity, beta, dynamic_coefficient, dt)
    kernel = force_kernel if n >= PARALLEL_BODIES else force_kernel_serial
    kernel(flow, body_arrays(state), inv_water, law, np.zeros(n, dtype=np.bool_), out)
    return as_fluid_forces(out)


def as_fluid_forces(out: ForceOut) -> FluidForces:
    """The :class:`FluidForces` of the force kernel's outputs (the same arrays)."""
    return FluidForces(force=out.force, torque=out.torque, bed_load=out.bed_load,
                       grounded=out.grounded, immersion=out.immersion, depth=out.depth,
                       dynamic=out.dynamic)
