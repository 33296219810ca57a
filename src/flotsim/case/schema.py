"""The case-file schema: every key a case may hold, its type, unit and default.

The names here are the public contract of the case file and of the Python API
(``flotsim.Case``): a key is spelled the same in both.  Unknown keys are rejected.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from flotsim.case.keys import key
from flotsim.case.schema_bridges import BridgeSpec
from flotsim.case.schema_dispersion import DispersionKeys
from flotsim.case.schema_forcing import FileForcingKeys, GaugeLine
from flotsim.case.schema_gis import DebrisSourceSpec, Resampling, RoughnessSpec
from flotsim.case.schema_structures import CulvertSpec, RackSpec

PositiveFloat = Annotated[float, Field(gt=0.0)]
NonNegativeFloat = Annotated[float, Field(ge=0.0)]
Pair = tuple[float, float]
#: a constant, or a table ``[[t, value], ...]`` (s, value) interpolated linearly in time
Hydrograph = float | list[Pair]


class _Strict(BaseModel):
    # NaN and infinities are refused everywhere (time.end = inf would run for ever)
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


def _check_range(v: Pair | None, what: str) -> Pair | None:
    if v is not None and not v[1] > v[0]:
        raise ValueError(f"{what} must be [start, end] with end > start, got {list(v)}")
    return v


def _check_table(v: list[Pair] | None, what: str, axis: str = "position"
                 ) -> list[Pair] | None:
    if v is None:
        return v
    if len(v) < 2:
        raise ValueError(f"{what} needs at least two [{axis}, value] rows")
    xs = [p[0] for p in v]
    if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
        raise ValueError(f"{what} {axis}s must increase strictly")
    return v


class TimeSection(_Strict):
    """``[time]``: simulated duration and output schedule (s)."""

    end: PositiveFloat = key(unit="s", doc="Simulated time at which the run ends.")
    start: float = key(0.0, unit="s", doc=(
        "Simulated time at which the run starts: the clock of the forcing, the outputs and the "
        "maxima. A hot start that continues an earlier run (`[[initial]] from`) sets it to the "
        "frame's time. Must be less than `end`."))
    output_interval: PositiveFloat | None = key(None, unit="s", doc=(
        "Simulated time between `fields.nc` frames, at its multiples (from time 0, the first at "
        "or after `start`); the steps land exactly on them. Omitted: a tenth of `end - start`."))
    gauge_interval: PositiveFloat = key(0.01, unit="s", doc=(
        "Time between the rows of `gauges.csv`, `debris.csv` and `structure_forces.csv` "
        "(interpolated between steps; shortens no step)."))
    cfl: Annotated[float, Field(gt=0.0, le=1.0)] | None = key(None, doc=(
        "Courant number of the time step. Omitted: 0.8 in 1D; in 2D 0.5 (`unsplit`) or 0.9 "
        "(`split`, `ctu`)."))
    min_time_step: PositiveFloat = key(1e-9, unit="s", doc=(
        "The run stops with an error when the stable time step falls below this (a collapsing "
        "step)."))


class GridSection(_Strict):
    """``[grid]``: extent (m) and cell size (m); omit ``y`` for a 1D run."""

    x: Pair = key(unit="m", doc="Extent along x, `[start, end]`.")
    y: Pair | None = key(None, unit="m", doc="Extent along y, `[start, end]`. Omitted: a 1D run.")
    cell_size: PositiveFloat = key(unit="m", doc="Side of the square cells.")
    width: PositiveFloat = key(1.0, unit="m", doc=(
        "Flume width of a 1D run (spreads the debris counter-forces); ignored in 2D."))
    crs: str | None = key(None, doc=(
        "Coordinate reference system of `x` and `y` (`\"EPSG:32610\"`), projected, in metres. "
        "Omitted: the bed raster's."))

    @field_validator("x")
    @classmethod
    def _x(cls, v):
        return _check_range(v, "x")

    @field_validator("y")
    @classmethod
    def _y(cls, v):
        return _check_range(v, "y")


class PhysicsSection(DispersionKeys, _Strict):
    """``[physics]``: constants, friction, numerics and the dispersive correction
    (:class:`~flotsim.case.schema_dispersion.DispersionKeys`)."""

    gravity: PositiveFloat = key(9.81, unit="m s-2", doc="Acceleration of gravity.")
    manning: NonNegativeFloat = key(0.0, unit="s m-1/3", doc=(
        "Manning's n of the whole bed (implicit friction); 0: frictionless."))
    limiter: Literal["minmod", "vanleer", "van_leer", "mc", "superbee", "none"] = key(
        "minmod", doc=(
        "Slope limiter of the MUSCL reconstruction (`van_leer` is `vanleer`); `none`: first "
        "order."))
    riemann: Literal["hll", "hllc", "roe"] = key("roe", doc=(
        "Riemann solver: `roe` (Roe's flux, HLLC's where Roe's is not safe), `hllc` or `hll`. Roe "
        "was chosen by work-precision."))
    scheme: Literal["unsplit", "split", "ctu"] = key("unsplit", doc=(
        "The 2D step: `unsplit` (one 2D predicted state), `split` (alternating x / y sweeps) or "
        "`ctu` (corner transport upwind)."))
    eddy_viscosity: NonNegativeFloat = key(0.0, unit="m2 s-1", doc=(
        "Constant turbulent eddy viscosity of the momentum equations; 0: off."))
    water_density: PositiveFloat = key(1000.0, unit="kg m-3", doc=(
        "Density of the water (buoyancy, pressure and structure forces)."))
    dry_depth: PositiveFloat = key(1e-6, unit="m", doc="Depth below which a cell counts as dry.")
    manning_file: str | None = key(None, doc=(
        "Raster of Manning's n (s m-1/3) per cell, relative to the case file; replaces `manning`, "
        "and `[[roughness]]` polygons override it. Needs `flotsim[gis]`."))
    manning_resampling: Resampling = key("bilinear", doc=(
        "How `manning_file` is resampled onto the grid."))


class BedSection(_Strict):
    """``[bed]``: exactly one of ``elevation``, ``profile`` or ``file``."""

    elevation: float | None = key(None, unit="m", doc=(
        "Constant bed elevation (absolute, in the datum of the case)."))
    profile: list[Pair] | None = key(None, unit="m", doc=(
        "Piecewise-linear bed along x, `[[x, z], ...]`."))
    file: str | None = key(None, doc=(
        "Bed raster (GeoTIFF, ESRI ASCII, NetCDF: anything GDAL reads), relative to the case "
        "file, resampled onto the grid. Needs `flotsim[gis]` except for ESRI ASCII."))
    resampling: Resampling = key("bilinear", doc=(
        "How `file` is resampled onto the grid: `bilinear`, `nearest` or `average` (block mean)."))

    @field_validator("profile")
    @classmethod
    def _profile(cls, v):
        return _check_table(v, "profile")

    @model_validator(mode="after")
    def _one(self):
        given = [k for k in ("elevation", "profile", "file") if getattr(self, k) is not None]
        if len(given) > 1:
            raise ValueError(f"give only one of elevation, profile, file (got {', '.join(given)})")
        return self


class Circle(_Strict):
    """A circular region: centre (m) and radius (m)."""

    centre: Pair = key(unit="m", doc="Centre `[x, y]`.")
    radius: PositiveFloat = key(unit="m", doc="Radius.")


class Solitary(_Strict):
    """``solitary = { height, depth, crest_x | crest_y, direction }``: the shallow-water
    solitary wave of height ``height`` (m) on still water of depth ``depth`` (m), crest at
    ``crest_x`` (or ``crest_y`` for the y directions, m), moving in ``direction``."""

    height: PositiveFloat = key(unit="m", doc="Wave height H above the still level.")
    depth: PositiveFloat = key(unit="m", doc="Still-water depth d the wave travels on.")
    crest_x: float | None = key(None, unit="m", doc="x of the crest (directions `+x`, `-x`).")
    crest_y: float | None = key(None, unit="m", doc="y of the crest (directions `+y`, `-y`).")
    direction: Literal["+x", "-x", "+y", "-y"] = key("+x", doc="Direction the wave travels.")

    @model_validator(mode="after")
    def _crest(self):
        want = "crest_x" if self.direction.endswith("x") else "crest_y"
        other = "crest_y" if want == "crest_x" else "crest_x"
        if getattr(self, want) is None:
            raise ValueError(f"direction {self.direction!r} needs {want}")
        if getattr(self, other) is not None:
            raise ValueError(f"direction {self.direction!r} takes {want}, not {other}")
        return self


class InitialRegion(_Strict):
    """``[[initial]]``: water in a region (whole domain where no region key is given)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              populate_by_name=True)

    x: Pair | None = key(None, unit="m", doc=(
        "The region's x range `[start, end]`; omitted: the whole extent."))
    y: Pair | None = key(None, unit="m", doc=(
        "The region's y range `[start, end]`; omitted: the whole extent."))
    polygon: list[Pair] | None = key(None, unit="m", doc="The region as a polygon `[[x, y], ...]`.")
    circle: Circle | None = key(None, doc=(
        "The region as a circle `{ centre = [x, y], radius = r }`."))
    level: float | None = key(None, unit="m", doc="Water surface level (absolute) in the region.")
    depth: NonNegativeFloat | None = key(None, unit="m", doc="Water depth in the region.")
    level_profile: list[Pair] | None = key(None, unit="m", doc=(
        "Water level varying along x, `[[x, level], ...]` (piecewise linear)."))
    level_file: str | None = key(None, doc=(
        "Raster of the water level (m, absolute), relative to the case file."))
    resampling: Resampling = key("bilinear", doc="How `level_file` is resampled onto the grid.")
    u: float = key(0.0, unit="m s-1", doc="Initial velocity, x component, where the region is wet.")
    v: float = key(0.0, unit="m s-1", doc="Initial velocity, y component, where the region is wet.")
    solitary: Solitary | None = key(None, doc=(
        "A shallow-water solitary wave added on top of the region's still level."))
    from_: str | None = key(None, alias="from", doc=(
        "Hot start: a NetCDF file (a flotsim `fields.nc`, or any CF file of level or depth "
        "(m) and velocity u, v (m/s) on a grid in the case's coordinates) whose state at "
        "`time` is interpolated onto the grid."))
    time: float | None = key(None, unit="s", doc=(
        "Hot start: the time (the file's clock) of the state taken from `from`; omitted: the "
        "file's last."))

    @field_validator("x")
    @classmethod
    def _x(cls, v):
        return _check_range(v, "x")

    @field_validator("y")
    @classmethod
    def _y(cls, v):
        return _check_range(v, "y")

    @field_validator("level_profile")
    @classmethod
    def _lp(cls, v):
        return _check_table(v, "level_profile")

    @field_validator("polygon")
    @classmethod
    def _poly(cls, v):
        if v is not None and len(v) < 3:
            raise ValueError("polygon needs at least three [x, y] vertices")
        return v

    @model_validator(mode="after")
    def _one(self):
        keys = ("level", "depth", "level_profile", "level_file", "from_")
        given = [k.rstrip("_") for k in keys if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of level, depth, level_profile, level_file, from"
                + (f" (got {', '.join(given)})" if given else ""))
        if self.from_ is not None:
            other = [k for k in ("solitary",) if getattr(self, k) is not None]
            other += [k for k in ("u", "v") if getattr(self, k) != 0.0]
            if other:
                raise ValueError(f"{other[0]} does not go with from (the file gives the "
                                 "velocity)")
        elif self.time is not None:
            raise ValueError("time needs from")
        return self


