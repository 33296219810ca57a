"""Perspective calibration: the homography between image pixels and the flume floor.

The paper's one-point-perspective construction (the floor edges converge at a vanishing
point, tape marks every 0.5 m on the side walls) is a special case of a plane-to-plane
homography.  Here the homography is fitted to any four or more pixel ↔ flume point pairs by
the normalised direct linear transform (DLT), optionally refined by minimising the
reprojection error in pixels.  A camera with a distorting lens names its lens file
(:mod:`flotsim.video.lens`); its pixels are undistorted before the homography.

This fit is flotsim's own rather than :func:`cv2.findHomography` (which solves the same
normalised DLT followed by a Levenberg-Marquardt refinement, and agrees with it to round-off:
``tests/video/test_video_lens.py``) for two reasons: calibration files are read, checked and
used by ``flotsim compare`` and the tests without the optional OpenCV, and the singular
values of the DLT system say *why* a set of points cannot fix a homography (collinear,
three of four on a line), which ``cv2.findHomography`` reports only as an empty result.

Coordinates
-----------
pixel : ``(u, v)`` = (column, row) in pixels, OpenCV convention (integer values are pixel
    centres, ``v`` grows downwards).
world : ``(x, y)`` in metres on the flume floor; ``x`` along the flume from its upstream end,
    ``y`` across it from one wall.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flotsim.errors import UserError
from flotsim.video.lens import Lens, load_lens

#: default largest accepted reprojection error of a calibration point (pixels).
DEFAULT_MAX_REPROJECTION_ERROR = 5.0
#: smallest accepted ratio of the 8th to the 1st singular value of the normalised DLT system.
#: Below it the points nearly lie in a degenerate configuration (three of four on a line,
#: all but one on a line) and the fitted homography is governed by the clicking noise:
#: good layouts give 0.1-0.3, a degenerate one clicked to 0.3 px about 1e-3.
DEGENERACY_RATIO = 5e-3
#: default spacing of the calibration grid drawn on overlays (m), the tape-mark spacing.
DEFAULT_GRID_SPACING = 0.5

_TOP_KEYS = (
    "points",
    "tape_marks",
    "width",
    "x_range",
    "grid_spacing",
    "max_reprojection_error",
    "refine",
    "lens",
    "camera",
)
#: camera name written in a trajectory's ``camera`` column when the file gives none.
DEFAULT_CAMERA = "cam1"
_POINT_KEYS = ("pixel", "world")
_TAPE_KEYS = ("x", "left", "right", "width")


class CalibrationError(UserError):
    """A calibration that cannot be used: too few, degenerate or inconsistent points."""


# --------------------------------------------------------------------------------------------
# homography algebra
# --------------------------------------------------------------------------------------------


def apply_homography(matrix: np.ndarray, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Map points through a homography.

    Parameters
    ----------
    matrix : ndarray, shape (3, 3)
        Homography acting on homogeneous column vectors ``(a, b, 1)``.
    points : array_like, shape (..., 2)
        Points to map.

    Returns
    -------
    mapped : ndarray, shape (..., 2)
        Mapped points (NaN where the homogeneous scale is zero).
    scale : ndarray, shape (...)
        Homogeneous scale ``w`` of each mapped point (its sign tells the side of the horizon).
    """
    pts = np.asarray(points, dtype=float)
    homog = pts @ matrix[:, :2].T + matrix[:, 2]
    w = homog[..., 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        mapped = homog[..., :2] / w[..., None]
    mapped[w == 0] = np.nan
    return mapped, w


def _normalising_transform(points: np.ndarray) -> np.ndarray:
    """Hartley's similarity that moves the centroid to 0 and the mean radius to sqrt(2)."""
    centre = points.mean(axis=0)
    radius = np.mean(np.linalg.norm(points - centre, axis=1))
    if not radius > 0:
        raise CalibrationError("calibration points are degenerate: all points coincide")
    s = math.sqrt(2.0) / radius
    return np.array([[s, 0.0, -s * centre[0]], [0.0, s, -s * centre[1]], [0.0, 0.0, 1.0]])


def _dlt(src: np.ndarray, dst: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Direct linear transform ``dst ~ G src`` of normalised points; returns G and the SVs."""
    n = len(src)
    a = np.zeros((2 * n, 9))
    x, y = src[:, 0], src[:, 1]
    u, v = dst[:, 0], dst[:, 1]
    a[0::2, 0], a[0::2, 1], a[0::2, 2] = x, y, 1.0
    a[0::2, 6], a[0::2, 7], a[0::2, 8] = -u * x, -u * y, -u
    a[1::2, 3], a[1::2, 4], a[1::2, 5] = x, y, 1.0
    a[1::2, 6], a[1::2, 7], a[1::2, 8] = -v * x, -v * y, -v
    _, sv, vt = np.linalg.svd(a)
    return vt[-1].reshape(3, 3), sv


def _refine(g0: np.ndarray, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Minimise the geometric error ``|G src - dst|`` (Levenberg-Marquardt, ``G[2,2] = 1``)."""
    from scipy.optimize import least_squares

    g0 = g0 / g0[2, 2]

    def residuals(p: np.ndarray) -> np.ndarray:
        mapped, _ = apply_homography(np.append(p, 1.0).reshape(3, 3), src)
        return (mapped - dst).ravel()

    sol = least_squares(residuals, g0.ravel()[:8], method="lm", xtol=1e-14, ftol=1e-14)
    g = np.append(sol.x, 1.0).reshape(3, 3)
    if not np.all(np.isfinite(g)):
        return g0
    return g


def _check_not_collinear(points: np.ndarray, what: str, tol: float) -> None:
    """Raise when all points lie on one straight line (within ``tol``, in their units)."""
    centred = points - points.mean(axis=0)
    sv = np.linalg.svd(centred, compute_uv=False)
    spread = sv[1] / math.sqrt(len(points))
    if sv[0] == 0 or spread <= tol or sv[1] <= 1e-9 * sv[0]:
        raise CalibrationError(
            f"calibration points are collinear: all {len(points)} {what} points lie on one "
            "straight line, so they cannot fix a homography (use marks on both walls)"
        )


def fit_homography(
    pixel: Sequence[Sequence[float]] | np.ndarray,
    world: Sequence[Sequence[float]] | np.ndarray,
    *,
    refine: bool = True,
) -> np.ndarray:
    """Fit the pixel → flume-floor homography to point pairs.

    The normalised DLT gives a linear least-squares estimate of the world → pixel map; with
    more than four pairs it is then refined by minimising the reprojection error in pixels
    (the clicked pixel positions are the noisy measurements, the flume positions are exact).

    Parameters
    ----------
    pixel : array_like, shape (N, 2)
        Image positions ``(u, v)`` (column, row) in pixels, ``N >= 4``.
    world : array_like, shape (N, 2)
        Matching flume floor positions ``(x, y)`` in metres.
    refine : bool, default True
        Refine the DLT estimate by non-linear least squares.

    Returns
    -------
    ndarray, shape (3, 3)
        Homography ``H`` with ``(x, y, 1) ~ H (u, v, 1)``, scaled so that ``H[2, 2] = 1``
        (or unit Frobenius norm when that entry vanishes).

    Raises
    ------
    CalibrationError
        Too few pairs, non-finite values, collinear or otherwise degenerate points, or points
        that no single camera view can produce (the fit folds the floor across the horizon).
    """
    pix = _as_points(pixel, "pixel")
    wld = _as_points(world, "world")
    if len(pix) != len(wld):
        raise CalibrationError(f"got {len(pix)} pixel points but {len(wld)} world points")
    if len(pix) < 4:
        raise CalibrationError(
            f"too few calibration points: a homography needs at least 4 pixel/world pairs, "
            f"got {len(pix)}"
        )
    _check_not_collinear(wld, "world", tol=1e-4)
    _check_not_collinear(pix, "pixel", tol=1e-3)
    t_pix, t_wld = _normalising_transform(pix), _normalising_transform(wld)
    pix_n, _ = apply_homography(t_pix, pix)
    wld_n, _ = apply_homography(t_wld, wld)
    g_n, sv = _dlt(wld_n, pix_n)
    if sv[7] <= DEGENERACY_RATIO * sv[0]:
        raise CalibrationError(
            "calibration points are degenerate: they do not fix a homography (are three of "
            "four points, or all points but one, on one line?); add points on both walls"
        )
    if refine and len(pix) > 4:
        g_n = _refine(g_n, wld_n, pix_n)
    g = np.linalg.inv(t_pix) @ g_n @ t_wld
    if np.linalg.cond(g) > 1e14:
        raise CalibrationError("calibration points are degenerate: the fitted map is singular")
    h = np.linalg.inv(g)
    h = h / h[2, 2] if abs(h[2, 2]) > 1e-12 * np.linalg.norm(h) else h / np.linalg.norm(h)
    _, w = apply_homography(h, pix)
    if not (np.all(w > 0) or np.all(w < 0)):
        raise CalibrationError(
            "calibration points are inconsistent: no single camera view maps them onto the "
            "floor (the fit puts some points beyond the horizon); check the point order"
        )
    return h


def _as_points(values, what: str) -> np.ndarray:
    """Convert to a finite float array of shape (N, 2)."""
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise CalibrationError(f"{what} points must be pairs of numbers") from exc
    if arr.ndim != 2 or arr.shape[1] != 2:
        raise CalibrationError(f"{what} points must have shape (N, 2), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise CalibrationError(f"{what} points must be finite numbers")
    return arr


# --------------------------------------------------------------------------------------------
# the calibration object
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Calibration:
    """A fitted pixel ↔ flume-floor homography and the points it was fitted to.

    Attributes
    ----------
    matrix : ndarray, shape (3, 3)
        Homography pixel → world, ``(x, y, 1) ~ matrix (u, v, 1)``.
    pixel : ndarray, shape (N, 2)
        Calibration points in the image (pixels).
    world : ndarray, shape (N, 2)
        Calibration points on the floor (m).
    walls : tuple of float
        Across-flume positions ``(y_0, y_1)`` of the two side walls (m).
    x_range : tuple of float or None
        Along-flume extent ``(x_0, x_1)`` (m) of the region searched for debris and of the
        overlay grid; None: no limit for the search, the calibration points' extent for the
        grid.
    grid_spacing : float
        Spacing (m) of the grid lines drawn on overlays.
    labels : tuple of str
        Where each point came from, used in error messages.
    lens : Lens or None
        The camera's lens distortion (:mod:`flotsim.video.lens`); None: a pinhole camera.
        ``matrix`` then maps *undistorted* pixels to the floor, and :meth:`pixel_to_world`
        undistorts first.
    camera : str
        Name of the camera (the ``camera`` column of a trajectory).
    """

    matrix: np.ndarray
    pixel: np.ndarray
    world: np.ndarray
    walls: tuple[float, float]
    x_range: tuple[float, float] | None = None
    grid_spacing: float = DEFAULT_GRID_SPACING
    labels: tuple[str, ...] = field(default=())
    lens: Lens | None = None
    camera: str = DEFAULT_CAMERA

    @classmethod
    def from_points(
        cls,
        pixel: Sequence[Sequence[float]] | np.ndarray,
        world: Sequence[Sequence[float]] | np.ndarray,
        *,
        walls: tuple[float, float] | None = None,
        x_range: tuple[float, float] | None = None,
        grid_spacing: float = DEFAULT_GRID_SPACING,
        refine: bool = True,
        max_reprojection_error: float = DEFAULT_MAX_REPROJECTION_ERROR,
        labels: Sequence[str] | None = None,
        lens: Lens | None = None,
        camera: str = DEFAULT_CAMERA,
    ) -> Calibration:
        """Fit a calibration and check that every point reprojects within tolerance.

        Parameters
        ----------
        pixel, world : array_like, shape (N, 2)
            Point pairs: pixels ``(u, v)`` and flume floor positions ``(x, y)`` (m).
        walls : tuple of float, optional
            Across positions of the side walls (m); default: the extent of the world ``y``.
        x_range : tuple of float, optional
            Along-flume extent of the search region and overlay grid (m).
        grid_spacing : float, default 0.5
            Overlay grid spacing (m).
        refine : bool, default True
            Refine the DLT fit by non-linear least squares.
        max_reprojection_error : float, default 5.0
            Largest accepted reprojection error of any point (pixels).
        labels : sequence of str, optional
            Names of the points for error messages (default ``point 1``, ``point 2``, ...).
        lens : Lens, optional
            Lens distortion of the camera: the pixels are undistorted before the fit.
        camera : str, default ``cam1``
            Name of the camera.

        Returns
        -------
        Calibration

        Raises
        ------
        CalibrationError
            Degenerate points (see :func:`fit_homography`) or a point whose reprojection error
            exceeds ``max_reprojection_error``.
        """
        pix, wld = _as_points(pixel, "pixel"), _as_points(world, "world")
        h = fit_homography(pix if lens is None else lens.undistort(pix), wld, refine=refine)
        names = tuple(labels) if labels is not None else tuple(
            f"point {i + 1}" for i in range(len(pix))
        )
        if walls is None:
            walls = (float(wld[:, 1].min()), float(wld[:, 1].max()))
        cal = cls(h, pix, wld, walls, x_range, grid_spacing, names, lens, camera)
        errors = cal.reprojection_px
        worst = int(np.argmax(errors))
        if errors[worst] > max_reprojection_error:
            raise CalibrationError(
                f"calibration points are inconsistent: {names[worst]} (pixel "
                f"{_fmt(pix[worst])}, world {_fmt(wld[worst])} m) reprojects "
                f"{errors[worst]:.1f} px away from where it was marked; the largest allowed "
                f"error is {max_reprojection_error:g} px (max_reprojection_error)"
            )
        return cal

    @property
    def inverse(self) -> np.ndarray:
        """ndarray, shape (3, 3): the homography world → pixel."""
        return np.linalg.inv(self.matrix)

    def pixel_to_world(self, uv: np.ndarray | Sequence[float]) -> np.ndarray:
        """Map image positions to the flume floor.

        Parameters
        ----------
        uv : array_like, shape (..., 2)
            Pixel positions ``(u, v)``.

        Returns
        -------
        ndarray, shape (..., 2)
            Floor positions ``(x, y)`` in metres.
        """
        return self.pixel_to_world_scale(uv)[0]

    def pixel_to_world_scale(
        self, uv: np.ndarray | Sequence[float]
    ) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`pixel_to_world`, also returning the homography's homogeneous scale.

        Returns
        -------
        xy : ndarray, shape (..., 2)
            Floor positions (m).
        w : ndarray, shape (...)
            Homogeneous scale; its sign tells which side of the horizon a pixel is.
        """
        ideal = uv if self.lens is None else self.lens.undistort(uv)
        return apply_homography(self.matrix, ideal)

    def world_to_pixel(self, xy: np.ndarray | Sequence[float]) -> np.ndarray:
        """Map flume floor positions to the image.

        Parameters
        ----------
        xy : array_like, shape (..., 2)
            Floor positions ``(x, y)`` in metres.

        Returns
        -------
        ndarray, shape (..., 2)
            Pixel positions ``(u, v)``.
        """
        ideal = apply_homography(self.inverse, xy)[0]
        return ideal if self.lens is None else self.lens.distort(ideal)

    @property
    def reprojection_px(self) -> np.ndarray:
        """ndarray, shape (N,): distance (pixels) from each marked pixel to its world point's
        projection."""
        return np.linalg.norm(self.world_to_pixel(self.world) - self.pixel, axis=1)

    @property
    def reprojection_m(self) -> np.ndarray:
        """ndarray, shape (N,): distance (m) from each world point to its marked pixel mapped
        onto the floor."""
        return np.linalg.norm(self.pixel_to_world(self.pixel) - self.world, axis=1)

    @property
    def vanishing_point(self) -> tuple[float, float] | None:
        """Image position ``(u, v)`` of the vanishing point of the flume axis (the point where
        the floor edges converge), or None when they are parallel in the image."""
        homog = self.inverse @ np.array([1.0, 0.0, 0.0])
        if abs(homog[2]) < 1e-12 * np.linalg.norm(homog):
            return None
        return float(homog[0] / homog[2]), float(homog[1] / homog[2])

    def grid_x_range(self) -> tuple[float, float]:
        """Along-flume extent (m) of the overlay grid: ``x_range`` or the points' extent
        widened to whole grid spacings."""
        if self.x_range is not None:
            return self.x_range
        s = self.grid_spacing
        lo, hi = float(self.world[:, 0].min()), float(self.world[:, 0].max())
        return math.floor(lo / s + 1e-9) * s, math.ceil(hi / s - 1e-9) * s

    def summary(self) -> str:
        """One line: number of points and the RMS/max reprojection error (px and m)."""
        px, m = self.reprojection_px, self.reprojection_m
        return (
            f"calibration: {len(px)} points, reprojection error RMS {_rms(px):.2f} px "
            f"(max {px.max():.2f} px), {1000 * _rms(m):.1f} mm RMS (max {1000 * m.max():.1f} mm)"
        )


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def _fmt(pair: np.ndarray) -> str:
    return f"[{pair[0]:g}, {pair[1]:g}]"


# --------------------------------------------------------------------------------------------
# tape marks and the calibration file
# --------------------------------------------------------------------------------------------


def tape_mark_pairs(
    x: Sequence[float],
    left: Sequence[Sequence[float]],
    right: Sequence[Sequence[float]],
    width: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Build point pairs from the tape marks seen on the two floor edges.

    Parameters
    ----------
    x : sequence of float, length M
        Along-flume positions (m) of the tape marks (every 0.5 m in the paper).
    left : sequence of (u, v), length M
        Pixels of the marks where the wall at ``y = 0`` meets the floor.
    right : sequence of (u, v), length M
        Pixels of the marks where the wall at ``y = width`` meets the floor.
    width : float
        Flume width (m).

    Returns
    -------
    pixel : ndarray, shape (2M, 2)
        Left marks then right marks (pixels).
    world : ndarray, shape (2M, 2)
        Their floor positions ``(x, 0)`` and ``(x, width)`` (m).
    """
    xs = np.asarray(x, dtype=float).ravel()
    lp, rp = _as_points(left, "tape_marks.left"), _as_points(right, "tape_marks.right")
    for side, pts in (("left", lp), ("right", rp)):
        if len(pts) != len(xs):
            raise CalibrationError(
                f"tape_marks.{side} has {len(pts)} pixels but tape_marks.x has {len(xs)} "
                "positions; give one pixel per mark"
            )
    world = np.concatenate(
        [np.column_stack([xs, np.zeros_like(xs)]), np.column_stack([xs, np.full_like(xs, width)])]
    )
    return np.concatenate([lp, rp]), world


def read_calibration_file(path: Path) -> dict:
    """The parsed TOML of a calibration file.

    Raises
    ------
    UserError
        A missing or unreadable file, or a TOML syntax error (one line naming the file).
    """
    if not path.is_file():
        raise UserError(f"calibration file not found: {path}")
    try:
        with path.open("rb") as fh:
            return tomllib.load(fh)
    except tomllib.TOMLDecodeError as exc:
        raise UserError(f"calibration file {path}: TOML syntax error: {exc}") from exc
    except (OSError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read calibration file {path}: {exc}") from exc


def load_calibration(path: str | Path) -> Calibration:
    """Read a calibration file (TOML) and fit its homography.

    The file holds ``[[points]]`` tables (``pixel = [u, v]``, ``world = [x, y]``) and/or one
    ``[tape_marks]`` table (``x = [...]``, ``left = [[u, v], ...]``, ``right = [[u, v], ...]``,
    ``width``), plus the optional top-level keys ``width`` (m; walls at ``y = 0`` and
    ``y = width``), ``x_range = [x0, x1]`` (m), ``grid_spacing`` (m, default 0.5),
    ``max_reprojection_error`` (px, default 5), ``refine`` (bool, default true), ``lens``
    (path of a lens file, relative to the calibration file: the clicked and the tracked
    pixels are undistorted first) and ``camera`` (its name, default ``cam1``).

    Parameters
    ----------
    path : str or Path
        The calibration file.

    Returns
    -------
    Calibration

    Raises
    ------
    UserError
        Missing file, TOML syntax error, unknown key, wrong type or value.
    CalibrationError
        Too few, degenerate or inconsistent points.
    """
    path = Path(path)
    data = read_calibration_file(path)
    if "cameras" in data:
        n = len(data["cameras"]) if isinstance(data["cameras"], list) else 1
        raise UserError(f"calibration file {path} holds {n} [[cameras]]: track them with one "
                        "video per camera (flotsim track A.avi B.avi --calibration ...)")
    try:
        return _calibration_from_dict(data, path.parent)
    except UserError as exc:
        cls = type(exc) if isinstance(exc, CalibrationError) else UserError
        raise cls(f"calibration file {path}: {exc}", key=exc.key) from None


def _calibration_from_dict(data: dict, base: Path | None = None) -> Calibration:
    """Build a :class:`Calibration` from a parsed calibration file.

    ``base`` is the folder a ``lens`` file is relative to; None (a calibration shown in the
    documentation): the lens file is not read and the camera is taken as a pinhole.
    """
    _check_keys(data, _TOP_KEYS, "")
    lens = None
    if "lens" in data:
        if not isinstance(data["lens"], str):
            raise UserError("lens must be the path of a lens file (flotsim calibrate-lens)",
                            key="lens")
        if base is not None:
            lens = load_lens(base / data["lens"])
    camera = data.get("camera", DEFAULT_CAMERA)
    if not isinstance(camera, str) or not camera:
        raise UserError("camera must be a name (a string)", key="camera")
    width = _number(data, "width", positive=True)
    pixel, world, labels = _points_from_dict(data.get("points", []))
    if "tape_marks" in data:
        tp, tw, tl, tape_width = _tape_marks_from_dict(data["tape_marks"], width)
        width = tape_width
        pixel, world, labels = pixel + tp, world + tw, labels + tl
    if not pixel:
        raise CalibrationError("no calibration points: give [[points]] tables or [tape_marks]")
    max_err = _number(data, "max_reprojection_error", positive=True)
    spacing = _number(data, "grid_spacing", positive=True)
    refine = data.get("refine", True)
    if not isinstance(refine, bool):
        raise UserError("refine must be true or false", key="refine")
    x_range = None
    if "x_range" in data:
        x_range = tuple(_pair(data["x_range"], "x_range"))
        if not x_range[1] > x_range[0]:
            raise UserError("x_range must be [x0, x1] with x1 > x0", key="x_range")
    return Calibration.from_points(
        pixel,
        world,
        walls=None if width is None else (0.0, width),
        x_range=x_range,
        grid_spacing=DEFAULT_GRID_SPACING if spacing is None else spacing,
        refine=refine,
        max_reprojection_error=DEFAULT_MAX_REPROJECTION_ERROR if max_err is None else max_err,
        labels=labels,
        lens=lens,
        camera=camera,
    )


def _points_from_dict(points) -> tuple[list, list, list]:
    """Pairs from the ``[[points]]`` array of tables."""
    if not isinstance(points, list) or not all(isinstance(p, dict) for p in points):
        raise UserError("points must be an array of tables [[points]]", key="points")
    pixel, world, labels = [], [], []
    for i, entry in enumerate(points):
        where = f"points[{i}]"
        _check_keys(entry, _POINT_KEYS, where + ".")
        for key in _POINT_KEYS:
            if key not in entry:
                raise UserError(f"{where} is missing '{key}'", key=f"{where}.{key}")
        pixel.append(_pair(entry["pixel"], f"{where}.pixel"))
        world.append(_pair(entry["world"], f"{where}.world"))
        labels.append(f"{where}")
    return pixel, world, labels


def _tape_marks_from_dict(table, width: float | None) -> tuple[list, list, list, float]:
    """Pairs from the ``[tape_marks]`` table; returns them and the flume width."""
    if not isinstance(table, dict):
        raise UserError("tape_marks must be a table [tape_marks]", key="tape_marks")
    _check_keys(table, _TAPE_KEYS, "tape_marks.")
    for key in ("x", "left", "right"):
        if key not in table:
            raise UserError(f"tape_marks is missing '{key}'", key=f"tape_marks.{key}")
    tape_width = _number(table, "width", positive=True, prefix="tape_marks.")
    if tape_width is None and width is None:
        raise UserError("tape_marks needs the flume 'width' (m)", key="tape_marks.width")
    if tape_width is not None and width is not None and tape_width != width:
        raise UserError(
            f"tape_marks.width = {tape_width:g} differs from width = {width:g}",
            key="tape_marks.width",
        )
    tape_width = width if tape_width is None else tape_width
    xs = table["x"]
    if not isinstance(xs, list) or not all(_is_number(v) for v in xs):
        raise UserError("tape_marks.x must be an array of numbers (m)", key="tape_marks.x")
    left = [_pair(p, f"tape_marks.left[{i}]") for i, p in enumerate(_list(table, "left"))]
    right = [_pair(p, f"tape_marks.right[{i}]") for i, p in enumerate(_list(table, "right"))]
    pix, wld = tape_mark_pairs(xs, left, right, tape_width)
    labels = [f"tape mark x = {v:g} m on the left wall (y = 0)" for v in xs] + [
        f"tape mark x = {v:g} m on the right wall (y = {tape_width:g})" for v in xs
    ]
    return pix.tolist(), wld.tolist(), labels, tape_width


def _check_keys(table: dict, allowed: Sequence[str], prefix: str) -> None:
    for key in table:
        if key not in allowed:
            raise UserError(
                f"unknown key '{prefix}{key}' (allowed: {', '.join(allowed)})", key=prefix + key
            )


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _list(table: dict, key: str) -> list:
    value = table[key]
    if not isinstance(value, list):
        raise UserError(f"tape_marks.{key} must be an array of [u, v] pixels",
                        key=f"tape_marks.{key}")
    return value


def _pair(value, key: str) -> list[float]:
    if not (isinstance(value, list) and len(value) == 2 and all(_is_number(v) for v in value)):
        raise UserError(f"{key} must be a pair of numbers, got {value!r}", key=key)
    return [float(value[0]), float(value[1])]


def _number(table: dict, key: str, *, positive: bool, prefix: str = "") -> float | None:
    if key not in table:
        return None
    value = table[key]
    if not _is_number(value) or not math.isfinite(value) or (positive and value <= 0):
        kind = "a positive number" if positive else "a number"
        raise UserError(f"{prefix}{key} must be {kind}, got {value!r}", key=prefix + key)
    return float(value)
