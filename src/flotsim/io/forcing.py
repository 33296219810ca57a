"""Reading forcing files: values over time at stations or on a grid (NetCDF or CSV).

The readers know nothing of the case or its sides (that is :mod:`flotsim.case.forcing`);
they turn a file into a :class:`ForcingFile`: times in seconds, positions, and the arrays of
the requested variables in SI units.

Layouts read:

- **NetCDF, gridded**: each variable has a time dimension and one (``x`` or ``y``) or two
  (``y``, ``x``) spatial dimensions with coordinate variables; a flotsim ``fields.nc`` is one.
- **NetCDF, stations**: each variable has dimensions (time, station), and the file has
  variables ``x`` and ``y`` (or ``lon``/``longitude``, ``lat``/``latitude``) over the station
  dimension; station names from a string variable of that dimension when there is one.
- **CSV, stations**: the long layout of flotsim's ``gauges.csv``: a first column of time, a
  ``gauge`` (or ``station``) column and one column per variable.  Positions from ``x``, ``y``
  columns when present, otherwise from the ``case.toml`` beside the file (the run that wrote
  it: its ``[[gauges]]`` and ``[[gauge_lines]]``).

Time (CF): a numeric axis with ``units`` ``s``/``seconds``/``minutes``/``hours``/``days``,
optionally ``since <date>``; no units means seconds.  Dates (a ``since`` axis, or date
strings in a CSV) are made seconds from ``reference_time`` when it is given, from the
``since`` date otherwise.
"""

from __future__ import annotations

import fnmatch
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError

#: unit strings (lower case, spaces removed) and their factor to SI (m, m/s, m^2/s)
UNIT_FACTORS = {
    "": 1.0, "1": 1.0, "m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0,
    "cm": 0.01, "mm": 0.001,
    "ms-1": 1.0, "m/s": 1.0, "ms^-1": 1.0, "meterspersecond": 1.0, "cms-1": 0.01,
    "cm/s": 0.01,
    "m2s-1": 1.0, "m2/s": 1.0, "m^2/s": 1.0, "m^2s^-1": 1.0, "m**2/s": 1.0,
}
#: time units and their length in seconds
TIME_UNITS = {"s": 1.0, "sec": 1.0, "secs": 1.0, "second": 1.0, "seconds": 1.0,
              "min": 60.0, "mins": 60.0, "minute": 60.0, "minutes": 60.0,
              "h": 3600.0, "hr": 3600.0, "hour": 3600.0, "hours": 3600.0,
              "d": 86400.0, "day": 86400.0, "days": 86400.0}
_X_NAMES = ("x", "lon", "longitude", "easting")
_Y_NAMES = ("y", "lat", "latitude", "northing")
_STATION_COLUMNS = ("gauge", "station", "name")


@dataclass(frozen=True)
class ForcingFile:
    """Values over time at points of a forcing file.

    Attributes
    ----------
    times : (nt,) array
        Seconds (from ``reference_time``, or the file's own origin), strictly increasing.
    layout : {"stations", "x", "y", "grid"}
        Stations at (``x``, ``y``); a line of values along ``x`` or ``y``; a (y, x) grid.
    x, y : arrays or None
        Station positions (n,) or the grid's axes (m, or the file's CRS units).
    values : dict of arrays
        Each requested variable: (nt, n) for stations and lines, (nt, ny, nx) for a grid.
    names : list of str
        Station names (empty for grids).
    """

    times: np.ndarray
    layout: str
    x: np.ndarray | None
    y: np.ndarray | None
    values: dict[str, np.ndarray]
    names: list[str] = field(default_factory=list)


