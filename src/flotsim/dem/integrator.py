"""Time integration of the bodies (Eq. 3 of the paper) with contact sub-stepping.

    m_i dw_i/dt = F_i^contact + F_i^fluid + F_i^bed,
    I_i domega_i/dt = T_i^contact + T_i^fluid + T_i^bed

is advanced by the symplectic (semi-implicit) Euler scheme: velocities first from the forces at
the current positions, then positions with the new velocities.  :func:`advance` covers a flow
time step dt with n = ceil(dt / dt_s) equal sub-steps, dt_s from
:func:`flotsim.dem.stable_substep`; the fluid force, torque and bed normal load are held
constant over dt.  The whole sub-step loop runs inside one compiled function (no Python per
sub-step).

**Bed friction.**  A body with bed normal load N > 0 (given by the coupling:
N = max(0, m g - F_buoyancy)) is grounded:

* at rest (u = v = 0 exactly) it stays exactly at rest while |F| <= mu_s N (F the sum of the
  horizontal contact and fluid forces);
* otherwise the kinetic friction impulse mu_k N dt opposes the trial velocity
  w* = w + dt F / m: w' = w* (1 - mu_k N dt / (m |w*|)), and w' = 0 when that would reverse it
  (the body stops exactly within the sub-step; it then needs |F| > mu_s N to start again).

Yaw is treated the same way with the torque mu N r_f, r_f = (2/3) sqrt(2 I / m) (a simple
model: the mean lever arm of a uniform pressure under a disc, 2R/3, generalised through the
radius of gyration).

**Open sides.**  A body whose centre crosses an open side is deactivated (``active`` False,
velocities zeroed) and reported with its exit time.

**Impacts.**  A contact event of a body with a wall or a structure lasts from the first sub-step
in which they touch to the last; it records the peak and the time integral (impulse) of the
total normal force the body exerts on that target (summed over its contact points).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit, prange
from numpy.typing import ArrayLike, NDArray

from flotsim.dem.contacts import (
    N_WALL_TARGETS,
    build_cell_list,
    contact_forces,
    contact_stiffness,
    stable_substep,
)
from flotsim.dem.obstacles import SIDE_NAMES, WALL_NAMES, Structures, Walls
from flotsim.dem.params import DemParams
from flotsim.dem.state import TARGET_SLOTS, BodyState
from flotsim.errors import BlowUpError

_STATUS_OK = 0
_STATUS_HISTORY_FULL = 1
_STATUS_TARGETS_FULL = 2
_STATUS_NONFINITE = 3


@dataclass(frozen=True, slots=True)
class ExitRecord:
    """A body that left the domain through an open side."""

    index: int
    name: str
    side: str
    time: float


@dataclass(frozen=True, slots=True)
class ImpactEvent:
    """One contact of a body with a wall or a structure, from first to last touching sub-step.

    Attributes
    ----------
    body : int
        Body index.
    body_name : str
    target : str
        Structure name, or ``"wall_west"``, ``"wall_east"``, ``"wall_south"``, ``"wall_north"``.
    t_start, t_end : float
        Start of the first and end of the last sub-step in contact (s).
    peak_force : float
        Peak normal force (N).
    impulse : float
        Time integral of the normal force (N s).
    """

    body: int
    body_name: str
    target: str
    t_start: float
    t_end: float
    peak_force: float
    impulse: float


@dataclass(eq=False)
class StepReport:
    """What happened during one call of :func:`advance`.

    Attributes
    ----------
    time : float
        Time at the end of the step (s).
    dt : float
        Step covered (s).
    substeps : int
        Number of DEM sub-steps.
    substep : float
        Sub-step length (s).
    stiffness : float
        Normal contact stiffness used (N/m).
    exits : list of ExitRecord
        Bodies that left the domain during the step.
    impacts : list of ImpactEvent
        Wall and structure contact events that ended during the step.
    structure_force : ndarray, shape (n_structures, 3)
        Mean over the step of (summed normal force N, force x, force y) exerted by the bodies
        ON each structure (N).
    structure_peak_normal : ndarray, shape (n_structures,)
        Largest per-sub-step summed normal force on each structure (N).
    wall_force : ndarray, shape (4, 3)
        Same as ``structure_force`` for the walls (west, east, south, north).
    wall_peak_normal : ndarray, shape (4,)
    max_overlap_ratio : float
        Largest contact overlap divided by the smaller capsule radius during the step.
    """

    time: float
    dt: float
    substeps: int
    substep: float
    stiffness: float
    exits: list[ExitRecord] = field(default_factory=list)
    impacts: list[ImpactEvent] = field(default_factory=list)
    structure_force: NDArray[np.float64] = field(default_factory=lambda: np.zeros((0, 3)))
    structure_peak_normal: NDArray[np.float64] = field(default_factory=lambda: np.zeros(0))
    wall_force: NDArray[np.float64] = field(default_factory=lambda: np.zeros((4, 3)))
    wall_peak_normal: NDArray[np.float64] = field(default_factory=lambda: np.zeros(4))
    max_overlap_ratio: float = 0.0


# ---------------------------------------------------------------------------------------------
# kernels
# ---------------------------------------------------------------------------------------------
@njit(cache=True, parallel=True)
def integrate_substep(
    x, y, heading, u, v, omega, mass, inertia, active,
    contact_force, contact_torque, fluid_force, fluid_torque, bed_load,
    mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t_end, exit_time, exit_side,
    overflow, max_overlap, x_ref, y_ref,
):  # fmt: skip
    """One semi-implicit Euler step of every active body, with Coulomb bed friction.

    The same parallel loop also checks the sub-step (one parallel region instead of two).

    Parameters
    ----------
    x, y, heading, u, v, omega : ndarray, shape (n,)
        Updated in place (m, rad, m/s, rad/s).
    mass, inertia : ndarray, shape (n,)
        kg, kg m^2.
    active : ndarray of bool, shape (n,)
        Updated in place (bodies leaving through an open side).
    contact_force, fluid_force : ndarray, shape (n, 2)
        N.
    contact_torque, fluid_torque : ndarray, shape (n,)
        N m.
    bed_load : ndarray, shape (n,)
        Bed normal load N >= 0 (N).
    mu_s, mu_k : float
        Static and kinetic bed friction coefficients.
    dt : float
        Sub-step (s).
    one_dimensional : bool
        Move along x only: y, v, heading and omega are left untouched (the y force and the
        torque are ignored, and bed friction sees the x velocity only).
    wall_pos : ndarray, shape (4,)
        x_min, x_max, y_min, y_max (m).
    wall_open : ndarray of bool, shape (4,)
        Open sides.
    t_end : float
        Time at the end of the sub-step (s), recorded as the exit time.
    exit_time, exit_side : ndarray, shape (n,)
        Written for bodies that leave.
    overflow, max_overlap : ndarray, shape (n,)
        Slot overflow flags and overlap ratios of :func:`flotsim.dem.contacts.contact_forces`.
    x_ref, y_ref : ndarray, shape (n,)
        Positions (m) at which the cell list was built.

    Returns
    -------
    n_hist, n_targ, n_bad : int
        Bodies whose history slots overflowed, whose target slots overflowed, and active
        bodies with a non-finite state after the step.
    d2 : float
        Largest squared displacement (m^2) of an active body since the cell list was built.
    mov : float
        Largest overlap ratio of the sub-step.
    """
    n_hist = 0
    n_targ = 0
    n_bad = 0
    d2 = 0.0
    mov = 0.0
    for i in prange(x.shape[0]):
        if overflow[i] == 1:
            n_hist += 1
        elif overflow[i] == 2:
            n_targ += 1
        mov = max(mov, max_overlap[i])
        if not active[i]:
            continue
        m = mass[i]
        fx = contact_force[i, 0] + fluid_force[i, 0]
        fy = contact_force[i, 1] + fluid_force[i, 1]
        tq = contact_torque[i] + fluid_torque[i]
        if one_dimensional:
            fy = 0.0
            tq = 0.0
        load = bed_load[i]
        ui = u[i]
        vi = v[i]
        if one_dimensional:
            vi = 0.0
        if load > 0.0:
            if ui == 0.0 and vi == 0.0 and math.sqrt(fx * fx + fy * fy) <= mu_s * load:
                pass  # static friction holds: stays exactly at rest
            else:
                ut = ui + dt * fx / m
                vt = vi + dt * fy / m
                speed = math.sqrt(ut * ut + vt * vt)
                dv = dt * mu_k * load / m
                if speed <= dv:
                    ui = 0.0
                    vi = 0.0
                else:
                    scale = 1.0 - dv / speed
                    ui = ut * scale
                    vi = vt * scale
        else:
            ui += dt * fx / m
            vi += dt * fy / m
        w = omega[i]
        if one_dimensional:
            w = 0.0
        else:
            inert = inertia[i]
            if load > 0.0:
                lever = (2.0 / 3.0) * math.sqrt(2.0 * inert / m)
                if not (w == 0.0 and abs(tq) <= mu_s * load * lever):
                    wt = w + dt * tq / inert
                    dw = dt * mu_k * load * lever / inert
                    if abs(wt) <= dw:
                        w = 0.0
                    else:
                        w = wt - math.copysign(dw, wt)
            else:
                w += dt * tq / inert
        u[i] = ui
        x[i] += dt * ui
        if not one_dimensional:
            v[i] = vi
            omega[i] = w
            y[i] += dt * vi
            heading[i] += dt * w
            if abs(heading[i]) > 2.0 * math.pi:
                heading[i] -= 2.0 * math.pi * np.round(heading[i] / (2.0 * math.pi))
        side = -1
        if wall_open[0] and x[i] < wall_pos[0]:
            side = 0
        elif wall_open[1] and x[i] > wall_pos[1]:
            side = 1
        elif wall_open[2] and y[i] < wall_pos[2]:
            side = 2
        elif wall_open[3] and y[i] > wall_pos[3]:
            side = 3
        if side >= 0:
            active[i] = False
            exit_side[i] = side
            exit_time[i] = t_end
            u[i] = 0.0
            v[i] = 0.0
            omega[i] = 0.0
        elif not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            n_bad += 1
        else:
            dx = x[i] - x_ref[i]
            dy = y[i] - y_ref[i]
            d2 = max(d2, dx * dx + dy * dy)
    return n_hist, n_targ, n_bad, d2, mov


@njit(cache=True)
def _first_bad(active, x, y, heading, u, v, omega, overflow):
    """(status, body) of the first body in error (serial; only called after an error)."""
    for i in range(x.shape[0]):
        if overflow[i] == 1:
            return _STATUS_HISTORY_FULL, i
        if overflow[i] == 2:
            return _STATUS_TARGETS_FULL, i
        if active[i] and not (
            math.isfinite(x[i]) and math.isfinite(y[i]) and math.isfinite(heading[i])
            and math.isfinite(u[i]) and math.isfinite(v[i]) and math.isfinite(omega[i])
        ):  # fmt: skip
            return _STATUS_NONFINITE, i
    return _STATUS_OK, -1


@njit(cache=True)
def _bookkeeping(
    touch_count, touch_target, touch_force,
    ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
    t0, dt, target_sum, target_peak, ev_buf, ev_n,
):  # fmt: skip
    """Serial pass after a sub-step: impact events and target force sums.

    Events of targets no longer touched are closed into ``ev_buf`` (rows: body, target,
    t_start, t_end, peak normal force, impulse; enlarged when full).  Returns (status, event
    buffer, events stored, offending body or -1).
    """
    n = touch_count.shape[0]
    t1 = t0 + dt
    n_targets = target_sum.shape[0]
    sub = np.zeros((n_targets, 3))
    for i in range(n):
        nt = touch_count[i]
        ne = ev_count[i]
        if nt == 0 and ne == 0:
            continue
        for q in range(nt):
            tg = touch_target[i, q]
            sub[tg, 0] += touch_force[i, q, 0]
            sub[tg, 1] += touch_force[i, q, 1]
            sub[tg, 2] += touch_force[i, q, 2]
        w = 0
        for k in range(ne):
            tg = ev_target[i, k]
            found = -1
            for q in range(nt):
                if touch_target[i, q] == tg:
                    found = q
            if found < 0:
                if ev_n >= ev_buf.shape[0]:
                    grown = np.empty((2 * ev_buf.shape[0] + 16, 6))
                    grown[:ev_n] = ev_buf[:ev_n]
                    ev_buf = grown
                ev_buf[ev_n, 0] = i
                ev_buf[ev_n, 1] = tg
                ev_buf[ev_n, 2] = ev_start[i, k]
                ev_buf[ev_n, 3] = ev_last[i, k]
                ev_buf[ev_n, 4] = ev_peak[i, k]
                ev_buf[ev_n, 5] = ev_impulse[i, k]
                ev_n += 1
            else:
                fn = touch_force[i, found, 0]
                ev_target[i, w] = tg
                ev_start[i, w] = ev_start[i, k]
                ev_last[i, w] = t1
                ev_peak[i, w] = max(ev_peak[i, k], fn)
                ev_impulse[i, w] = ev_impulse[i, k] + fn * dt
                w += 1
        n_kept = w
        for q in range(nt):
            tg = touch_target[i, q]
            known = False
            for k in range(n_kept):
                if ev_target[i, k] == tg:
                    known = True
            if not known:
                if w >= ev_target.shape[1]:
                    return _STATUS_TARGETS_FULL, ev_buf, ev_n, i
                fn = touch_force[i, q, 0]
                ev_target[i, w] = tg
                ev_start[i, w] = t0
                ev_last[i, w] = t1
                ev_peak[i, w] = fn
                ev_impulse[i, w] = fn * dt
                w += 1
        ev_count[i] = w
    for tg in range(n_targets):
        target_sum[tg, 0] += sub[tg, 0] * dt
        target_sum[tg, 1] += sub[tg, 1] * dt
        target_sum[tg, 2] += sub[tg, 2] * dt
        target_peak[tg] = max(target_peak[tg], sub[tg, 0])
    return _STATUS_OK, ev_buf, ev_n, -1


@njit(cache=True)
def _run_substeps(
    n_sub, dt, t_start,
    x, y, heading, u, v, omega, mass, inertia, radius, half_length, axis_offset, active,
    fluid_force, fluid_torque, bed_load, one_dimensional,
    wall_pos, wall_closed, wall_open,
    edge_a, edge_b, edge_normal, edge_structure, edge_prev,
    eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
    k_n, k_t, zeta, mu, mu_s, mu_k, cell_size,
    h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
    ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
    exit_time, exit_side, target_sum, target_peak, ev_buf,
):  # fmt: skip
    """Run ``n_sub`` sub-steps; returns (status, sub-steps done, offending body, history
    arrays now current, event buffer, events stored, largest overlap ratio).

    The cell list is built with cells of ``cell_size`` (the largest centre distance of two
    touching capsules) plus a skin of 5 % and kept while no body has moved by more than half
    the skin since it was built: then every pair within reach still lies in neighbouring
    cells, so the contacts found are exactly those of a rebuild every sub-step.
    """
    n = x.shape[0]
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    touch_count = np.zeros(n, dtype=np.int64)
    touch_target = np.zeros((n, ev_target.shape[1]), dtype=np.int64)
    touch_force = np.zeros((n, ev_target.shape[1], 3))
    max_ov = np.zeros(n)
    overflow = np.zeros(n, dtype=np.int64)
    axis_x = np.zeros(n)
    axis_y = np.zeros(n)
    inv_mass = 1.0 / mass
    x_ref = x.copy()
    y_ref = y.copy()
    ev_n = 0
    mov_all = 0.0
    max_cells = max(4 * n, 1024)
    skin = 0.05 * cell_size
    rebuild_d2 = (0.5 * skin) ** 2
    start, bodies, body_cell, gx0, gy0, h, nx, ny = build_cell_list(
        x, y, active, cell_size + skin, max_cells
    )
    for k in range(n_sub):
        t0 = t_start + k * dt
        contact_forces(
            x, y, heading, u, v, omega, inv_mass, radius, half_length, axis_offset, active,
            start, bodies, body_cell, nx, ny,
            wall_pos, wall_closed,
            edge_a, edge_b, edge_normal, edge_structure, edge_prev,
            eg_x0, eg_y0, eg_h, eg_nx, eg_ny, eg_start, eg_edges,
            k_n, k_t, zeta, mu, dt,
            h_count, h_partner, h_disp, h2_count, h2_partner, h2_disp,
            force, torque, touch_count, touch_target, touch_force, max_ov, overflow,
            axis_x, axis_y,
        )  # fmt: skip
        n_hist, n_targ, n_bad, d2, mov = integrate_substep(
            x, y, heading, u, v, omega, mass, inertia, active,
            force, torque, fluid_force, fluid_torque, bed_load,
            mu_s, mu_k, dt, one_dimensional, wall_pos, wall_open, t0 + dt, exit_time, exit_side,
            overflow, max_ov, x_ref, y_ref,
        )  # fmt: skip
        h_count, h2_count = h2_count, h_count
        h_partner, h2_partner = h2_partner, h_partner
        h_disp, h2_disp = h2_disp, h_disp
        mov_all = max(mov_all, mov)
        if n_hist + n_targ + n_bad > 0:
            status, bad = _first_bad(active, x, y, heading, u, v, omega, overflow)
            return status, k, bad, h_count, h_partner, h_disp, ev_buf, ev_n, mov_all
        status, ev_buf, ev_n, bad = _bookkeeping(
            touch_count, touch_target, touch_force,
            ev_count, ev_target, ev_start, ev_last, ev_peak, ev_impulse,
            t0, dt, target_sum, target_peak, ev_buf, ev_n,
        )  # fmt: skip
        if status != _STATUS_OK:
            return status, k, bad, h_count, h_partner, h_disp, ev_buf, ev_n, mov_all
        if d2 > rebuild_d2 and k + 1 < n_sub:
            start, bodies, body_cell, gx0, gy0, h, nx, ny = build_cell_list(
                x, y, active, cell_size + skin, max_cells
            )
            x_ref[:] = x
            y_ref[:] = y
    return _STATUS_OK, n_sub, -1, h_count, h_partner, h_disp, ev_buf, ev_n, mov_all


# ---------------------------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------------------------
def _vector(a: ArrayLike | None, n: int, cols: int | None, name: str) -> NDArray[np.float64]:
    shape = (n,) if cols is None else (n, cols)
    if a is None:
        return np.zeros(shape)
    out = np.ascontiguousarray(np.broadcast_to(np.asarray(a, dtype=np.float64), shape))
    if not np.all(np.isfinite(out)):
        raise BlowUpError(f"non-finite {name} passed to the DEM")
    return out


def advance(
    state: BodyState,
    params: DemParams,
    fluid_force: ArrayLike | None,
    fluid_torque: ArrayLike | None,
    bed_normal_load: ArrayLike | None,
    dt: float,
    walls: Walls | None = None,
    structures: Structures | None = None,
    *,
    one_dimensional: bool = False,
) -> StepReport:
    """Advance the bodies by ``dt`` under constant fluid forces, with contact sub-steps.

    Parameters
    ----------
    state : BodyState
        Updated in place (positions, velocities, activity, contact history, time).
    params : DemParams
    fluid_force : array_like, shape (n, 2), or None
        Horizontal fluid force on each body (N), held constant over dt (None: zero).
    fluid_torque : array_like, shape (n,), or None
        Fluid yaw torque (N m).
    bed_normal_load : array_like, shape (n,), or None
        Normal load on the bed N_i = max(0, m g - F_buoyancy) >= 0 (N); N > 0 makes body i
        grounded with Coulomb bed friction.  None: all floating.
    dt : float
        Step (s) > 0, covered by ceil(dt / :func:`stable_substep`) equal sub-steps.
    walls : Walls, optional
        Domain rectangle with solid or open sides (None: unbounded).
    structures : Structures, optional
        Polygonal obstacles.
    one_dimensional : bool
        Bodies move along x only: y, v, heading and omega are not changed (zero v and omega
        are expected in a 1D case); contacts still act along x.

    Returns
    -------
    StepReport

    Raises
    ------
    flotsim.errors.BlowUpError
        On non-finite values or when a body has more simultaneous contacts than
        ``params.contact_slots`` (or touches more than 8 walls/structures at once).
    """
    if not (dt > 0.0 and math.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    n = state.n
    state.ensure_history(params.contact_slots)
    ff = _vector(fluid_force, n, 2, "fluid force")
    tf = _vector(fluid_torque, n, None, "fluid torque")
    bed = _vector(bed_normal_load, n, None, "bed normal load")
    if np.any(bed < 0.0):
        raise ValueError("bed_normal_load must be >= 0")
    k_n = contact_stiffness(state, params)
    dt_stable = stable_substep(state, params, k_n)
    n_sub = 1 if not math.isfinite(dt_stable) else max(1, math.ceil(dt / dt_stable - 1e-9))
    dt_sub = dt / n_sub
    extent = state.half_length + state.radius
    cell_size = 2.0 * float(np.max(extent[state.active])) if np.any(state.active) else 1.0
    if walls is not None:
        wall_pos = walls.position
        wall_closed = walls.closed
    else:
        wall_pos = np.zeros(4)
        wall_closed = np.zeros(4, dtype=np.bool_)
    wall_open = ~wall_closed if walls is not None else np.zeros(4, dtype=np.bool_)
    if structures is None:
        structures = Structures.from_polygons([])
    grid = structures.edge_grid(float(np.max(extent)) if n else 1.0)
    n_targets = N_WALL_TARGETS + structures.n
    target_sum = np.zeros((n_targets, 3))
    target_peak = np.zeros(n_targets)
    was_active = state.active.copy()
    h2 = (
        np.zeros_like(state.hist_count),
        np.empty_like(state.hist_partner),
        np.empty_like(state.hist_disp),
    )
    status, done, bad, hc, hp, hd, ev_buf, ev_n, mov = _run_substeps(
        n_sub, dt_sub, float(state.time),
        state.x, state.y, state.heading, state.u, state.v, state.omega, state.mass,
        state.inertia, state.radius, state.half_length, state.axis_offset, state.active,
        ff, tf, bed, bool(one_dimensional),
        wall_pos, wall_closed, wall_open,
        structures.edge_start, structures.edge_end, structures.edge_normal,
        structures.edge_structure, structures.edge_prev,
        grid.x0, grid.y0, grid.cell_size, grid.nx, grid.ny, grid.cell_start, grid.cell_edges,
        k_n, params.tangential_stiffness_ratio * k_n, params.damping_ratio, params.friction,
        params.bed_friction, params.kinetic_bed, cell_size,
        state.hist_count, state.hist_partner, state.hist_disp, *h2,
        state.event_count, state.event_target, state.event_start, state.event_last,
        state.event_peak, state.event_impulse,
        state.exit_time, state.exit_side, target_sum, target_peak, np.empty((16, 6)),
    )  # fmt: skip
    state.hist_count, state.hist_partner, state.hist_disp = hc, hp, hd
    state.time = float(state.time) + (dt if status == _STATUS_OK else (done + 1) * dt_sub)
    if status != _STATUS_OK:
        name = state.names[bad] if 0 <= bad < n else "?"
        if status == _STATUS_HISTORY_FULL:
            msg = (
                f"body {name!r} has more than {params.contact_slots} simultaneous contacts "
                "(raise DemParams.contact_slots)"
            )
        elif status == _STATUS_TARGETS_FULL:
            msg = f"body {name!r} touches more than {TARGET_SLOTS} walls/structures at once"
        else:
            msg = f"non-finite position or velocity of body {name!r} in the DEM"
        raise BlowUpError(msg, time=state.time)
    target_names = list(WALL_NAMES) + list(structures.names)
    impacts = [
        ImpactEvent(
            body=int(r[0]),
            body_name=state.names[int(r[0])],
            target=target_names[int(r[1])],
            t_start=float(r[2]),
            t_end=float(r[3]),
            peak_force=float(r[4]),
            impulse=float(r[5]),
        )
        for r in ev_buf[:ev_n]
    ]
    left = np.flatnonzero(was_active & ~state.active)
    exits = [
        ExitRecord(
            index=int(i),
            name=state.names[i],
            side=SIDE_NAMES[int(state.exit_side[i])],
            time=float(state.exit_time[i]),
        )
        for i in left
    ]
    mean = target_sum / dt
    return StepReport(
        time=state.time,
        dt=dt,
        substeps=n_sub,
        substep=dt_sub,
        stiffness=k_n,
        exits=exits,
        impacts=impacts,
        structure_force=mean[N_WALL_TARGETS:],
        structure_peak_normal=target_peak[N_WALL_TARGETS:],
        wall_force=mean[:N_WALL_TARGETS],
        wall_peak_normal=target_peak[:N_WALL_TARGETS],
        max_overlap_ratio=float(mov),
    )


def open_impacts(state: BodyState, structures: Structures | None = None) -> list[ImpactEvent]:
    """Wall/structure contact events still in progress (e.g. to close them at the end of a run).

    ``t_end`` is the end of the last sub-step in contact so far.
    """
    names = list(WALL_NAMES) + (list(structures.names) if structures is not None else [])
    out = []
    for i in np.flatnonzero(state.event_count > 0):
        for k in range(int(state.event_count[i])):
            tg = int(state.event_target[i, k])
            out.append(
                ImpactEvent(
                    body=int(i),
                    body_name=state.names[i],
                    target=names[tg] if tg < len(names) else f"structure{tg - N_WALL_TARGETS}",
                    t_start=float(state.event_start[i, k]),
                    t_end=float(state.event_last[i, k]),
                    peak_force=float(state.event_peak[i, k]),
                    impulse=float(state.event_impulse[i, k]),
                )
            )
    return out
