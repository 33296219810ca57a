"""Time series (hydrographs) read from CSV files: ``time, value`` tables for boundaries."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError


def read_time_series(path: str | Path, column: str | None = None, offset: float = 0.0
                     ) -> tuple[np.ndarray, np.ndarray]:
    """Times (s) and values of one column of a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        The CSV file; its first column is time (s), strictly increasing.
    column : str, optional
        Name of the value column (default: the second column).
    offset : float
        Added to the values (e.g. a still-water level, m).

    Returns
    -------
    times, values : (n,) float arrays, n >= 1

    Raises
    ------
    UserError
        With ``key`` ``"file"`` (missing or unreadable file, fewer than two columns, times not
        strictly increasing, non-numeric or NaN entries) or ``"column"`` (no such column).
    """
    path = Path(path)
    if not path.is_file():
        raise UserError(f"file {path} not found", key="file")
    try:
        table = pd.read_csv(path, skipinitialspace=True)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise UserError(f"{path} is not a readable CSV table ({exc})", key="file") from None
    if table.shape[1] < 2 or len(table) == 0:
        raise UserError(f"{path} needs a time column and a value column with at least one "
                        "row", key="file")
    if column is None:
        column = str(table.columns[1])
    elif column not in table.columns:
        names = ", ".join(str(c) for c in table.columns[1:])
        raise UserError(f"{path} has no column {column!r} (it has {names})", key="column")
    times = _numeric(table.iloc[:, 0], path, str(table.columns[0]))
    values = _numeric(table[column], path, column)
    bad = np.flatnonzero(np.diff(times) <= 0.0)
    if bad.size:
        k = int(bad[0]) + 1
        raise UserError(f"{path}: times must increase strictly (row {k + 1}: "
                        f"{times[k]:g} s after {times[k - 1]:g} s)", key="file")
    return times, values + float(offset)


def _numeric(series: pd.Series, path: Path, name: str) -> np.ndarray:
    values = pd.to_numeric(series, errors="coerce").to_numpy(dtype=float)
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        k = int(bad[0])
        raise UserError(f"{path}: column {name!r} row {k + 1} is {series.iloc[k]!r}, not a "
                        "finite number", key="file")
    return values