def read_forcing(path: Path, variables: dict[str, str], reference_time: str | None = None,
                 stations: str | None = None) -> ForcingFile:
    """Read the ``variables`` of a NetCDF or CSV forcing file.

    Parameters
    ----------
    path : Path
        The file (``.nc``/``.nc4``/``.cdf`` is NetCDF, anything else CSV).
    variables : dict
        Case key (``variable``, ``u``, ...) -> name of the variable or column in the file.
    reference_time : str, optional
        ISO date of t = 0 for a time axis of dates.
    stations : str, optional
        fnmatch pattern: only the stations whose names match.

    Raises
    ------
    UserError
        With ``key`` the case key at fault: ``file`` (missing or unreadable file, no time
        axis, no positions), one of ``variables``' keys (no such variable, unknown units),
        ``reference_time`` or ``stations``.
    """
    if not path.is_file():
        raise UserError(f"file {path} not found", key="file")
    if path.suffix.lower() in (".nc", ".nc4", ".cdf", ".netcdf"):
        out = _read_netcdf(path, variables, reference_time)
    else:
        out = _read_csv(path, variables, reference_time)
    if stations is not None:
        if out.layout != "stations":
            raise UserError(f"{path} holds a grid, not stations", key="stations")
        keep = [k for k, n in enumerate(out.names) if fnmatch.fnmatchcase(n, stations)]
        if not keep:
            raise UserError(f"no station of {path} matches {stations!r} (it has "
                            f"{', '.join(out.names[:6])}{', ...' if len(out.names) > 6 else ''})",
                            key="stations")
        out = ForcingFile(out.times, "stations", out.x[keep], out.y[keep],
                          {k: v[:, keep] for k, v in out.values.items()},
                          [out.names[k] for k in keep])
    bad = np.flatnonzero(np.diff(out.times) <= 0.0)
    if bad.size:
        k = int(bad[0]) + 1
        raise UserError(f"{path}: times must increase strictly ({out.times[k]:g} s after "
                        f"{out.times[k - 1]:g} s)", key="file")
    return out


# ---------------------------------------------------------------------- time
def seconds(values: np.ndarray, units: str | None, reference_time: str | None,
            path: Path) -> np.ndarray:
    """Seconds of a CF time axis: numeric ``values`` in ``units`` ("s", "hours since
    2011-03-11 05:46"), from ``reference_time`` when given (it needs a dated axis)."""
    units = (units or "s").strip()
    m = re.match(r"^\s*([A-Za-z]+)\s*(?:since\s+(.+))?$", units)
    if m is None or m.group(1).lower() not in TIME_UNITS:
        raise UserError(f"{path}: time units {units!r} not understood (give seconds, "
                        "minutes, hours or days, optionally 'since <date>')", key="file")
    t = np.asarray(values, dtype=float) * TIME_UNITS[m.group(1).lower()]
    if reference_time is not None:
        if m.group(2) is None:
            raise UserError(f"{path}: its time is plain {units!r}, not dates: "
                            "reference_time needs a time axis of dates", key="reference_time")
        t = t + (_timestamp(m.group(2), path, "file")
                 - _timestamp(reference_time, path, "reference_time"))
    return t


def _timestamp(text: str, path: Path, key: str) -> float:
    """Seconds since 1970 of an ISO date (naive dates are UTC)."""
    try:
        stamp = pd.Timestamp(str(text).strip())
    except (ValueError, TypeError):
        raise UserError(f"{path}: {text!r} is not a date and time", key=key) from None
    if stamp.tzinfo is not None:
        stamp = stamp.tz_convert("UTC").tz_localize(None)
    return float((stamp - pd.Timestamp("1970-01-01")).total_seconds())


def _dates_to_seconds(column: pd.Series, reference_time: str | None, path: Path
                      ) -> np.ndarray:
    """Seconds from ``reference_time`` of a CSV column of date strings."""
    if reference_time is None:
        raise UserError(f"{path}: its time column holds dates ({column.iloc[0]!r}): give "
                        "reference_time, the date of the run's t = 0", key="reference_time")
    try:
        stamps = pd.to_datetime(column)
    except (ValueError, TypeError):
        raise UserError(f"{path}: time column {column.name!r} is neither numbers of seconds "
                        "nor dates", key="file") from None
    if stamps.dt.tz is not None:
        stamps = stamps.dt.tz_convert("UTC").dt.tz_localize(None)
    base = pd.Timestamp("1970-01-01") + pd.Timedelta(
        seconds=_timestamp(reference_time, path, "reference_time"))
    return ((stamps - base).dt.total_seconds()).to_numpy(dtype=float)


def unit_factor(units: str | None, path: Path, name: str, key: str) -> float:
    """Factor from a variable's ``units`` to SI (m, m/s, m^2/s)."""
    text = re.sub(r"\s+", "", (units or "")).lower()
    if text not in UNIT_FACTORS:
        raise UserError(f"{path}: units {units!r} of {name!r} not understood (m, cm, m s-1, "
                        "m2 s-1)", key=key)
    return UNIT_FACTORS[text]


