"""Trajectory files: every tracked body of a video, one row per body per frame.

A trajectory file holds every tracked body, one row per body per tracked frame (long
format, like the simulation's ``debris.csv``), with the columns
``time,body,x,y,yaw,detected,camera`` (its header, exactly; declared with their units in
:data:`flotsim.io.layouts.TRACK_COLUMNS`):

``time``
    Frame index / fps (s), counted from the first frame of the video.
``body``
    The body's name: the colour's (``red``), or ``red-1, red-2, ...`` for several bodies of
    one colour, numbered by their initial position along the flume.
``x, y``
    Floor position of the body (m), flume coordinates of the calibration.
``yaw``
    Direction of the body's long axis (degrees, counter-clockwise from +x), unwrapped over
    time; empty for a body whose blob is not elongated.
``detected``
    1 when the body was found in that frame, 0 when it was not.
``camera``
    The camera that saw it (the calibration's ``camera``); empty when it has no position.

Frames without a detection are kept.  Those in a short gap (at most ``max_gap`` frames with
a detection on both sides) are filled by linear interpolation: they read ``detected = 0``
*with* a position.  Frames of longer, leading or trailing gaps read ``detected = 0`` with
empty position fields.  In memory (:class:`TrackResult`, :func:`read_trajectory`) the table
carries a derived column ``interpolated`` (0/1) that makes the first kind explicit.

Files of flotsim 0.x (one body, header ``time,x,y,pixel_u,pixel_v,detected``) are still
read: their body is called ``body``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.io.layouts import TRACK_COLUMNS, header

#: the columns of a trajectory file, in order (its header, exactly).
TRAJECTORY_COLUMNS = tuple(header(TRACK_COLUMNS))
#: the header of the one-body trajectory files of flotsim 0.x, still read.
LEGACY_COLUMNS = ("time", "x", "y", "pixel_u", "pixel_v", "detected")


def combine(trajectories: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Every body's trajectory in one table, sorted by time, then in the bodies' order.

    Parameters
    ----------
    trajectories : dict of str to DataFrame
        Body name → its rows.

    Returns
    -------
    DataFrame
    """
    if not trajectories:
        return pd.DataFrame(columns=[*TRAJECTORY_COLUMNS, "interpolated"])
    order = {name: i for i, name in enumerate(trajectories)}
    df = pd.concat(list(trajectories.values()), ignore_index=True)
    key = df["body"].map(order)
    return df.assign(_order=key).sort_values(["time", "_order"], kind="stable") \
        .drop(columns="_order").reset_index(drop=True)


def split_bodies(trajectory: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """A trajectory table → body name → its rows (in the order the bodies first appear)."""
    names = list(dict.fromkeys(trajectory["body"]))
    return {name: trajectory[trajectory["body"] == name].reset_index(drop=True)
            for name in names}


def write_trajectory(trajectory: pd.DataFrame | dict[str, pd.DataFrame],
                     path: str | Path) -> Path:
    """Write a trajectory CSV with the header ``time,body,x,y,yaw,detected,camera``.

    Parameters
    ----------
    trajectory : DataFrame or dict of str to DataFrame
        Columns :data:`TRAJECTORY_COLUMNS` (others, such as ``interpolated``, are not
        written: an interpolated frame is a row with ``detected = 0`` and a position), or
        one such table per body (:attr:`TrackResult.trajectories`).  A table without
        ``body``, ``yaw`` or ``camera`` gets ``body``, empty yaw and empty camera.
    path : str or Path
        The CSV file; its directory is created when missing.

    Returns
    -------
    Path
        The file written.  Times and positions have 6 decimals (µs, µm), yaw 4 (degrees);
        undetected frames without a position have empty ``x, y, yaw, camera`` fields.

    Raises
    ------
    UserError
        When the file cannot be written.
    """
    path = Path(path)
    df = combine(trajectory) if isinstance(trajectory, dict) else trajectory.copy()
    defaults = {"body": "body", "yaw": np.nan, "camera": ""}
    for col, value in defaults.items():
        if col not in df:
            df[col] = value
    df = df.loc[:, list(TRAJECTORY_COLUMNS)]
    df["detected"] = df["detected"].astype(int)
    df["yaw"] = df["yaw"].round(4)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        df.to_csv(path, index=False, float_format="%.6f", na_rep="")
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc}") from exc
    return path


def read_trajectory(path: str | Path) -> pd.DataFrame:
    """Read a trajectory CSV written by :func:`write_trajectory` (or by hand).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    DataFrame
        Columns :data:`TRAJECTORY_COLUMNS` (numeric; missing positions NaN, ``detected``
        0/1, ``body`` and ``camera`` strings) plus the derived ``interpolated``: 1 on
        undetected rows that have a position.  A file of flotsim 0.x (header
        ``time,x,y,pixel_u,pixel_v,detected``) is read as one body called ``body``.

    Raises
    ------
    UserError
        Missing or unreadable file, a header that does not start with
        :data:`TRAJECTORY_COLUMNS`, or ``detected`` values other than 0 and 1.
    """
    path = Path(path)
    if not path.is_file():
        raise UserError(f"trajectory file not found: {path}")
    try:
        df = pd.read_csv(path, dtype={"body": str, "camera": str}, keep_default_na=False,
                         na_values=[""])
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        reason = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        raise UserError(f"cannot read trajectory file {path}: {reason}") from exc
    if tuple(df.columns[: len(LEGACY_COLUMNS)]) == LEGACY_COLUMNS:
        df = df.loc[:, list(LEGACY_COLUMNS)].drop(columns=["pixel_u", "pixel_v"])
        df.insert(1, "body", "body")
        df.insert(4, "yaw", np.nan)
        df["camera"] = ""
    if tuple(df.columns[: len(TRAJECTORY_COLUMNS)]) != TRAJECTORY_COLUMNS:
        raise UserError(
            f"trajectory file {path}: the header must be {','.join(TRAJECTORY_COLUMNS)}, "
            f"got {','.join(map(str, df.columns))}"
        )
    for col in ("time", "x", "y", "yaw", "detected"):
        df[col] = pd.to_numeric(df[col], errors="coerce")
    if not df["detected"].isin([0, 1]).all():
        raise UserError(f"trajectory file {path}: column 'detected' must hold 0 or 1 only")
    if df["body"].isna().any():
        raise UserError(f"trajectory file {path}: column 'body' must name a body on every row")
    df["detected"] = df["detected"].astype(int)
    df["body"] = df["body"].astype(str)
    df["camera"] = df["camera"].fillna("").astype(str)
    has_position = df[["x", "y"]].notna().all(axis=1)
    df["interpolated"] = ((df["detected"] == 0) & has_position).astype(int)
    return df


def interpolated_rows(trajectory: pd.DataFrame) -> np.ndarray:
    """Which rows of a trajectory are gap-filled: ``detected = 0`` with a position.

    Parameters
    ----------
    trajectory : DataFrame
        Columns :data:`TRAJECTORY_COLUMNS` (``interpolated`` is used when present).

    Returns
    -------
    ndarray, shape (n,), bool
    """
    if "interpolated" in trajectory:
        return trajectory["interpolated"].to_numpy() == 1
    has_position = trajectory[["x", "y"]].notna().all(axis=1).to_numpy()
    return (trajectory["detected"].to_numpy() == 0) & has_position
