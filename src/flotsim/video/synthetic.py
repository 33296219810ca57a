"""Synthetic flume videos with known debris paths (for the video tests and the gallery).

A pinhole camera above the middle of the flume looks downstream and down at 45° (a
one-point perspective: the floor edges converge at a vanishing point above the image).  The
frames are ray cast: a yellow floor, vertical grey side walls with dark tape marks every
0.5 m at their foot, the laboratory beyond.  Coloured logs (flat rectangles on the floor,
drawn through the floor homography) move along known paths; pixel noise is added, a grey
patch hides the red log in a few frames, and the video is written with lossy MJPG.

:mod:`flotsim.video.synthetic_lab` builds the larger laboratory scenes on this camera: a
distorting lens, many bodies, an occluding column, ArUco tags, checkerboard photos.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

WIDTH, HEIGHT = 512, 360
FPS = 50.0
N_FRAMES = 80
FLUME_WIDTH = 1.0
TAPE_X = np.arange(4.0, 7.51, 0.5)
#: frames where the red log is hidden: a short gap (interpolated) and a long one (kept empty).
SHORT_GAP = (30, 31, 32)
LONG_GAP = tuple(range(55, 63))

FLOOR_BGR = (0, 210, 230)
WALL_BGR = (110, 110, 110)
LOG_BGR = {"red": (30, 30, 200), "green": (40, 170, 40), "wood": (60, 120, 190)}
LOG_HALF = (0.10, 0.03)  # half length and half width of a log, m


#: camera: centre (m), the floor point it looks at (m), focal length (px).
CAMERA_CENTRE = np.array([3.0, 0.5, 2.0])
CAMERA_TARGET = np.array([5.0, 0.5, 0.0])
FOCAL = 400.0
WALL_HEIGHT = 0.4  # m
BACKGROUND_BGR = (45, 40, 35)  # the laboratory beyond the walls
TAPE_BGR = (20, 20, 20)


def camera_pose() -> tuple[np.ndarray, np.ndarray]:
    """Intrinsics K (3, 3) and rotation R (3, 3, world → camera) of the synthetic camera."""
    forward = CAMERA_TARGET - CAMERA_CENTRE
    forward /= np.linalg.norm(forward)
    right = np.array([0.0, -1.0, 0.0])
    down = np.cross(forward, right)
    rot = np.stack([right, down, forward])
    k = np.array([[FOCAL, 0.0, WIDTH / 2], [0.0, FOCAL, HEIGHT / 2], [0.0, 0.0, 1.0]])
    return k, rot


def camera_matrix() -> np.ndarray:
    """Projection P (3, 4): world (x, y, z, 1) → pixel (u, v, 1) up to scale."""
    k, rot = camera_pose()
    return k @ np.column_stack([rot, -rot @ CAMERA_CENTRE])


def camera_homography() -> np.ndarray:
    """World floor (x, y) → pixel (u, v) of the synthetic camera (the z = 0 plane of P),
    shape (3, 3), normalised to ``h[2, 2] = 1``."""
    h = camera_matrix()[:, [0, 1, 3]]
    return h / h[2, 2]


def project(h: np.ndarray, xy: np.ndarray) -> np.ndarray:
    """Apply a homography to points of shape (..., 2)."""
    xy = np.asarray(xy, float)
    p = xy @ h[:, :2].T + h[:, 2]
    return p[..., :2] / p[..., 2:3]


def path(name: str, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """True centre x, y (m) and heading (rad) of a log at times t (s)."""
    t = np.asarray(t, float)
    if name == "red":
        return 4.3 + 1.5 * t + 0.15 * t**2, 0.5 + 0.2 * np.sin(2 * np.pi * t / 1.6), 0.3 * t
    if name == "green":
        return 4.5 + 1.2 * t, np.full_like(t, 0.15), np.full_like(t, 0.1)
    return 5.6 - 0.5 * t, np.full_like(t, 0.85), np.full_like(t, -0.2)  # wood


def log_corners(x: float, y: float, heading: float) -> np.ndarray:
    """Floor corners (4, 2) of a log."""
    a, b = LOG_HALF
    local = np.array([[a, b], [-a, b], [-a, -b], [a, -b]])
    c, s = np.cos(heading), np.sin(heading)
    return local @ np.array([[c, s], [-s, c]]) + [x, y]


def floor_image(h: np.ndarray | None = None) -> np.ndarray:
    """The empty flume as the camera sees it (BGR), by casting one ray per pixel.

    The yellow floor (``0 <= y <= FLUME_WIDTH``, lit a little unevenly), the two vertical
    grey side walls (``y = 0`` and ``y = FLUME_WIDTH``, ``WALL_HEIGHT`` high) seen in
    perspective with dark tape marks every 0.5 m at their foot, and the darker laboratory
    above the walls.  ``h`` is accepted for symmetry with the other helpers and unused: the
    rays come from :func:`camera_pose`.
    """
    k, rot = camera_pose()
    return ray_cast_flume(k, rot, CAMERA_CENTRE, (WIDTH, HEIGHT))


def ray_cast_flume(
    k: np.ndarray, rot: np.ndarray, centre: np.ndarray, size: tuple[int, int]
) -> np.ndarray:
    """The empty flume seen by a pinhole camera (BGR image, shape (rows, cols, 3)).

    Parameters
    ----------
    k : ndarray, shape (3, 3)
        Intrinsics (px).
    rot : ndarray, shape (3, 3)
        Rotation world → camera.
    centre : ndarray, shape (3,)
        Camera centre (m).
    size : tuple of int
        ``(columns, rows)`` of the image.
    """
    width, height = size
    uu, vv = np.meshgrid(np.arange(width, dtype=float), np.arange(height, dtype=float))
    rays = np.stack([uu, vv, np.ones_like(uu)], -1) @ np.linalg.inv(k).T @ rot  # world dirs
    cx, cy, cz = centre
    dx, dy, dz = rays[..., 0], rays[..., 1], rays[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(dz < 0, -cz / dz, np.inf)
        t_wall = np.where(dy < 0, -cy / dy, np.where(dy > 0, (FLUME_WIDTH - cy) / dy, np.inf))
        z_wall = np.where(np.isfinite(t_wall), cz + t_wall * dz, np.nan)
        x_wall = np.where(np.isfinite(t_wall), cx + t_wall * dx, np.nan)
        x_floor = np.where(np.isfinite(t_floor), cx + t_floor * dx, np.nan)
        # walls: the ray meets a wall plane before the floor, below the wall top
        wall = (t_wall < t_floor) & (z_wall >= 0) & (z_wall <= WALL_HEIGHT)
        mark = wall & (np.abs(x_wall - 0.5 * np.round(x_wall / 0.5)) < 0.015) & (z_wall < 0.2)
        # floor: everything the walls do not hide, with a gentle illumination gradient in x
        floor = (t_floor <= t_wall) & np.isfinite(t_floor)
        light = np.clip(1.0 - 0.04 * (x_floor - 5.5), 0.9, 1.05)
    img = np.empty((height, width, 3), np.uint8)
    img[:] = BACKGROUND_BGR
    img[wall] = WALL_BGR
    img[mark] = TAPE_BGR
    shaded = np.clip(np.array(FLOOR_BGR, float) * light[..., None], 0, 255).astype(np.uint8)
    img[floor] = shaded[floor]
    return img


def _fill(img: np.ndarray, pixels: np.ndarray, colour) -> None:
    import cv2

    pts = np.round(pixels * 16).astype(np.int32).reshape(-1, 1, 2)
    cv2.fillPoly(img, [pts], colour, cv2.LINE_8, shift=4)


def render_frame(h, base, index, names, rng, noise=3.0) -> np.ndarray:
    """One frame: logs, the occluding patch on the red log's gap frames, noise."""
    img = base.copy()
    t = index / FPS
    for name in names:
        x, y, a = (float(v) for v in path(name, t))
        _fill(img, project(h, log_corners(x, y, a)), LOG_BGR[name])
        if name == "red" and index in SHORT_GAP + LONG_GAP:
            patch = np.array([[x - 0.14, y - 0.09], [x + 0.14, y - 0.09],
                              [x + 0.14, y + 0.09], [x - 0.14, y + 0.09]])
            _fill(img, project(h, patch), (90, 90, 90))
    noisy = img.astype(np.int16) + rng.normal(0.0, noise, img.shape).round().astype(np.int16)
    return np.clip(noisy, 0, 255).astype(np.uint8)


def tape_mark_pixels(h: np.ndarray, rng, sigma: float) -> tuple[np.ndarray, np.ndarray]:
    """Pixels of the tape marks on the two walls, with clicking noise (px)."""
    left = project(h, np.column_stack([TAPE_X, np.zeros_like(TAPE_X)]))
    right = project(h, np.column_stack([TAPE_X, np.full_like(TAPE_X, FLUME_WIDTH)]))
    return (left + rng.normal(0, sigma, left.shape), right + rng.normal(0, sigma, right.shape))


def write_tape_calibration(
    path: Path, left: np.ndarray, right: np.ndarray, extra: str = ""
) -> Path:
    """A calibration file with a [tape_marks] table (and ``extra`` top-level lines)."""

    def rows(a):
        return ", ".join(f"[{u:.2f}, {v:.2f}]" for u, v in a)

    path.write_text(
        f"{extra}max_reprojection_error = 5.0\n\n[tape_marks]\n"
        f"x = [{', '.join(f'{x:g}' for x in TAPE_X)}]\n"
        f"left = [{rows(left)}]\nright = [{rows(right)}]\nwidth = {FLUME_WIDTH}\n"
    )
    return path


