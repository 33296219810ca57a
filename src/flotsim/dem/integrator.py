"""Time integration of the bodies (Eq. 3 of the paper) with contact sub-stepping.

    m_i dw_i/dt = F_i^contact + F_i^fluid + F_i^bed,
    I_i domega_i/dt = T_i^contact + T_i^fluid + T_i^bed

is advanced by the symplectic (semi-implicit) Euler scheme: velocities first from the forces at
the current positions, then positions with the new velocities.  :func:`advance` covers a flow
time step dt with n = ceil(dt / dt_s) equal sub-steps, dt_s from
:func:`flotsim.dem.stable_substep`; the fluid force, torque and bed normal load are held
constant over dt.  The whole sub-step loop runs inside one compiled function
(:func:`flotsim.dem.kernels.run_substeps`, no Python per sub-step); with fewer than
:data:`SERIAL_BELOW` active bodies its serial twin runs (no parallel region at all).  The
result does not depend on the number of threads, nor on which of the two runs.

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

**Impacts.**  See :mod:`flotsim.dem.events`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from flotsim.dem.contacts import body_stiffness, contact_mass, contact_stiffness, stable_substep
from flotsim.dem.events import ExitRecord, ImpactEvent, StepReport, open_impacts
from flotsim.dem.kernels import (
    N_WALL_TARGETS,
    Capsules,
    ContactLaw,
    EdgeGrid,
    Events,
    History,
    Loads,
    Obstacles,
    StateArrays,
    Status,
    SubSteps,
    cluster_groups,
    contact_clusters,
    run_clusters,
    run_substeps,
    run_substeps_serial,
    travel_bound,
)
from flotsim.dem.obstacles import SIDE_NAMES, WALL_NAMES, Structures, Walls
from flotsim.dem.params import DemParams
from flotsim.dem.state import TARGET_SLOTS, BodyState
from flotsim.dem.workspace import workspace_for
from flotsim.errors import BlowUpError

__all__ = ["CLUSTER_ATTEMPTS", "SERIAL_BELOW", "TRAVEL_SAFETY", "ExitRecord", "ImpactEvent",
           "StepReport", "advance", "open_impacts", "substep_kernel"]

#: below this many active bodies the sub-steps run in the serial twin of the kernels: a
#: parallel region costs more than the work it shares out, and much more when the cores are
#: busy with other processes.
SERIAL_BELOW = 2000

#: factor of the travel bound of the contact clusters (as :mod:`flotsim.coupling.guard`'s)
TRAVEL_SAFETY = 2.0

#: tries of the per-cluster sub-steps in one step (each with the bounds of the members that
#: moved further widened) before the step sub-steps every body
CLUSTER_ATTEMPTS = 3


def _vector(a: ArrayLike | None, n: int, cols: int | None, name: str) -> NDArray[np.float64]:
    shape = (n,) if cols is None else (n, cols)
    if a is None:
        return np.zeros(shape)
    # a fresh writable copy: read-only views would compile another specialisation of the kernels
    out = np.array(np.broadcast_to(np.asarray(a, dtype=np.float64), shape), order="C")
    if not np.all(np.isfinite(out)):
        raise BlowUpError(f"non-finite {name} passed to the DEM")
    return out


_STATE_ARRAYS = {
    **dict.fromkeys(
        ("x", "y", "heading", "u", "v", "omega", "mass", "inertia", "radius", "half_length",
         "axis_offset", "exit_time", "contact_stiffness", "hist_disp", "event_start",
         "event_last", "event_peak", "event_impulse"),
        np.float64,
    ),
    **dict.fromkeys(
        ("exit_side", "hist_count", "hist_partner", "event_count", "event_target"), np.int64
    ),
    "active": np.bool_,
}  # fmt: skip


def _normalise_state(state: BodyState) -> None:
    """Replace state arrays that are strided, read-only or of another dtype by C-ordered
    writable copies, so the compiled kernels always see the same types (one cached build)."""
    for name, dtype in _STATE_ARRAYS.items():
        a = getattr(state, name)
        if not (
            isinstance(a, np.ndarray)
            and a.dtype == dtype
            and a.flags.c_contiguous
            and a.flags.writeable
        ):
            setattr(state, name, np.array(a, dtype=dtype, order="C"))


def _state_arrays(state: BodyState) -> StateArrays:
    return StateArrays(state.x, state.y, state.heading, state.u, state.v, state.omega,
                       state.mass, state.inertia, state.radius, state.half_length,
                       state.axis_offset, state.active, state.exit_time, state.exit_side,
                       state.contact_stiffness)


def _obstacles(walls: Walls | None, structures: Structures, reach: float) -> tuple:
    """The :class:`Obstacles` and :class:`EdgeGrid` bundles of the walls and structures."""
    if walls is not None:
        wall_pos, wall_closed = walls.position, walls.closed
        wall_open = ~wall_closed
    else:
        wall_pos = np.zeros(4)
        wall_closed = np.zeros(4, dtype=np.bool_)
        wall_open = np.zeros(4, dtype=np.bool_)
    grid = structures.edge_grid(reach)
    obstacles = Obstacles(wall_pos, wall_closed, wall_open, structures.edge_start,
                          structures.edge_end, structures.edge_normal, structures.edge_structure,
                          structures.edge_prev, structures.edge_level, grid.cell_start,
                          grid.cell_edges)
    edge_grid = EdgeGrid(float(grid.x0), float(grid.y0), float(grid.cell_size), int(grid.nx),
                         int(grid.ny))
    return obstacles, edge_grid


def _blow_up(state: BodyState, params: DemParams, status: Status, bad: int) -> BlowUpError:
    name = state.names[bad] if 0 <= bad < state.n else "?"
    if status == Status.HISTORY_FULL:
        msg = (f"body {name!r} has more than {params.contact_slots} simultaneous contacts "
               "(raise DemParams.contact_slots)")
    elif status == Status.TARGETS_FULL:
        msg = f"body {name!r} touches more than {TARGET_SLOTS} walls/structures at once"
    else:
        msg = f"non-finite position or velocity of body {name!r} in the DEM"
    return BlowUpError(msg, time=state.time)


def _impacts(state: BodyState, structures: Structures, ev_buf: NDArray, ev_n: int,
             k_body: NDArray) -> list:
    target_names = list(WALL_NAMES) + list(structures.names)
    return [
        ImpactEvent(body=int(r[0]), body_name=state.names[int(r[0])],
                    target=target_names[int(r[1])], t_start=float(r[2]), t_end=float(r[3]),
                    peak_force=float(r[4]), impulse=float(r[5]),
                    stiffness=float(k_body[int(r[0])]))
        for r in ev_buf[:ev_n]
    ]  # fmt: skip


def _exits(state: BodyState, was_active: NDArray[np.bool_]) -> list[ExitRecord]:
    return [
        ExitRecord(index=int(i), name=state.names[i], side=SIDE_NAMES[int(state.exit_side[i])],
                   time=float(state.exit_time[i]))
        for i in np.flatnonzero(was_active & ~state.active)
    ]  # fmt: skip


def substep_kernel(state: BodyState):
    """The compiled sub-step kernel :func:`advance` calls for ``state``: the parallel one
    from :data:`SERIAL_BELOW` active bodies, else its serial twin."""
    return run_substeps if np.count_nonzero(state.active) >= SERIAL_BELOW else run_substeps_serial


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
    clusters: bool = False,
    body_top: ArrayLike | None = None,
    frozen: NDArray[np.bool_] | None = None,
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
    clusters : bool
        Sub-step only the contact clusters, each group of clusters with the sub-steps of its
        own stiffest oscillator, and step every other body once (see the module docstring).
        False: every body takes ceil(dt / :func:`stable_substep`) sub-steps.
    body_top : array_like, shape (n,), optional
        Level of each body's top (m): the edges of a structure with a level
        (:attr:`Structures.level`, a bridge deck's soffit) act only on bodies whose top
        reaches it.  None: 0 for every body.
    frozen : ndarray of bool, shape (n,), optional
        Bodies held still through the step (a frozen jam, :mod:`flotsim.coupling.freeze`):
        they keep their state and contact history, are neither sub-stepped nor stepped,
        and set no sub-step, unless an awake body may touch them in the step (they share a
        contact cluster with it), which wakes them.  Updated in place: False for the bodies
        woken.  Only with ``clusters``; when the step falls back to sub-stepping every body
        (or without ``clusters``) every frozen body wakes.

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
    _normalise_state(state)
    loads = Loads(_vector(fluid_force, n, 2, "fluid force"),
                  _vector(fluid_torque, n, None, "fluid torque"),
                  _vector(bed_normal_load, n, None, "bed normal load"),
                  _vector(body_top, n, None, "body top"))  # fmt: skip
    if np.any(loads.bed < 0.0):
        raise ValueError("bed_normal_load must be >= 0")
    k_n = contact_stiffness(state, params)
    dt_stable = stable_substep(state, params, k_n)
    n_sub = 1 if not math.isfinite(dt_stable) else max(1, math.ceil(dt / dt_stable - 1e-9))
    dt_sub = dt / n_sub
    extent = state.half_length + state.radius
    cell_size = 2.0 * float(np.max(extent[state.active])) if np.any(state.active) else 1.0
    if structures is None:
        structures = Structures.from_polygons([])
    obstacles, edge_grid = _obstacles(walls, structures, float(np.max(extent)) if n else 1.0)
    law = ContactLaw(float(k_n), float(params.tangential_stiffness_ratio * k_n),
                     float(params.damping_ratio), float(params.friction),
                     float(params.bed_friction), float(params.kinetic_bed), float(dt_sub))
    n_targets = N_WALL_TARGETS + structures.n
    events = Events(state.event_count, state.event_target, state.event_start, state.event_last,
                    state.event_peak, state.event_impulse, np.zeros((n_targets, 3)),
                    np.zeros(n_targets))  # fmt: skip
    history = History(state.hist_count, state.hist_partner, state.hist_disp)
    was_active = state.active.copy()
    if clusters and n:
        report = _step_by_clusters(state, params, loads, dt, k_n, walls, structures, obstacles,
                                   edge_grid, law, history, events, one_dimensional,
                                   was_active, frozen)  # fmt: skip
        if report is not None:
            return report
    if frozen is not None:
        frozen[:] = False  # every body is sub-stepped: the frozen ones wake
    ws = workspace_for(state)
    kernel = substep_kernel(state)
    status, done, bad, current, ev_buf, ev_n, mov = kernel(
        SubSteps(int(n_sub), float(state.time), float(cell_size), bool(one_dimensional),
                 bool(np.any(state.contact_stiffness > 0.0))),
        _state_arrays(state), loads, obstacles, edge_grid, law, history, events,
        np.empty((16, 6)), ws.bodies, ws.work, ws.alt,
    )  # fmt: skip
    if np.shares_memory(current.partner, ws.alt.spare_partner):
        ws.keep_spare(history)  # odd number of sub-steps: the spare now holds the history
    state.hist_count, state.hist_partner, state.hist_disp = current
    status = Status(status)
    state.time = float(state.time) + (dt if status == Status.OK else (done + 1) * dt_sub)
    if status != Status.OK:
        raise _blow_up(state, params, status, bad)
    impacts = (_impacts(state, structures, ev_buf, ev_n, body_stiffness(state, params, k_n))
               if ev_n else [])
    return _report(state, dt, n_sub, dt_sub, k_n, was_active, impacts, events, mov,
                   body_substeps=n_sub * int(np.count_nonzero(was_active)),
                   contact_bodies=int(np.count_nonzero(was_active)),
                   clusters=1 if np.any(was_active) else 0,
                   cluster_tries=CLUSTER_ATTEMPTS + 1 if clusters else 0)


def _report(state: BodyState, dt: float, n_sub: int, dt_sub: float, k_n: float,
            was_active: np.ndarray, impacts: list, events: Events, mov: float,
            **counts: int) -> StepReport:
    """The :class:`StepReport` of a step: the mean obstacle forces over ``dt`` and their peaks
    from ``events``, the exits, and the sub-step ``counts`` of the step's path."""
    mean = events.target_sum / dt
    return StepReport(
        time=state.time,
        dt=dt,
        substeps=n_sub,
        substep=dt_sub,
        stiffness=k_n,
        exits=_exits(state, was_active),
        impacts=impacts,
        structure_force=mean[N_WALL_TARGETS:],
        structure_peak_normal=events.target_peak[N_WALL_TARGETS:],
        wall_force=mean[:N_WALL_TARGETS],
        wall_peak_normal=events.target_peak[:N_WALL_TARGETS],
        max_overlap_ratio=float(mov),
        **counts,
    )


