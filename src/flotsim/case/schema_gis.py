"""Case-file sections of georeferenced inputs: ``[[roughness]]`` and ``[[debris_source]]``
(the GIS keys of ``[grid]``, ``[bed]``, ``[physics]`` and ``[[structures]]`` are in
:mod:`flotsim.case.schema`).  Reading the files is :mod:`flotsim.io.gis`; expanding the
sources into ordinary structures and bodies is :mod:`flotsim.case.sources`."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from flotsim.case.keys import key

PositiveFloat = Annotated[float, Field(gt=0.0)]
Pair = tuple[float, float]
Resampling = Literal["bilinear", "nearest", "average"]
#: a fixed value or a range ``[min, max]`` drawn uniformly
PositiveOrRange = PositiveFloat | tuple[PositiveFloat, PositiveFloat]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


def _check_polygon(v):
    if v is not None and len(v) < 3:
        raise ValueError("polygon needs at least three [x, y] vertices")
    return v


def _check_ranges(values: dict) -> None:
    for name, v in values.items():
        if isinstance(v, tuple) and not v[1] >= v[0]:
            raise ValueError(f"{name} range must be [min, max] with max >= min, got {list(v)}")


class RoughnessSpec(_Strict):
    """``[[roughness]]``: Manning n (s/m^(1/3)) in land-use polygons (later entries win)."""

    manning: Annotated[float, Field(ge=0.0)] = key(unit="s m-1/3", doc=(
        "Manning's n inside the polygons."))
    file: str | None = key(None, doc=(
        "Vector file of land-use polygons, relative to the case file. Needs `flotsim[gis]`."))
    layer: str | None = key(None, doc="Layer of `file`. Omitted: its first.")
    where: str | None = key(None, doc=(
        "SQL filter of the features of `file` (`\"use = 'meadow'\"`)."))
    polygon: list[Pair] | None = key(None, unit="m", doc=(
        "A polygon `[[x, y], ...]` instead of a file."))

    @field_validator("polygon")
    @classmethod
    def _poly(cls, v):
        return _check_polygon(v)

    @model_validator(mode="after")
    def _one(self):
        if (self.file is None) == (self.polygon is None):
            raise ValueError("give exactly one of file, polygon")
        if self.file is None and (self.layer or self.where):
            raise ValueError("layer and where go with file")
        return self


class DebrisSourceSpec(_Strict):
    """``[[debris_source]]``: many bodies from a point layer, or generated in an area.

    Point layer (no ``count``): one body per point of ``file``; attribute columns named like
    the ``[[debris]]`` keys (``shape``, ``length``, ``density``, ``heading``...) give each
    body's values, the keys of this section the defaults.  Generator (``count``): ``count``
    bodies placed at random without overlap inside ``polygon`` or the polygons of ``file``,
    with sizes, ``density`` and ``heading`` fixed or drawn uniformly from ``[min, max]``
    (``heading = "random"``: 0-360 degrees), reproducibly from ``seed``.
    """

    name: str = key(min_length=1, doc="Prefix of the bodies' names: `<name>-1`, `<name>-2`, ...")
    file: str | None = key(None, doc=(
        "Point layer (one body per point) or, with `count`, polygon layer of the areas. Needs "
        "`flotsim[gis]`."))
    layer: str | None = key(None, doc="Layer of `file`. Omitted: its first.")
    where: str | None = key(None, doc="SQL filter of the features of `file`.")
    polygon: list[Pair] | None = key(None, unit="m", doc=(
        "The generator's area `[[x, y], ...]` instead of a file."))
    count: Annotated[int, Field(ge=1, le=1_000_000)] | None = key(None, doc=(
        "Number of bodies the generator places at random, without overlap, in the area."))
    shape: Literal["disc", "cylinder", "box"] | None = key(None, doc=(
        "Shape of the bodies (as `[[debris]] shape`)."))
    length: PositiveOrRange | None = key(None, unit="m", doc=(
        "Length: a value or a range `[min, max]` drawn uniformly."))
    radius: PositiveOrRange | None = key(None, unit="m", doc=(
        "Radius: a value or a range `[min, max]`."))
    thickness: PositiveOrRange | None = key(None, unit="m", doc=(
        "Disc thickness: a value or a range `[min, max]`."))
    width: PositiveOrRange | None = key(None, unit="m", doc=(
        "Box width: a value or a range `[min, max]`."))
    height: PositiveOrRange | None = key(None, unit="m", doc=(
        "Box height: a value or a range `[min, max]`."))
    density: PositiveOrRange | None = key(None, unit="kg m-3", doc=(
        "Density: a value or a range `[min, max]`."))
    heading: float | tuple[float, float] | Literal["random"] = key(0.0, unit="degree", doc=(
        "Heading: a value, a range `[min, max]` or `\"random\"` (0-360)."))
    u: float = key(0.0, unit="m s-1", doc="Initial velocity of every body, x component.")
    v: float = key(0.0, unit="m s-1", doc="Initial velocity of every body, y component.")
    contact_stiffness: PositiveOrRange | None = key(None, unit="N m-1", doc=(
        "Effective contact stiffness of every body (as in `[[debris]]`): a value or a range."))
    seed: int = key(0, doc=(
        "Seed of the generator's random draws (the same seed places the same bodies)."))
    spacing: Annotated[float, Field(ge=0.0)] = key(0.0, unit="m", doc=(
        "Smallest clear distance between generated bodies."))

    @field_validator("polygon")
    @classmethod
    def _poly(cls, v):
        return _check_polygon(v)

    @model_validator(mode="after")
    def _mode(self):
        _check_ranges({k: getattr(self, k) for k in ("length", "radius", "thickness", "width",
                                                     "height", "density", "heading",
                                                     "contact_stiffness")})
        if self.count is None:
            if self.file is None:
                raise ValueError("give file (a point layer), or count with polygon or file "
                                 "(an area)")
            if self.polygon is not None:
                raise ValueError("polygon needs count (the generator)")
            return self
        if (self.file is None) == (self.polygon is None):
            raise ValueError("the generator (count) needs exactly one of polygon, file")
        if self.shape is None:
            raise ValueError("the generator (count) needs shape")
        if self.density is None:
            raise ValueError("the generator (count) needs density")
        return self
