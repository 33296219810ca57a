"""The coupled flow + debris model: one stepping interface over the two models.

**Exchange order of one step** ``time_step(dt)`` (the only place it is written down):

1. *sample and force*: the fluid force, torque and bed load of every body are computed from
   the flow at the start of the step and the bodies' current state
   (:func:`flotsim.coupling.forces.fluid_forces`, Eqs. 4-6);
2. *counter-force*: in two-way mode the opposite of each force is written as the momentum
   source ``S_p`` on the wet cells under the body (:mod:`flotsim.coupling.spreading`,
   Eq. 7), replacing the previous step's;
3. *flow step*: the shallow-water model advances by ``dt`` with that source;
4. *DEM step*: the bodies advance by ``dt`` under the same (constant) forces, with contact
   sub-steps when a contact is possible in the step (:mod:`flotsim.coupling.guard`) and one
   sub-step otherwise; impacts and bodies leaving through open sides are recorded.

Both models see the same forces over the same interval, so the momentum the flow loses in a
step equals the fluid impulse the bodies receive, to round-off (``impulse_to_flow`` and
``impulse_to_bodies`` after each step; the test suite checks it).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from flotsim.coupling.forces import FluidForces, body_height, fluid_forces
from flotsim.coupling.guard import contacts_possible, travel_bound
from flotsim.coupling.sampling import flow_arrays
from flotsim.coupling.spreading import clear_sources, footprint_counts, spread_counter_forces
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
    footprint_size,
    open_impacts,
)
from flotsim.errors import CaseError, UserError

if TYPE_CHECKING:
    from flotsim.case.load import Case
    from flotsim.grid import Grid
    from flotsim.swe.model import ShallowWaterModel, StepStats

__all__ = ["CoupledModel", "CouplingParams", "build_coupled_model", "walls_of"]

DEBRIS_HEADER = ["time", "body", "x", "y", "heading", "u", "v", "omega", "draft", "grounded"]
IMPACT_HEADER = ["time", "body", "target", "normal_force", "impulse"]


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
        Run a step as one DEM sub-step when no contact is possible in it (see
        :mod:`flotsim.coupling.guard`); False always uses the DEM's contact sub-steps.
    """

    beta: float = 1.0
    force_model: str = "pressure"
    drag_coefficient: float = 1.2
    two_way: bool = True
    face_samples: int = 5
    body_courant: float = 0.5
    adaptive_substeps: bool = True

    def __post_init__(self) -> None:
        if self.force_model not in ("pressure", "drag"):
            raise UserError(f"debris_model.force_model must be 'pressure' or 'drag', got "
                            f"{self.force_model!r}", "debris_model.force_model")
        if not (self.beta > 0 and self.drag_coefficient > 0 and self.face_samples >= 1
                and self.body_courant > 0):
            raise UserError("debris_model: beta, drag_coefficient, face_samples must be "
                            "positive")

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


def _structure_boxes(structures: Structures) -> NDArray[np.float64]:
    boxes = np.zeros((structures.n, 4))
    for s in range(structures.n):
        sel = structures.edge_structure == s
        pts = np.concatenate([structures.edge_start[sel], structures.edge_end[sel]])
        boxes[s] = (pts[:, 0].min(), pts[:, 0].max(), pts[:, 1].min(), pts[:, 1].max())
    return boxes


