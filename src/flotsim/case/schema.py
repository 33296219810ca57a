"""The case-file schema: every key a case may hold, its type, unit and default.

The names here are the public contract of the case file and of the Python API
(``flotsim.Case``): a key is spelled the same in both.  Unknown keys are rejected.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from flotsim.case.schema_forcing import FileForcingKeys, GaugeLine
from flotsim.case.schema_gis import DebrisSourceSpec, Resampling, RoughnessSpec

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

    end: PositiveFloat
    output_interval: PositiveFloat | None = None
    gauge_interval: PositiveFloat = 0.01
    cfl: Annotated[float, Field(gt=0.0, le=1.0)] | None = None
    #: stop with an error if the step falls below this (s): a collapsing time step
    min_time_step: PositiveFloat = 1e-9


class GridSection(_Strict):
    """``[grid]``: extent (m) and cell size (m); omit ``y`` for a 1D run."""

    x: Pair
    y: Pair | None = None
    cell_size: PositiveFloat
    #: flume width (m) of a 1D run (spreads debris counter-forces); ignored in 2D
    width: PositiveFloat = 1.0
    #: coordinate system of x, y ("EPSG:32610"); omitted: the bed raster's (projected, m)
    crs: str | None = None

    @field_validator("x")
    @classmethod
    def _x(cls, v):
        return _check_range(v, "x")

    @field_validator("y")
    @classmethod
    def _y(cls, v):
        return _check_range(v, "y")


class PhysicsSection(_Strict):
    """``[physics]``: constants, friction and numerics."""

    gravity: PositiveFloat = 9.81
    manning: NonNegativeFloat = 0.0
    limiter: Literal["minmod", "vanleer", "van_leer", "mc", "superbee", "none"] = "minmod"
    #: the Riemann solver: ``roe`` (Roe's flux, HLLC's where Roe's is not safe), ``hllc``
    #: or ``hll``; roe was chosen by work-precision (README, "The default 2D scheme")
    riemann: Literal["hll", "hllc", "roe"] = "roe"
    #: the 2D step: ``unsplit`` (one 2D predicted state), ``split`` (alternating x / y
    #: sweeps) or ``ctu`` (corner transport upwind); see flotsim.swe.model.SWEParameters
    scheme: Literal["unsplit", "split", "ctu"] = "unsplit"
    eddy_viscosity: NonNegativeFloat = 0.0
    water_density: PositiveFloat = 1000.0
    dry_depth: PositiveFloat = 1e-6
    #: Manning n from a raster (replaces ``manning``; ``[[roughness]]`` polygons override it)
    manning_file: str | None = None
    manning_resampling: Resampling = "bilinear"


class BedSection(_Strict):
    """``[bed]``: exactly one of ``elevation``, ``profile`` or ``file``."""

    elevation: float | None = None
    profile: list[Pair] | None = None
    #: any raster GDAL reads (GeoTIFF, ESRI ASCII, NetCDF), resampled onto the grid
    file: str | None = None
    resampling: Resampling = "bilinear"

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

    centre: Pair
    radius: PositiveFloat


class Solitary(_Strict):
    """``solitary = { height, depth, crest_x | crest_y, direction }``: the shallow-water
    solitary wave of height ``height`` (m) on still water of depth ``depth`` (m), crest at
    ``crest_x`` (or ``crest_y`` for the y directions, m), moving in ``direction``."""

    height: PositiveFloat
    depth: PositiveFloat
    crest_x: float | None = None
    crest_y: float | None = None
    direction: Literal["+x", "-x", "+y", "-y"] = "+x"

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

    x: Pair | None = None
    y: Pair | None = None
    polygon: list[Pair] | None = None
    circle: Circle | None = None
    level: float | None = None
    depth: NonNegativeFloat | None = None
    level_profile: list[Pair] | None = None
    level_file: str | None = None
    #: how level_file is resampled onto the grid
    resampling: Resampling = "bilinear"
    u: float = 0.0
    v: float = 0.0
    #: a solitary wave added on top of the region's still level
    solitary: Solitary | None = None
    from_: str | None = Field(None, alias="from", description=(
        "hot start: a NetCDF file (a flotsim fields.nc, or any CF file of level or depth "
        "(m) and velocity u, v (m/s) on a grid in the case's coordinates) whose state at "
        "``time`` is interpolated onto the grid"))
    time: float | None = Field(None, description=(
        "hot start: the time (s, the file's clock) of the state taken from ``from``; "
        "omitted: the file's last"))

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

    file: str | None = None
    column: str | None = None
    offset: float = Field(0.0, description="added to the values (m for levels, m^2/s for "
                          "a discharge)")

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

    type: Literal["discharge"]
    q: Hydrograph | None = None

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

    type: Literal["level"]
    level: Hydrograph | None = None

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

    type: Literal["wave"]
    still_level: float | None = None


class SimpleBoundary(_Strict):
    """``{ type = "wall" }`` or ``{ type = "open" }`` (same as the plain strings)."""

    type: Literal["wall", "open"]


_Condition = DischargeBoundary | LevelBoundary | WaveBoundary | SimpleBoundary
BoundarySpec = (
    Literal["wall", "open"]
    | Annotated[_Condition, Field(discriminator="type")]
)


class BoundariesSection(_Strict):
    """``[boundaries]``: one condition per side (default: walls)."""

    west: BoundarySpec = "wall"
    east: BoundarySpec = "wall"
    south: BoundarySpec = "wall"
    north: BoundarySpec = "wall"


class _SegmentKeys(_Strict):
    """Where a ``[[boundary_segments]]`` entry lies: ``side`` and the coordinate along it,
    ``from`` .. ``to`` (m; y on west/east, x on south/north)."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    side: Literal["west", "east", "south", "north"]
    from_: float = Field(alias="from")
    to: float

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

    name: str = Field(min_length=1)
    x: float
    y: float | None = None


