"""Lens distortion: calibration from checkerboard photos, and undistortion of pixels.

A wide-angle camera bends straight lines; OpenCV's model (Brown-Conrady: radial ``k1, k2,
k3`` and tangential ``p1, p2``) describes it by the camera matrix ``K`` and the distortion
coefficients.  ``flotsim calibrate-lens`` finds them from photos (or a video) of a
checkerboard with :func:`cv2.findChessboardCorners` and :func:`cv2.calibrateCamera`, and
writes a lens file::

    image_size = [512, 360]                      # (columns, rows), px
    camera_matrix = [[400.0, 0.0, 256.0], [0.0, 400.0, 180.0], [0.0, 0.0, 1.0]]
    distortion = [-0.3, 0.1, 0.001, -0.001, 0.0]  # k1, k2, p1, p2, k3
    rms = 0.12                                   # px, reprojection error of the fit

A calibration file names it (``lens = "lens.toml"``, relative to the calibration file); its
clicked pixels and every tracked pixel are then undistorted (:func:`cv2.undistortPoints`,
back to pixels of the ideal pinhole camera ``K``) before the floor homography.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2

_LENS_KEYS = ("image_size", "camera_matrix", "distortion", "rms", "board", "square", "images")
#: image suffixes read as photos by :func:`calibrate_lens`; anything else is read as a video.
IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff")
#: frames taken from a video of the board: every n-th, so that about this many are used.
VIDEO_VIEWS = 30


@dataclass(frozen=True)
class Lens:
    """A camera's intrinsics and distortion (OpenCV's model).

    Attributes
    ----------
    camera_matrix : ndarray, shape (3, 3)
        ``K``: focal lengths and principal point (px).
    distortion : ndarray, shape (5,) or longer
        ``k1, k2, p1, p2, k3`` (and OpenCV's optional further terms).
    image_size : tuple of int
        ``(columns, rows)`` of the images the lens was calibrated on (px).
    rms : float
        RMS reprojection error of the calibration (px); NaN when unknown.
    """

    camera_matrix: np.ndarray
    distortion: np.ndarray
    image_size: tuple[int, int]
    rms: float = math.nan

    def undistort(self, uv: np.ndarray | Sequence[float]) -> np.ndarray:
        """Pixels of the distorted image → pixels of the ideal pinhole camera ``K``.

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Distorted pixel positions ``(u, v)``.

        Returns
        -------
        ndarray, shape (..., 2)
            Undistorted positions (px).
        """
        cv2 = require_cv2()
        pts = np.asarray(uv, dtype=np.float64)
        flat = pts.reshape(-1, 1, 2)
        k = self.camera_matrix.astype(np.float64)
        criteria = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-10)
        out = cv2.undistortPoints(flat, k, self.distortion, None, None, k, criteria)
        return out.reshape(pts.shape)

    def distort(self, uv: np.ndarray | Sequence[float]) -> np.ndarray:
        """Pixels of the ideal pinhole camera → pixels of the distorted image.

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Undistorted pixel positions ``(u, v)``.

        Returns
        -------
        ndarray, shape (..., 2)
            Where the lens puts them (px).
        """
        cv2 = require_cv2()
        pts = np.asarray(uv, dtype=np.float64)
        k = self.camera_matrix.astype(np.float64)
        flat = pts.reshape(-1, 2)
        norm = (flat - k[:2, 2]) / [k[0, 0], k[1, 1]]
        rays = np.column_stack([norm, np.ones(len(norm))]).reshape(-1, 1, 3)
        zero = np.zeros(3)
        out, _ = cv2.projectPoints(rays, zero, zero, k, self.distortion)
        return out.reshape(pts.shape)

    def to_toml(self, extra: dict | None = None) -> str:
        """The lens file's text (see the module docstring)."""
        k = self.camera_matrix
        rows = ", ".join("[" + ", ".join(f"{v:.6f}" for v in row) + "]" for row in k)
        lines = [
            f"image_size = [{self.image_size[0]}, {self.image_size[1]}]",
            f"camera_matrix = [{rows}]",
            f"distortion = [{', '.join(f'{v:.8f}' for v in self.distortion)}]",
            f"rms = {self.rms:.4f}",
        ]
        for key, value in (extra or {}).items():
            lines.append(f"{key} = {value!r}".replace("'", '"'))
        return "\n".join(lines) + "\n"


def load_lens(path: str | Path) -> Lens:
    """Read a lens file written by ``flotsim calibrate-lens``.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    Lens

    Raises
    ------
    UserError
        Missing file, bad TOML, unknown key, or a camera matrix / distortion of the wrong
        shape.
    """
    path = Path(path)
    if not path.is_file():
        raise UserError(f"lens file not found: {path}")
    try:
        with path.open("rb") as fh:
            data = tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"lens file {path}: TOML syntax error: {exc}") from exc
    try:
        return lens_from_dict(data)
    except UserError as exc:
        raise UserError(f"lens file {path}: {exc}", key=exc.key) from None