class CoupledModel:
    """Shallow-water flow and rigid floating bodies, two-way coupled.

    Offers the stepping interface of the run loop (``time``, ``steps``,
    ``max_time_step(cfl)``, ``time_step(dt)``, ``flow``) and the body outputs
    (``body_names``, ``body_static()``, ``body_fields()``, ``structure_contact_forces()``,
    ``outputs()``, ``summary()``).  See the module docstring for the exchange order.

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
        self._free_params = dataclasses.replace(self.dem_params, steps_per_period=1e-12)
        self.walls = walls if walls is not None else walls_of(flow)
        if structures is None:
            structures = Structures.from_polygons([s.polygon for s in flow.structures],
                                                  [s.name for s in flow.structures])
        self.structures = structures
        self.one_dimensional = bool(flow.grid.one_dimensional)
        self._fa = flow_arrays(flow)
        g = flow.grid
        self._cell = float(g.dx if self.one_dimensional else min(g.dx, g.dy))
        self._h_wet = max(100.0 * p.dry_depth, 1e-4)
        self._boxes = _structure_boxes(structures)
        self._reach = np.ascontiguousarray(bodies.half_length + bodies.radius)
        self._counts = footprint_counts(bodies.shape, bodies.dims,
                                        np.ones(bodies.n, dtype=np.bool_), self._cell, 16)
        self._touched = np.zeros(4 * int(np.sum(self._counts[:, 0] * self._counts[:, 1])) + 1,
                                 dtype=np.int64)
        self._n_touched = 0
        if self.one_dimensional:
            bodies.v[:] = 0.0
            bodies.omega[:] = 0.0
        bodies.time = flow.time
        # diagnostics
        self.last_forces: FluidForces | None = None
        self.last_report: StepReport | None = None
        self.impulse_to_flow = np.zeros(2)  # N s, last step
        self.impulse_to_bodies = np.zeros(2)  # N s, last step (fluid part)
        self.total_impulse_to_flow = np.zeros(2)
        self.unbalanced_impulse = np.zeros(2)  # N s that found no wet cell (two-way)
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

    def fluid_forces(self, dt: float) -> FluidForces:
        """Fluid forces on the bodies from the current state, for a step of ``dt`` s."""
        p = self.flow.parameters
        return fluid_forces(self.bodies, self._fa, water_density=p.water_density,
                            gravity=p.gravity, beta=self.params.beta,
                            dynamic_coefficient=self.params.dynamic_coefficient, dt=dt,
                            samples=self.params.face_samples)

    def _write_sources(self, force: NDArray[np.float64]) -> NDArray[np.float64]:
        """Replace the momentum source by the counter-forces; returns the force (N) spread."""
        fa = self._fa
        clear_sources(fa.source_x, fa.source_y, self._touched, self._n_touched)
        self._n_touched = 0
        if not self.params.two_way:
            return np.zeros(2)
        b = self.bodies
        n_t, lost_x, lost_y = spread_counter_forces(
            fa.eta, fa.z, fa.kind, fa.x0, fa.y0, fa.dx, fa.dy, fa.nx, fa.ny,
            fa.one_dimensional, self._h_wet, b.shape, b.dims, b.x, b.y, b.heading, b.active,
            force, self._counts, self.flow.parameters.water_density, fa.source_x, fa.source_y,
            self._touched)
        self._n_touched = int(n_t)
        total = force[b.active].sum(axis=0)
        lost = np.array([lost_x, lost_y])
        if self.one_dimensional:
            total[1] = 0.0
        return total - lost

    def _dem_params_for(self, forces: FluidForces, dt: float) -> DemParams:
        if not self.params.adaptive_substeps:
            return self.dem_params
        b = self.bodies
        move = travel_bound(b.u, b.v, b.omega, forces.force, b.mass, self._reach, b.active,
                            dt, 2.0)
        margin = 0.05 * float(np.min(b.radius)) if b.n else 0.0
        if contacts_possible(b.x, b.y, self._reach, move, b.active, self.walls.position,
                             self.walls.closed, self._boxes, margin, b.heading,
                             b.half_length, b.radius, b.axis_offset):
            return self.dem_params
        return self._free_params

    def time_step(self, dt: float) -> StepStats:
        """Advance flow and bodies by ``dt`` seconds (see the module docstring for the order).

        Returns
        -------
        flotsim.swe.model.StepStats
            The flow step's figures.
        """
        b = self.bodies
        clock = time.perf_counter
        t0 = clock()
        forces = self.fluid_forces(dt)
        self.last_forces = forces
        t1 = clock()
        spread = self._write_sources(forces.force)
        t2 = clock()
        stats = self.flow.time_step(dt)
        t3 = clock()
        was_active = b.active.copy()
        params = self._dem_params_for(forces, dt)
        report = advance(b, params, forces.force, forces.torque, forces.bed_load, dt,
                         self.walls, self.structures, one_dimensional=self.one_dimensional)
        b.time = self.flow.time
        t4 = clock()
        ph = self.phase_seconds
        ph["forces"] += t1 - t0
        ph["counter_forces"] += t2 - t1
        ph["flow"] += t3 - t2
        ph["dem"] += t4 - t3
        self.last_report = report
        gained = forces.force[was_active].sum(axis=0) * dt
        if self.one_dimensional:
            gained[1] = 0.0
        self.impulse_to_bodies = gained
        self.impulse_to_flow = -spread * dt
        self.total_impulse_to_flow += self.impulse_to_flow
        if self.params.two_way:
            self.unbalanced_impulse += gained + self.impulse_to_flow
        self.exits.extend(report.exits)
        self.pending_impacts.extend(report.impacts)
        self.n_impacts += len(report.impacts)
        self.max_overlap_ratio = max(self.max_overlap_ratio, report.max_overlap_ratio)
        self.dem_substeps += report.substeps
        self.max_substeps = max(self.max_substeps, report.substeps)
        if params is self.dem_params:
            self.contact_steps += 1
        return stats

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

    def outputs(self, out_dir: str | Path, gauge_interval: float) -> list:
        """Scheduled outputs of the bodies: ``debris.csv`` and ``impacts.csv``."""
        out_dir = Path(out_dir)
        return [DebrisOutput(out_dir / "debris.csv", gauge_interval),
                ImpactOutput(out_dir / "impacts.csv", self, gauge_interval)]

    def summary(self) -> dict[str, Any]:
        """Figures of the bodies for ``summary.json``."""
        b = self.bodies
        scale = float(np.abs(self.total_impulse_to_flow).sum())
        return {
            "bodies": b.n,
            "bodies_in_domain": int(b.active.sum()),
            "bodies_removed": [{"body": e.name, "side": e.side, "time": e.time}
                               for e in self.exits],
            "debris_impacts": self.n_impacts + len(open_impacts(b, self.structures)),
            "max_overlap_ratio": self.max_overlap_ratio,
            "dem_substeps": self.dem_substeps,
            "dem_contact_steps": self.contact_steps,
            "dem_max_substeps_per_step": self.max_substeps,
            "debris_two_way": self.params.two_way,
            "debris_force_model": self.params.force_model,
            "debris_impulse_to_flow": self.total_impulse_to_flow.tolist(),
            "debris_unbalanced_impulse": self.unbalanced_impulse.tolist(),
            "debris_relative_momentum_imbalance": (
                float(np.abs(self.unbalanced_impulse).sum()) / scale if scale > 0 else 0.0),
            "debris_phase_seconds": dict(self.phase_seconds),
        }


class DebrisOutput:
    """``debris.csv``: state of every body still in the domain at the gauge interval.

    Columns ``time,body,x,y,heading,u,v,omega,draft,grounded``: time (s), name, centre (m),
    heading (degrees counter-clockwise from +x, as in the case file), velocity (m/s), yaw rate
    (degrees/s), immersed height (m) and 0/1 for grounded.
    """

    def __init__(self, path: Path, interval: float):
        from flotsim.io.tables import CsvWriter

        self.interval = interval
        self._writer = CsvWriter(path, DEBRIS_HEADER)

    def write(self, model: CoupledModel) -> None:
        """Append one row per body still in the domain."""
        b = model.bodies
        a = b.active
        if not np.any(a):
            return
        d = model.diagnostics()
        names = np.array(b.names, dtype=object)[a]
        self._writer.write_columns({
            "time": model.time, "body": names, "x": b.x[a], "y": b.y[a],
            "heading": np.degrees(b.heading[a]), "u": b.u[a], "v": b.v[a],
            "omega": np.degrees(b.omega[a]), "draft": d.immersion[a],
            "grounded": d.grounded[a].astype(np.int64),
        })

    def close(self) -> None:
        """Close the file."""
        self._writer.close()


class ImpactOutput:
    """``impacts.csv``: one row per contact event of a body with a wall or a structure.

    Columns ``time,body,target,normal_force,impulse``: start of the contact (s), body name,
    target (structure name or ``wall_west`` ...), peak normal force (N) and impulse (N s).
    Events are written once they end (those still open at the end of the run on close).
    """

    def __init__(self, path: Path, model: CoupledModel, interval: float):
        from flotsim.io.tables import CsvWriter

        self.interval = interval
        self._model = model
        self._writer = CsvWriter(path, IMPACT_HEADER)
        self._closed = False

    def _flush(self, events: list[ImpactEvent]) -> None:
        if not events:
            return
        self._writer.write_columns({
            "time": np.array([e.t_start for e in events]),
            "body": np.array([e.body_name for e in events], dtype=object),
            "target": np.array([e.target for e in events], dtype=object),
            "normal_force": np.array([e.peak_force for e in events]),
            "impulse": np.array([e.impulse for e in events]),
        })

    def write(self, model: CoupledModel) -> None:
        """Append the contact events that ended since the last call."""
        self._flush(model.pending_impacts)
        model.pending_impacts = []

    def close(self) -> None:
        """Append the remaining events (including those still open) and close the file."""
        if self._closed:
            return
        m = self._model
        self._flush(m.pending_impacts)
        m.pending_impacts = []
        self._flush(open_impacts(m.bodies, m.structures))
        self._writer.close()
        self._closed = True


# ---------------------------------------------------------------------- from a case file
def _body_dicts(case: Case) -> list[dict]:
    spec = case.spec
    g = spec.grid
    one_d = g.y is None
    keys = {"disc": ("radius", "thickness"), "cylinder": ("length", "radius"),
            "box": ("length", "width", "height")}
    out = []
    for body in spec.debris:
        d = {"name": body.name, "shape": body.shape, "density": body.density, "x": body.x,
             "y": (0.5 * g.width if body.y is None else body.y) if one_d else body.y,
             "heading": math.radians(body.heading), "u": body.u,
             "v": 0.0 if one_d else body.v}
        for key in keys[body.shape]:
            d[key] = getattr(body, key)
        out.append(d)
    return out


def build_coupled_model(case: Case, flow: ShallowWaterModel) -> CoupledModel:
    """The coupled model of a case with ``[[debris]]`` bodies, around its flow model."""
    spec = case.spec
    dm = spec.debris_model
    phys = spec.physics
    try:
        bodies = BodyState.from_bodies(_body_dicts(case), water_density=phys.water_density)
    except UserError as exc:
        raise CaseError(f"{case.source}: debris: {exc}", key="debris") from None
    try:
        dem = DemParams(restitution=dm.restitution, friction=dm.friction,
                        bed_friction=dm.bed_friction,
                        kinetic_bed_friction=dm.kinetic_bed_friction, stiffness=dm.stiffness,
                        gravity=phys.gravity, water_density=phys.water_density)
    except UserError as exc:
        msg = str(exc).replace("dem.", "debris_model.")
        raise CaseError(f"{case.source}: {msg}", key="debris_model") from None
    params = CouplingParams(beta=dm.beta, force_model=dm.force_model,
                            drag_coefficient=dm.drag_coefficient, two_way=dm.two_way,
                            face_samples=dm.face_samples)
    return CoupledModel(flow, bodies, dem, params)