class _SeriesKeys(FileForcingKeys, _Strict):
    """A time series from a CSV file instead of inline values: ``file`` (relative to the case
    file; first column time in s), ``column`` (default: the second) and ``offset`` (added to
    the values, default 0).

    With ``variable``, ``file`` instead holds values that vary along the side
    (:class:`~flotsim.case.schema_forcing.FileForcingKeys`)."""

    file: str | None = key(None, doc=(
        "CSV file of the series (header row; first column time in s, strictly increasing), "
        "relative to the case file; instead of inline values."))
    column: str | None = key(None, doc="The value column of `file`. Omitted: the second column.")
    offset: float = key(0.0, doc=(
        "Added to the values of the series (in their unit: m for levels, m2 s-1 for a "
        "discharge)."))

    def _one_source(self, key: str):
        given = getattr(self, key) is not None
        if self._forced_along_side(key, given):
            return self
        if given == (self.file is not None):
            raise ValueError(f"give exactly one of {key}, file")
        if self.column is not None and self.file is None:
            raise ValueError("column needs file")
        return self


class DischargeBoundary(_SeriesKeys):
    """``{ type = "discharge", q = ... }``: unit discharge into the domain (m^2/s)."""

    type: Literal["discharge"] = key(doc="A prescribed discharge into the domain.")
    q: Hydrograph | None = key(None, unit="m2 s-1", doc=(
        "Unit discharge into the domain, per metre of side: a constant or `[[t, q], ...]`."))

    @field_validator("q")
    @classmethod
    def _q(cls, v):
        if isinstance(v, list):
            _check_table(v, "q", "time")
            if any(p[1] < 0 for p in v):
                raise ValueError("q must be >= 0 (discharge into the domain)")
        elif v is not None and v < 0:
            raise ValueError("q must be >= 0 (discharge into the domain)")
        return v

    @model_validator(mode="after")
    def _source(self):
        velocity = [k for k in ("u", "v", "hu", "hv") if getattr(self, k) is not None]
        if velocity:
            raise ValueError(f"{velocity[0]}: a discharge side takes no velocity (u, v, hu, "
                             "hv go with level and wave sides)")
        return self._one_source("q")


