"""Building the model of a :class:`~flotsim.case.load.Case`: grid, bed, initial state,
boundaries, structures, gauges, the flow model, and for a case with ``[[debris]]`` the bodies,
the DEM and coupling parameters and the coupled model.  No physics here, only translation of
the case file (the one place the case is turned into model objects)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from matplotlib.path import Path as MplPath

from flotsim.case.load import Case
from flotsim.errors import CaseError, UserError
from flotsim.grid import Grid
from flotsim.swe.boundaries import SIDES, Boundary, BoundarySegment
from flotsim.swe.dispersion import DispersionParameters
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure

if TYPE_CHECKING:
    from flotsim.coupling.model import CoupledModel, CouplingParams
    from flotsim.dem import BodyState, DemParams
    from flotsim.model import Model


@dataclass(frozen=True)
class GaugeSet:
    """Gauge names and the interior cell ``(j, i)`` that holds each one."""

    names: list[str]
    rows: np.ndarray
    cols: np.ndarray
    x: np.ndarray
    y: np.ndarray


def build_grid(case: Case) -> Grid:
    """The grid of a case (1D when ``grid.y`` is omitted: one row of width ``grid.width``)."""
    g = case.spec.grid
    if g.y is None:
        return Grid(g.x[0], g.x[1], 0.0, g.width, g.cell_size, one_dimensional=True)
    return Grid(g.x[0], g.x[1], g.y[0], g.y[1], g.cell_size)


def _raster(case: Case, name: str, key: str, grid: Grid, resampling: str) -> np.ndarray:
    """A raster file of the case resampled onto the grid cells (:mod:`flotsim.io.gis`)."""
    from flotsim.io import gis

    path = Path(name)
    if not path.is_absolute():
        path = case.base_dir / path
    crs = gis.parse_crs(case.spec.grid.crs, "grid.crs", case.source) if case.spec.grid.crs \
        else None
    return gis.read_raster(path, grid, crs, resampling, key, case.source)


def build_manning(case: Case, grid: Grid) -> float | np.ndarray:
    """Manning n (s/m^(1/3)): ``physics.manning``, or per cell (ny, nx) from
    ``physics.manning_file`` and the ``[[roughness]]`` polygons (later ones win)."""
    p = case.spec.physics
    if p.manning_file is None and not case.spec.roughness:
        return p.manning
    if grid.one_dimensional:
        key = "physics.manning_file" if p.manning_file else "roughness"
        raise CaseError(f"{case.source}: {key}: a roughness map needs a 2D grid", key=key)
    if p.manning_file is not None:
        n = _raster(case, p.manning_file, "physics.manning_file", grid, p.manning_resampling)
        bad = ~(n >= 0.0)
        if bad.any():
            j, i = np.argwhere(bad)[0]
            raise CaseError(f"{case.source}: physics.manning_file: Manning n must be >= 0, "
                            f"got {n[j, i]:g} at x = {grid.x[i]:.10g}, y = {grid.y[j]:.10g} m",
                            key="physics.manning_file")
    else:
        n = np.full((grid.ny, grid.nx), float(p.manning))
    for k, r in enumerate(case.spec.roughness):
        n[_roughness_mask(case, k, r, grid)] = r.manning
    return n


def _roughness_mask(case: Case, k: int, r, grid: Grid) -> np.ndarray:
    """Cells whose centre lies in the ``[[roughness]]`` entry ``k`` (ny, nx)."""
    if r.polygon is not None:
        xx, yy = grid.centres()
        pts = np.column_stack([xx.ravel(), yy.ravel()])
        return MplPath(np.array(r.polygon)).contains_points(pts).reshape(xx.shape)
    import shapely

    from flotsim.case.sources import resolve_path
    from flotsim.io import gis

    key = f"roughness[{k}]"
    crs = gis.parse_crs(case.spec.grid.crs, "grid.crs", case.source) if case.spec.grid.crs \
        else None
    frame = gis.read_layer(resolve_path(case.base_dir, r.file), r.layer, r.where, crs,
                           "polygon", key, case.source)
    return gis.cells_inside(shapely.union_all(frame.geometry.values), grid)


def build_bed(case: Case, grid: Grid) -> np.ndarray:
    """Bed elevation at cell centres (m), shape (ny, nx)."""
    bed = case.spec.bed
    shape = (grid.ny, grid.nx)
    if bed.profile is not None:
        xs, zs = np.array(bed.profile).T
        return np.broadcast_to(np.interp(grid.x, xs, zs), shape).copy()
    if bed.file is not None:
        if grid.one_dimensional:
            raise CaseError(f"{case.source}: bed.file: a raster bed needs a 2D grid",
                            key="bed.file")
        return _raster(case, bed.file, "bed.file", grid, bed.resampling)
    return np.full(shape, float(bed.elevation if bed.elevation is not None else 0.0))


def _region_mask(region, grid: Grid) -> np.ndarray:
    xx, yy = grid.centres()
    mask = np.ones(xx.shape, dtype=bool)
    if region.x is not None:
        mask &= (xx >= region.x[0]) & (xx <= region.x[1])
    if not grid.one_dimensional:
        if region.y is not None:
            mask &= (yy >= region.y[0]) & (yy <= region.y[1])
        if region.polygon is not None:
            pts = np.column_stack([xx.ravel(), yy.ravel()])
            mask &= MplPath(np.array(region.polygon)).contains_points(pts).reshape(xx.shape)
        if region.circle is not None:
            cx, cy = region.circle.centre
            mask &= (xx - cx) ** 2 + (yy - cy) ** 2 <= region.circle.radius ** 2
    return mask


def build_initial_state(case: Case, grid: Grid, bed: np.ndarray,
                        reports: list[dict] | None = None, exact: list | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Initial level (m) and velocities (m/s), each (ny, nx); dry where no region applies.
    The report of each hot start (``from``, :mod:`flotsim.case.hotstart`) is appended to
    ``reports``; ``exact`` gets the :class:`~flotsim.case.hotstart.ExactStart` of a last
    entry that takes a whole run's exact state (a frame of ``[output] conserved``)."""
    level = bed.copy()
    u = np.zeros_like(bed)
    v = np.zeros_like(bed)
    if exact is not None:
        exact.clear()
    for k, region in enumerate(case.spec.initial):
        mask = _region_mask(region, grid)
        if exact is not None:
            exact.clear()  # a later entry changes what the exact state gave
        if region.from_ is not None:
            from flotsim.case.hotstart import hot_start_state

            value, fu, fv, covered, report, whole = hot_start_state(case, k, region, grid,
                                                                    bed)
            mask &= covered
            if reports is not None:
                reports.append(report)
            if exact is not None and whole is not None and mask.all():
                exact.append(whole)
            level = np.where(mask, value, level)
            u = np.where(mask, fu, u)
            v = np.where(mask, fv, v)
            continue
        if region.level is not None:
            value = np.full_like(bed, region.level)
        elif region.depth is not None:
            value = bed + region.depth
        elif region.level_profile is not None:
            xs, es = np.array(region.level_profile).T
            value = np.broadcast_to(np.interp(grid.x, xs, es), bed.shape)
        else:
            if grid.one_dimensional:
                raise CaseError(f"{case.source}: initial[{k}].level_file: a raster needs a "
                                "2D grid", key=f"initial[{k}].level_file")
            value = _raster(case, region.level_file, f"initial[{k}].level_file", grid,
                            region.resampling)
        value = np.maximum(value, bed)
        du = dv = 0.0
        if region.solitary is not None:
            value, du, dv = _add_solitary(region.solitary, grid, bed, value,
                                          case.spec.physics.gravity)
        level = np.where(mask, value, level)
        u = np.where(mask, region.u + du, u)
        v = np.where(mask, region.v + dv, v)
    return level, u, v


