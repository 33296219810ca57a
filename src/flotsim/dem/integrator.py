"""Time integration of the bodies (Eq. 3 of the paper) with contact sub-stepping.

    m_i dw_i/dt = F_i^contact + F_i^fluid + F_i^bed,
    I_i domega_i/dt = T_i^contact + T_i^fluid + T_i^bed

is advanced by the symplectic (semi-implicit) Euler scheme: velocities first from the forces at
the current positions, then positions with the new velocities.  :func:`advance` covers a flow
time step dt with n = ceil(dt / dt_s) equal sub-steps, dt_s from
:func:`flotsim.dem.stable_substep`; the fluid force, torque and bed normal load are held
constant over dt.  The whole sub-step loop runs inside one compiled function (no Python per
sub-step); with fewer than :data:`SERIAL_BELOW` active bodies it runs on one thread.  The
result does not depend on the number of threads.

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

import numba
import numpy as np
from numpy.typing import ArrayLike, NDArray

from flotsim.dem.contacts import contact_stiffness, stable_substep
from flotsim.dem.kernels import (  # noqa: F401  (integrate_substep re-exported)
    N_BODY_ROWS,
    N_WALL_TARGETS,
    STATUS_HISTORY_FULL,
    STATUS_OK,
    STATUS_TARGETS_FULL,
    integrate_substep,
    run_substeps,
)
from flotsim.dem.obstacles import SIDE_NAMES, WALL_NAMES, Structures, Walls
from flotsim.dem.params import DemParams
from flotsim.dem.state import TARGET_SLOTS, BodyState
from flotsim.errors import BlowUpError

#: below this many active bodies the sub-steps run on one thread: a parallel region costs more
#: than the work it shares out, and much more when the cores are busy with other processes.
SERIAL_BELOW = 2000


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
# public entry point
# ---------------------------------------------------------------------------------------------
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
         "axis_offset", "exit_time", "hist_disp", "event_start", "event_last", "event_peak",
         "event_impulse"),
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


def _scratch(state: BodyState) -> tuple[tuple, tuple]:
    """Work arrays of :func:`flotsim.dem.kernels.run_substeps`, kept in ``state.scratch``.

    Returns the spare contact history (count, partner, displacement) and the per-body scratch
    arrays; reallocated only when the number of bodies or history slots changes.
    """
    n, slots = state.n, state.hist_partner.shape[1]
    key = (n, slots, TARGET_SLOTS)
    if state.scratch.get("key") != key:
        state.scratch.clear()
        state.scratch["key"] = key
        state.scratch["h2"] = (
            np.zeros(n, dtype=np.int64),
            np.zeros((n, slots), dtype=np.int64),
            np.zeros((n, slots, 2)),
        )
        state.scratch["work"] = (
            np.zeros((n, 2)),  # force
            np.zeros(n),  # torque
            np.zeros(n, dtype=np.int64),  # touch_count
            np.zeros((n, TARGET_SLOTS), dtype=np.int64),  # touch_target
            np.zeros((n, TARGET_SLOTS, 3)),  # touch_force
            np.zeros(n),  # max overlap
            np.zeros(n, dtype=np.int64),  # overflow
            np.zeros(n),  # axis_x
            np.zeros(n),  # axis_y
            np.zeros(n),  # x_ref
            np.zeros(n),  # y_ref
            np.zeros((N_BODY_ROWS, n)),  # bodies in cell order: float fields
            np.zeros(n, dtype=np.bool_),  # ... active
            np.zeros((n, 2)),  # ... fluid force
            np.zeros(n, dtype=np.int64),  # ... exit side
            np.zeros(n, dtype=np.int64),  # body at each position
            np.zeros(n, dtype=np.int64),  # position of each body
            # touch_* and overflow of the next sub-step (they alternate)
            np.zeros(n, dtype=np.int64),
            np.zeros((n, TARGET_SLOTS), dtype=np.int64),
            np.zeros((n, TARGET_SLOTS, 3)),
            np.zeros(n, dtype=np.int64),
        )
    h2 = state.scratch["h2"]
    if h2[1] is state.hist_partner:  # the history and its spare swap every sub-step
        raise AssertionError("contact history aliases its spare")
    return h2, state.scratch["work"]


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
    _normalise_state(state)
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
    h2, scratch = _scratch(state)
    threads = numba.get_num_threads()
    if threads > 1 and int(np.count_nonzero(state.active)) < SERIAL_BELOW:
        numba.set_num_threads(1)
    try:
        result = run_substeps(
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
            *scratch,
        )  # fmt: skip
    finally:
        if numba.get_num_threads() != threads:
            numba.set_num_threads(threads)
    status, done, bad, hc, hp, hd, ev_buf, ev_n, mov = result
    if hp is h2[1]:  # odd number of sub-steps: the spare now holds the history
        state.scratch["h2"] = (state.hist_count, state.hist_partner, state.hist_disp)
    state.hist_count, state.hist_partner, state.hist_disp = hc, hp, hd
    state.time = float(state.time) + (dt if status == STATUS_OK else (done + 1) * dt_sub)
    if status != STATUS_OK:
        name = state.names[bad] if 0 <= bad < n else "?"
        if status == STATUS_HISTORY_FULL:
            msg = (
                f"body {name!r} has more than {params.contact_slots} simultaneous contacts "
                "(raise DemParams.contact_slots)"
            )
        elif status == STATUS_TARGETS_FULL:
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
