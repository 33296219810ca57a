"""Several cameras along the flume, merged into one trajectory per body.

A calibration file may hold several cameras, one ``[[cameras]]`` table each: a whole
calibration (``[[points]]`` / ``[tape_marks]``, ``width``, ``lens``, ...) plus its ``name``
and its ``time_offset``: the video time (s) of the common clock's zero in that camera's
video, e.g. the frame where it sees the gate open (the sync event).  ``flotsim track`` is
then given one video per camera, in the order of the tables.

Each camera is tracked on its own (:func:`~flotsim.video.tracking.track_video`); its tracks
are put on the common clock and resampled onto the first camera's frame times (linearly,
between consecutive detected frames only).  Tracks of the same colour seen by two cameras
at the same times are the same body when their median distance over those times is within
``merge_gate`` (assigned by :func:`scipy.optimize.linear_sum_assignment`; tags by their
id).  A body seen by several cameras gets one position, their mean weighted by each
camera's uncertainty there: the inverse of the floor area one pixel of that camera sees at
that point (a nearer, sharper view counts more).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.video.calibration import Calibration, _calibration_from_dict, read_calibration_file
from flotsim.video.detection import Target
from flotsim.video.multitrack import FloorMap, body_names
from flotsim.video.reader import VideoReader
from flotsim.video.tracking import TrackResult, fill_gaps, track_video

#: default largest median distance (m) between two cameras' tracks of one body.
MERGE_GATE = 0.05
_CAMERA_KEYS = ("name", "time_offset")


@dataclass(frozen=True)
class CameraSetup:
    """One camera of a multi-camera calibration: its calibration and clock.

    Attributes
    ----------
    calibration : Calibration
    time_offset : float
        Video time (s) of the common time zero; common time = video time - time_offset.
    """

    calibration: Calibration
    time_offset: float = 0.0

    @property
    def name(self) -> str:
        """The camera's name."""
        return self.calibration.camera


def read_cameras(path: str | Path) -> list[CameraSetup] | None:
    """The cameras of a calibration file with ``[[cameras]]`` tables; None for a file of one
    camera (read it with :func:`~flotsim.video.calibration.load_calibration`).

    Raises
    ------
    UserError
        A bad table, a missing or repeated name, a non-numeric ``time_offset``.
    """
    path = Path(path)
    data = read_calibration_file(path)
    if "cameras" not in data:
        return None
    try:
        return _cameras_from_dict(data, path.parent)
    except UserError as exc:
        raise type(exc)(f"calibration file {path}: {exc}", key=exc.key) from None


def _cameras_from_dict(data: dict, base: Path | None) -> list[CameraSetup]:
    """The cameras of a parsed file (``base``: the folder lens files are relative to; None:
    lens files are not read, as for :func:`~flotsim.video.calibration._calibration_from_dict`)."""
    extra = sorted(set(data) - {"cameras"})
    if extra:
        raise UserError(f"a file of [[cameras]] holds nothing else at the top level, got "
                        f"{', '.join(extra)} (give each camera its own keys)", key=extra[0])
    tables = data["cameras"]
    if not isinstance(tables, list) or not tables or not all(isinstance(t, dict)
                                                             for t in tables):
        raise UserError("cameras must be an array of tables [[cameras]]", key="cameras")
    setups, names = [], set()
    for i, table in enumerate(tables):
        where = f"cameras[{i}]"
        name = table.get("name")
        if not isinstance(name, str) or not name:
            raise UserError(f"{where} needs a 'name' (a string)", key=f"{where}.name")
        if name in names:
            raise UserError(f"camera name '{name}' is used twice", key=f"{where}.name")
        names.add(name)
        offset = table.get("time_offset", 0.0)
        if not isinstance(offset, int | float) or isinstance(offset, bool) \
                or not math.isfinite(offset):
            raise UserError(f"{where}.time_offset must be a number (s)",
                            key=f"{where}.time_offset")
        rest = {k: v for k, v in table.items() if k not in _CAMERA_KEYS}
        if "camera" in rest:
            raise UserError(f"{where}: name the camera with 'name'", key=f"{where}.camera")
        try:
            cal = _calibration_from_dict({**rest, "camera": name}, base)
        except UserError as exc:
            raise type(exc)(f"camera '{name}': {exc}", key=exc.key) from None
        setups.append(CameraSetup(cal, float(offset)))
    return setups