# ---------------------------------------------------------------------- NetCDF
def open_netcdf(path: Path, key: str | None, prefix: str = ""):
    """``path`` opened with xarray (times left as numbers, :func:`seconds` reads them).

    Raises
    ------
    UserError
        Naming ``key``: a missing file, or one that is not readable NetCDF (``prefix`` goes
        before the message, e.g. ``"drift: "``).
    """
    import xarray as xr

    if not path.is_file():
        raise UserError(f"{prefix}file {path} not found", key=key)
    try:
        return xr.open_dataset(path, decode_times=False)
    except (OSError, ValueError) as exc:
        raise UserError(f"{prefix}{path} is not a readable NetCDF file ({exc})",
                        key=key) from None


def _read_netcdf(path: Path, variables: dict[str, str], reference_time: str | None
                 ) -> ForcingFile:
    with open_netcdf(path, "file") as ds:
        first = None
        values = {}
        for key, name in variables.items():
            if name not in ds.variables:
                have = ", ".join(str(v) for v in ds.data_vars)
                raise UserError(f"{path} has no variable {name!r} (it has {have})", key=key)
            da = ds[name]
            if first is None:
                first = da
            elif set(da.dims) != set(first.dims):
                raise UserError(f"{path}: {name!r} has dimensions {da.dims}, "
                                f"{first.name!r} {first.dims}", key=key)
            values[key] = da
        tdim = _time_dim(ds, first, path)
        space = [d for d in first.dims if d != tdim]
        order = [tdim, *space]
        arrays = {k: da.transpose(*order).values.astype(float)
                  * unit_factor(da.attrs.get("units"), path, str(da.name), k)
                  for k, da in values.items()}
        tvar = ds[tdim] if tdim in ds.variables else None
        if tvar is None:
            raise UserError(f"{path}: dimension {tdim!r} has no time coordinate", key="file")
        times = seconds(tvar.values, tvar.attrs.get("units"), reference_time, path)
        if len(space) == 2:
            ydim, xdim = _grid_axes(ds, space, path)
            if order[1:] != [ydim, xdim]:
                arrays = {k: np.swapaxes(a, 1, 2) for k, a in arrays.items()}
            return ForcingFile(times, "grid", _axis(ds, xdim, path), _axis(ds, ydim, path),
                               arrays)
        if len(space) != 1:
            raise UserError(f"{path}: {first.name!r} has dimensions {first.dims}: expected "
                            "(time, station), (time, x), (time, y) or (time, y, x)",
                            key="file")
        dim = space[0]
        kind = _axis_kind(ds, dim)
        if kind is not None:
            return ForcingFile(times, kind, _axis(ds, dim, path) if kind == "x" else None,
                               _axis(ds, dim, path) if kind == "y" else None, arrays)
        x = _station_coordinate(ds, dim, _X_NAMES, path)
        y = _station_coordinate(ds, dim, _Y_NAMES, path)
        names = [str(n) for n in ds[dim].values] if dim in ds.variables else \
            [f"{dim}-{k}" for k in range(x.size)]
        for var in ds.data_vars:
            if ds[var].dims == (dim,) and ds[var].dtype.kind in "OSU":
                names = [str(n) for n in ds[var].values]
                break
        return ForcingFile(times, "stations", x, y, arrays, names)


def _time_dim(ds, da, path: Path) -> str:
    for d in da.dims:
        if d in ds.variables:
            attrs = ds[d].attrs
            if attrs.get("axis") == "T" or attrs.get("standard_name") == "time":
                return str(d)
    for d in da.dims:
        if str(d).lower() in ("time", "t"):
            return str(d)
    raise UserError(f"{path}: {da.name!r} has no time dimension (dims {da.dims})", key="file")


def _axis_kind(ds, dim: str) -> str | None:
    """"x" or "y" when ``dim`` is a spatial axis (by name or CF attributes)."""
    attrs = ds[dim].attrs if dim in ds.variables else {}
    name = str(dim).lower()
    if attrs.get("axis") == "X" or attrs.get("standard_name") in (
            "projection_x_coordinate", "longitude") or name in _X_NAMES:
        return "x"
    if attrs.get("axis") == "Y" or attrs.get("standard_name") in (
            "projection_y_coordinate", "latitude") or name in _Y_NAMES:
        return "y"
    return None


def _grid_axes(ds, dims: list[str], path: Path) -> tuple[str, str]:
    kinds = {_axis_kind(ds, d): d for d in dims}
    if "x" not in kinds or "y" not in kinds:
        raise UserError(f"{path}: cannot tell the x and y axes of dimensions {dims}",
                        key="file")
    return kinds["y"], kinds["x"]


