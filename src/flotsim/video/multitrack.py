"""Many bodies of one colour: blobs on the floor, Kalman prediction, optimal assignment.

Each frame, every blob of a target's colour is measured on the flume floor
(:class:`FloorMap`: each pixel's floor position and the floor area it sees, with the lens
undistorted and the perspective removed, computed once per video): its area centroid, its
floor area, and the orientation and elongation of its second moments.  Each body is a
constant-velocity Kalman filter (:class:`cv2.KalmanFilter`, state ``x, y, u, v``); the blobs
are given to the bodies by :func:`scipy.optimize.linear_sum_assignment` on the distance from
each body's prediction, within a gate.  A blob much larger than the body (two bodies merged
where they cross) or much smaller (partly hidden) updates nobody: the bodies coast on their
prediction, and the frame reads ``detected = 0``.  Blobs cut by the frame's edge are left
out.  With automatic counting, a blob that no body claims and that is followed for
:data:`BIRTH_FRAMES` frames becomes a new body (one entering the view).

The yaw of an elongated blob is the direction of its long axis, known modulo 180°; it is
unwrapped over time, each new angle taken as the one of ``θ + k·180°`` closest to the
body's predicted yaw (previous yaw plus its rate), which resolves the 180° ambiguity of a
symmetric body by continuity.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2
from flotsim.video.calibration import Calibration

#: a blob whose second moments have a long/short axis ratio below this has no yaw.
MIN_ELONGATION = 1.3
#: floor areas (relative to the body's own) accepted as the whole body: smaller is partly
#: hidden, larger is merged with another body.  A small blob's area is uncertain by about
#: its boundary, ``4 sqrt(n)`` of its ``n`` pixels: the range is widened to
#: ``1 -/+ AREA_EDGE / sqrt(n)`` when that is wider.
AREA_RANGE = (0.8, 1.5)
AREA_EDGE = 2.0
#: default gate (m): the farthest a blob may lie from a body's prediction (plus 3 sigma).
DEFAULT_GATE = 0.10
#: frames a new blob (automatic counting) must be followed before it is a body.
BIRTH_FRAMES = 5
#: standard deviation of a position measurement (m) and of the bodies' acceleration (m/s²).
MEASUREMENT_SIGMA = 0.004
ACCELERATION_SIGMA = 3.0


class FloorMap:
    """Floor position and floor area of every pixel of a camera, computed once.

    Parameters
    ----------
    calibration : Calibration
        With its lens, if any.
    shape : tuple of int
        Frame ``(rows, cols)``.
    margin : float, default 0.02
        Band (m) outside the walls and ``x_range`` still searched.

    Attributes
    ----------
    x, y : ndarray, shape (rows, cols), float64
        Floor position (m) seen by each pixel centre (NaN beyond the horizon).
    area : ndarray, shape (rows, cols), float64
        Floor area (m²) one pixel sees: the Jacobian determinant of pixel → floor.
    roi : ndarray, shape (rows, cols), uint8
        255 on the floor between the walls (and inside ``x_range``), else 0.
    """

    def __init__(self, calibration: Calibration, shape: tuple[int, int],
                 margin: float = 0.02) -> None:
        rows, cols = shape
        vv, uu = np.mgrid[0:rows, 0:cols].astype(float)
        world, w = calibration.pixel_to_world_scale(np.stack([uu, vv], axis=-1))
        side = np.sign(calibration.pixel_to_world_scale(calibration.pixel[:1])[1][0])
        ahead = w * side > 0
        self.x = np.where(ahead, world[..., 0], np.nan)
        self.y = np.where(ahead, world[..., 1], np.nan)
        dxdv, dxdu = np.gradient(self.x)
        dydv, dydu = np.gradient(self.y)
        self.area = np.abs(dxdu * dydv - dxdv * dydu)
        y0, y1 = calibration.walls
        with np.errstate(invalid="ignore"):
            inside = ahead & (self.y >= y0 - margin) & (self.y <= y1 + margin)
            if calibration.x_range is not None:
                x0, x1 = calibration.x_range
                inside &= (self.x >= x0 - margin) & (self.x <= x1 + margin)
            inside &= np.isfinite(self.area)
        self.roi = np.where(inside, 255, 0).astype(np.uint8)

    def contains(self, xy: np.ndarray) -> bool:
        """Whether the floor point ``xy`` (m) is seen by some pixel of the region."""
        inside = self.roi > 0
        if not inside.any():
            return False
        x, y = self.x[inside], self.y[inside]
        return bool(x.min() <= xy[0] <= x.max() and y.min() <= xy[1] <= y.max())


@dataclass(frozen=True)
class Blob:
    """One connected blob of a colour, measured on the floor.

    Attributes
    ----------
    xy : ndarray, shape (2,)
        Area centroid on the floor (m).
    area : float
        Floor area (m²).
    orientation : float
        Direction of the long axis (rad, counter-clockwise from +x, in (-π/2, π/2]); NaN
        when the blob is not elongated (axis ratio below :data:`MIN_ELONGATION`).
    elongation : float
        Ratio of the long to the short axis of its second moments.
    pixels : int
        Number of pixels.
    """

    xy: np.ndarray
    area: float
    orientation: float
    elongation: float
    pixels: int


def measure_blobs(mask: np.ndarray, floor: FloorMap, min_area: int) -> list[Blob]:
    """All 8-connected blobs of at least ``min_area`` pixels, measured on the floor.

    Parameters
    ----------
    mask : ndarray, shape (rows, cols), uint8
        Non-zero where the colour is.
    floor : FloorMap
    min_area : int
        Smallest blob (pixels).

    Returns
    -------
    list of Blob
        Largest first.  Blobs that touch the edge of the frame are left out: the body is
        partly outside the view, its centroid would be off.
    """
    cv2 = require_cv2()
    rows, cols = mask.shape
    # outer contours (much faster than connectedComponentsWithStats on a large frame), each
    # filled in its bounding box and intersected with the mask: the blob's pixels, holes out
    contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    found = []
    for contour in contours:
        left, top, width, height = cv2.boundingRect(contour)
        if width * height < max(min_area, 1):
            continue
        if left == 0 or top == 0 or left + width == cols or top + height == rows:
            continue
        crop = np.zeros((height, width), np.uint8)
        cv2.drawContours(crop, [contour - np.array([left, top], np.int32)], -1, 255, -1)
        inside = (crop > 0) & (mask[top : top + height, left : left + width] > 0)
        v, u = np.nonzero(inside)
        if len(v) >= max(min_area, 1):
            found.append((len(v), v + top, u + left))
    found.sort(key=lambda item: -item[0])
    blobs = []
    for n, v, u in found:
        a = floor.area[v, u]
        x, y = floor.x[v, u], floor.y[v, u]
        ok = np.isfinite(a) & np.isfinite(x) & np.isfinite(y)
        if not ok.any():
            continue
        a, x, y = a[ok], x[ok], y[ok]
        total = a.sum()
        cx, cy = (a * x).sum() / total, (a * y).sum() / total
        dx, dy = x - cx, y - cy
        sxx, syy, sxy = (a * dx * dx).sum(), (a * dy * dy).sum(), (a * dx * dy).sum()
        half_diff, mean = 0.5 * (sxx - syy), 0.5 * (sxx + syy)
        root = math.hypot(half_diff, sxy)
        big, small = mean + root, max(mean - root, 1e-30)
        elongation = math.sqrt(big / small)
        theta = 0.5 * math.atan2(2.0 * sxy, sxx - syy) if elongation >= MIN_ELONGATION \
            else math.nan
        blobs.append(Blob(np.array([cx, cy]), float(total), theta, elongation, n))
    return blobs


class BodyTrack:
    """One body: its Kalman filter, its floor area and its unwrapped yaw.

    Parameters
    ----------
    blob : Blob
        Where it starts.
    dt : float
        Time between frames (s).
    """

    def __init__(self, blob: Blob, dt: float) -> None:
        cv2 = require_cv2()
        kf = cv2.KalmanFilter(4, 2)
        kf.transitionMatrix = np.array(
            [[1, 0, dt, 0], [0, 1, 0, dt], [0, 0, 1, 0], [0, 0, 0, 1]], np.float32)
        kf.measurementMatrix = np.array([[1, 0, 0, 0], [0, 1, 0, 0]], np.float32)
        q1 = np.array([[dt**4 / 4, dt**3 / 2], [dt**3 / 2, dt**2]]) * ACCELERATION_SIGMA**2
        q = np.zeros((4, 4))
        q[np.ix_([0, 2], [0, 2])] = q1
        q[np.ix_([1, 3], [1, 3])] = q1
        kf.processNoiseCov = q.astype(np.float32)
        kf.measurementNoiseCov = np.eye(2, dtype=np.float32) * MEASUREMENT_SIGMA**2
        kf.statePost = np.array([[blob.xy[0]], [blob.xy[1]], [0.0], [0.0]], np.float32)
        kf.errorCovPost = np.diag([MEASUREMENT_SIGMA**2] * 2 + [1.0, 1.0]).astype(np.float32)
        self.kf = kf
        self.area = blob.area
        self.start = blob.xy.copy()
        self.yaw, self.yaw_rate, self.since_yaw = blob.orientation, 0.0, 0
        self.dt = dt

    def predict(self) -> tuple[np.ndarray, float]:
        """Advance one frame; returns the predicted position (m) and its standard
        deviation (m)."""
        state = self.kf.predict()
        p = self.kf.errorCovPre
        return state[:2, 0].astype(float), float(math.sqrt(max(p[0, 0], p[1, 1])))

    def update(self, blob: Blob) -> float:
        """Correct with a matched blob; returns the unwrapped yaw (rad, NaN if none)."""
        self.kf.correct(blob.xy.astype(np.float32).reshape(2, 1))
        self.area = 0.9 * self.area + 0.1 * blob.area
        self.since_yaw += 1
        theta = blob.orientation
        if math.isnan(theta):
            return math.nan
        if math.isnan(self.yaw):
            self.yaw, self.since_yaw = theta, 0
            return theta
        predicted = self.yaw + self.yaw_rate * self.since_yaw * self.dt
        yaw = theta + math.pi * round((predicted - theta) / math.pi)
        rate = (yaw - self.yaw) / (self.since_yaw * self.dt)
        self.yaw_rate = rate if self.since_yaw == 1 else 0.5 * (self.yaw_rate + rate)
        self.yaw, self.since_yaw = yaw, 0
        return yaw

    def coast(self) -> None:
        """No blob this frame: keep the prediction."""
        self.kf.statePost = self.kf.statePre.copy()
        self.kf.errorCovPost = self.kf.errorCovPre.copy()
        self.since_yaw += 1


def assign(tracks: list[BodyTrack], blobs: list[Blob], gate: float) -> list[Blob | None]:
    """Predict every body one frame and give each at most one blob.

    Parameters
    ----------
    tracks : list of BodyTrack
    blobs : list of Blob
        This frame's blobs of the bodies' colour.
    gate : float
        Farthest distance (m) of a blob from a prediction, widened by 3 sigma of the
        prediction.

    Returns
    -------
    list of Blob or None
        The blob of each body (None: it coasts); the tracks are updated.
    """
    from scipy.optimize import linear_sum_assignment

    predictions = [t.predict() for t in tracks]
    out: list[Blob | None] = [None] * len(tracks)
    if blobs:
        pred = np.array([p for p, _ in predictions])
        sigma = np.array([s for _, s in predictions])
        centres = np.array([b.xy for b in blobs])
        cost = np.linalg.norm(pred[:, None, :] - centres[None, :, :], axis=2)
        limit = (gate + 3.0 * sigma)[:, None]
        big = 1e6
        cost = np.where(cost <= limit, cost, big)
        rows, cols = linear_sum_assignment(cost)
        for r, c in zip(rows, cols, strict=True):
            if cost[r, c] >= big:
                continue
            ratio = blobs[c].area / tracks[r].area
            slack = AREA_EDGE / math.sqrt(blobs[c].pixels)
            if min(AREA_RANGE[0], 1 - slack) <= ratio <= max(AREA_RANGE[1], 1 + slack):
                out[r] = blobs[c]
    for track, blob in zip(tracks, out, strict=True):
        if blob is None:
            track.coast()
    return out


def initial_bodies(blobs: list[Blob], count: int | None) -> list[Blob] | None:
    """The bodies to start from in a frame: the ``count`` largest blobs (all of them when
    ``count`` is None), ordered by ``x`` along the flume; None when there are too few."""
    if not blobs or (count is not None and len(blobs) < count):
        return None
    chosen = blobs if count is None else blobs[:count]
    return sorted(chosen, key=lambda b: (float(b.xy[0]), float(b.xy[1])))


def body_names(target: str, n: int) -> list[str]:
    """``red`` for one body of a colour, ``red-1 .. red-n`` for several."""
    return [target] if n == 1 else [f"{target}-{i + 1}" for i in range(n)]


def check_count(count: int | None) -> None:
    """``--count`` must be a positive number of bodies."""
    if count is not None and count < 1:
        raise UserError(f"--count must be >= 1 body, got {count}")


class ColourTracker:
    """The bodies of one target colour through a video, frame by frame.

    Parameters
    ----------
    name : str
        The target's name (``red``): the bodies are ``red`` or ``red-1 .. red-n``.
    count : int or None
        Number of bodies; None: automatic (see Notes).
    dt : float
        Time between frames (s).
    gate : float, default :data:`DEFAULT_GATE`
        See :func:`assign`.

    Notes
    -----
    With ``count``, the bodies start in the first frame that holds at least ``count``
    blobs (the largest ones); frames before it read undetected, and no other body is
    picked up.  Automatic: the blobs of the first frame that has any start a body each, and
    a blob that appears later, away from every body's gate, becomes a new body once it has
    been followed for :data:`BIRTH_FRAMES` frames (from its first frame on): bodies that
    enter the view.  Names are given at the end, by the position along the flume where each
    body was first seen.
    """

    def __init__(self, name: str, count: int | None, dt: float,
                 gate: float = DEFAULT_GATE) -> None:
        check_count(count)
        self.name, self.count, self.dt, self.gate = name, count, dt, gate
        self.tracks: list[BodyTrack] | None = None
        self.pending: list[BodyTrack] = []
        self.frame = 0
        self.most_blobs = 0

    def _start(self, blob: Blob) -> BodyTrack:
        track = BodyTrack(blob, self.dt)
        track.history = {self.frame: (float(blob.xy[0]), float(blob.xy[1]), blob.orientation)}
        track.hits = 1
        return track

    def step(self, blobs: list[Blob]) -> None:
        """Take one frame's blobs of this colour (largest first)."""
        self.most_blobs = max(self.most_blobs, len(blobs))
        if self.tracks is None:
            start = initial_bodies(blobs, self.count)
            if start is not None:
                self.tracks = [self._start(b) for b in start]
            self.frame += 1
            return
        matched = assign(self.tracks, blobs, self.gate)
        for track, blob in zip(self.tracks, matched, strict=True):
            if blob is not None:
                yaw = track.update(blob)
                track.history[self.frame] = (float(blob.xy[0]), float(blob.xy[1]), yaw)
        if self.count is None:
            self._births(blobs, matched)
        self.frame += 1

    def _births(self, blobs: list[Blob], matched: list[Blob | None]) -> None:
        """Follow the blobs no body claims; promote those seen :data:`BIRTH_FRAMES` times."""
        used = {id(b) for b in matched if b is not None}
        near = []
        for blob in blobs:
            if id(blob) in used:
                continue
            close = False
            for track in self.tracks:
                pos = track.kf.statePost[:2, 0].astype(float)
                if np.hypot(*(pos - blob.xy)) <= 2.0 * self.gate:
                    close = True
                    break
            if not close:
                near.append(blob)
        if self.pending:
            found = assign(self.pending, near, self.gate)
            taken = {id(b) for b in found if b is not None}
            alive = []
            for track, blob in zip(self.pending, found, strict=True):
                if blob is None:
                    continue
                yaw = track.update(blob)
                track.history[self.frame] = (float(blob.xy[0]), float(blob.xy[1]), yaw)
                track.hits += 1
                (self.tracks if track.hits >= BIRTH_FRAMES else alive).append(track)
            self.pending = alive
            near = [b for b in near if id(b) not in taken]
        self.pending += [self._start(b) for b in near]

    def bodies(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Body name → (positions (frames, 2) in m, yaw (frames,) in rad), NaN where not
        detected; named by where each body was first seen along the flume.

        Raises
        ------
        UserError
            When ``count`` bodies were never seen together in one frame.
        """
        if self.tracks is None:
            if self.count is None or self.most_blobs == 0:
                raise UserError(f"no {self.name} body found in any frame (check the colour, "
                                "--min-area and the calibration's region)")
            raise UserError(
                f"--count {self.count} is larger than the {self.name} bodies found: at most "
                f"{self.most_blobs} in any frame"
            )
        def start(track):
            first = min(track.history)
            x, y, _ = track.history[first]
            return (x, y)

        ordered = sorted(self.tracks, key=start)
        out = {}
        for name, track in zip(body_names(self.name, len(ordered)), ordered, strict=True):
            xy = np.full((self.frame, 2), np.nan)
            yaw = np.full(self.frame, np.nan)
            for k, (x, y, a) in track.history.items():
                xy[k] = (x, y)
                yaw[k] = a
            out[name] = (xy, yaw)
        return out