def _add_solitary(sol, grid: Grid, bed: np.ndarray, still: np.ndarray, g: float
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Level (m) and velocities (m/s), each (ny, nx), of a solitary wave on top of the still
    level ``still`` (where it is above the bed)."""
    from flotsim.analytic.solitary import solitary_wave

    xx, yy = grid.centres()
    along = xx if sol.direction.endswith("x") else yy
    crest = sol.crest_x if sol.direction.endswith("x") else sol.crest_y
    sign = 1.0 if sol.direction.startswith("+") else -1.0
    eta, q = solitary_wave(sign * (along - crest), sol.height, sol.depth, g)
    wet = still > bed
    h = np.where(wet, still - bed + eta, 1.0)
    speed = np.where(wet, sign * q / h, 0.0)
    level = np.where(wet, still + eta, still)
    if sol.direction.endswith("x"):
        return level, speed, np.zeros_like(speed)
    return level, np.zeros_like(speed), speed


def _series(case: Case, spec, key: str) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values of a boundary condition's series: inline (a constant or
    ``[[t, value], ...]``) or ``file``/``column``/``offset``; ``key`` names the condition."""
    from flotsim.io.series import read_time_series

    if spec.file is not None:
        path = Path(spec.file)
        if not path.is_absolute():
            path = case.base_dir / path
        try:
            return read_time_series(path, spec.column, spec.offset)
        except UserError as exc:
            raise CaseError(f"{case.source}: {key}.{exc.key}: {exc}",
                            key=f"{key}.{exc.key}") from None
    value = spec.q if spec.type == "discharge" else spec.level
    if isinstance(value, list):
        t, val = np.array(value, dtype=float).T
    else:
        t, val = np.zeros(1), np.array([float(value)])
    if spec.type == "discharge" and np.any(val + spec.offset < 0.0):
        raise CaseError(f"{case.source}: {key}.offset: q + offset must be >= 0 (discharge "
                        "into the domain)", key=f"{key}.offset")
    return t, val + spec.offset


def _condition(case: Case, spec, key: str, side: str | None = None,
               span: tuple[float, float] | None = None) -> Boundary:
    """The :class:`Boundary` of one side or segment specification (``side`` and, for a
    segment, ``span``: where it lies, for a file varying along the side)."""
    if isinstance(spec, str):
        return Boundary(spec)
    if spec.type in ("wall", "open"):
        return Boundary(spec.type)
    if getattr(spec, "variable", None) is not None:
        from flotsim.case.forcing import side_profile

        profile = side_profile(case, spec, key, side or spec.side, build_grid(case), span)
        # times, values: the highest value along the side (what the MPI work weights read)
        return Boundary(spec.type, profile.times, profile.value.max(axis=1),
                        getattr(spec, "still_level", None), profile)
    t, val = _series(case, spec, key)
    if spec.type == "discharge" and np.any(val < 0.0):
        raise CaseError(f"{case.source}: {key}.file: q must be >= 0 (discharge into the "
                        "domain)", key=f"{key}.file")
    return Boundary(spec.type, t, val, getattr(spec, "still_level", None))


def build_boundaries(case: Case) -> dict[str, Boundary]:
    """Boundary objects for the four sides."""
    return {side: _condition(case, getattr(case.spec.boundaries, side), f"boundaries.{side}",
                             side)
            for side in SIDES}


def build_segments(case: Case, grid: Grid) -> list[BoundarySegment]:
    """The ``[[boundary_segments]]`` of a case (each must hold a boundary cell)."""
    out = []
    for k, spec in enumerate(case.spec.boundary_segments):
        key = f"boundary_segments[{k}]"
        if grid.one_dimensional and spec.side in ("south", "north"):
            raise CaseError(f"{case.source}: {key}.side: a 1D case has walls on the south and "
                            "north sides", key=f"{key}.side")
        centres = grid.y if spec.side in ("west", "east") else grid.x
        if not np.any((centres >= spec.from_) & (centres <= spec.to)):
            raise CaseError(f"{case.source}: {key}: from {spec.from_} to {spec.to} m along the "
                            f"{spec.side} side covers no cell centre", key=f"{key}.from")
        out.append(BoundarySegment(spec.side, spec.from_, spec.to,
                                   _condition(case, spec, key, spec.side,
                                              (spec.from_, spec.to))))
    return out


def build_structures(case: Case) -> list[Structure]:
    """Structure polygons of the case."""
    return [Structure(s.name, np.array(s.polygon, dtype=float)) for s in case.spec.structures]


def build_gauges(case: Case, grid: Grid) -> GaugeSet:
    """The gauges and the cells holding them."""
    rows, cols, xs, ys = [], [], [], []
    for gauge in case.spec.gauges:
        y = gauge.y if gauge.y is not None else 0.5 * (grid.y0 + grid.y1)
        j, i = grid.cell_index(gauge.x, y)
        rows.append(j)
        cols.append(i)
        xs.append(gauge.x)
        ys.append(y)
    return GaugeSet([g.name for g in case.spec.gauges], np.array(rows, dtype=int),
                    np.array(cols, dtype=int), np.array(xs, float), np.array(ys, float))


@dataclass(frozen=True)
class FlowParts:
    """What a case's flow model is made of: its grid, bed (m), parameters, side conditions,
    structures, boundary segments and initial level (m) and velocities (m/s), each (ny, nx).
    One process builds the model from them (:func:`build_flow_model`); under MPI each rank
    builds the window of its block from them (:mod:`flotsim.parallel`)."""

    grid: Grid
    bed: np.ndarray
    parameters: SWEParameters
    boundaries: dict[str, Boundary]
    structures: list[Structure]
    segments: list[BoundarySegment]
    level: np.ndarray
    u: np.ndarray
    v: np.ndarray
    #: the reports of the hot starts (``[[initial]] from``), see :mod:`flotsim.case.hotstart`
    hot_start: tuple[dict, ...] = ()
    #: the exact state of a hot start that continues a run bitwise, or None
    #: (:class:`flotsim.case.hotstart.ExactStart`)
    exact_start: Any = None
    #: simulated time (s) at the start (``[time] start``)
    start_time: float = 0.0


def build_dispersion(case: Case) -> DispersionParameters | None:
    """The dispersive correction of a case (``[physics] dispersion``), None for none."""
    p = case.spec.physics
    if p.dispersion == "none":
        return None
    return DispersionParameters(alpha=p.alpha, off_depth=p.dispersion_off_depth,
                                breaking_slope=p.breaking_criterion)


def build_flow_parts(case: Case) -> FlowParts:
    """The :class:`FlowParts` of a case."""
    grid = build_grid(case)
    bed = build_bed(case, grid)
    p = case.spec.physics
    params = SWEParameters(gravity=p.gravity, manning=build_manning(case, grid),
                           limiter=p.limiter, scheme=p.scheme,
                           riemann=p.riemann, eddy_viscosity=p.eddy_viscosity,
                           water_density=p.water_density, dry_depth=p.dry_depth,
                           dispersion=build_dispersion(case))
    reports: list[dict] = []
    exact: list = []
    level, u, v = build_initial_state(case, grid, bed, reports, exact)
    return FlowParts(grid, bed, params, build_boundaries(case), build_structures(case),
                     build_segments(case, grid), level, u, v, tuple(reports),
                     exact[0] if exact else None, float(case.spec.time.start))


def check_structures_cover(case: Case, labels: np.ndarray) -> None:
    """Raise a :class:`CaseError` for a structure that covers no cell centre (``labels``:
    :func:`flotsim.swe.structures.rasterise_structures` of the case's grid)."""
    present = np.zeros(len(case.spec.structures) + 1, dtype=bool)
    present[np.unique(labels)] = True
    if case.spec.racks:  # bars thinner than a cell stop bodies only (the water passes)
        from flotsim.case.racks import rack_groups

        for bars in rack_groups(case.spec).values():
            present[np.asarray(bars, dtype=int) + 1] = True
    for k, s in enumerate(case.spec.structures):
        if not present[k + 1]:
            raise CaseError(f"{case.source}: structures[{k}].polygon: structure {s.name!r} "
                            "covers no cell centre (too small for grid.cell_size?)",
                            key=f"structures[{k}].polygon")


def build_flow_model(case: Case) -> ShallowWaterModel:
    """The shallow-water model of a case, with its initial state set."""
    from flotsim.case.bridges import build_bridges, check_bridges

    parts = build_flow_parts(case)
    model = ShallowWaterModel(parts.grid, parts.bed, parts.parameters, parts.boundaries,
                              parts.structures, parts.segments, build_bridges(case))
    check_structures_cover(case, model.labels)
    check_bridges(case, model)
    model.set_state(parts.level, parts.u, parts.v)
    model.time = parts.start_time
    if parts.exact_start is not None:
        parts.exact_start.apply(model)
    if case.spec.culverts:
        from flotsim.case.culverts import build_culverts

        model.culverts = build_culverts(case, model)
        model.culverts.observe(model)
    if parts.hot_start:
        model.hot_start = list(parts.hot_start)
    return model


# ---------------------------------------------------------------------- the bodies
def body_dicts(case: Case) -> list[dict]:
    """The ``[[debris]]`` bodies as the body descriptions of
    :meth:`flotsim.dem.BodyState.from_bodies` (heading in radians; in 1D, y at mid-width and
    v = 0): the one translation of the bodies, used by the case checks and the model."""
    from flotsim.dem.shapes import SHAPE_DIMENSIONS

    spec = case.spec
    g = spec.grid
    one_d = g.y is None
    out = []
    for body in spec.debris:
        d = {"name": body.name, "shape": body.shape, "density": body.density, "x": body.x,
             "y": (0.5 * g.width if body.y is None else body.y) if one_d else body.y,
             "heading": math.radians(body.heading), "u": body.u,
             "v": 0.0 if one_d else body.v,
             "contact_stiffness": body.contact_stiffness}
        for key in SHAPE_DIMENSIONS[body.shape]:
            d[key] = getattr(body, key)
        out.append(d)
    return out


def build_bodies(case: Case) -> BodyState:
    """The bodies of a case (validated by the schema and :mod:`flotsim.case.checks`)."""
    from flotsim.dem import BodyState

    return BodyState.from_bodies(body_dicts(case), water_density=case.spec.physics.water_density)


def build_dem_params(case: Case) -> DemParams:
    """Contact and bed-friction parameters of the DEM (``[debris_model]``)."""
    from flotsim.dem import DemParams

    dm = case.spec.debris_model
    phys = case.spec.physics
    try:
        return DemParams(restitution=dm.restitution, friction=dm.friction,
                         bed_friction=dm.bed_friction,
                         kinetic_bed_friction=dm.kinetic_bed_friction, stiffness=dm.stiffness,
                         gravity=phys.gravity, water_density=phys.water_density)
    except UserError as exc:
        msg = str(exc).replace("dem.", "debris_model.")
        raise CaseError(f"{case.source}: {msg}", key="debris_model") from None


def build_coupling_params(case: Case) -> CouplingParams:
    """Flow-body coupling parameters (``[debris_model]``)."""
    from flotsim.case.racks import jam_holders
    from flotsim.coupling.model import CouplingParams

    dm = case.spec.debris_model
    return CouplingParams(beta=dm.beta, force_model=dm.force_model,
                          drag_coefficient=dm.drag_coefficient, two_way=dm.two_way,
                          face_samples=dm.face_samples, sleep_speed=dm.sleep_speed,
                          jam_holders=jam_holders(case.spec) if dm.freeze_jams else ())


def build_coupled_model(case: Case, flow: ShallowWaterModel) -> CoupledModel:
    """The coupled model of a case with ``[[debris]]`` bodies, around its flow model."""
    from flotsim.coupling.model import CoupledModel

    return CoupledModel(flow, build_bodies(case), build_dem_params(case),
                        build_coupling_params(case))


def build_model(case: Case) -> Model:
    """The model of a case: the flow alone, or flow and debris coupled when it has bodies
    (:class:`flotsim.model.Model` either way)."""
    flow = build_flow_model(case)
    if case.spec.debris:
        return build_coupled_model(case, flow)
    return flow