def _hold_frozen(label: NDArray[np.int64], frozen: NDArray[np.bool_],
                 active: NDArray[np.bool_]) -> int:
    """Wake the ``frozen`` bodies (in place) whose contact cluster (``label``) holds an awake
    body, and take the others out of the clusters (label -1); the clusters left out."""
    clustered = label >= 0
    awake = clustered & active & ~frozen
    reached = np.zeros(label.shape[0] + 1, dtype=np.bool_)
    reached[label[awake]] = True
    frozen &= ~reached[np.where(clustered, label, -1)]  # label -1: slot n, never reached
    held = frozen & clustered
    n_out = int(np.unique(label[held]).size)
    label[held] = -1
    return n_out


def _step_by_clusters(state, params, loads, dt, k_n, walls, structures, obstacles, edge_grid,
                      law, history, events, one_dimensional, was_active,
                      frozen=None) -> StepReport | None:
    """The step of :func:`advance` sub-stepped per contact cluster, or None when the members
    of the clusters outran their travel bounds in :data:`CLUSTER_ATTEMPTS` tries (the state
    is then unchanged).  ``frozen`` bodies stay out of the clusters and of the free step
    (inactive for them), except those a cluster joins to an awake body (woken, in place)."""
    reach = state.half_length + state.radius
    caps = Capsules(state.x, state.y, reach, state.heading, state.half_length, state.radius,
                    state.axis_offset, state.active)  # fmt: skip
    move = travel_bound(state.u, state.v, state.omega, loads.force, state.mass, reach,
                        state.active, float(dt), TRAVEL_SAFETY)  # fmt: skip
    margin = 0.05 * float(np.min(state.radius))
    if walls is not None:
        wall_pos, wall_closed = walls.position, walls.closed
    else:
        wall_pos, wall_closed = np.zeros(4), np.zeros(4, dtype=np.bool_)
    own = bool(np.any(state.contact_stiffness > 0.0))
    q = contact_mass(state)
    if own:
        q = q / body_stiffness(state, params, k_n)
    label = np.empty(state.n, dtype=np.int64)
    sub = SubSteps(0, float(state.time), 1.0, bool(one_dimensional), own)
    arrays = _state_arrays(state)
    tries = 0
    while True:
        tries += 1
        n_clusters, n_members = contact_clusters(caps, move, wall_pos, wall_closed,
                                                 structures.boxes, margin, state.hist_count,
                                                 state.hist_partner, state.event_count,
                                                 label)  # fmt: skip
        still = None
        if frozen is not None and frozen.any():
            n_clusters -= _hold_frozen(label, frozen, state.active)
            still = frozen & state.active
            n_members -= int(np.count_nonzero(still))
            state.active[still] = False  # held still: out of the groups and the free step
        members, group_start, group_n = cluster_groups(
            label, q, own, float(k_n), 2.0 * math.pi / params.steps_per_period, float(dt)
        )
        try:
            status, bad, t_fail, n_over, travel, ev_buf, ev_n, mov, body_substeps = (
                run_clusters(sub, arrays, loads, obstacles, edge_grid, law, history, events,
                             label, members, group_start, group_n, move, margin,
                             SERIAL_BELOW, float(dt)))  # fmt: skip
        finally:
            if still is not None:
                state.active[still] = True
        status = Status(status)
        if status != Status.OK:
            state.time = float(t_fail)
            raise _blow_up(state, params, status, bad)
        if n_over == 0:
            break
        if tries == CLUSTER_ATTEMPTS:
            return None
        move = np.maximum(move, 2.0 * travel)
    state.time = float(state.time) + dt
    n_sub = int(group_n.max()) if group_n.size else 1
    impacts = []
    if ev_n:
        rows = ev_buf[:ev_n]
        rows = rows[np.lexsort((rows[:, 0], rows[:, 3]))]  # by end, then body: as one loop
        impacts = _impacts(state, structures, rows, ev_n, body_stiffness(state, params, k_n))
    return _report(state, dt, n_sub, dt / n_sub, k_n, was_active, impacts, events, mov,
                   body_substeps=int(body_substeps), contact_bodies=int(n_members),
                   clusters=int(n_clusters), cluster_tries=tries)
