"""Readers of published high-resolution reference solutions.

:func:`radial_dam_break_reference` reads the circular dam-break profiles distributed with the
ANUGA validation suite (a very fine 1D solution of the radially symmetric shallow-water
equations).  The files are not part of flotsim; the caller gives their path.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError

__all__ = ["RADIAL_DAM_BREAK_COLUMNS", "radial_dam_break_reference"]

#: Column names given to the six columns of the radial dam-break reference files.
RADIAL_DAM_BREAK_COLUMNS: tuple[str, ...] = (
    "r",
    "stage",
    "momentum",
    "bed",
    "depth",
    "velocity",
)


def radial_dam_break_reference(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read an ANUGA-style radial dam-break reference profile.

    The file is comma-separated, without a header, with six columns: radius ``r`` (m),
    stage (m), radial momentum (m^2/s), bed elevation (m), depth (m) and radial velocity
    (m/s), one row per sample, radius non-decreasing (radii may repeat).

    Parameters
    ----------
    path : str or os.PathLike
        The CSV file, e.g. ``<data>/radial_dam_break_reference/wet_t2.csv``.

    Returns
    -------
    pandas.DataFrame
        Shape ``(n_samples, 6)``, float64 columns :data:`RADIAL_DAM_BREAK_COLUMNS`
        (``r, stage, momentum, bed, depth, velocity``), in file order.

    Raises
    ------
    flotsim.errors.UserError
        If the file is missing or unreadable, has not exactly six numeric columns, contains
        non-finite values or negative radii/depths, or its radii decrease.
    """
    path = Path(path)
    if not path.is_file():
        raise UserError(f"radial dam-break reference file not found: {path}")
    try:
        frame = pd.read_csv(path, header=None, dtype=float, skipinitialspace=True)
    except (OSError, ValueError, pd.errors.ParserError) as exc:
        raise UserError(f"cannot read radial dam-break reference {path}: {exc}") from exc
    if frame.shape[1] != len(RADIAL_DAM_BREAK_COLUMNS) or frame.shape[0] == 0:
        raise UserError(
            f"radial dam-break reference {path}: expected rows of 6 comma-separated numbers "
            f"(r, stage, momentum, bed, depth, velocity), got {frame.shape[1]} column(s) "
            f"and {frame.shape[0]} row(s)"
        )
    frame.columns = list(RADIAL_DAM_BREAK_COLUMNS)
    values = frame.to_numpy()
    if not np.all(np.isfinite(values)):
        raise UserError(f"radial dam-break reference {path}: non-finite values")
    if np.any(frame["r"] < 0.0) or np.any(frame["depth"] < 0.0):
        raise UserError(f"radial dam-break reference {path}: negative radius or depth")
    if np.any(np.diff(frame["r"].to_numpy()) < 0.0):
        raise UserError(f"radial dam-break reference {path}: radii are not in increasing order")
    return frame
