"""Case-file keys of nesting (issue 30): the keys of a side forced from a file that varies
along it (mixed into the ``level``, ``wave`` and ``discharge`` conditions of
:mod:`flotsim.case.schema`), and ``[[gauge_lines]]``.  Reading the files is
:mod:`flotsim.io.forcing`, building the side's profile :mod:`flotsim.case.forcing`."""

from __future__ import annotations

from typing import Annotated

from pydantic import BaseModel, ConfigDict, Field

from flotsim.case.keys import key

PositiveFloat = Annotated[float, Field(gt=0.0)]
Pair = tuple[float, float]

#: the keys of a side forced from a file varying along it
FILE_FORCING_KEYS = ("variable", "u", "v", "hu", "hv", "crs", "time_offset",
                     "reference_time", "stations")


class FileForcingKeys(BaseModel):
    """With ``variable``, a condition's ``file`` holds values that vary along the side: a
    NetCDF grid (time, x | y | y, x), stations (NetCDF with a station dimension and ``x``,
    ``y``) or a CSV of stations in the long layout of ``gauges.csv``."""

    variable: str | None = key(None, doc=(
        "Name of the value in a file varying along the side (NetCDF variable or CSV "
        "column): the level (m, absolute) or the discharge into the domain (m2 s-1)."))
    u: str | None = key(None, doc=(
        "Level and wave sides: file variable of the x velocity (m s-1) that enters."))
    v: str | None = key(None, doc=(
        "Level and wave sides: file variable of the y velocity (m s-1) that enters."))
    hu: str | None = key(None, doc=(
        "Instead of `u`: file variable of the x unit discharge (m2 s-1)."))
    hv: str | None = key(None, doc=(
        "Instead of `v`: file variable of the y unit discharge (m2 s-1)."))
    crs: str | None = key(None, doc=(
        "Coordinate system of the file's x, y (`\"EPSG:4326\"`); needs `grid.crs`. Omitted: "
        "the case's."))
    time_offset: float = key(0.0, unit="s", doc=(
        "The file's time at the run's t = 0: run time = file time − `time_offset`."))
    reference_time: str | None = key(None, doc=(
        "ISO date and time of the run's t = 0, for a file whose time is a date "
        "(`\"2011-03-11T06:30:00\"`). Omitted: the date in the time units."))
    stations: str | None = key(None, doc=(
        "Station files: only the stations whose name matches this pattern (`\"west-*\"`, "
        "fnmatch). Omitted: all."))

    def _forced_along_side(self, key: str, given: bool) -> bool:
        """Check the keys of a file varying along the side; True when ``variable`` is used
        (``key``: the inline value's key, ``given``: whether it is given)."""
        if self.variable is not None:
            if given:
                raise ValueError(f"give only one of {key}, variable")
            if self.file is None:
                raise ValueError("variable needs file")
            if self.column is not None:
                raise ValueError("column goes with a time series file, not with variable")
            if self.u is not None and self.hu is not None:
                raise ValueError("give only one of u, hu")
            if self.v is not None and self.hv is not None:
                raise ValueError("give only one of v, hv")
            if (self.u or self.v) and (self.hu or self.hv):
                raise ValueError("give velocities (u, v) or unit discharges (hu, hv), "
                                 "not both")
            return True
        for k in FILE_FORCING_KEYS[1:]:
            if getattr(self, k) not in (None, 0.0):
                what = "a velocity without a level" if k in ("u", "v", "hu", "hv") else k
                raise ValueError(f"{what}: {k} needs variable (the file's level or "
                                 "discharge)")
        return False


class GaugeLine(BaseModel):
    """``[[gauge_lines]]``: a row of gauges ``<name>-1``, ``<name>-2``, ... from ``from`` to
    ``to`` every ``spacing`` (the last at ``to`` when the length is a whole number of
    spacings): e.g. along the side of an inner run that an outer run feeds."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False,
                              populate_by_name=True)

    name: str = key(min_length=1, doc="Prefix of the gauge names.")
    from_: Pair = key(alias="from", unit="m", doc="First gauge `[x, y]`.")
    to: Pair = key(unit="m", doc="End of the line `[x, y]`.")
    spacing: PositiveFloat = key(unit="m", doc="Distance between gauges.")
