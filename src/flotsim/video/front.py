"""The bore front in a video: ``flotsim track-front`` and its comparison with a simulation.

The dry bed (the average of the first ``dry_frames`` frames tracked, before the water
arrives) is the reference: a floor pixel is *wet* where its colour differs from it by more
than ``threshold`` (largest difference of the three channels, 0-255).  Each pixel's floor
position is known (:class:`~flotsim.video.multitrack.FloorMap`, lens and perspective
included); the wet share of the floor between the walls is taken in bins of ``bin`` metres
along the flume (``np.bincount``, weighted by the floor area each pixel sees).  The front is
where that share falls through one half, downstream of the first wet bin: interpolated
linearly between the two bins around it.  Frames where the floor is all dry, or wet to the
end of the view, have no front (an empty ``x_front``).

``front.csv`` has the header ``time,x_front`` (s, m; :data:`FRONT_COLUMNS`).  The simulated
front is found in the run's ``fields.nc`` by the same rule on the depth averaged across the
flume: the downstream end of the wet cells (depth above ``wet_depth``) joined to the
upstream ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.io.layouts import FRONT_COLUMNS, header
from flotsim.video._cv import require_cv2
from flotsim.video.calibration import Calibration, load_calibration
from flotsim.video.multitrack import FloorMap
from flotsim.video.reader import VideoReader

#: the header of ``front.csv``.
FRONT_HEADER = tuple(header(FRONT_COLUMNS))
#: depth (m) above which a simulated cell is wet.
WET_DEPTH = 0.002


def front_position(centres: np.ndarray, wet_share: np.ndarray) -> float:
    """The front along a line of bins: where the wet share falls through 0.5 downstream of
    the first wet bin (m), NaN when there is none (all dry, or wet to the end).

    Parameters
    ----------
    centres : ndarray, shape (n,)
        Bin centres (m), increasing.
    wet_share : ndarray, shape (n,)
        Wet fraction of each bin (NaN: no floor seen there, skipped).
    """
    ok = np.isfinite(wet_share)
    x, w = centres[ok], wet_share[ok]
    wet = w >= 0.5
    if not wet.any():
        return math.nan
    first = int(np.argmax(wet))
    dry = np.flatnonzero(~wet[first:])
    if not dry.size:
        return math.nan
    j = first + int(dry[0])
    i = j - 1
    return float(x[i] + (w[i] - 0.5) / (w[i] - w[j]) * (x[j] - x[i]))


@dataclass
class FrontResult:
    """The outcome of :func:`track_front`.

    Attributes
    ----------
    table : DataFrame
        Columns ``time, x_front`` (s, m; NaN where there is no front).
    fps : float
    frame : ndarray
        The last frame tracked (BGR), for an overlay.
    """

    table: pd.DataFrame
    fps: float
    frame: np.ndarray


def track_front(
    video: str | Path,
    calibration: Calibration | str | Path,
    *,
    start: float = 0.0,
    end: float | None = None,
    fps: float | None = None,
    dry_frames: int = 5,
    threshold: float = 40.0,
    bin_size: float = 0.01,
    margin: float = 0.05,
) -> FrontResult:
    """Find the wet/dry front along the flume in every frame of a video.

    Parameters
    ----------
    video : str or Path
    calibration : Calibration or path
    start, end : float, optional
        Time window (s).
    fps : float, optional
        Frame rate; default: the container's.
    dry_frames : int, default 5
        Number of frames, from ``start``, averaged as the dry bed (the water must not have
        reached the view yet).
    threshold : float, default 40
        Colour difference (0-255) from the dry bed above which a pixel is wet.
    bin_size : float, default 0.01
        Length of the bins along the flume (m).
    margin : float, default 0.05
        Band along each wall (m) left out (wall shadows, menisci).

    Returns
    -------
    FrontResult
    """
    from flotsim.video.tracking import _check_frame_size, _frame_bounds

    cv2 = require_cv2()
    if dry_frames < 1:
        raise UserError(f"--dry-frames must be >= 1, got {dry_frames}")
    if not (bin_size > 0 and threshold >= 0 and margin >= 0):
        raise UserError("--bin must be positive, --threshold and --margin >= 0")
    if not isinstance(calibration, Calibration):
        calibration = load_calibration(calibration)
    times, fronts, dry, last = [], [], [], None
    with VideoReader(video) as reader:
        rate = fps if fps is not None else reader.fps
        if rate is None:
            raise UserError(f"video {video} has no frame rate: give it with --fps")
        first, stop = _frame_bounds(start, end, rate)
        for index, frame in reader.frames(first, stop):
            if not dry:
                _check_frame_size(calibration, frame)
                floor = FloorMap(calibration, frame.shape[:2], margin=0.0)
                y0, y1 = calibration.walls
                with np.errstate(invalid="ignore"):
                    use = (floor.roi > 0) & (floor.y >= y0 + margin) & (floor.y <= y1 - margin)
                lo = np.nanmin(floor.x[use])
                nbins = int(math.ceil((np.nanmax(floor.x[use]) - lo) / bin_size)) + 1
                bins = np.zeros(floor.x.shape, np.int64)
                bins[use] = ((floor.x[use] - lo) / bin_size).astype(np.int64)
                weight = np.where(use, floor.area, 0.0).ravel()
                seen = np.bincount(bins.ravel(), weight, nbins)
                centres = lo + (np.arange(nbins) + 0.5) * bin_size
            if len(dry) < dry_frames:
                dry.append(frame.astype(np.float32))
                if len(dry) == dry_frames:
                    bed = np.mean(dry, axis=0).astype(np.uint8)
                    frames = [d.astype(np.uint8) for d in dry]
                    for k, f in enumerate(frames):
                        times.append((index - dry_frames + 1 + k) / rate)
                        fronts.append(_front(cv2, f, bed, threshold, bins, weight, seen,
                                             centres, nbins))
                continue
            times.append(index / rate)
            fronts.append(_front(cv2, frame, bed, threshold, bins, weight, seen, centres,
                                 nbins))
            last = frame
    if len(dry) < dry_frames:
        raise UserError(f"video {video} has {len(dry)} frame(s) in the window, fewer than "
                        f"--dry-frames {dry_frames}")
    table = pd.DataFrame({"time": times, "x_front": fronts})
    return FrontResult(table, rate, last if last is not None else dry[-1].astype(np.uint8))


def _front(cv2, frame, bed, threshold, bins, weight, seen, centres, nbins) -> float:
    """The front in one frame (m)."""
    wet = (cv2.absdiff(frame, bed).max(axis=2) > threshold).ravel()
    share = np.bincount(bins.ravel(), weight * wet, nbins)
    with np.errstate(invalid="ignore", divide="ignore"):
        fraction = np.where(seen > 0, share / seen, np.nan)
    return front_position(centres, fraction)


def write_front(table: pd.DataFrame, path: str | Path) -> Path:
    """Write ``front.csv`` (header ``time,x_front``; an empty field where there is no
    front)."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        table.loc[:, list(FRONT_HEADER)].to_csv(path, index=False, float_format="%.6f",
                                                na_rep="")
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc}") from exc
    return path