def _view(setup: CameraSetup, video: str | Path) -> tuple[float, float]:
    """Along-flume extent (m) of the floor a camera sees (from its first frame)."""
    with VideoReader(video) as reader:
        for _, frame in reader.frames(0, 0):
            floor = FloorMap(setup.calibration, frame.shape[:2])
            seen = floor.roi > 0
            if not seen.any():
                raise UserError(f"camera '{setup.name}' sees none of the flume floor between "
                                "the walls (and inside its x_range)")
            return float(np.nanmin(floor.x[seen])), float(np.nanmax(floor.x[seen]))
    raise UserError(f"cannot read video {video}")


def check_overlap(views: dict[str, tuple[float, float]]) -> None:
    """Consecutive cameras along the flume must see a common stretch of floor."""
    ordered = sorted(views.items(), key=lambda item: item[1][0])
    for (a, (a0, a1)), (b, (b0, b1)) in zip(ordered[:-1], ordered[1:], strict=True):
        if b0 >= a1:
            raise UserError(
                f"cameras '{a}' (x = {a0:.2f} to {a1:.2f} m) and '{b}' (x = {b0:.2f} to "
                f"{b1:.2f} m) do not overlap: their tracks cannot be merged across the gap"
            )


def footprint(calibration: Calibration, xy: np.ndarray) -> np.ndarray:
    """Floor area (m²) one pixel sees at floor points ``xy`` (shape (n, 2)), shape (n,)."""
    uv = calibration.world_to_pixel(xy)
    d = 0.5
    du = calibration.pixel_to_world(uv + [d, 0]) - calibration.pixel_to_world(uv - [d, 0])
    dv = calibration.pixel_to_world(uv + [0, d]) - calibration.pixel_to_world(uv - [0, d])
    return np.abs(du[:, 0] * dv[:, 1] - du[:, 1] * dv[:, 0]) / (2 * d) ** 2


