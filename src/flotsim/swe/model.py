"""The shallow-water model: state, one stepping interface, diagnostics.

``ShallowWaterModel`` owns the padded state arrays and calls the compiled step of
:mod:`flotsim.swe.kernels.step` with the kernel bundles it builds once.  Its interface is
the one every flotsim model offers:

- ``time`` (s), ``max_time_step(cfl)`` (s) and ``time_step(dt)``;
- views ``depth``, ``level``, ``u``, ``v``, ``bed`` of shape ``(ny, nx)``;
- ``source_x``, ``source_y``: the per-cell external momentum source ``S_p`` (m^2/s^2, force per
  unit plan area divided by the water density) that a coupled model writes before a step;
- diagnostics: ``volume``, ``boundary_outflow``, ``clipped_volume``, ``structure_forces()``.

Memory: a model holds the level, the discharges and the bed (8 bytes a cell each), the
cell kinds and structure labels (5), the wall forces (16) and one array of zeros (8) that
stands in for the kernels' arguments of the features a case does not use: the momentum
source until something asks for it (``source_x``, ``source_y``, ``padded``: 16 bytes a cell
from then on) and Manning's n per cell where n is uniform (a per-cell n adds its padded
copy, 8 bytes a cell).  Tracking maxima (:meth:`ShallowWaterModel.track_maxima`) adds the
tracker's six arrays.  The stand-in is a full-size C-contiguous float64 array, like the
arrays it replaces, so the kernels are compiled and vectorised exactly as before.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from flotsim.compiling import CompilePart
from flotsim.errors import BlowUpError
from flotsim.grid import Grid
from flotsim.model import Model
from flotsim.swe import kernels
from flotsim.swe.boundaries import (
    SIDES,
    Boundary,
    BoundarySegment,
    fill_prescribed_ghosts,
    side_cells,
)
from flotsim.swe.bridges import Bridge, BridgeDecks
from flotsim.swe.dispersion import DispersionParameters
from flotsim.swe.kernels import Friction, Maxima, Numerics, StepWork
from flotsim.swe.maxima import TRACKED, maxima_kernel
from flotsim.swe.state import PaddedState
from flotsim.swe.structures import Structure, rasterise_structures, structure_faces

#: the 2D steps (:attr:`SWEParameters.scheme`) and their kernel codes
SCHEMES = {"unsplit": kernels.UNSPLIT, "split": kernels.SWEEP_X, "ctu": kernels.CTU}
#: default 2D Courant number of each scheme (the unsplit step is stable only up to ~0.5)
DEFAULT_CFL = {"unsplit": 0.5, "split": 0.9, "ctu": 0.9}
#: default Courant number of a 1D run (every scheme is the same 1D step)
DEFAULT_CFL_1D = 0.8
#: the maxima bundle of a model that tracks none (its stand-in arrays are never touched)
NO_MAXIMA = kernels.no_maxima()


def cell_velocities(depth: np.ndarray, qx: np.ndarray, qy: np.ndarray,
                    dry_depth: float) -> tuple[np.ndarray, np.ndarray]:
    """Velocities ``(u, v)`` (m/s) of cells with depth ``depth`` (m) and unit discharges
    ``qx``, ``qy`` (m^2/s): ``q / h`` where ``h > dry_depth`` (m), 0 in dry cells (the rule
    of the ``u``, ``v`` views)."""
    wet = depth > dry_depth
    safe = np.where(wet, depth, 1.0)
    return np.where(wet, qx / safe, 0.0), np.where(wet, qy / safe, 0.0)


@dataclass(frozen=True)
class SWEParameters:
    """Physical and numerical parameters of the shallow-water model.

    Parameters
    ----------
    gravity : float
        Gravitational acceleration (m/s^2).
    manning : float or (ny, nx) array
        Manning roughness n (s/m^(1/3)), uniform or per cell; 0 for a frictionless bed.
    limiter : str
        Slope limiter: ``minmod`` (default), ``vanleer``, ``mc``, ``superbee`` or ``none``
        (first order).
    riemann : str
        ``roe`` (the default: Roe's flux, HLLC's where Roe's is not safe; chosen by
        work-precision, see the README's "The default 2D scheme"), ``hllc`` (HLL with the
        tangential momentum upwinded by the contact wave) or ``hll``.
    eddy_viscosity : float
        Constant turbulent eddy viscosity (m^2/s) of the term ``S_v``; 0 to omit it.
    scheme : str
        The 2D step (:data:`SCHEMES`): ``unsplit``, one 2D predicted state for all faces
        (stable up to a 2D Courant number of about 0.5); ``split``, dimensionally split
        MUSCL-Hancock, an x and a y sweep per step, their order alternating from step to
        step (stable up to 1); ``ctu``, corner transport upwind, the x- and y-face states
        predicted with the upwind transverse fluxes (stable up to 1; a step that would take
        a cell below its bed is redone in halves, see :meth:`ShallowWaterModel.time_step`).
        A 1D run has one step either way.
    water_density : float
        Water density (kg/m^3), used for forces.
    dry_depth : float
        Depth (m) below which a cell is dry (velocity set to zero).
    dispersion : DispersionParameters or None
        The Serre-Green-Naghdi dispersive correction after each step
        (:mod:`flotsim.swe.dispersion`); None (the default) for none.
    """

    gravity: float = 9.81
    manning: float | np.ndarray = 0.0
    limiter: str = "minmod"
    riemann: str = "roe"
    eddy_viscosity: float = 0.0
    scheme: str = "unsplit"
    water_density: float = 1000.0
    dry_depth: float = 1e-6
    dispersion: DispersionParameters | None = None


@dataclass
class StepStats:
    """What one step did (for the mass balance and progress reports)."""

    dt: float
    outflow_volume: float
    clipped_volume: float


@dataclass
class _Workspace:
    """Arrays the kernels write each step (allocated once)."""

    edges: np.ndarray  # predicted rows at the block boundaries (see kernels.StepWork)
    row_lo: np.ndarray  # first / last column of each row holding water
    row_hi: np.ndarray
    row_special: np.ndarray  # rows with structure cells (and the ghost rows)
    wall_x: np.ndarray
    wall_y: np.ndarray
    block_stats: np.ndarray = field(default_factory=lambda: np.zeros((1, 6)))
    #: the first sweep's figures of a split step
    sweep_stats: np.ndarray = field(default_factory=lambda: np.zeros((1, 6)))
    #: the rows and columns the figures count (kernels.StepWork.trusted; None: all)
    trusted: np.ndarray | None = None


def side_conditions(grid: Grid, boundaries: Mapping[str, Boundary],
                    segments: list[BoundarySegment]) -> list[tuple[str, slice, Boundary]]:
    """``(side, cells along the side, condition)`` of a grid: the four sides (``boundaries``,
    every side given), then the ``segments`` (later ones override earlier ones).

    Raises
    ------
    ValueError
        A segment on an unknown side, on the south or north of a 1D grid, or holding no
        cell centre.
    """
    out = [(side, slice(None), boundaries[side]) for side in SIDES]
    g = grid
    for seg in segments:
        if seg.side not in SIDES:
            raise ValueError(f"unknown side {seg.side!r}")
        if g.one_dimensional and seg.side in ("south", "north"):
            raise ValueError("a 1D model has walls on the south and north sides")
        centres = g.y if seg.side in ("west", "east") else g.x
        inside = np.flatnonzero((centres >= seg.start) & (centres <= seg.end))
        if inside.size == 0:
            raise ValueError(f"segment {seg.start}..{seg.end} m of the {seg.side} side "
                             "holds no cell centre")
        out.append((seg.side, slice(int(inside[0]), int(inside[-1]) + 1), seg.boundary))
    return out


class ShallowWaterModel(Model):
    """Second-order Godunov shallow-water model on a uniform grid (1D or 2D).

    Implements :class:`flotsim.model.Model` (its ``flow`` is the model itself).

    Parameters
    ----------
    grid : Grid
        The grid (``grid.one_dimensional`` for a flume run).
    bed : (ny, nx) array
        Bed elevation at cell centres (m).
    parameters : SWEParameters
        Physics and numerics.
    boundaries : mapping side -> Boundary
        Conditions on ``west``, ``east``, ``south``, ``north`` (missing sides are walls; in
        1D south and north are always walls).
    structures : list of Structure
        Solid obstacles.
    segments : list of BoundarySegment
        Conditions on parts of sides (later ones override earlier ones where they overlap);
        the rest of each side keeps its condition from ``boundaries``.
    bridges : list of Bridge
        Bridge decks over fluid cells (:mod:`flotsim.swe.bridges`): a pass after each step,
        which touches no cell while its level is below the deck's soffit.

    Notes
    -----
    Levels are stored relative to an internal datum, the lowest bed (``datum``), which keeps
    the pre-balanced pressure ``g (eta^2 - 2 eta z) / 2`` well conditioned at any elevation.
    Everything that goes in or comes out (``set_state``, prescribed boundary levels, the
    ``level`` and ``bed`` views) is absolute.

    ``culverts`` (:class:`flotsim.swe.culverts.Culverts`, attached by the case builder; None
    without) move their water between their end cells after each step (:meth:`_finish_step`).
    """

    #: the culverts of the model (an instance attribute only once some are attached)
    culverts = None
    #: the dispersive correction (:class:`flotsim.swe.dispersion.step.SGNDispersion`), set
    #: on the instance only when the parameters ask for one (so that a run without it keeps
    #: its checkpoints' attributes)
    _dispersion = None

    def __init__(self, grid: Grid, bed: np.ndarray, parameters: SWEParameters | None = None,
                 boundaries: Mapping[str, Boundary] | None = None,
                 structures: list[Structure] | None = None,
                 segments: list[BoundarySegment] | None = None,
                 bridges: list[Bridge] | None = None):
        self.grid = grid
        self.parameters = parameters or SWEParameters()
        self.boundaries = {s: Boundary("wall") for s in SIDES}
        self.boundaries.update(boundaries or {})
        if grid.one_dimensional:
            self.boundaries["south"] = self.boundaries["north"] = Boundary("wall")
        self.structures = list(structures or [])
        self.segments = list(segments or [])
        self._conditions = self._side_conditions()
        ny, nx = grid.ny, grid.nx
        bed = np.asarray(bed, dtype=float)
        if bed.shape != (ny, nx):
            raise ValueError(f"bed has shape {bed.shape}, expected {(ny, nx)}")
        # a datum near the bed keeps eta^2 - 2 eta z well conditioned for any elevation
        self.datum = float(np.min(bed))
        shape = (ny + 2, nx + 2)
        self._z = np.zeros(shape)
        self._z[1:-1, 1:-1] = bed - self.datum
        self._extend_bed_to_ghosts()
        self.labels = rasterise_structures(grid, self.structures)
        self._kind = self._build_kinds()
        self._eta = self._z.copy()
        self._qx = np.zeros(shape)
        self._qy = np.zeros(shape)
        #: zeros that the kernels read in place of the arrays of unused features: the
        #: momentum source until it is asked for (see :meth:`_own_sources`) and Manning's n
        #: per cell when n is uniform.  Never written; full-size and C-contiguous like the
        #: arrays it stands for (a smaller stand-in changes how LLVM vectorises the loops,
        #: through their run-time overlap checks, and with it the last bits of results)
        self._zeros = np.zeros(shape)
        #: the momentum source S_p (m^2/s^2), None (zero, read from ``_zeros``) until asked for
        self._source_x: np.ndarray | None = None
        self._source_y: np.ndarray | None = None
        self._faces = structure_faces(self.labels)
        self._manning, self._n_uniform = self._manning_cells(self.parameters.manning)
        nb = kernels.default_blocks(grid.cells)
        work = kernels.step_work(shape, nb)
        self._ws = _Workspace(edges=work.edges, row_lo=work.row_lo, row_hi=work.row_hi,
                              row_special=work.row_special, wall_x=work.wall_x,
                              wall_y=work.wall_y, block_stats=work.block_stats,
                              sweep_stats=work.block_stats.copy(), trusted=work.trusted)
        self._limiter = kernels.LIMITERS[self.parameters.limiter.lower()]
        self._riemann = kernels.RIEMANN_SOLVERS[self.parameters.riemann.lower()]
        if self.parameters.scheme not in SCHEMES:
            raise ValueError(f"unknown scheme {self.parameters.scheme!r} (one of "
                             f"{', '.join(SCHEMES)})")
        self._kernels = self._step_kernels(parallel=grid.cells >= kernels.SERIAL_CELLS)
        self.time = 0.0
        self.steps = 0
        #: corner-transport-upwind steps undone and made again as two half steps
        #: (:meth:`_positive_step`); each half counts in :attr:`steps`
        self.redone_steps = 0
        self.boundary_outflow = 0.0  # m^3 that left through open/prescribed sides
        self.clipped_volume = 0.0  # m^3 added by clipping negative depths
        self._speed_ratio: float | None = None
        self._maxima = NO_MAXIMA  # see track_maxima
        self._undo: tuple[np.ndarray, ...] | None = None  # see _positive_step
        self._bind_kernels()
        #: the bridge decks (:mod:`flotsim.swe.bridges`), None without bridges
        self.decks = (BridgeDecks(grid, bridges, self.datum, shape, self.parameters.gravity,
                                  self.parameters.water_density, self.parameters.dry_depth)
                      if bridges else None)
        if self.parameters.dispersion is not None:
            from flotsim.swe.dispersion.step import SGNDispersion

            self._dispersion = SGNDispersion(self, self.parameters.dispersion)

    # ------------------------------------------------------------------ set-up
    def _bind_kernels(self) -> None:
        """Build the kernel bundles (:mod:`flotsim.swe.kernels.bundles`) on the model's own
        arrays: the state, the friction, the numerics of a step (its ``dt`` set per step) and
        the work arrays.  Called once, and again after a checkpoint is restored."""
        p = self.parameters
        g = self.grid
        ws = self._ws
        self._state = self._padded_state()
        manning = self._zeros if self._manning is None else self._manning
        self._friction = Friction(manning=manning, n_uniform=float(self._n_uniform))
        self._numerics = Numerics(
            dt=0.0, dx=float(g.dx), dy=float(g.dy), g=float(p.gravity),
            h_dry=float(p.dry_depth), limiter=int(self._limiter), riemann=int(self._riemann),
            viscosity=float(p.eddy_viscosity), two_d=not g.one_dimensional,
            sweep=kernels.UNSPLIT if g.one_dimensional else SCHEMES[p.scheme], sources=True)
        self._work = StepWork(n_blocks=int(ws.block_stats.shape[0]), edges=ws.edges,
                              row_lo=ws.row_lo, row_hi=ws.row_hi, row_special=ws.row_special,
                              wall_x=ws.wall_x, wall_y=ws.wall_y,
                              block_stats=ws.block_stats, trusted=ws.trusted)

    def _step_kernels(self, parallel: bool) -> tuple:
        """``(step, wave-speed ratio, y sweep)``: the compiled kernels of this model,
        block-parallel or serial.  The step is the variant of the model's dimension, limiter
        and scheme (:data:`flotsim.swe.kernels.step.VARIANTS`), so a case compiles only the
        code it uses; for the split step it is the x sweep's, and the third entry the y
        sweep's (else the step again)."""
        two_d = not self.grid.one_dimensional
        sweep = SCHEMES[self.parameters.scheme] if two_d else kernels.UNSPLIT
        num = Numerics(dt=0.0, dx=1.0, dy=1.0, g=1.0, h_dry=0.0, limiter=int(self._limiter),
                       riemann=0, viscosity=0.0, two_d=two_d, sweep=sweep, sources=True)
        steps = kernels.STEPS if parallel else kernels.STEPS_SERIAL
        speed = kernels.wave_speed_ratio if parallel else kernels.wave_speed_ratio_serial
        first = steps[kernels.step_variant(num)]
        y_sweep = (steps[kernels.step_variant(num._replace(sweep=kernels.SWEEP_Y))]
                   if sweep == kernels.SWEEP_X else first)
        return first, speed, y_sweep

    def _extend_bed_to_ghosts(self) -> None:
        z = self._z
        z[:, 0] = z[:, 1]
        z[:, -1] = z[:, -2]
        z[0, :] = z[1, :]
        z[-1, :] = z[-2, :]

    def _side_conditions(self) -> list[tuple[str, slice, Boundary]]:
        """``(side, cells along the side, condition)``: the four sides, then the segments."""
        return side_conditions(self.grid, self.boundaries, self.segments)

    def _manning_cells(self, manning: float | np.ndarray) -> tuple[np.ndarray | None, float]:
        """The kernel's Manning arguments (:class:`flotsim.swe.kernels.Friction`).

        Returns ``(n per cell, n_uniform)``: n (s/m^(1/3)) on the padded grid, shape
        (ny+2, nx+2), ghosts copying the edge cells, or None where n is uniform (the
        constant-n loops do not read it; the kernels get the full-size stand-in ``_zeros``:
        a smaller one changes how LLVM vectorises them, its run-time overlap checks, and
        with it the last bits of results); and the value of a uniform n (a scalar, or an
        array with one value), else -1.
        """
        ny, nx = self.grid.ny, self.grid.nx
        n = np.asarray(manning, dtype=float)
        if n.ndim and n.shape != (ny, nx):
            raise ValueError(f"manning has shape {n.shape}, expected {(ny, nx)} or a scalar")
        if not np.all(np.isfinite(n) & (n >= 0.0)):
            raise ValueError("manning must be finite and >= 0 in every cell")
        if np.all(n == n.flat[0]):
            return None, float(n.flat[0])
        return np.pad(n, 1, mode="edge").astype(np.float64), -1.0

    def _build_kinds(self) -> np.ndarray:
        kind = np.full(self._z.shape, kernels.SOLID, dtype=np.int8)
        kind[1:-1, 1:-1] = np.where(self.labels > 0, np.int8(kernels.SOLID),
                                    np.int8(kernels.FLUID))  # int8: no int64 temporary
        for side, cells, bc in self._conditions:
            ghost, _, _, _ = side_cells(side, cells)
            kind[ghost] = bc.kind
        return kind

    def set_state(self, level: np.ndarray, u: np.ndarray | float = 0.0,
                  v: np.ndarray | float = 0.0) -> None:
        """Set the initial water level (m) and velocities (m/s), shape (ny, nx) or scalars.

        Levels below the bed are raised to the bed (dry cells); solid cells are kept dry.
        """
        inner = (slice(1, -1), slice(1, -1))
        z = self._z[inner]
        eta = self._eta[inner]
        # computed in place, so that the only whole-grid temporary is the depth (8 bytes a
        # cell; the same values as max(level - datum, z) and where(h > h_dry, h u, 0))
        np.subtract(np.broadcast_to(np.asarray(level, float), z.shape), self.datum, out=eta)
        np.maximum(eta, z, out=eta)
        solid = self.labels != 0
        if solid.any():
            np.copyto(eta, z, where=solid)
        h = eta - z
        dry = ~(h > self.parameters.dry_depth)
        for q, velocity in ((self._qx[inner], u), (self._qy[inner], v)):
            np.multiply(h, velocity, out=q)
            np.copyto(q, 0.0, where=dry)
        if self.grid.one_dimensional:
            self._qy[inner] = 0.0
        self._speed_ratio = None

    def conserved_state(self) -> dict:
        """The exact state of the flow, for a hot start that continues the run bitwise:
        ``eta`` (level above :attr:`datum`, m), ``hu``, ``hv`` (unit discharges, m^2/s), each
        an (ny, nx) copy, ``wave_speed_ratio`` (1/s, bounding the next step; NaN when not
        known) and ``steps`` (the step count, which orders the split sweeps)."""
        inner = (slice(1, -1), slice(1, -1))
        ratio = self._speed_ratio
        return {"eta": self._eta[inner].copy(), "hu": self._qx[inner].copy(),
                "hv": self._qy[inner].copy(), "steps": int(self.steps),
                "wave_speed_ratio": np.nan if ratio is None else float(ratio)}

    def set_conserved_state(self, eta: np.ndarray, hu: np.ndarray, hv: np.ndarray,
                            wave_speed_ratio: float, steps: int) -> None:
        """Set the state from a :meth:`conserved_state` (same grid, bed and datum)."""
        inner = (slice(1, -1), slice(1, -1))
        self._eta[inner] = eta
        self._qx[inner] = hu
        self._qy[inner] = hv
        self._speed_ratio = None if np.isnan(wave_speed_ratio) else float(wave_speed_ratio)
        self.steps = int(steps)

    # ------------------------------------------------------------------ views
    @property
    def bed(self) -> np.ndarray:
        """Bed elevation (m), shape (ny, nx)."""
        return self._z[1:-1, 1:-1] + self.datum

    @property
    def depth(self) -> np.ndarray:
        """Water depth (m), shape (ny, nx)."""
        return np.maximum(self._eta[1:-1, 1:-1] - self._z[1:-1, 1:-1], 0.0)

    @property
    def level(self) -> np.ndarray:
        """Water-surface elevation eta (m), shape (ny, nx)."""
        return self._eta[1:-1, 1:-1] + self.datum

    @property
    def discharge(self) -> tuple[np.ndarray, np.ndarray]:
        """Unit discharges ``(h u, h v)`` (m^2/s), each shape (ny, nx)."""
        return self._qx[1:-1, 1:-1], self._qy[1:-1, 1:-1]

    def _velocity(self, q: np.ndarray) -> np.ndarray:
        h = self.depth
        wet = h > self.parameters.dry_depth
        return np.where(wet, q[1:-1, 1:-1] / np.where(wet, h, 1.0), 0.0)

    @property
    def u(self) -> np.ndarray:
        """Depth-averaged x velocity (m/s), shape (ny, nx); 0 in dry cells."""
        return self._velocity(self._qx)

    @property
    def v(self) -> np.ndarray:
        """Depth-averaged y velocity (m/s), shape (ny, nx); 0 in dry cells."""
        return self._velocity(self._qy)

    def sample_cells(self, rows: np.ndarray, cols: np.ndarray) -> dict[str, np.ndarray]:
        """Depth (m), level (m, absolute) and velocities (m/s) of the cells ``(rows, cols)``
        only (the same values as the ``depth``, ``level``, ``u``, ``v`` views there, without
        making the whole-grid arrays).

        Parameters
        ----------
        rows, cols : (n,) int arrays
            Interior cell indices ``j, i`` (0-based, unpadded).
        """
        at = self.sample_conserved(rows, cols)
        u, v = cell_velocities(at["depth"], at["qx"], at["qy"], self.parameters.dry_depth)
        return {"depth": at["depth"], "level": at["level"], "u": u, "v": v}

    def sample_conserved(self, rows: np.ndarray, cols: np.ndarray) -> dict[str, np.ndarray]:
        """Depth (m), level (m, absolute) and unit discharges ``qx``, ``qy`` (m^2/s) of the
        cells ``(rows, cols)`` only: the state the scheme advances, which gauges interpolate
        in time (:func:`cell_velocities` gives the velocities of :meth:`sample_cells`).

        Parameters
        ----------
        rows, cols : (n,) int arrays
            Interior cell indices ``j, i`` (0-based, unpadded).
        """
        j = np.asarray(rows, dtype=np.int64) + 1
        i = np.asarray(cols, dtype=np.int64) + 1
        eta = self._eta[j, i]
        return {"depth": np.maximum(eta - self._z[j, i], 0.0), "level": eta + self.datum,
                "qx": self._qx[j, i], "qy": self._qy[j, i]}

    @property
    def source_x(self) -> np.ndarray:
        """Writable x momentum source S_px (m^2/s^2), shape (ny, nx).

        The source arrays are allocated by the first access to it, ``source_y`` or
        :attr:`padded` (until then the source is zero and takes no memory of its own)."""
        return self._own_sources()[0][1:-1, 1:-1]

    @property
    def source_y(self) -> np.ndarray:
        """Writable y momentum source S_py (m^2/s^2), shape (ny, nx); see :attr:`source_x`."""
        return self._own_sources()[1][1:-1, 1:-1]

    def _own_sources(self) -> tuple[np.ndarray, np.ndarray]:
        """The padded source arrays ``(S_px, S_py)``, allocated (zero) on the first call and
        handed to the kernels from then on."""
        if self._source_x is None or self._source_y is None:
            shape = self._eta.shape
            self._source_x = np.zeros(shape) if self._source_x is None else self._source_x
            self._source_y = np.zeros(shape) if self._source_y is None else self._source_y
            self._state = self._padded_state()
        return self._source_x, self._source_y

    @property
    def padded(self) -> PaddedState:
        """Zero-copy handles on the padded state (:class:`flotsim.swe.state.PaddedState`), for
        kernels outside the model (the coupling); its source arrays are the model's own,
        writable (allocated by the first access, see :attr:`source_x`)."""
        self._own_sources()
        return self._padded_state()

    def _padded_state(self) -> PaddedState:
        """The kernels' state bundle: :attr:`padded`, with the stand-in zeros for a source
        not yet asked for."""
        g = self.grid
        sx = self._zeros if self._source_x is None else self._source_x
        sy = self._zeros if self._source_y is None else self._source_y
        return PaddedState(
            eta=self._eta, z=self._z, qx=self._qx, qy=self._qy, kind=self._kind,
            source_x=sx, source_y=sy, x0=float(g.x0), y0=float(g.y0),
            dx=float(g.dx), dy=float(g.dy), nx=int(g.nx), ny=int(g.ny),
            one_dimensional=bool(g.one_dimensional), datum=float(self.datum),
            dry_depth=float(self.parameters.dry_depth), col0=0, row0=0, nx_all=int(g.nx),
            ny_all=int(g.ny))

    @property
    def fluid(self) -> np.ndarray:
        """Mask of fluid (non-structure) cells, shape (ny, nx)."""
        return self.labels == 0

    @property
    def volume(self) -> float:
        """Water volume in the domain (m^3); in 1D per the flume width ``grid.dy``."""
        return float(self.depth[self.fluid].sum() * self.grid.dx * self.grid.dy)

    @property
    def momentum(self) -> tuple[float, float]:
        """Total fluid momentum over the water density ``(sum h u, sum h v) dA`` (m^4/s)."""
        area = self.grid.dx * self.grid.dy
        qx, qy = self.discharge
        return float(qx.sum() * area), float(qy.sum() * area)

    # ------------------------------------------------------------------ model interface
    @property
    def flow(self) -> ShallowWaterModel:
        """The shallow-water model: itself (see :class:`flotsim.model.Model`)."""
        return self

    @property
    def default_cfl(self) -> float:
        """Courant number when the case gives none: 0.8 in 1D, in 2D that of the scheme
        (:data:`DEFAULT_CFL`: 0.5 for the unsplit step, 0.9 for the split and CTU steps)."""
        if self.grid.one_dimensional:
            return DEFAULT_CFL_1D
        return DEFAULT_CFL[self.parameters.scheme]

    @property
    def body_names(self) -> list[str]:
        """No bodies: an empty list."""
        return []

    def summary(self) -> dict:
        """No figures beyond the run's and the mass balance (an empty dict), but for bridges
        ``impulse_on_bridges``: the water's impulse on the decks over the run (N s, [x, y])."""
        if self.decks is None:
            return {}
        return {"impulse_on_bridges": self.decks.impulse.tolist()}

    def mass_balance(self, initial_volume: float) -> dict[str, float]:
        """The water volume balance of the run so far (m^3; in 1D per flume width).

        Parameters
        ----------
        initial_volume : float
            Volume at the start of the run (m^3).

        Returns
        -------
        dict
            ``relative_mass_error`` = |V - V0 + V_out| / max(V0, V, |V_out|), then
            ``initial_volume`` V0, ``final_volume`` V, ``boundary_outflow_volume`` V_out (what
            left through open and prescribed sides) and ``clipped_volume`` (added by clipping
            negative depths).
        """
        final = self.volume
        outflow = self.boundary_outflow
        scale = max(initial_volume, final, abs(outflow), 1e-300)
        return {"relative_mass_error": abs(final - initial_volume + outflow) / scale,
                "initial_volume": initial_volume, "final_volume": final,
                "boundary_outflow_volume": outflow, "clipped_volume": self.clipped_volume}

    # ------------------------------------------------------------------ stepping
    def max_time_step(self, cfl: float) -> float:
        """Largest stable step (s) for Courant number ``cfl``; ``inf`` if nothing moves."""
        p = self.parameters
        if self._speed_ratio is None:
            self._speed_ratio = self._kernels[1](self._state, self._numerics)
        rate = self._speed_ratio
        if p.eddy_viscosity > 0.0:
            # advection and explicit diffusion together: cfl / (max (|u|+c)/dx + 2 d nu/dx^2)
            dims = 1 if self.grid.one_dimensional else 2
            rate += 2.0 * dims * p.eddy_viscosity / self.grid.dx**2
        return cfl / rate if rate > 0.0 else np.inf

    def fastest_cell(self) -> tuple[float, float, float, float]:
        """The cell limiting the time step: ``(x, y, depth, speed)`` (m, m, m, m/s) of the cell
        with the largest ``(|u| + sqrt(g h)) / dx`` (for blow-up messages)."""
        h = self.depth
        wave = np.maximum(np.abs(self.u), np.abs(self.v)) + np.sqrt(self.parameters.gravity * h)
        wave = np.where(np.isfinite(wave), wave, np.inf)
        j, i = np.unravel_index(int(np.argmax(wave)), wave.shape)
        return (float(self.grid.x[i]), float(self.grid.y[j]), float(h[j, i]),
                float(np.hypot(self.u[j, i], self.v[j, i])))

    def instability_site(self) -> str:
        """Where the flow is least stable, in words (for blow-up messages)."""
        x, y, h, speed = self.fastest_cell()
        return (f"fastest cell at x = {x:.4g} m, y = {y:.4g} m: depth {h:.3g} m, "
                f"speed {speed:.3g} m/s")

    def _fill_ghosts(self, dt: float) -> None:
        """Ghost states of the prescribed sides, from their values at ``t + dt / 2`` (the time
        of the MUSCL-Hancock fluxes, so a hydrograph enters without a half-step lag)."""
        p = self.parameters
        t = self.time + 0.5 * dt
        for side, cells, bc in self._conditions:
            if bc.prescribed:
                along = None if bc.profile is None else \
                    (self.grid.y if side in ("west", "east") else self.grid.x)[cells]
                fill_prescribed_ghosts(side, bc, t, self._eta, self._qx, self._qy,
                                       self._z, p.gravity, p.dry_depth, self.datum, cells,
                                       along)

    def time_step(self, dt: float) -> StepStats:
        """Advance the flow by ``dt`` seconds (MUSCL-Hancock predictor and corrector).

        With ``scheme = "ctu"`` a step that would clip a depth is undone and made as two
        half steps (:meth:`_positive_step`); :attr:`steps` counts the steps made.

        Raises
        ------
        BlowUpError
            If any cell becomes non-finite; the state is left as it was computed.
        """
        if self._numerics.sweep == kernels.CTU and dt > 0.0:
            stats = self._positive_step(dt, 0)
        else:
            stats = self._finish_step(dt, self._advance(dt))
        if self.decks is not None:
            self.decks.apply(self._eta, self._z, self._qx, self._qy, dt)
        return stats

    #: halvings of a corner-transport-upwind step that would clip a depth (see
    #: :meth:`_positive_step`); after as many the step is kept, its clipped volume counted
    CTU_HALVINGS = 4

    def _positive_step(self, dt: float, halvings: int) -> StepStats:
        """A corner-transport-upwind step of ``dt`` that keeps every depth non-negative
        without clipping: a cell may drain through an x and a y face in the same step, so a
        step that would take a cell below its bed is undone and made as two half steps (up to
        :attr:`CTU_HALVINGS` times).  Conservative and positivity preserving; the maxima are
        raised only with the states of the steps kept."""
        arrays = (self._eta, self._qx, self._qy)
        if self._undo is None or self._undo[0].shape != self._eta.shape:
            self._undo = tuple(np.empty_like(a) for a in arrays)
        saved = self._undo  # the halves below overwrite it only after it was put back
        for kept, arr in zip(saved, arrays, strict=True):
            np.copyto(kept, arr)
        maxima = self._maxima
        self._maxima = NO_MAXIMA
        try:
            stats = self._advance(dt)
        finally:
            self._maxima = maxima
        if (stats[:, 3].sum() > 0.0 and halvings < self.CTU_HALVINGS
                and not stats[:, 4].sum() > 0):
            for kept, arr in zip(saved, arrays, strict=True):
                np.copyto(arr, kept)
            self.redone_steps += 1
            first = self._positive_step(0.5 * dt, halvings + 1)
            second = self._positive_step(0.5 * dt, halvings + 1)
            return StepStats(dt=dt, outflow_volume=first.outflow_volume + second.outflow_volume,
                             clipped_volume=first.clipped_volume + second.clipped_volume)
        out = self._finish_step(dt, stats)
        if maxima.on and self._dispersion is None:  # with it, _finish_step raised them
            self._raise_maxima()
        return out

    def _finish_step(self, dt: float, stats: np.ndarray) -> StepStats:
        """The step's figures into the model's clock and ledgers (``stats``: the kernel's
        per-block statistics); raises :class:`BlowUpError` for a non-finite state."""
        n_bad = stats[:, 4].sum()
        if n_bad > 0:
            x, y = self._cell_centre(int(stats[stats[:, 5] >= 0, 5].min()))
            raise BlowUpError(
                f"non-finite water state in {int(n_bad)} cell(s), first at "
                f"x = {x:.4g} m, y = {y:.4g} m, during the step from "
                f"t = {self.time:.6g} s (dt = {dt:.3g} s)", time=self.time, where=(x, y))
        if self._dispersion is not None and dt > 0.0:
            self._dispersion.apply(dt)  # the maxima are raised with the corrected state
        self._speed_ratio = float(stats[:, 0].max())
        if self.culverts is not None and dt > 0.0:
            self._culvert_transfer(dt)
        outflow = float(stats[:, 2].sum()) * dt
        clipped = float(stats[:, 3].sum())
        self.boundary_outflow += outflow
        self.clipped_volume += clipped
        self.time += dt
        self.steps += 1
        if self._dispersion is not None and self._maxima.on and dt > 0.0:
            self._raise_maxima()
        return StepStats(dt=dt, outflow_volume=outflow, clipped_volume=clipped)

    def _culvert_transfer(self, dt: float) -> None:
        """The culverts' volumes of a step of ``dt`` s between their end cells
        (:mod:`flotsim.swe.culverts`), and the wave speed of the cells they changed into the
        time-step bound."""
        g = self.grid
        fastest = self.culverts.transfer(self._eta, self._z, self._qx, self._qy, dt,
                                         self.parameters.gravity, self.datum)
        size = g.dx if g.one_dimensional else min(g.dx, g.dy)
        self._speed_ratio = max(self._speed_ratio, fastest / size)

    def _raise_maxima(self) -> None:
        """Raise the tracked maxima with the current state, outside the step kernel."""
        maxima = self._maxima
        work = self._work
        maxima_kernel(self.grid.cells)(
            self._eta, self._qx, self._qy, self._z, work.row_lo, work.row_hi,
            float(self.time), self.parameters.dry_depth, maxima.arrival_depth, maxima.max_h,
            maxima.max_speed2, maxima.max_flux, maxima.t_max, maxima.h_t_max, maxima.arrival)

    def _cell_centre(self, flat: int) -> tuple[float, float]:
        """Centre ``(x, y)`` (m) of the padded cell of flat index ``flat`` (the step's
        ``B_FIRST_BAD``)."""
        j, i = np.unravel_index(flat, self._eta.shape)
        return float(self.grid.x[i - 1]), float(self.grid.y[j - 1])

    def compile_parts(self) -> list[CompilePart]:
        """The flow's kernels as one group to compile ahead (:mod:`flotsim.compiling`): the
        time-step search and the step, compiled by taking one step."""
        return [CompilePart("flow", (self._kernels[0],), self._compile_step)]

    def _compile_step(self) -> None:
        """One step, to compile its kernels (in a child process: the change is discarded)."""
        dt = self.max_time_step(self.default_cfl)
        self.time_step(dt if 0.0 < dt < np.inf else 1e-6)

    def update_diagnostics(self) -> None:
        """Recompute wall forces and the wave-speed ratio from the current state.

        Runs the predictor and corrector with ``dt = 0``, which leaves the state unchanged.
        """
        stats = self._advance(0.0)
        self._speed_ratio = float(stats[:, 0].max())

    def sweeps(self) -> tuple[int, ...]:
        """The kernel calls of the next step, as ``Numerics.sweep`` codes
        (:mod:`flotsim.swe.kernels.bundles`): one call for the unsplit, the CTU and every 1D
        step; for the split step ``(SWEEP_X, SWEEP_Y)`` on even steps and ``(SWEEP_Y,
        SWEEP_X)`` on odd ones (Strang-type alternation: the x-y and y-x splitting errors of
        two consecutive steps cancel to second order)."""
        code = self._numerics.sweep
        if code != kernels.SWEEP_X:
            return (code,)
        if self.steps % 2 == 0:
            return (kernels.SWEEP_X, kernels.SWEEP_Y)
        return (kernels.SWEEP_Y, kernels.SWEEP_X)

    def _advance(self, dt: float) -> np.ndarray:
        """Fill ghosts, run predictor and corrector (one kernel call, or one per sweep of a
        split step); returns the per-block statistics of the step (speed and volume after
        it; outflow rate, clipped volume and non-finite cells of all its sweeps)."""
        work = self._work
        if self.structures:
            # faces of structures in dry regions are skipped by the kernel: no stale forces
            work.wall_x.fill(0.0)
            work.wall_y.fill(0.0)
        sweeps = self.sweeps()
        num = self._numerics._replace(dt=float(dt))
        # the maxima are raised with the new state of a step, not by a dt = 0 diagnostic
        maxima = self._maxima
        if maxima.on:
            maxima = maxima._replace(t=float(self.time + dt),
                                     on=dt > 0.0 and self._dispersion is None)
        if len(sweeps) == 1:
            self._fill_ghosts(dt)
            self._kernels[0](self._state, num, self._friction, work, maxima)
            return work.block_stats
        # the first sweep: no friction or source, its figures kept aside
        first = work._replace(block_stats=self._ws.sweep_stats)
        sweep_kernel = {kernels.SWEEP_X: self._kernels[0], kernels.SWEEP_Y: self._kernels[2]}
        self._fill_ghosts(dt)
        sweep_kernel[sweeps[0]](self._state, num._replace(sweep=sweeps[0], sources=False),
                                self._friction, first, NO_MAXIMA)
        self._fill_ghosts(dt)
        sweep_kernel[sweeps[1]](self._state, num._replace(sweep=sweeps[1]), self._friction,
                                work, maxima)
        last = work.block_stats
        a = first.block_stats
        last[:, kernels.B_OUTFLOW] += a[:, kernels.B_OUTFLOW]
        last[:, kernels.B_CLIPPED] += a[:, kernels.B_CLIPPED]
        last[:, kernels.B_BAD] += a[:, kernels.B_BAD]
        bad = a[:, kernels.B_FIRST_BAD] >= 0
        last[bad, kernels.B_FIRST_BAD] = a[bad, kernels.B_FIRST_BAD]
        return last

    def track_maxima(self, arrays: Mapping[str, np.ndarray] | None,
                     arrival_depth: float = 0.01) -> None:
        """Let every step raise the per-cell maxima ``arrays`` with its new state, in the
        step kernel while the updated rows are in cache (see :mod:`flotsim.swe.maxima`).

        Parameters
        ----------
        arrays : mapping of (ny, nx) float64 arrays, or None
            ``max_depth``, ``max_speed_squared``, ``max_momentum_flux``,
            ``time_of_max_depth``, ``depth_at_time_of_max`` and ``arrival_time``
            (:data:`flotsim.swe.maxima.TRACKED`), raised in place; None stops the tracking.
        arrival_depth : float
            Depth (m) whose first exceedance is the arrival time.
        """
        if arrays is None:
            self._maxima = NO_MAXIMA
            return
        shape = (self.grid.ny, self.grid.nx)
        for name in TRACKED:
            a = arrays[name]
            if a.shape != shape or a.dtype != np.float64 or not a.flags.c_contiguous:
                raise ValueError(f"{name} must be a C-contiguous float64 array of shape "
                                 f"{shape}")
        self._maxima = Maxima(*(arrays[name] for name in TRACKED), t=float(self.time),
                              arrival_depth=float(arrival_depth), on=True)

    # ------------------------------------------------------------------ kernel handles
    @property
    def step_work(self) -> StepWork:
        """The work arrays of the step (:class:`flotsim.swe.kernels.StepWork`): the water
        extent of each row at the start of the last step (``row_lo``, ``row_hi``), the wall
        forces of the last step (``wall_x``, ``wall_y``) and its per-block figures."""
        return self._work

    def use_blocks(self, n_blocks: int, parallel: bool = True) -> None:
        """Run the step over ``n_blocks`` row blocks, with the parallel kernel or its serial
        twin (by default chosen by the grid size, see :data:`flotsim.swe.kernels.SERIAL_CELLS`).

        Every choice gives the same results; this is for tests and benchmarks of the
        block-parallel step.  New work arrays are allocated; the wall forces are kept.
        """
        if n_blocks < 1:
            raise ValueError(f"n_blocks must be >= 1, got {n_blocks}")
        ws = self._ws
        work = kernels.step_work(self._eta.shape, n_blocks, ws.wall_x, ws.wall_y, ws.trusted)
        ws.edges, ws.row_lo, ws.row_hi = work.edges, work.row_lo, work.row_hi
        ws.row_special, ws.block_stats = work.row_special, work.block_stats
        ws.sweep_stats = work.block_stats.copy()
        self._kernels = self._step_kernels(parallel)
        self._bind_kernels()

    # ------------------------------------------------------------------ checkpoints
    #: attributes rebuilt from the case file, not part of a checkpoint
    CHECKPOINT_STATIC = ("grid", "parameters", "boundaries", "structures", "_faces",
                         "_kernels", "segments", "_conditions", "_state", "_friction",
                         "_numerics", "_work", "_maxima", "_undo", "_zeros", "hot_start",
                         "decks")
    #: the key of the bridge decks' state (forces, impulses) in a checkpoint with bridges
    DECK_STATE = "bridge_decks"

    def checkpoint_state(self) -> dict:
        """Every other attribute (padded state and sources with ghosts, clock, mass ledger,
        cached wave-speed ratio, wall-force workspace), see :mod:`flotsim.io.checkpoint`."""
        from flotsim.io.checkpoint import attribute_state

        state = attribute_state(self, self.CHECKPOINT_STATIC)
        if self.decks is not None:  # the decks' forces and impulses (the rest is the case's)
            d = self.decks
            state[self.DECK_STATE] = {"force": d.force, "impulse": d.impulse,
                                      "last_impulse": d.last_impulse}
        return state

    def restore_state(self, state: dict) -> None:
        """Restore a :meth:`checkpoint_state` (arrays in place).  A source this model has
        allocated stays allocated (other objects may hold it, e.g. a coupled model's handle),
        set to zero where the checkpoint has none."""
        from flotsim.io.checkpoint import restore_attributes

        own = (self._source_x, self._source_y)
        state = dict(state)
        decks = state.pop(self.DECK_STATE, None)
        if decks is not None and self.decks is not None:
            d = self.decks
            d.force[...] = decks["force"]
            d.impulse[...] = decks["impulse"]
            d.last_impulse = np.array(decks["last_impulse"], dtype=float)
        restore_attributes(self, state, self.CHECKPOINT_STATIC)
        for name, array in zip(("_source_x", "_source_y"), own, strict=True):
            if array is not None and getattr(self, name) is None:
                array.fill(0.0)
                setattr(self, name, array)
        self._bind_kernels()  # arrays of another shape (e.g. block count) are new objects

    # ------------------------------------------------------------------ forces
    def structure_forces(self) -> np.ndarray:
        """Force of the water on each structure during the last step (N), shape (n, 2).

        The wall pressure (hydrostatic plus impact, from the wall Riemann problem) integrated
        over every face between the structure and fluid cells.
        """
        rho = self.parameters.water_density
        out = np.zeros((len(self.structures), 2))
        wx = self._ws.wall_x.ravel()
        wy = self._ws.wall_y.ravel()
        # the structures after the last that covers a cell centre (a rack's thin bars) have
        # no faces: zero force
        for k in range(len(self._faces.x_faces)):
            out[k, 0] = rho * self.grid.dy * wx[self._faces.x_faces[k]].sum()
            out[k, 1] = rho * self.grid.dx * wy[self._faces.y_faces[k]].sum()
        return out
