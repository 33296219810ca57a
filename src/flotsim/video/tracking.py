"""Tracking debris through a video: detection per frame, tracking, gap filling.

The trajectories it makes are written and read by :mod:`flotsim.video.trajectory` (whose
names this module re-exports); see there for the file's columns.  Frames without a
detection are kept.  Those in a short gap (at most ``max_gap`` frames with a detection on
both sides) are filled by linear interpolation: they read ``detected = 0`` *with* a
position.  Frames of longer, leading or trailing gaps read ``detected = 0`` with empty
position fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2
from flotsim.video.aruco import MarkerTracker
from flotsim.video.calibration import Calibration, load_calibration
from flotsim.video.detection import MedianBackground, MOG2Background, Target, clean_mask
from flotsim.video.multitrack import DEFAULT_GATE, ColourTracker, FloorMap, measure_blobs
from flotsim.video.reader import VideoReader
from flotsim.video.trajectory import (  # noqa: F401  (re-exported)
    LEGACY_COLUMNS,
    TRAJECTORY_COLUMNS,
    combine,
    interpolated_rows,
    read_trajectory,
    split_bodies,
    write_trajectory,
)

#: overlay colours (BGR) of tagged bodies.
MARKER_DRAW = ((255, 0, 255), (255, 128, 0), (0, 128, 255), (128, 0, 128), (0, 90, 0))
#: background-subtraction methods of :func:`track_video`.
BACKGROUND_METHODS = ("none", "median", "mog2")
#: number of frames sampled for the median background.
MEDIAN_SAMPLES = 25


@dataclass
class TrackResult:
    """The outcome of :func:`track_video`.

    Attributes
    ----------
    trajectories : dict of str to DataFrame
        Body name → trajectory (columns :data:`TRAJECTORY_COLUMNS` + ``interpolated``).
    targets : list of Target
        The tracked targets (colours), in order.
    calibration : Calibration
    fps : float
        Frame rate used for the times (frames per second).
    frame_range : tuple of int
        Indices of the first and last frames tracked.
    frame : ndarray, shape (rows, cols, 3), uint8
        The first tracked frame (BGR), the backdrop of the overlay.
    """

    trajectories: dict[str, pd.DataFrame]
    targets: list[Target]
    calibration: Calibration
    fps: float
    frame_range: tuple[int, int]
    frame: np.ndarray
    colours: dict[str, Target] = field(default_factory=dict)

    @property
    def table(self) -> pd.DataFrame:
        """DataFrame: every body's rows in one table, sorted by time (then body order)."""
        return combine(self.trajectories)

    def counts(self, name: str) -> tuple[int, int, int]:
        """Frames of target ``name`` that were detected, interpolated and missing."""
        df = self.trajectories[name]
        detected = int(df["detected"].sum())
        interpolated = int(df["interpolated"].sum())
        return detected, interpolated, len(df) - detected - interpolated


def fill_gaps(
    positions: np.ndarray, detected: np.ndarray, max_gap: int
) -> tuple[np.ndarray, np.ndarray]:
    """Linearly interpolate runs of at most ``max_gap`` undetected frames.

    Only gaps with a detection on both sides are filled; leading and trailing gaps and gaps
    longer than ``max_gap`` frames stay NaN.

    Parameters
    ----------
    positions : ndarray, shape (n, k)
        Positions (or any per-frame values) per frame, NaN where not detected.
    detected : ndarray, shape (n,), bool
        Whether each frame has a detection.
    max_gap : int
        Longest gap (frames) to fill.

    Returns
    -------
    filled : ndarray, shape (n, k)
        Positions with the short gaps filled.
    interpolated : ndarray, shape (n,), bool
        True on the filled frames.
    """
    filled = np.array(positions, dtype=float, copy=True)
    interpolated = np.zeros(len(filled), dtype=bool)
    hits = np.flatnonzero(detected)
    for a, b in zip(hits[:-1], hits[1:], strict=True):
        gap = b - a - 1
        if 0 < gap <= max_gap:
            frac = (np.arange(1, gap + 1) / (gap + 1))[:, None]
            filled[a + 1 : b] = filled[a] + frac * (filled[b] - filled[a])
            interpolated[a + 1 : b] = True
    return filled, interpolated