def is_front_file(path: str | Path) -> bool:
    """Whether a CSV file starts with the header of ``front.csv``."""
    try:
        with open(path, encoding="utf-8") as fh:
            return tuple(fh.readline().strip().split(",")) == FRONT_HEADER
    except (OSError, UnicodeDecodeError):
        return False


def simulated_front(run_dir: str | Path, wet_depth: float = WET_DEPTH) -> pd.DataFrame:
    """The front of a simulation (``fields.nc``): columns ``time, x_front`` (s, m).

    The depth is averaged across the flume (over ``y``, in a 2D run); the front is the
    downstream end of the wet cells joined to the upstream ones (:func:`front_position`).
    """
    import xarray as xr

    path = Path(run_dir) / "fields.nc"
    if not path.is_file():
        raise UserError(f"no fields.nc in run directory {run_dir} (the simulated front is "
                        "found in the depth fields)")
    with xr.open_dataset(path) as ds:
        depth = ds["depth"]
        if "y" in depth.dims:
            depth = depth.mean("y")
        x = ds["x"].to_numpy()
        values = depth.transpose("time", "x").to_numpy()
        t = ds["time"].to_numpy()
    wet = (values > wet_depth).astype(float)
    return pd.DataFrame({"time": t, "x_front": [front_position(x, w) for w in wet]})


def compare_front(front: str | Path, run_dir: str | Path, *, time_offset: float = 0.0,
                  wet_depth: float = WET_DEPTH) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Measured and simulated front at the measured times where both exist.

    Returns
    -------
    time, measured, simulated : ndarray, shape (n,)
        Simulation time (s) and the two fronts (m).
    """
    meas = pd.read_csv(front)
    meas = meas.dropna()
    sim = simulated_front(run_dir, wet_depth).dropna()
    if meas.empty or sim.empty:
        raise UserError("no front to compare: the measured or the simulated front is empty")
    t = meas["time"].to_numpy(float) - time_offset
    ts = sim["time"].to_numpy(float)
    inside = (t >= ts[0]) & (t <= ts[-1])
    if not inside.any():
        raise UserError(f"measured and simulated fronts do not overlap in time: measured "
                        f"{t.min():.3f} to {t.max():.3f} s, simulated {ts[0]:.3f} to "
                        f"{ts[-1]:.3f} s")
    t = t[inside]
    return t, meas["x_front"].to_numpy(float)[inside], np.interp(t, ts, sim["x_front"])