class LevelBoundary(_SeriesKeys):
    """``{ type = "level", level = ... }``: prescribed water level (m, absolute)."""

    type: Literal["level"] = key(doc=(
        "A prescribed water level (velocity extrapolated from inside)."))
    level: Hydrograph | None = key(None, unit="m", doc=(
        "Water level (absolute): a constant or `[[t, level], ...]`."))

    @field_validator("level")
    @classmethod
    def _lvl(cls, v):
        if isinstance(v, list):
            _check_table(v, "level", "time")
        return v

    @model_validator(mode="after")
    def _source(self):
        return self._one_source("level")


class WaveBoundary(LevelBoundary):
    """``{ type = "wave", level = ... }``: an incoming long wave of prescribed level (m,
    absolute); outgoing waves leave (characteristic, Flather-type side).  ``still_level``
    (m, default: the first value of the series) is the level of still water at the side."""

    type: Literal["wave"] = key(doc=(
        "An incoming long wave of prescribed level; outgoing waves leave (characteristic side)."))
    still_level: float | None = key(None, unit="m", doc=(
        "Still-water level at the side, about which the incoming wave is measured. Omitted: the "
        "first value of the series."))


class SimpleBoundary(_Strict):
    """``{ type = "wall" }`` or ``{ type = "open" }`` (same as the plain strings)."""

    type: Literal["wall", "open"] = key(doc="A reflecting wall or an open (transmissive) side.")