def lens_from_dict(data: dict) -> Lens:
    """Build a :class:`Lens` from a parsed lens file."""
    for key in data:
        if key not in _LENS_KEYS:
            raise UserError(f"unknown key '{key}' (allowed: {', '.join(_LENS_KEYS)})", key=key)
    for key in ("image_size", "camera_matrix", "distortion"):
        if key not in data:
            raise UserError(f"missing '{key}'", key=key)
    try:
        k = np.asarray(data["camera_matrix"], dtype=float)
        dist = np.asarray(data["distortion"], dtype=float).ravel()
        size = [int(v) for v in data["image_size"]]
    except (TypeError, ValueError) as exc:
        raise UserError(f"camera_matrix, distortion and image_size must be numbers: {exc}") \
            from None
    if k.shape != (3, 3) or not np.all(np.isfinite(k)) or not (k[0, 0] > 0 and k[1, 1] > 0):
        raise UserError("camera_matrix must be a 3 x 3 matrix with positive focal lengths",
                        key="camera_matrix")
    if len(dist) not in (4, 5, 8, 12, 14) or not np.all(np.isfinite(dist)):
        raise UserError("distortion must hold 4, 5, 8, 12 or 14 numbers (k1, k2, p1, p2[, k3 "
                        "...])", key="distortion")
    if len(size) != 2 or min(size) <= 0:
        raise UserError("image_size must be [columns, rows]", key="image_size")
    rms = float(data.get("rms", math.nan))
    return Lens(k, dist, (size[0], size[1]), rms)


def parse_board(text: str) -> tuple[int, int]:
    """``'9x6'`` → (9, 6): the inner corners of a checkerboard, per row and per column."""
    parts = text.lower().split("x")
    try:
        cols, rows = (int(p) for p in parts)
    except ValueError:
        cols = rows = 0
    if len(parts) != 2 or cols < 2 or rows < 2:
        raise UserError(f"--board needs the inner corners as COLSxROWS (e.g. 9x6), got '{text}'")
    return cols, rows


def _views(paths: Sequence[str | Path]):
    """(name, grey image) of every photo, and of every n-th frame of every video."""
    from flotsim.video.reader import VideoReader

    cv2 = require_cv2()
    for path in map(Path, paths):
        if path.suffix.lower() in IMAGE_SUFFIXES:
            if not path.is_file():
                raise UserError(f"image not found: {path}")
            image = cv2.imread(str(path), cv2.IMREAD_GRAYSCALE)
            if image is None:
                raise UserError(f"cannot read image {path}")
            yield path.name, image
            continue
        with VideoReader(path) as reader:
            count = int(reader._cap.get(cv2.CAP_PROP_FRAME_COUNT)) or VIDEO_VIEWS
            stride = max(1, count // VIDEO_VIEWS)
            for index, frame in reader.frames():
                if index % stride == 0:
                    yield f"{path.name} frame {index}", cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)


def calibrate_lens(
    images: Sequence[str | Path], board: tuple[int, int], square: float
) -> tuple[Lens, list[str]]:
    """Calibrate a lens from photos (or videos) of a checkerboard.

    Parameters
    ----------
    images : sequence of path
        Photos of the board (PNG, JPEG, ...) or videos of it (every n-th frame is used).
    board : tuple of int
        Inner corners ``(per row, per column)`` of the board, e.g. ``(9, 6)``.
    square : float
        Side of a square (m); it scales the board poses only, not the lens.

    Returns
    -------
    lens : Lens
        With the RMS reprojection error of :func:`cv2.calibrateCamera` (px).
    used : list of str
        The views where the board was found.

    Raises
    ------
    UserError
        A board found in no image (or in fewer than 3), images of different sizes.
    """
    cv2 = require_cv2()
    if not square > 0:
        raise UserError(f"--square must be a positive length (m), got {square:g}")
    object_points = np.zeros((board[0] * board[1], 3), np.float32)
    object_points[:, :2] = np.mgrid[0 : board[0], 0 : board[1]].T.reshape(-1, 2) * square
    flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
    criteria = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_MAX_ITER, 50, 1e-4)
    obj, img, used, size, seen = [], [], [], None, 0
    for name, grey in _views(images):
        seen += 1
        here = (grey.shape[1], grey.shape[0])
        if size is not None and here != size:
            raise UserError(f"{name} is {here[0]} x {here[1]} px but the first image is "
                            f"{size[0]} x {size[1]} px; calibrate one camera setting at a time")
        size = here
        found, corners = cv2.findChessboardCorners(grey, board, flags)
        if not found:
            continue
        corners = cv2.cornerSubPix(grey, corners, (5, 5), (-1, -1), criteria)
        obj.append(object_points)
        img.append(corners)
        used.append(name)
    if not used:
        raise UserError(
            f"checkerboard of {board[0]} x {board[1]} inner corners not found in any of the "
            f"{seen} image(s); check --board (inner corners, not squares)"
        )
    if len(used) < 3:
        raise UserError(f"checkerboard found in only {len(used)} image(s) ({', '.join(used)}); "
                        "a lens calibration needs at least 3 views of the board")
    rms, k, dist, _, _ = cv2.calibrateCamera(obj, img, size, None, None)
    return Lens(k, dist.ravel(), size, float(rms)), used