def _axis(ds, dim: str, path: Path) -> np.ndarray:
    if dim not in ds.variables:
        raise UserError(f"{path}: dimension {dim!r} has no coordinate values", key="file")
    values = np.asarray(ds[dim].values, dtype=float)
    if values.size > 1 and not (np.all(np.diff(values) > 0) or np.all(np.diff(values) < 0)):
        raise UserError(f"{path}: coordinate {dim!r} is not monotonic", key="file")
    return values


def _station_coordinate(ds, dim: str, names: tuple[str, ...], path: Path) -> np.ndarray:
    for var in ds.variables:
        if str(var).lower() in names and ds[var].dims == (dim,):
            return np.asarray(ds[var].values, dtype=float)
    raise UserError(f"{path}: no station positions: give variables {names[0]!r} and "
                    f"{'y' if names[0] == 'x' else 'x'!r} over dimension {dim!r}", key="file")


# ---------------------------------------------------------------------- CSV
def _read_csv(path: Path, variables: dict[str, str], reference_time: str | None
              ) -> ForcingFile:
    try:
        table = pd.read_csv(path, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise UserError(f"{path} is not a readable CSV table ({exc})", key="file") from None
    station = next((c for c in table.columns if str(c).lower() in _STATION_COLUMNS), None)
    if station is None or len(table) == 0:
        raise UserError(f"{path}: a CSV of stations needs a time column, a 'gauge' (or "
                        "'station') column and a column per variable (the layout of "
                        "gauges.csv)", key="file")
    for key, name in variables.items():
        if name not in table.columns:
            have = ", ".join(str(c) for c in table.columns)
            raise UserError(f"{path} has no column {name!r} (it has {have})", key=key)
    tcol = table.columns[0]
    numeric = pd.to_numeric(table[tcol], errors="coerce")
    if numeric.notna().all():
        table["_t"] = numeric.to_numpy(dtype=float)
    else:
        table["_t"] = _dates_to_seconds(table[tcol], reference_time, path)
    table[station] = table[station].astype(str)
    names = list(dict.fromkeys(table[station]))
    times = np.unique(table["_t"].to_numpy())
    arrays = {}
    for key, name in variables.items():
        wide = table.pivot_table(index="_t", columns=station, values=name, aggfunc="first",
                                 dropna=False)
        wide = wide.reindex(index=times, columns=names)
        arrays[key] = pd.DataFrame(wide).apply(pd.to_numeric, errors="coerce").to_numpy(float)
    if {"x", "y"} <= set(table.columns):
        first = table.groupby(station, sort=False)[["x", "y"]].first().reindex(names)
        x, y = first["x"].to_numpy(float), first["y"].to_numpy(float)
    else:
        x, y = _positions_from_case(path, names)
    return ForcingFile(times, "stations", x, y, arrays, names)


def _positions_from_case(path: Path, names: list[str]) -> tuple[np.ndarray, np.ndarray]:
    """Positions of gauges named ``names`` from the ``case.toml`` beside ``path``."""
    from flotsim.case.gauge_lines import line_gauges
    from flotsim.case.schema import Gauge, GaugeLine

    case_file = path.parent / "case.toml"
    if not case_file.is_file():
        raise UserError(f"{path}: no station positions: give x and y columns, or keep the "
                        f"case.toml of the run that wrote it beside it ({case_file} not "
                        "found)", key="file")
    try:
        data = tomllib.loads(case_file.read_text(encoding="utf-8"))
        gauges = [Gauge.model_validate(g) for g in data.get("gauges", [])]
        gauges += line_gauges([GaugeLine.model_validate(g)
                               for g in data.get("gauge_lines", [])],
                              data.get("grid", {}).get("y") is None)
    except (tomllib.TOMLDecodeError, ValueError) as exc:
        raise UserError(f"{case_file}: cannot read the gauge positions ({exc})",
                        key="file") from None
    where = {g.name: (g.x, np.nan if g.y is None else g.y) for g in gauges}
    missing = [n for n in names if n not in where]
    if missing:
        raise UserError(f"{path}: gauge {missing[0]!r} is not in {case_file}", key="file")
    xy = np.array([where[n] for n in names], dtype=float).reshape(-1, 2)
    return xy[:, 0], xy[:, 1]
