"""The coupled flow + debris model: one stepping interface over the two models.

**Exchange order of one step** ``time_step(dt)`` (the only place it is written down):

1. *sample and force*: the fluid force, torque and bed load of every body are computed from
   the flow at the start of the step and the bodies' current state
   (:func:`flotsim.coupling.forces.fluid_forces`, Eqs. 4-6);
2. *counter-force*: in two-way mode the opposite of each force is written as the momentum
   source ``S_p`` on the wet cells under the body (:mod:`flotsim.coupling.spreading`,
   Eq. 7), replacing the previous step's;
3. *flow step*: the shallow-water model advances by ``dt`` with that source;
4. *DEM step*: the bodies advance by ``dt`` under the same (constant) forces: the contact
   clusters of the step (bodies that may touch, :mod:`flotsim.coupling.guard`) with contact
   sub-steps, each group of clusters as many as its own stiffest contact needs, the other
   bodies in one step; impacts and bodies leaving through open sides are recorded.

Both models see the same forces over the same interval, so the momentum the flow loses in a
step equals the fluid impulse the bodies receive, to round-off (``impulse_to_flow`` and
``impulse_to_bodies`` after each step; the test suite checks it).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numba import get_num_threads
from numpy.typing import NDArray

from flotsim.compiling import CompilePart
from flotsim.coupling.body_pass import body_pass, body_pass_serial
from flotsim.coupling.bridges import body_tops, obstacle_structures
from flotsim.coupling.bundles import Entries, body_arrays
from flotsim.coupling.exchange import limit_exchange
from flotsim.coupling.forces import (
    FluidForces,
    as_fluid_forces,
    body_height,
    fluid_forces,
    force_law,
    force_outputs,
)
from flotsim.coupling.ledger import LEDGER_TERMS, MomentumLedger
from flotsim.coupling.spreading import (
    PARALLEL_BODIES,
    clear_sources,
    clear_sources_serial,
    drying_shares,
    drying_shares_serial,
    footprint_counts,
    spread_counter_forces,
)
from flotsim.dem import (
    SHAPE_NAMES,
    BodyState,
    DemParams,
    ExitRecord,
    ImpactEvent,
    StepReport,
    Structures,
    Walls,
    advance,
    contact_stiffness,
    footprint_size,
    open_impacts,
)
from flotsim.errors import BlowUpError, UserError
from flotsim.model import BodyModel

if TYPE_CHECKING:
    from flotsim.grid import Grid
    from flotsim.swe.model import ShallowWaterModel, StepStats

__all__ = ["CoupledModel", "CouplingParams", "walls_of"]

_QUALNAME = "flotsim.coupling.model.CoupledModel"


@dataclass(frozen=True, slots=True)
class CouplingParams:
    """Parameters of the flow-body coupling (``[debris_model]`` of the case file).

    Parameters
    ----------
    beta : float
        Surface-velocity factor of Eq. (5) (the body sees ``beta u``).
    force_model : {"pressure", "drag"}
        Dynamic pressure ``rho (beta u - w)^2`` on the exposed face (Eqs. 5-6), or the drag law
        ``C_d rho |u_r| u_r A / 2``.
    drag_coefficient : float
        C_d of the drag law.
    two_way : bool
        Give the counter-force back to the flow (False: one-way, the flow ignores the bodies).
    face_samples : int
        Sample points per face.
    body_courant : float
        Largest fraction of a cell a body may cross in one step (limits the time step).
    adaptive_substeps : bool
        Sub-step only the bodies of the step's contact clusters, each group of clusters with
        its own sub-step, and the others once (``flotsim.dem.advance(..., clusters=True)``,
        :mod:`flotsim.coupling.guard`); False sub-steps every body in every step.
    sleep_speed : float
        Speed (m/s) below which a body at rest in still water sleeps: the exchange skips it,
        which changes its velocity by at most this much per step
        (:mod:`flotsim.coupling.sleep`; bodies over dry ground sleep exactly whatever it
        is; 0: only those and bodies in exactly still water).
    jam_holders : tuple of int
        The obstacles (indices into the model's structures) whose jams freeze while held
        (:mod:`flotsim.coupling.freeze`: a rack's bars, a bridge's piers and deck); empty:
        no jam freezes.
    """

    beta: float = 1.0
    force_model: str = "pressure"
    drag_coefficient: float = 1.2
    two_way: bool = True
    face_samples: int = 5
    body_courant: float = 0.5
    adaptive_substeps: bool = True
    sleep_speed: float = 1e-9
    jam_holders: tuple[int, ...] = ()

    def __post_init__(self) -> None:
        if self.force_model not in ("pressure", "drag"):
            raise UserError(f"debris_model.force_model must be 'pressure' or 'drag', got "
                            f"{self.force_model!r}", "debris_model.force_model")
        if not (self.beta > 0 and self.drag_coefficient > 0 and self.face_samples >= 1
                and self.body_courant > 0):
            raise UserError("debris_model: beta, drag_coefficient, face_samples must be "
                            "positive")
        if not self.sleep_speed >= 0.0:
            raise UserError(f"debris_model.sleep_speed must be >= 0 m/s, got "
                            f"{self.sleep_speed!r}", "debris_model.sleep_speed")

    @property
    def dynamic_coefficient(self) -> float:
        """Factor c of the dynamic pressure c rho q^2: 1 (Eq. 5) or C_d / 2 (drag law)."""
        return 1.0 if self.force_model == "pressure" else 0.5 * self.drag_coefficient


def walls_of(flow: ShallowWaterModel) -> Walls:
    """DEM walls of a flow domain: solid where the flow has a wall, open elsewhere."""
    g = flow.grid
    kind = {s: ("wall" if flow.boundaries[s].type == "wall" else "open")
            for s in ("west", "east", "south", "north")}
    return Walls(g.x0, g.x1, g.y0, g.y1, **kind)


class CoupledModel(MomentumLedger, BodyModel):
    """Shallow-water flow and rigid floating bodies, two-way coupled.

    Implements :class:`flotsim.model.BodyModel`: the stepping interface of the run loop
    (``time``, ``steps``, ``max_time_step(cfl)``, ``time_step(dt)``), the public handle
    ``flow`` on the shallow-water model, and what the body outputs of :mod:`flotsim.outputs`
    read (``body_names``, ``body_static()``, ``body_fields()``,
    ``structure_contact_forces()``, ``bodies``, ``diagnostics()``, ``pending_impacts``) and
    ``summary()``.  See the module docstring for the exchange order.

    Parameters
    ----------
    flow : ShallowWaterModel
        The flow, with its initial state set.
    bodies : BodyState
        The bodies (updated in place by the steps).
    dem_params : DemParams, optional
        Contact and bed-friction parameters (default: :class:`DemParams` with the flow's
        gravity and water density).
    params : CouplingParams, optional
        Coupling parameters.
    walls : Walls, optional
        Domain sides for the bodies (default :func:`walls_of` the flow).
    structures : Structures, optional
        Obstacles for the bodies (default: the flow's structures).
    """

    def __init__(self, flow: ShallowWaterModel, bodies: BodyState,
                 dem_params: DemParams | None = None, params: CouplingParams | None = None,
                 walls: Walls | None = None, structures: Structures | None = None):
        p = flow.parameters
        self.flow = flow
        self.bodies = bodies
        self.params = params or CouplingParams()
        self.dem_params = dem_params or DemParams(gravity=p.gravity,
                                                  water_density=p.water_density)
        self.walls = walls if walls is not None else walls_of(flow)
        if structures is None:  # the flow's structures, then its bridge decks
            structures = obstacle_structures(flow)
        self.structures = structures
        self.one_dimensional = bool(flow.grid.one_dimensional)
        self._fa = flow.padded
        g = flow.grid
        self._cell = float(g.dx if self.one_dimensional else min(g.dx, g.dy))
        self._h_wet = max(100.0 * p.dry_depth, 1e-4)
        self._counts = footprint_counts(bodies.shape, bodies.dims,
                                        np.ones(bodies.n, dtype=np.bool_), self._cell, 16)
        capacity = 4 * int(np.sum(self._counts[:, 0] * self._counts[:, 1])) + 1
        self._touched = np.zeros(capacity, dtype=np.int64)
        self._share = np.zeros(capacity)
        self._start = np.zeros(bodies.n + 1, dtype=np.int64)
        self._count = np.zeros(bodies.n, dtype=np.int64)
        self._water = np.zeros((bodies.n, 3))
        self._cell_weight = np.zeros(self._fa.eta.size)
        self._entries = Entries(self._touched, self._share, self._start, self._count,
                                self._water, self._cell_weight)
        self._asleep = np.zeros(bodies.n, dtype=np.bool_)
        self._inv_water = np.zeros(bodies.n)
        #: the sleep speed the pass uses (m/s; negative: no body sleeps)
        self._sleep_speed = float(self.params.sleep_speed)
        self._lost_share = np.zeros(bodies.n)
        self._removed = np.zeros(2)
        self._n_touched = 0
        self.sleeping_body_steps = 0
        #: the frozen jams (None: no structure holds jams, or no cluster sub-steps)
        self._freezer = self._jam_freezer()
        if self.one_dimensional:
            bodies.v[:] = 0.0
            bodies.omega[:] = 0.0
        bodies.time = flow.time
        # diagnostics
        self.last_forces: FluidForces | None = None
        self.last_report: StepReport | None = None
        self.impulse_to_flow = np.zeros(2)  # N s, last step (received by the flow)
        self.impulse_to_bodies = np.zeros(2)  # N s, last step (fluid part)
        #: the momentum ledger of the run, N s (see :meth:`momentum_ledger`)
        self.ledger = {key: np.zeros(2) for key in LEDGER_TERMS}
        if flow.decks is not None:
            self.ledger["impulse_on_bridges"] = np.zeros(2)
        self.limited_body_steps = 0
        self.exits: list[ExitRecord] = []
        self.pending_impacts: list[ImpactEvent] = []
        self.n_impacts = 0
        self.max_overlap_ratio = 0.0
        self.dem_substeps = 0
        self.contact_steps = 0
        self.max_substeps = 0
        self._diag_key: tuple | None = None
        self._diag: FluidForces | None = None
        #: wall-clock seconds spent in each part of the steps so far
        self.phase_seconds = {"forces": 0.0, "counter_forces": 0.0, "flow": 0.0, "dem": 0.0}

    def _jam_freezer(self):
        """The :class:`flotsim.coupling.freeze.JamFreezer` of the ``jam_holders``, or None."""
        held = [k for k in self.params.jam_holders if 0 <= k < self.structures.n]
        if not held or not self.params.adaptive_substeps:
            return None
        from flotsim.coupling.freeze import JamFreezer

        holding = np.zeros(self.structures.n, dtype=np.bool_)
        holding[held] = True
        return JamFreezer(self.bodies.n, holding, self.structures, self.walls)

    # ------------------------------------------------------------------ clock
    @property
    def time(self) -> float:
        """Simulated time (s), shared by the flow and the bodies."""
        return self.flow.time

    @time.setter
    def time(self, value: float) -> None:
        self.flow.time = float(value)
        self.bodies.time = float(value)

    @property
    def steps(self) -> int:
        """Steps taken."""
        return self.flow.steps

    @property
    def grid(self) -> Grid:
        """The flow grid."""
        return self.flow.grid

    @property
    def default_cfl(self) -> float:
        """The flow's default Courant number (the body Courant limit applies on top)."""
        return self.flow.default_cfl

    # ------------------------------------------------------------------ stepping
    def max_time_step(self, cfl: float) -> float:
        """Largest step (s): the flow's CFL step, limited so that no body crosses more than
        ``params.body_courant`` of a cell."""
        dt = self.flow.max_time_step(cfl)
        b = self.bodies
        if np.any(b.active):
            speed = float(np.max(np.hypot(b.u, b.v)[b.active]))
            if speed > 0.0:
                dt = min(dt, self.params.body_courant * self._cell / speed)
        return dt

    def fluid_forces(self, dt: float,
                     inv_water_mass: NDArray[np.float64] | None = None) -> FluidForces:
        """Fluid forces on the bodies from the current state, for a step of ``dt`` s (before
        the bound of :mod:`flotsim.coupling.exchange`; ``inv_water_mass`` as in
        :func:`flotsim.coupling.forces.fluid_forces`); no body sleeps."""
        p = self.flow.parameters
        return fluid_forces(self.bodies, self._fa, water_density=p.water_density,
                            gravity=p.gravity, beta=self.params.beta,
                            dynamic_coefficient=self.params.dynamic_coefficient, dt=dt,
                            samples=self.params.face_samples, inv_water_mass=inv_water_mass)

    def _exchange_pass(self, dt: float) -> FluidForces:
        """The pass over the bodies of :mod:`flotsim.coupling.body_pass`: which sleep, the
        water under the others' footprints, and every body's fluid force for a step of
        ``dt`` s (before the bound of :mod:`flotsim.coupling.exchange`)."""
        b = self.bodies
        p = self.flow.parameters
        out = force_outputs(b.n)
        law = force_law(self.params.face_samples, p.water_density, p.gravity,
                        self.params.beta, self.params.dynamic_coefficient, dt)
        self._n_touched = self._pass_kernel()(self._fa, body_arrays(b), self._counts, self._h_wet,
                                 self._entries, self._sleep_speed, law, self.params.two_way,
                                 self._inv_water, self._asleep, out, get_num_threads())
        return as_fluid_forces(out)

    def _clear_sources(self) -> None:
        """Zero the momentum source where the previous step wrote it."""
        if not self.params.two_way or self._n_touched == 0:
            return
        kernel = clear_sources if self.bodies.n >= PARALLEL_BODIES else clear_sources_serial
        kernel(self._fa, self._entries)

    def _write_sources(self, force: NDArray[np.float64]) -> None:
        """Write the counter-forces of ``force`` (N, shape (n, 2)) as the momentum source."""
        if not self.params.two_way:
            return
        spread_counter_forces(force, self.bodies.active, self._entries,
                              self.flow.parameters.water_density, self._fa)

    def _block_culverts(self) -> None:
        """The culverts' inlet areas the bodies block now (:mod:`flotsim.coupling.jams`),
        for the flow step to come."""
        from flotsim.coupling.jams import culvert_blockage

        culverts = self.flow.culverts
        culverts.body_blocked[:] = culvert_blockage(self.bodies, culverts, self._cell)

    def _body_tops(self, forces: FluidForces) -> NDArray[np.float64]:
        """Level of each body's top (m), for the obstacles with a level (bridge decks):
        :func:`flotsim.coupling.bridges.body_tops`."""
        return body_tops(self.flow, self.bodies, forces)

    def _drying_shares(self) -> None:
        """Each body's share of its counter-force that fell on cells the flow step dried,
        into ``_lost_share``."""
        b = self.bodies
        dry = drying_shares if b.n >= PARALLEL_BODIES else drying_shares_serial
        dry(self._fa, b.active, self._entries, self._lost_share)

    def compile_parts(self) -> list[CompilePart]:
        """Two groups of kernels to compile ahead, each in its own process
        (:mod:`flotsim.compiling`): the flow's step, and the debris' (forces, exchange,
        counter-forces, contacts and sub-steps)."""
        return [*self.flow.compile_parts(),
                CompilePart("debris", (self._pass_kernel(),), self._compile_debris)]

    def _pass_kernel(self):
        """The kernel of :mod:`flotsim.coupling.body_pass` this model's steps call."""
        return body_pass if self.bodies.n >= PARALLEL_BODIES else body_pass_serial

    def _compile_debris(self) -> None:
        """One coupled step with the flow held still, to compile the debris' kernels (in a
        child process: the change is discarded)."""
        from flotsim.swe.model import StepStats

        flow = self.flow
        flow.time_step = lambda dt: StepStats(dt=dt, outflow_volume=0.0, clipped_volume=0.0)
        flow.max_time_step = lambda cfl: 1e-3
        self.time_step(self.max_time_step(self.default_cfl))

    def time_step(self, dt: float) -> StepStats:
        """Advance flow and bodies by ``dt`` seconds (see the module docstring for the order).

        Returns
        -------
        flotsim.swe.model.StepStats
            The flow step's figures.
        """
        b = self.bodies
        two_way = self.params.two_way
        clock = time.perf_counter
        t0 = clock()
        self._clear_sources()  # before the entries of this step overwrite the last ones
        forces = self._exchange_pass(dt)
        self.sleeping_body_steps += int(np.count_nonzero(self._asleep))
        limited = limit_exchange(forces.force, forces.torque, body_arrays(b), self._water, dt,
                                 self.one_dimensional, two_way, self._removed)
        self.last_forces = forces
        t1 = clock()
        self._write_sources(forces.force)
        if self.flow.culverts is not None:
            self._block_culverts()
        t2 = clock()
        try:
            stats = self.flow.time_step(dt)
        except BlowUpError as exc:
            if exc.where is None:
                raise
            raise BlowUpError(f"{exc}; {self._nearest_body(*exc.where)}", time=exc.time,
                              where=exc.where) from None
        t3 = clock()
        dried = np.zeros(2)
        if two_way:
            self._drying_shares()
            if np.any(self._lost_share > 0.0):
                cut = forces.force * self._lost_share[:, None]
                dried = cut[b.active].sum(axis=0) * dt
                forces.force -= cut
        t3b = clock()
        was_active = b.active.copy()
        p_before = self._body_momenta()
        tops = self._body_tops(forces) if self.structures.has_levels else None
        freezer = self._freezer
        still = None if freezer is None else freezer.before_step(forces.force,
                                                                 forces.bed_load)
        report = advance(b, self.dem_params, forces.force, forces.torque, forces.bed_load, dt,
                         self.walls, self.structures, one_dimensional=self.one_dimensional,
                         clusters=self.params.adaptive_substeps, body_top=tops, frozen=still)
        if freezer is not None:
            freezer.after_step(b, still, forces.force, forces.bed_load, report, dt)
        b.time = self.flow.time
        t4 = clock()
        ph = self.phase_seconds
        ph["forces"] += t1 - t0
        ph["counter_forces"] += (t2 - t1) + (t3b - t3)  # spreading, and the drying shares
        ph["flow"] += t3 - t2
        ph["dem"] += t4 - t3b
        self.last_report = report
        self._book(forces, was_active, p_before, report, dt, dried, limited)
        self.exits.extend(report.exits)
        self.pending_impacts.extend(report.impacts)
        self.n_impacts += len(report.impacts)
        self.max_overlap_ratio = max(self.max_overlap_ratio, report.max_overlap_ratio)
        self.dem_substeps += report.substeps
        self.max_substeps = max(self.max_substeps, report.substeps)
        if report.contact_bodies:
            self.contact_steps += 1
        return stats

    def _nearest_body(self, x: float, y: float) -> str:
        """The active body nearest to ``(x, y)`` (m) and its state, in words."""
        b = self.bodies
        if not np.any(b.active):
            return "no body in the domain"
        d = np.where(b.active, np.hypot(b.x - x, 0.0 if self.one_dimensional else b.y - y),
                     np.inf)
        i = int(np.argmin(d))
        state = "grounded" if (self.last_forces is not None
                               and self.last_forces.grounded[i]) else "afloat"
        return (f"nearest body {b.names[i]!r} ({state}, speed {math.hypot(b.u[i], b.v[i]):.3g} "
                f"m/s) at x = {b.x[i]:.4g} m, y = {b.y[i]:.4g} m, {d[i]:.3g} m from it")

    def instability_site(self) -> str:
        """Where the flow is least stable and the body nearest to it, in words."""
        x, y, _, _ = self.flow.fastest_cell()
        return f"{self.flow.instability_site()}; {self._nearest_body(x, y)}"

    # ------------------------------------------------------------------ checkpoints
    def checkpoint_state(self) -> dict[str, Any]:
        """The model's state for :mod:`flotsim.io.checkpoint` (its attributes)."""
        from flotsim.io.checkpoint import STATIC_ATTRIBUTES, attribute_state

        return attribute_state(self, STATIC_ATTRIBUTES[_QUALNAME])

    def restore_state(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`checkpoint_state`.  A checkpoint written before the entries
        had per-body slots (no ``_count``, ``sleeping_body_steps``) restores too: its
        counter-forces are cleared with the flow's source arrays, which the next step writes
        afresh; the structure boxes and reaches it holds are no longer the model's."""
        from flotsim.io.checkpoint import STATIC_ATTRIBUTES, restore_attributes

        state = dict(state)
        for gone in ("_boxes", "_reach"):  # the DEM's contact guard keeps these now
            state.pop(gone, None)
        state.setdefault("_freezer", self._freezer)  # written before jams froze
        legacy = "_count" not in state
        if legacy:
            state.setdefault("_count", np.zeros_like(self._count))
            state.setdefault("sleeping_body_steps", 0)
        restore_attributes(self, state, STATIC_ATTRIBUTES[_QUALNAME])
        if legacy:
            self._fa.source_x[...] = 0.0
            self._fa.source_y[...] = 0.0
            self._count[:] = 0
            self._n_touched = 0

    # ------------------------------------------------------------------ outputs
    def diagnostics(self) -> FluidForces:
        """Forces, grounding and immersion of the bodies in the current state (cached)."""
        key = (self.flow.steps, self.flow.time)
        if self._diag is None or self._diag_key != key:
            self._diag = self.fluid_forces(0.0)
            self._diag_key = key
        return self._diag

    @property
    def body_names(self) -> list[str]:
        """Names of the bodies."""
        return list(self.bodies.names)

    def body_static(self) -> dict[str, NDArray]:
        """Static body data for ``fields.nc``: shape name, footprint length and width (m),
        height (m), mass (kg), each shape (n,)."""
        b = self.bodies
        length, width = footprint_size(b.shape, b.dims)
        return {"shape": np.array([SHAPE_NAMES[int(c)] for c in b.shape]),
                "length": length, "width": width, "height": body_height(b), "mass": b.mass}

    def body_fields(self) -> dict[str, NDArray[np.float64]]:
        """Body state for ``fields.nc``, each shape (n,): x, y (m), heading (rad), u, v (m/s),
        omega (rad/s), draft (immersed height, m), grounded (0/1); NaN once a body has left."""
        b = self.bodies
        d = self.diagnostics()
        gone = ~b.active
        out = {"x": b.x.copy(), "y": b.y.copy(), "heading": b.heading.copy(), "u": b.u.copy(),
               "v": b.v.copy(), "omega": b.omega.copy(), "draft": d.immersion.copy(),
               "grounded": d.grounded.astype(np.float64)}
        for arr in out.values():
            arr[gone] = np.nan
        return out

    def structure_contact_forces(self) -> NDArray[np.float64]:
        """Force of the bodies on each structure (N), shape (n_structures, 2): the mean over
        the last step of the contact forces (zeros before the first step)."""
        if self.last_report is None or self.last_report.structure_force.shape[0] == 0:
            return np.zeros((self.structures.n, 2))
        return np.array(self.last_report.structure_force[:, 1:3])

    def open_impacts(self) -> list[ImpactEvent]:
        """The wall and structure contact events still in progress, with their stiffness."""
        return open_impacts(self.bodies, self.structures,
                            contact_stiffness(self.bodies, self.dem_params))

    def stiffness_summary(self) -> dict[str, Any]:
        """Which contact stiffness the peak forces rest on: the global value (N/m, given or
        automatic) and the range of the bodies' own ``contact_stiffness``."""
        b = self.bodies
        own = b.contact_stiffness[b.contact_stiffness > 0.0]
        return {"global_N_per_m": contact_stiffness(b, self.dem_params),
                "global_source": ("debris_model.stiffness" if self.dem_params.stiffness
                                  is not None else "automatic (from the bodies' masses)"),
                "bodies_with_own": int(own.size),
                "own_min_N_per_m": float(own.min()) if own.size else None,
                "own_max_N_per_m": float(own.max()) if own.size else None}

    def summary(self) -> dict[str, Any]:
        """Figures of the bodies for ``summary.json``."""
        b = self.bodies
        ledger = self.momentum_ledger()
        return {
            "bodies": b.n,
            "bodies_in_domain": int(b.active.sum()),
            "bodies_removed": [{"body": e.name, "side": e.side, "time": e.time}
                               for e in self.exits],
            "debris_impacts": self.n_impacts + len(open_impacts(b, self.structures)),
            "debris_contact_stiffness": self.stiffness_summary(),
            "max_overlap_ratio": self.max_overlap_ratio,
            "dem_substeps": self.dem_substeps,
            "dem_contact_steps": self.contact_steps,
            "dem_max_substeps_per_step": self.max_substeps,
            "debris_sleeping_body_steps": self.sleeping_body_steps,
            **({} if self._freezer is None else self._freezer.summary()),
            "debris_two_way": self.params.two_way,
            "debris_force_model": self.params.force_model,
            "debris_impulse_to_flow": ledger["impulse_received_by_flow"],
            "debris_unbalanced_impulse": ledger["exchange_residual"],
            "debris_relative_momentum_imbalance": ledger["relative_exchange_residual"],
            "debris_momentum_ledger": ledger,
            "debris_phase_seconds": dict(self.phase_seconds),
        }
