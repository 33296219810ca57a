"""Overlay image: the calibration grid and the tracked paths drawn on a video frame.

The grid (lines every ``grid_spacing`` in x, and the two walls) is the calibration projected
back into the image, so a person can check by eye that it sits on the tape marks and floor
edges, and that the tracked path follows the debris.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2
from flotsim.video.calibration import Calibration, apply_homography
from flotsim.video.detection import Target
from flotsim.video.tracking import interpolated_rows

_GRID_BGR = (255, 255, 0)
_WALL_BGR = (200, 0, 0)
_POINT_BGR = (255, 255, 255)


def _world_polyline(
    calibration: Calibration, xy: np.ndarray, shape: tuple[int, int]
) -> np.ndarray | None:
    """Image polyline (int32, shape (m, 1, 2)) of world points in front of the camera."""
    uv, w = apply_homography(calibration.inverse, xy)
    side = np.sign(apply_homography(calibration.inverse, calibration.world[:1])[1][0])
    keep = (w * side > 0) & np.all(np.isfinite(uv), axis=1)
    if keep.sum() < 2:
        return None
    if calibration.lens is not None:
        uv = uv.copy()
        uv[keep] = calibration.lens.distort(uv[keep])
    limit = 4 * max(shape)
    return np.clip(uv[keep], -limit, limit).round().astype(np.int32).reshape(-1, 1, 2)


def draw_grid(image: np.ndarray, calibration: Calibration, x_range: tuple[float, float]) -> None:
    """Draw grid lines every ``grid_spacing`` across the flume and the walls (in place).

    Parameters
    ----------
    image : ndarray, shape (rows, cols, 3), uint8
    calibration : Calibration
    x_range : tuple of float
        Along-flume extent (m) of the grid.
    """
    cv2 = require_cv2()
    shape = image.shape[:2]
    y0, y1 = calibration.walls
    s = calibration.grid_spacing
    x0, x1 = x_range
    across = np.linspace(y0, y1, 20)  # a line is curved in an image with lens distortion
    for k in range(int(np.ceil(x0 / s - 1e-9)), int(np.floor(x1 / s + 1e-9)) + 1):
        x = k * s
        line = _world_polyline(calibration, np.column_stack([np.full(20, x), across]), shape)
        if line is None:
            continue
        cv2.polylines(image, [line], False, _GRID_BGR, 1, cv2.LINE_AA)
        u, v = line[0, 0]
        cv2.putText(image, f"{x:g}", (int(u) + 3, int(v) - 3), cv2.FONT_HERSHEY_SIMPLEX,
                    0.35, _GRID_BGR, 1, cv2.LINE_AA)
    xs = np.linspace(x0, x1, 200)
    for y in (y0, y1):
        line = _world_polyline(calibration, np.column_stack([xs, np.full_like(xs, y)]), shape)
        if line is not None:
            cv2.polylines(image, [line], False, _WALL_BGR, 2, cv2.LINE_AA)


def draw_calibration_points(image: np.ndarray, calibration: Calibration) -> None:
    """Mark the calibration pixels (circles) and their reprojections (crosses), in place."""
    cv2 = require_cv2()
    for marked, projected in zip(
        calibration.pixel, calibration.world_to_pixel(calibration.world), strict=True
    ):
        cv2.circle(image, tuple(int(round(c)) for c in marked), 4, _POINT_BGR, 1, cv2.LINE_AA)
        cv2.drawMarker(image, tuple(int(round(c)) for c in projected), _POINT_BGR,
                       cv2.MARKER_CROSS, 6, 1)


def draw_path(image: np.ndarray, trajectory: pd.DataFrame, colour: tuple[int, int, int]) -> None:
    """Draw a tracked path on an image, in place.

    A line through the frames that have a position (broken where the debris was lost for
    longer than the interpolated gaps), small open circles on the interpolated frames, a
    filled dot at the first detection and a square at the last.

    Parameters
    ----------
    image : ndarray, shape (rows, cols, 3), uint8
        BGR image drawn on.
    trajectory : DataFrame
        Columns ``pixel_u, pixel_v, detected`` (and optionally ``interpolated``), px.
    colour : tuple of int
        (B, G, R) of the path.
    """
    cv2 = require_cv2()
    uv = trajectory[["pixel_u", "pixel_v"]].to_numpy(float)
    known = np.all(np.isfinite(uv), axis=1)
    detected = (trajectory["detected"].to_numpy() == 1) & known
    interpolated = interpolated_rows(trajectory) & known
    # runs of consecutive frames with a position
    edges = np.flatnonzero(np.diff(np.concatenate([[0], known.astype(np.int8), [0]])))
    runs = [uv[a:b] for a, b in zip(edges[::2], edges[1::2], strict=True) if b - a >= 2]
    if runs:
        pts = [np.round(r).astype(np.int32).reshape(-1, 1, 2) for r in runs]
        cv2.polylines(image, pts, False, colour, 1, cv2.LINE_AA)
    for u, v in uv[interpolated]:
        cv2.circle(image, (int(round(u)), int(round(v))), 3, colour, 1, cv2.LINE_AA)
    hit = uv[detected]
    if len(hit):
        cv2.circle(image, tuple(int(round(c)) for c in hit[0]), 4, colour, -1, cv2.LINE_AA)
        cv2.drawMarker(image, tuple(int(round(c)) for c in hit[-1]), colour,
                       cv2.MARKER_SQUARE, 9, 2)


def draw_yaw(image: np.ndarray, calibration: Calibration, trajectory: pd.DataFrame,
             colour: tuple[int, int, int], every: int = 20, length: float = 0.12) -> None:
    """Draw the body's long axis (a bar ``length`` m long on the floor, centred on the body)
    every ``every`` detected frames (thin) and at the last one (thick), in place.

    Parameters
    ----------
    image : ndarray, shape (rows, cols, 3), uint8
    calibration : Calibration
    trajectory : DataFrame
        Columns ``x, y, yaw`` (m, m, degrees) and ``detected``.
    colour : tuple of int
        (B, G, R).
    every : int, default 20
        Spacing of the bars (detected frames).
    length : float, default 0.12
        Length of a bar on the floor (m).
    """
    cv2 = require_cv2()
    if "yaw" not in trajectory:
        return
    rows = trajectory[(trajectory["detected"] == 1) & trajectory["yaw"].notna()]
    if rows.empty:
        return
    picked = rows.iloc[sorted({*range(0, len(rows), every), len(rows) - 1})]
    xy = picked[["x", "y"]].to_numpy(float)
    a = np.radians(picked["yaw"].to_numpy(float))
    half = 0.5 * length * np.column_stack([np.cos(a), np.sin(a)])
    ends = calibration.world_to_pixel(np.concatenate([xy - half, xy + half]))
    n = len(xy)
    for k, (p, q) in enumerate(zip(ends[:n], ends[n:], strict=True)):
        if np.all(np.isfinite(p)) and np.all(np.isfinite(q)):
            cv2.line(image, tuple(int(round(c)) for c in p), tuple(int(round(c)) for c in q),
                     colour, 3 if k == n - 1 else 1, cv2.LINE_AA)


def with_pixels(calibration: Calibration, trajectory: pd.DataFrame) -> pd.DataFrame:
    """A copy of a trajectory with ``pixel_u, pixel_v``: its positions seen by the camera."""
    df = trajectory.copy()
    xy = df[["x", "y"]].to_numpy(float)
    uv = np.full_like(xy, np.nan)
    ok = np.all(np.isfinite(xy), axis=1)
    if ok.any():
        uv[ok] = calibration.world_to_pixel(xy[ok])
    df["pixel_u"], df["pixel_v"] = uv[:, 0], uv[:, 1]
    return df


def draw_overlay(
    frame: np.ndarray,
    calibration: Calibration,
    paths: list[tuple[Target, pd.DataFrame]],
) -> np.ndarray:
    """The overlay image: grid, calibration points, paths and a legend on a copy of a frame.

    Parameters
    ----------
    frame : ndarray, shape (rows, cols, 3), uint8
        Backdrop (BGR).
    calibration : Calibration
    paths : list of (Target, DataFrame)
        Each body (a target named like it) with its trajectory (``x, y``, m; ``yaw``,
        degrees, drawn as a bar every 20 detected frames).

    Returns
    -------
    ndarray, shape (rows, cols, 3), uint8
    """
    cv2 = require_cv2()
    image = frame.copy()
    lo, hi = calibration.grid_x_range()
    xs = [df["x"].to_numpy(float) for _, df in paths]
    xs = np.concatenate(xs) if xs else np.array([])
    xs = xs[np.isfinite(xs)]
    if xs.size and calibration.x_range is None:
        s = calibration.grid_spacing
        lo, hi = min(lo, np.floor(xs.min() / s) * s), max(hi, np.ceil(xs.max() / s) * s)
    draw_grid(image, calibration, (lo, hi))
    draw_calibration_points(image, calibration)
    for row, (target, df) in enumerate(paths):
        draw_path(image, with_pixels(calibration, df), target.draw_bgr)
        draw_yaw(image, calibration, df, target.draw_bgr)
        cv2.putText(image, target.name, (8, 16 + 16 * row), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    target.draw_bgr, 1, cv2.LINE_AA)
    return image


def save_image(image: np.ndarray, path: str | Path) -> Path:
    """Write an image (PNG by the suffix) and return its path."""
    cv2 = require_cv2()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    if not cv2.imwrite(str(path), image):
        raise UserError(f"cannot write image {path}")
    return path