def _make_trajectory(
    indices: np.ndarray,
    body: str,
    positions: np.ndarray,
    yaw: np.ndarray,
    fps: float,
    camera: str,
    max_gap: int,
) -> pd.DataFrame:
    """Trajectory table of one body from per-frame detections (NaN rows = not detected);
    ``yaw`` in radians, written in degrees."""
    detected = np.all(np.isfinite(positions), axis=1)
    values = np.column_stack([positions, yaw])
    filled, interpolated = fill_gaps(values, detected, max_gap)
    has = np.all(np.isfinite(filled[:, :2]), axis=1)
    return pd.DataFrame(
        {
            "time": indices / fps,
            "body": body,
            "x": filled[:, 0],
            "y": filled[:, 1],
            "yaw": np.degrees(filled[:, 2]),
            "detected": detected.astype(int),
            "camera": np.where(has, camera, ""),
            "interpolated": interpolated.astype(int),
        }
    )


def _frame_bounds(start: float, end: float | None, fps: float) -> tuple[int, int | None]:
    """Indices of the first and last frames with ``start <= time <= end``."""
    first = max(0, math.ceil(start * fps - 1e-6))
    last = None if end is None else math.floor(end * fps + 1e-6)
    return first, last


def _check_frame_size(calibration: Calibration, frame: np.ndarray) -> None:
    """The calibration pixels must lie inside the frame (same resolution as calibrated)."""
    rows, cols = frame.shape[:2]
    lens = calibration.lens
    if lens is not None and tuple(lens.image_size) != (cols, rows):
        raise UserError(
            f"the calibration's lens was calibrated on {lens.image_size[0]} x "
            f"{lens.image_size[1]} px images but the video is {cols} x {rows} px"
        )
    u, v = calibration.pixel[:, 0], calibration.pixel[:, 1]
    outside = (u < -1) | (u > cols) | (v < -1) | (v > rows)
    if outside.any():
        i = int(np.flatnonzero(outside)[0])
        raise UserError(
            f"calibration point {calibration.labels[i] if calibration.labels else i + 1} at "
            f"pixel ({u[i]:g}, {v[i]:g}) lies outside the {cols} x {rows} video frame; was "
            "the calibration made at another resolution?"
        )


def _median_background(
    video: str | Path, first: int, last: int | None, threshold: float
) -> MedianBackground:
    """Median of up to :data:`MEDIAN_SAMPLES`·2 frames spread over ``first .. last``."""
    samples: list[np.ndarray] = []
    stride = 1
    with VideoReader(video) as reader:
        for index, frame in reader.frames(first, last):
            if (index - first) % stride:
                continue
            samples.append(frame)
            if len(samples) >= 2 * MEDIAN_SAMPLES:
                samples = samples[::2]
                stride *= 2
    return MedianBackground(samples, threshold)


def _check_options(
    start: float, end: float | None, fps: float | None, max_gap: int, min_area: int, opening: int
) -> None:
    if not (math.isfinite(start) and start >= 0):
        raise UserError(f"--start must be a time >= 0 s, got {start:g}")
    if end is not None and not end > start:
        raise UserError(f"--end ({end:g} s) must come after --start ({start:g} s)")
    if fps is not None and not (math.isfinite(fps) and fps > 0):
        raise UserError(f"--fps must be positive, got {fps:g}")
    if max_gap < 0:
        raise UserError(f"--max-gap must be >= 0 frames, got {max_gap}")
    if min_area < 1:
        raise UserError(f"--min-area must be >= 1 pixel, got {min_area}")
    if opening < 0:
        raise UserError(f"--opening must be >= 0 pixels, got {opening}")