class StructureSpec(_Strict):
    """``[[structures]]``: a solid polygon (m) that acts as a wall for the flow, or
    ``file`` (+ ``layer``, ``name_field``, ``where``): one structure per polygon of a vector
    layer (expanded into polygons when the case is loaded, :mod:`flotsim.case.sources`)."""

    name: str | None = Field(default=None, min_length=1)
    polygon: list[Pair] | None = None
    file: str | None = None
    layer: str | None = None
    name_field: str | None = None
    where: str | None = None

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

    fields: bool = True
    plots: bool = True
    #: simulated seconds between checkpoints (``checkpoint.npz``); omitted: none
    checkpoint_interval: PositiveFloat | None = None
    #: write maxima.nc (per-cell maxima and arrival times, tracked at every step)
    maxima: bool = True
    #: depth (m) whose first exceedance is a cell's arrival time in maxima.nc
    arrival_depth: PositiveFloat = 0.01
    #: also write the GIS files (GeoTIFF maps, debris.gpkg; see ``flotsim export --gis``)
    gis: bool = False


class DebrisModelSection(_Strict):
    """``[debris_model]``: the coupling and contact parameters of all bodies."""

    beta: PositiveFloat = 1.0
    force_model: Literal["pressure", "drag"] = "pressure"
    drag_coefficient: PositiveFloat = 1.2
    restitution: Annotated[float, Field(gt=0.0, le=1.0)] = 0.5
    friction: NonNegativeFloat = 0.4
    bed_friction: NonNegativeFloat = 0.5
    kinetic_bed_friction: NonNegativeFloat | None = None
    two_way: bool = True
    #: contact normal stiffness (N/m) of the bodies without their own ``contact_stiffness``;
    #: omitted: derived from the bodies' masses (a numerical value that keeps overlaps small)
    stiffness: PositiveFloat | None = None
    #: points sampled along each submerged face (several turn a long log in a shear flow)
    face_samples: Annotated[int, Field(ge=1, le=64)] = 5
    #: speed (m/s) below which a body at rest in still water sleeps: the exchange skips it,
    #: changing its velocity by at most this much a step (bodies over dry ground sleep
    #: exactly whatever it is; 0: only those and bodies in exactly still water)
    sleep_speed: NonNegativeFloat = 1e-9


class DebrisSpec(_Strict):
    """``[[debris]]``: one rigid floating body."""

    name: str = Field(min_length=1)
    shape: Literal["disc", "cylinder", "box"]
    length: PositiveFloat | None = None
    radius: PositiveFloat | None = None
    thickness: PositiveFloat | None = None
    width: PositiveFloat | None = None
    height: PositiveFloat | None = None
    density: PositiveFloat
    x: float
    y: float | None = None
    heading: float = 0.0
    u: float = 0.0
    v: float = 0.0
    #: the body's effective contact stiffness (N/m), overriding ``[debris_model] stiffness``:
    #: k against a rigid wall or structure, in series k_i k_j / (k_i + k_j) with another body
    contact_stiffness: PositiveFloat | None = None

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

    #: the process grid ``[px, py]`` (blocks along x, along y); omitted: the one that
    #: minimises the largest block's work plus halo.  Ignored in a serial run.
    ranks: tuple[Annotated[int, Field(ge=1)], Annotated[int, Field(ge=1)]] | None = None


class CaseSchema(_Strict):
    """A whole case file."""

    name: str = "case"
    description: str = ""
    time: TimeSection
    grid: GridSection
    physics: PhysicsSection = PhysicsSection()
    bed: BedSection = BedSection(elevation=0.0)
    initial: list[InitialRegion] = Field(default_factory=list)
    boundaries: BoundariesSection = BoundariesSection()
    boundary_segments: list[SegmentSpec] = Field(default_factory=list)
    gauges: list[Gauge] = Field(default_factory=list)
    gauge_lines: list[GaugeLine] = Field(default_factory=list)
    structures: list[StructureSpec] = Field(default_factory=list)
    output: OutputSection = OutputSection()
    debris_model: DebrisModelSection = DebrisModelSection()
    debris: list[DebrisSpec] = Field(default_factory=list)
    roughness: list[RoughnessSpec] = Field(default_factory=list)
    debris_source: list[DebrisSourceSpec] = Field(default_factory=list)
    parallel: ParallelSection = ParallelSection()