def resample(times: np.ndarray, values: np.ndarray, detected: np.ndarray, grid: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Values at the grid times, interpolated between consecutive detected frames only.

    Parameters
    ----------
    times : ndarray, shape (n,)
        Frame times on the common clock (s).
    values : ndarray, shape (n, k)
    detected : ndarray, shape (n,), bool
    grid : ndarray, shape (g,)
        Times to resample to (s).
    dt : float
        The camera's frame interval (s).

    Returns
    -------
    out : ndarray, shape (g, k)
        NaN where not known.
    valid : ndarray, shape (g,), bool
    """
    t, v = times[detected], values[detected]
    out = np.full((len(grid), values.shape[1]), np.nan)
    if len(t) == 0:
        return out, np.zeros(len(grid), bool)
    j = np.clip(np.searchsorted(t, grid, side="right"), 1, max(len(t) - 1, 1))
    i = j - 1
    if len(t) == 1:
        i = j = np.zeros(len(grid), int)
    t0, t1 = t[i], t[j]
    exact = np.isclose(grid, t0, atol=1e-9 + 1e-6 * dt) | np.isclose(grid, t1, atol=1e-9)
    inside = (grid >= t0) & (grid <= t1) & (t1 - t0 <= 1.5 * dt)
    valid = exact | inside
    span = np.where(t1 > t0, t1 - t0, 1.0)
    frac = np.clip((grid - t0) / span, 0.0, 1.0)[:, None]
    out[valid] = (v[i] + frac * (v[j] - v[i]))[valid]
    return out, valid


def _colour_of(name: str, targets: list[Target]) -> str | None:
    for t in targets:
        if name == t.name or name.startswith(t.name + "-"):
            return t.name
    return None


def track_cameras(
    videos: list[str | Path],
    cameras: list[CameraSetup],
    targets: list[Target] | None = None,
    *,
    max_gap: int = 5,
    merge_gate: float = MERGE_GATE,
    **options,
) -> TrackResult:
    """Track one video per camera and merge the tracks into one trajectory per body.

    Parameters
    ----------
    videos : list of path
        One video per camera, in the order of ``cameras``.
    cameras : list of CameraSetup
    targets : list of Target, optional
        As for :func:`~flotsim.video.tracking.track_video`.
    max_gap : int, default 5
        Longest gap (frames of the first camera) of the merged tracks filled by
        interpolation.
    merge_gate : float, default 0.05
        Largest median distance (m) between two cameras' tracks of one body.
    **options
        Passed to :func:`~flotsim.video.tracking.track_video` (``count``, ``markers``, ...);
        ``start`` and ``end`` are times on the common clock, shifted into each video's.

    Returns
    -------
    TrackResult
        On the common clock (``time`` = video time of the first camera − its offset); the
        ``camera`` column names every camera that saw the body in that frame (``a+b``).
    """
    if len(videos) != len(cameras):
        raise UserError(f"the calibration holds {len(cameras)} camera(s) "
                        f"({', '.join(c.name for c in cameras)}) but {len(videos)} video(s) "
                        "were given: give one video per camera, in the same order")
    check_overlap({c.name: _view(c, v) for c, v in zip(cameras, videos, strict=True)})
    start, end = options.pop("start", None), options.pop("end", None)
    results = []
    for cam, video in zip(cameras, videos, strict=True):
        window = {}
        if start is not None:
            window["start"] = max(0.0, start + cam.time_offset)
        if end is not None:
            window["end"] = end + cam.time_offset
        results.append(track_video(video, cam.calibration, targets, max_gap=0, **options,
                                   **window))
    first = results[0]
    dt = 1.0 / first.fps
    starts = [r.trajectories[next(iter(r.trajectories))]["time"].iloc[0] - c.time_offset
              for r, c in zip(results, cameras, strict=True)]
    ends = [r.trajectories[next(iter(r.trajectories))]["time"].iloc[-1] - c.time_offset
            for r, c in zip(results, cameras, strict=True)]
    t0 = starts[0]
    k0, k1 = math.floor((min(starts) - t0) / dt + 1e-9), math.ceil((max(ends) - t0) / dt - 1e-9)
    grid = t0 + np.arange(k0, k1 + 1) * dt
    tracks = {}  # (camera index, body) -> (values (g, 3), valid, weight, colour)
    for ci, (result, cam) in enumerate(zip(results, cameras, strict=True)):
        rdt = 1.0 / result.fps
        for name, df in result.trajectories.items():
            values = df[["x", "y", "yaw"]].to_numpy(float).copy()
            values[:, 2] = np.radians(values[:, 2])
            res, valid = resample(df["time"].to_numpy(float) - cam.time_offset, values,
                                  df["detected"].to_numpy() == 1, grid, rdt)
            if not valid.any():  # seen in one frame only, between two grid times
                continue
            weight = np.zeros(len(grid))
            weight[valid] = 1.0 / footprint(cam.calibration, res[valid, :2])
            tracks[(ci, name)] = (res, valid, weight, _colour_of(name, result.targets))
    groups = _associate(tracks, len(cameras), merge_gate)
    return _merged_result(groups, tracks, grid, cameras, first, max_gap, first.targets)


def _associate(tracks: dict, n_cameras: int, gate: float) -> list[list[tuple[int, str]]]:
    """Groups of (camera, body) that are one body (union of pairwise assignments)."""
    from scipy.optimize import linear_sum_assignment

    parent = {key: key for key in tracks}

    def root(key):
        while parent[key] != key:
            parent[key] = parent[parent[key]]
            key = parent[key]
        return key

    for a in range(n_cameras):
        for b in range(a + 1, n_cameras):
            ka = [k for k in tracks if k[0] == a]
            kb = [k for k in tracks if k[0] == b]
            if not ka or not kb:
                continue
            cost = np.full((len(ka), len(kb)), np.inf)
            for i, x in enumerate(ka):
                for j, y in enumerate(kb):
                    (va, ok_a, _, col_a), (vb, ok_b, _, col_b) = tracks[x], tracks[y]
                    if col_a != col_b or (col_a is None and x[1] != y[1]):
                        continue
                    both = ok_a & ok_b
                    if both.any():
                        cost[i, j] = float(np.median(np.hypot(*(va[both, :2]
                                                                - vb[both, :2]).T)))
            rows, cols = linear_sum_assignment(np.where(np.isfinite(cost), cost, 1e6))
            for r, c in zip(rows, cols, strict=True):
                if cost[r, c] <= gate:
                    parent[root(kb[c])] = root(ka[r])
    groups: dict = {}
    for key in tracks:
        groups.setdefault(root(key), []).append(key)
    return list(groups.values())


def _merged_result(groups, tracks, grid, cameras, first, max_gap, targets) -> TrackResult:
    merged = []
    for members in groups:
        colour = tracks[members[0]][3]
        period = math.pi if colour is not None else 2.0 * math.pi
        wsum = np.zeros(len(grid))
        xy = np.zeros((len(grid), 2))
        ysum, ywt = np.zeros(len(grid)), np.zeros(len(grid))
        seen_by = [[] for _ in grid]
        for key in sorted(members, key=lambda k: -tracks[k][1].sum()):
            values, valid, weight, _ = tracks[key]
            yaw = values[:, 2].copy()
            both = valid & (ywt > 0) & np.isfinite(yaw)
            if both.any():  # the same axis may be unwrapped a half turn apart
                shift = np.median(ysum[both] / ywt[both] - yaw[both])
                yaw += period * round(shift / period)
            xy[valid] += weight[valid, None] * values[valid, :2]
            wsum[valid] += weight[valid]
            ok = valid & np.isfinite(yaw)
            ysum[ok] += weight[ok] * yaw[ok]
            ywt[ok] += weight[ok]
            for g in np.flatnonzero(valid):
                seen_by[g].append(key[0])
        with np.errstate(invalid="ignore", divide="ignore"):
            pos = np.where(wsum[:, None] > 0, xy / wsum[:, None], np.nan)
            yaw = np.where(ywt > 0, ysum / ywt, np.nan)
        camera = ["+".join(cameras[c].name for c in sorted(set(s))) for s in seen_by]
        merged.append((colour, members, pos, yaw, camera))
    trajectories, colours = {}, {}
    by_colour: dict = {}
    for item in merged:
        by_colour.setdefault(item[0], []).append(item)
    for colour, items in by_colour.items():
        def start(item):
            pos = item[2]
            k = int(np.argmax(np.isfinite(pos[:, 0])))
            return (pos[k, 0], pos[k, 1])

        items.sort(key=start)
        if colour is None:
            names = [item[1][0][1] for item in items]
        else:
            names = body_names(colour, len(items))
        for name, (_, members, pos, yaw, camera) in zip(names, items, strict=True):
            detected = np.isfinite(pos[:, 0])
            filled, interpolated = fill_gaps(np.column_stack([pos, yaw]), detected, max_gap)
            has = np.isfinite(filled[:, 0])
            cams = np.array(camera, dtype=object)
            for k in np.flatnonzero(interpolated):
                cams[k] = cameras[members[0][0]].name
            trajectories[name] = pd.DataFrame({
                "time": grid, "body": name, "x": filled[:, 0], "y": filled[:, 1],
                "yaw": np.degrees(filled[:, 2]), "detected": detected.astype(int),
                "camera": np.where(has, cams, ""), "interpolated": interpolated.astype(int),
            })
            draw = next((t.draw_bgr for t in targets if t.name == colour), (255, 0, 255))
            colours[name] = Target(name, None, draw)
    return TrackResult(trajectories, first.targets, first.calibration, first.fps,
                       first.frame_range, first.frame, colours)