def _resolve_targets(targets: list[Target] | None, background: str) -> list[Target]:
    if background not in BACKGROUND_METHODS:
        raise UserError(
            f"unknown background method '{background}' (available: "
            f"{', '.join(BACKGROUND_METHODS)})"
        )
    if not targets:
        if background == "none":
            raise UserError("nothing to track: give a colour (--colour or --hsv)")
        return [Target("foreground", None)]
    names = [t.name for t in targets]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise UserError(f"target given twice: {', '.join(duplicates)}")
    return list(targets)


def track_video(
    video: str | Path,
    calibration: Calibration | str | Path,
    targets: list[Target] | None = None,
    *,
    start: float = 0.0,
    end: float | None = None,
    fps: float | None = None,
    background: str = "none",
    bg_threshold: float | None = None,
    max_gap: int = 5,
    min_area: int = 20,
    opening: int = 3,
    roi: bool = True,
    count: int | dict[str, int] | None = None,
    gate: float = DEFAULT_GATE,
    markers: str | None = None,
) -> TrackResult:
    """Track coloured debris through a video: every body of every target colour.

    Parameters
    ----------
    video : str or Path
        Video file, or image-sequence pattern (``img_%04d.png``, needs ``fps``).
    calibration : Calibration or path
        The perspective calibration (with its lens, if any), or its TOML file.
    targets : list of Target, optional
        The colours to track (see :func:`~flotsim.video.detection.preset_target`); may be
        omitted with background subtraction, which then tracks the moving blobs.
    start, end : float, optional
        Time window (s from the start of the video) to track; ``end`` None: to the end.
    fps : float, optional
        Frame rate (frames per second); default: the container's.
    background : {'none', 'median', 'mog2'}
        Background subtraction combined with the colour masks: ``median`` of frames spread
        over the window (debris must move), or OpenCV's adaptive MOG2 starting from that
        median.
    bg_threshold : float, optional
        Foreground threshold: colour difference (0-255, default 30) for ``median``,
        ``varThreshold`` (default 16) for ``mog2``.
    max_gap : int, default 5
        Longest run of undetected frames filled by linear interpolation.
    min_area : int, default 20
        Smallest accepted blob (pixels).
    opening : int, default 3
        Size (pixels) of the morphological opening that removes noise (0: none).
    roi : bool, default True
        Search only the floor between the walls (and inside the calibration's ``x_range``).
    count : int or dict, optional
        Number of bodies of each colour (one number for all, or target name → number);
        None: as many as blobs in the first frame that has any.
    gate : float, default 0.1
        Farthest a blob may be from a body's predicted position (m), widened by three
        standard deviations of the prediction (see :mod:`flotsim.video.multitrack`).
    markers : str, optional
        An ArUco dictionary (``aruco``, ``DICT_5X5_100``, ...): also track the tags of that
        dictionary, each a body named by its id, its yaw from the tag
        (:mod:`flotsim.video.aruco`).

    Returns
    -------
    TrackResult
        With one trajectory per body.
    """
    _check_options(start, end, fps, max_gap, min_area, opening)
    if bg_threshold is not None and not (math.isfinite(bg_threshold) and bg_threshold >= 0):
        raise UserError(f"--bg-threshold must be >= 0, got {bg_threshold:g}")
    if not (math.isfinite(gate) and gate > 0):
        raise UserError(f"--gate must be a positive distance (m), got {gate:g}")
    targets = [] if markers is not None and not targets else _resolve_targets(targets,
                                                                              background)
    counts = _resolve_counts(count, targets)
    if not isinstance(calibration, Calibration):
        calibration = load_calibration(calibration)
    tags = None if markers is None else MarkerTracker(markers, calibration)
    with VideoReader(video) as reader:
        rate = fps if fps is not None else reader.fps
        if rate is None:
            raise UserError(f"video {video} has no frame rate: give it with --fps")
        first, last = _frame_bounds(start, end, rate)
        model = _background_model(video, background, bg_threshold, first, last)
        trackers = [ColourTracker(t.name, counts[t.name], 1.0 / rate, gate) for t in targets]
        indices, backdrop, floor, mask_roi = [], None, None, None
        cv2 = require_cv2()
        for index, frame in reader.frames(first, last):
            if floor is None:
                _check_frame_size(calibration, frame)
                floor = FloorMap(calibration, frame.shape[:2])
                if roi and not floor.roi.any():
                    raise UserError(
                        f"camera '{calibration.camera}' sees none of the flume floor between "
                        "the walls and inside the calibration's x_range: the calibration "
                        "does not overlap the tracked area"
                    )
                mask_roi = floor.roi if roi else None
                backdrop = frame.copy()
            indices.append(index)
            if tags is not None:
                tags.step(frame)
            if not targets:
                continue
            hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
            fg = None if model is None else model.foreground(frame)
            for target, tracker in zip(targets, trackers, strict=True):
                mask = fg.copy() if target.colour is None else target.colour.mask(hsv)
                if fg is not None and target.colour is not None:
                    mask = cv2.bitwise_and(mask, fg)
                if mask_roi is not None:
                    mask = cv2.bitwise_and(mask, mask_roi)
                tracker.step(measure_blobs(clean_mask(mask, opening), floor, min_area))
    if not indices:
        window = f"{start:g} s to {'the end' if end is None else f'{end:g} s'}"
        raise UserError(f"video {video} has no frames from {window} (at {rate:g} fps)")
    idx = np.asarray(indices, dtype=float)
    trajectories, colours = {}, {}
    for target, tracker in zip(targets, trackers, strict=True):
        for name, (xy, yaw) in tracker.bodies().items():
            trajectories[name] = _make_trajectory(idx, name, xy, yaw, rate, calibration.camera,
                                                  max_gap)
            colours[name] = replace(target, name=name)
    if tags is not None:
        for i, (name, (xy, yaw)) in enumerate(tags.bodies().items()):
            if name in trajectories:
                raise UserError(f"marker {name} has the name of a tracked colour's body")
            trajectories[name] = _make_trajectory(idx, name, xy, yaw, rate, calibration.camera,
                                                  max_gap)
            colours[name] = Target(name, None, MARKER_DRAW[i % len(MARKER_DRAW)])
    return TrackResult(
        trajectories, targets, calibration, rate, (indices[0], indices[-1]), backdrop, colours
    )