_Condition = DischargeBoundary | LevelBoundary | WaveBoundary | SimpleBoundary
BoundarySpec = (
    Literal["wall", "open"]
    | Annotated[_Condition, Field(discriminator="type")]
)


class BoundariesSection(_Strict):
    """``[boundaries]``: one condition per side (default: walls)."""

    west: BoundarySpec = key("wall", doc="Condition of the west side (x = x start).")
    east: BoundarySpec = key("wall", doc="Condition of the east side (x = x end).")
    south: BoundarySpec = key("wall", doc="Condition of the south side (y = y start).")
    north: BoundarySpec = key("wall", doc="Condition of the north side (y = y end).")


class _SegmentKeys(_Strict):
    """Where a ``[[boundary_segments]]`` entry lies: ``side`` and the coordinate along it,
    ``from`` .. ``to`` (m; y on west/east, x on south/north)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    side: Literal["west", "east", "south", "north"] = key(doc="The side the segment lies on.")
    from_: float = key(alias="from", unit="m", doc=(
        "Start of the segment along its side (y on west/east, x on south/north)."))
    to: float = key(unit="m", doc="End of the segment along its side (greater than `from`).")

    @model_validator(mode="after")
    def _range(self):
        if not self.to > self.from_:
            raise ValueError(f"to ({self.to}) must be greater than from ({self.from_})")
        return self


class DischargeSegment(DischargeBoundary, _SegmentKeys):
    """A discharge entering through part of a side."""


class LevelSegment(LevelBoundary, _SegmentKeys):
    """A prescribed level on part of a side."""


class WaveSegment(WaveBoundary, _SegmentKeys):
    """An incoming-wave condition on part of a side."""


class SimpleSegment(SimpleBoundary, _SegmentKeys):
    """A wall or open part of a side."""


SegmentSpec = Annotated[DischargeSegment | LevelSegment | WaveSegment | SimpleSegment,
                        Field(discriminator="type")]


class Gauge(_Strict):
    """``[[gauges]]``: a named point (m) where depth, level and velocity are recorded."""

    name: str = key(min_length=1, doc="Name of the gauge (the `gauge` column of `gauges.csv`).")
    x: float = key(unit="m", doc="x of the gauge.")
    y: float | None = key(None, unit="m", doc="y of the gauge (omit in 1D).")


class StructureSpec(_Strict):
    """``[[structures]]``: a solid polygon (m) that acts as a wall for the flow, or
    ``file`` (+ ``layer``, ``name_field``, ``where``): one structure per polygon of a vector
    layer (expanded into polygons when the case is loaded, :mod:`flotsim.case.sources`)."""

    name: str | None = key(default=None, min_length=1, doc=(
        "Name of the structure (`structure_forces.csv`, `impacts.csv`); with `file`, the prefix "
        "of the names."))
    polygon: list[Pair] | None = key(None, unit="m", doc=(
        "The structure's footprint `[[x, y], ...]` (at least three vertices)."))
    file: str | None = key(None, doc=(
        "Vector file (GeoPackage, Shapefile, GeoJSON) whose polygons are structures, one each. "
        "Needs `flotsim[gis]`."))
    layer: str | None = key(None, doc="Layer of `file`. Omitted: its first.")
    name_field: str | None = key(None, doc=(
        "Attribute of `file` that names each structure. Omitted: `<name or file stem>-<k>`."))
    where: str | None = key(None, doc="SQL filter of the features of `file` (`\"height > 3\"`).")

    @field_validator("polygon")
    @classmethod
    def _poly(cls, v):
        if v is not None and len(v) < 3:
            raise ValueError("polygon needs at least three [x, y] vertices")
        return v

    @model_validator(mode="after")
    def _one(self):
        if (self.polygon is None) == (self.file is None):
            raise ValueError("give exactly one of polygon, file")
        if self.polygon is not None:
            if self.name is None:
                raise ValueError("a structure polygon needs a name")
            given = [k for k in ("layer", "name_field", "where") if getattr(self, k)]
            if given:
                raise ValueError(f"{', '.join(given)} go with file, not polygon")
        return self


class OutputSection(_Strict):
    """``[output]``: which outputs to write."""

    fields: bool = key(True, doc="Write `fields.nc`.")
    plots: bool = key(True, doc="Write the PNG plots.")
    checkpoint_interval: PositiveFloat | None = key(None, unit="s", doc=(
        "Simulated time between checkpoints (`checkpoint.npz`). Omitted: none (SIGINT/SIGTERM "
        "still write one)."))
    maxima: bool = key(True, doc=(
        "Write `maxima.nc` (per-cell maxima and arrival times, tracked at every step)."))
    arrival_depth: PositiveFloat = key(0.01, unit="m", doc=(
        "Depth whose first exceedance is a cell's arrival time in `maxima.nc`."))
    gis: bool = key(False, doc=(
        "Also write the GIS files (GeoTIFF maps, `debris.gpkg`; as `flotsim export --gis`)."))
    conserved: bool = key(False, doc=(
        "Also write the exact state of the flow in `fields.nc` (`hu`, `hv`, `level` stored "
        "relative to the model's datum with a CF `add_offset`, the step count and the "
        "wave-speed ratio), so that a hot start from one of its frames continues the run "
        "bitwise (one more grid pair per frame)."))


class DebrisModelSection(_Strict):
    """``[debris_model]``: the coupling and contact parameters of all bodies."""

    beta: PositiveFloat = key(1.0, doc=(
        "Velocity factor β of the pressure force (Eq. 5 of Xiong et al. 2018)."))
    force_model: Literal["pressure", "drag"] = key("pressure", doc=(
        "Flow force on the bodies: `pressure` (hydrostatic and hydrodynamic pressure, Eqs. 5-6) "
        "or `drag` (quadratic drag)."))
    drag_coefficient: PositiveFloat = key(1.2, doc=(
        "Drag coefficient C_d of `force_model = \"drag\"`."))
    restitution: Annotated[float, Field(gt=0.0, le=1.0)] = key(0.5, doc=(
        "Normal coefficient of restitution of every contact (body-body, walls, structures)."))
    friction: NonNegativeFloat = key(0.4, doc="Coulomb friction coefficient of the contacts.")
    bed_friction: NonNegativeFloat = key(0.5, doc=(
        "Static Coulomb friction coefficient between a grounded body and the bed."))
    kinetic_bed_friction: NonNegativeFloat | None = key(None, doc=(
        "Kinetic Coulomb coefficient of a sliding grounded body (at most `bed_friction`). "
        "Omitted: equal to `bed_friction`."))
    two_way: bool = key(True, doc="Two-way coupling (the bodies act on the flow); false: one-way.")
    stiffness: PositiveFloat | None = key(None, unit="N m-1", doc=(
        "Contact normal stiffness of the bodies without their own `contact_stiffness`. Omitted: "
        "derived from the bodies' masses (a numerical value that keeps overlaps small)."))
    face_samples: Annotated[int, Field(ge=1, le=64)] = key(5, doc=(
        "Points sampled along each submerged face for the pressure force (several turn a long log "
        "in a shear flow)."))
    sleep_speed: NonNegativeFloat = key(1e-9, unit="m s-1", doc=(
        "Speed below which a body at rest in still water sleeps: the exchange skips it, changing "
        "its velocity by at most this much a step (0: only bodies over dry ground or in exactly "
        "still water)."))
    freeze_jams: bool = key(True, doc=(
        "Freeze the jams at racks and bridges while they rest: bodies held still against a "
        "rack's bars or a bridge's piers or deck keep their flow force and counter-force, "
        "their force on the structure is the cluster's force balance, and the DEM no longer "
        "sub-steps them until the flow force changes or a body hits them (false: every jam "
        "is sub-stepped)."))


class DebrisSpec(_Strict):
    """``[[debris]]``: one rigid floating body."""

    name: str = key(min_length=1, doc="Name of the body (the `body` column of `debris.csv`).")
    shape: Literal["disc", "cylinder", "box"] = key(doc=(
        "`disc` (radius, thickness), `cylinder` (a log: length, radius) or `box` (length, width, "
        "height)."))
    length: PositiveFloat | None = key(None, unit="m", doc=(
        "Length (cylinder axis, box length along the heading)."))
    radius: PositiveFloat | None = key(None, unit="m", doc="Radius (disc, cylinder).")
    thickness: PositiveFloat | None = key(None, unit="m", doc="Thickness of a disc.")
    width: PositiveFloat | None = key(None, unit="m", doc="Width of a box, across the heading.")
    height: PositiveFloat | None = key(None, unit="m", doc="Height of a box.")
    density: PositiveFloat = key(unit="kg m-3", doc=(
        "Density of the body (its mass over its volume)."))
    x: float = key(unit="m", doc="Initial x of the body's centre.")
    y: float | None = key(None, unit="m", doc="Initial y of the body's centre (omit in 1D).")
    heading: float = key(0.0, unit="degree", doc=(
        "Initial heading of the log axis or box length, counter-clockwise from +x."))
    u: float = key(0.0, unit="m s-1", doc="Initial velocity, x component.")
    v: float = key(0.0, unit="m s-1", doc="Initial velocity, y component.")
    contact_stiffness: PositiveFloat | None = key(None, unit="N m-1", doc=(
        "The body's effective contact stiffness, overriding `[debris_model] stiffness`: k against "
        "a wall or structure, in series k_i k_j / (k_i + k_j) with another body."))

    @model_validator(mode="after")
    def _dims(self):
        needed = {"disc": ("radius", "thickness"), "cylinder": ("length", "radius"),
                  "box": ("length", "width", "height")}[self.shape]
        missing = [k for k in needed if getattr(self, k) is None]
        if missing:
            raise ValueError(f"a {self.shape} needs {', '.join(needed)}: missing "
                             f"{', '.join(missing)}")
        extra = [k for k in ("length", "radius", "thickness", "width", "height")
                 if k not in needed and getattr(self, k) is not None]
        if extra:
            raise ValueError(f"a {self.shape} takes {', '.join(needed)}, not {', '.join(extra)}")
        return self


class ParallelSection(_Strict):
    """``[parallel]``: how a run under ``mpiexec`` cuts the grid among its processes."""

    ranks: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]] | None = key(None, doc=(
        "The process grid `[px, py]` of a run under `mpiexec` (blocks along x, along y). Omitted: "
        "the one that minimises the largest block's work plus halo. Ignored in a serial run."))


class CaseSchema(_Strict):
    """A whole case file."""

    name: str = key("case", doc=(
        "Name of the case (the default output folder `flotsim-out/<name>/`)."))
    description: str = key("", doc="Free text describing the case.")
    time: TimeSection = key(doc="`[time]`: duration and output schedule.")
    grid: GridSection = key(doc="`[grid]`: extent and cells.")
    physics: PhysicsSection = key(PhysicsSection(), doc=(
        "`[physics]`: constants, friction and numerics."))
    bed: BedSection = key(BedSection(elevation=0.0), doc="`[bed]`: the bed elevation.")
    initial: list[InitialRegion] = key(default_factory=list, doc=(
        "`[[initial]]`: the water at t = 0, region by region (later entries override earlier ones "
        "where they overlap). None: dry."))
    boundaries: BoundariesSection = key(BoundariesSection(), doc=(
        "`[boundaries]`: the condition of each side (default walls)."))
    boundary_segments: list[SegmentSpec] = key(default_factory=list, doc=(
        "`[[boundary_segments]]`: conditions on parts of sides (later entries override earlier "
        "ones)."))
    gauges: list[Gauge] = key(default_factory=list, doc=(
        "`[[gauges]]`: points where depth, level and velocity are recorded (`gauges.csv`)."))
    gauge_lines: list[GaugeLine] = key(default_factory=list, doc=(
        "`[[gauge_lines]]`: rows of gauges, one entry each (e.g. along the side of an inner "
        "run that this run feeds)."))
    structures: list[StructureSpec] = key(default_factory=list, doc=(
        "`[[structures]]`: solid obstacles, walls for the flow and the bodies."))
    bridges: list[BridgeSpec] = key(default_factory=list, doc=(
        "`[[bridges]]`: bridge decks over the flow, obstacles for bodies up to their soffit."))
    output: OutputSection = key(OutputSection(), doc="`[output]`: which outputs to write.")
    debris_model: DebrisModelSection = key(DebrisModelSection(), doc=(
        "`[debris_model]`: coupling and contact parameters of all bodies."))
    debris: list[DebrisSpec] = key(default_factory=list, doc=(
        "`[[debris]]`: the floating bodies, one entry each."))
    roughness: list[RoughnessSpec] = key(default_factory=list, doc=(
        "`[[roughness]]`: Manning's n in land-use polygons (later entries win)."))
    debris_source: list[DebrisSourceSpec] = key(default_factory=list, doc=(
        "`[[debris_source]]`: many bodies from a point layer or generated in an area."))
    parallel: ParallelSection = key(ParallelSection(), doc=(
        "`[parallel]`: how a run under `mpiexec` cuts the grid."))
    culverts: list[CulvertSpec] = key(default_factory=list, doc=(
        "`[[culverts]]`: barrels carrying water from an inlet to an outlet (HDS-5)."))
    racks: list[RackSpec] = key(default_factory=list, doc=(
        "`[[racks]]`: rows of bars, expanded into `[[structures]]` when the case is loaded."))