def _background_model(
    video: str | Path, background: str, bg_threshold: float | None, first: int,
    last: int | None,
) -> MedianBackground | MOG2Background | None:
    """The background model of ``--background`` (None for ``none``)."""
    if background == "median":
        threshold = 30.0 if bg_threshold is None else bg_threshold
        return _median_background(video, first, last, threshold)
    if background == "mog2":
        initial = _median_background(video, first, last, 0.0).image
        return MOG2Background(16.0 if bg_threshold is None else bg_threshold, initial=initial)
    return None


def _resolve_counts(
    count: int | dict[str, int] | None, targets: list[Target]
) -> dict[str, int | None]:
    """Number of bodies per target name (None: automatic)."""
    names = [t.name for t in targets]
    if count is None:  # automatic, but the moving blob of background subtraction is one
        return {t.name: 1 if t.colour is None else None for t in targets}
    if isinstance(count, int):
        return {name: count for name in names}
    unknown = sorted(set(count) - set(names))
    if unknown:
        raise UserError(f"--count names {', '.join(unknown)}, which is not a tracked colour "
                        f"(tracked: {', '.join(names)})")
    return {name: count.get(name) for name in names}


def overlay_path(out: str | Path) -> Path:
    """The overlay image written next to a trajectory file: ``<stem>_overlay.png``."""
    out = Path(out)
    return out.with_name(f"{out.stem}_overlay.png")
