"""Detection of coloured debris in video frames.

A *target* is one piece of debris, recognised by its colour: a range of HSV values in
OpenCV's convention (H 0-179, S and V 0-255; a range whose lower hue exceeds its upper hue
wraps around H = 0, as red does), optionally restricted to pixels that differ from the
background.  In each frame the mask of the target is cleaned by a morphological opening and
the largest connected blob of at least ``min_area`` pixels is taken as the debris.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2
from flotsim.video.calibration import Calibration, apply_homography


@dataclass(frozen=True)
class HSVRange:
    """Bounds of a colour in OpenCV's HSV space.

    Attributes
    ----------
    lower, upper : tuple of int
        ``(H, S, V)`` bounds, inclusive; H in 0-179, S and V in 0-255.  When
        ``lower[0] > upper[0]`` the hue range wraps around 0 (``[lower, 179] ∪ [0, upper]``).
    """

    lower: tuple[int, int, int]
    upper: tuple[int, int, int]

    @property
    def wraps(self) -> bool:
        """bool: whether the hue range wraps around H = 0."""
        return self.lower[0] > self.upper[0]

    def mask(self, hsv: np.ndarray) -> np.ndarray:
        """Pixels of an HSV image inside the range.

        Parameters
        ----------
        hsv : ndarray, shape (rows, cols, 3), uint8
            Image in OpenCV HSV.

        Returns
        -------
        ndarray, shape (rows, cols), uint8
            255 inside the range, 0 outside.
        """
        cv2 = require_cv2()
        (h0, s0, v0), (h1, s1, v1) = self.lower, self.upper
        if not self.wraps:
            return cv2.inRange(hsv, np.array(self.lower), np.array(self.upper))
        high = cv2.inRange(hsv, np.array([h0, s0, v0]), np.array([179, s1, v1]))
        low = cv2.inRange(hsv, np.array([0, s0, v0]), np.array([h1, s1, v1]))
        return cv2.bitwise_or(high, low)


@dataclass(frozen=True)
class Target:
    """One piece of debris to track.

    Attributes
    ----------
    name : str
        Used in output file names and messages.
    colour : HSVRange or None
        Its colour; None: any foreground pixel (needs background subtraction).
    draw_bgr : tuple of int
        Colour (B, G, R) of its path on the overlay.
    """

    name: str
    colour: HSVRange | None
    draw_bgr: tuple[int, int, int] = (255, 0, 255)


#: colour presets for the paper's debris on a yellow floor (OpenCV HSV).
COLOUR_PRESETS: dict[str, HSVRange] = {
    "red": HSVRange((170, 100, 60), (10, 255, 255)),
    "green": HSVRange((40, 60, 40), (90, 255, 255)),
    "white": HSVRange((0, 0, 190), (179, 50, 255)),
    "wood": HSVRange((5, 60, 60), (19, 210, 235)),
}
#: other names of the presets.
PRESET_ALIASES = {"nude": "wood", "natural": "wood"}
_PRESET_DRAW = {
    "red": (0, 0, 230),
    "green": (0, 150, 0),
    "white": (128, 0, 128),
    "wood": (20, 70, 140),
}
_EXTRA_DRAW = [(255, 0, 255), (0, 128, 255), (0, 0, 0), (0, 90, 0)]


def preset_target(name: str) -> Target:
    """A target with one of the colour presets.

    Parameters
    ----------
    name : str
        ``red``, ``green``, ``white``, ``wood`` (alias ``nude``, ``natural``).

    Returns
    -------
    Target
    """
    key = PRESET_ALIASES.get(name.lower(), name.lower())
    if key not in COLOUR_PRESETS:
        names = ", ".join(sorted([*COLOUR_PRESETS, *PRESET_ALIASES]))
        raise UserError(f"unknown colour preset '{name}' (available: {names})")
    return Target(key, COLOUR_PRESETS[key], _PRESET_DRAW[key])


def parse_hsv(text: str) -> HSVRange:
    """Parse ``H1,S1,V1,H2,S2,V2`` into an :class:`HSVRange`.

    Parameters
    ----------
    text : str
        Six integers: lower then upper bounds; H in 0-179, S and V in 0-255.  ``H1 > H2``
        means a hue range that wraps around 0 (red).

    Returns
    -------
    HSVRange
    """
    parts = [p.strip() for p in text.split(",")]
    try:
        values = [int(p) for p in parts]
    except ValueError:
        values = []
    if len(values) != 6:
        raise UserError(f"--hsv needs six integers H1,S1,V1,H2,S2,V2, got '{text}'")
    limits = (179, 255, 255, 179, 255, 255)
    for name, value, top in zip(("H1", "S1", "V1", "H2", "S2", "V2"), values, limits, strict=True):
        if not 0 <= value <= top:
            raise UserError(f"--hsv {name} = {value} is outside 0-{top} (OpenCV HSV)")
    if values[1] > values[4] or values[2] > values[5]:
        raise UserError(f"--hsv '{text}': S1 and V1 must not exceed S2 and V2")
    return HSVRange(tuple(values[:3]), tuple(values[3:]))


def hsv_target(text: str, name: str, index: int = 0) -> Target:
    """A target with explicit HSV bounds (see :func:`parse_hsv`)."""
    return Target(name, parse_hsv(text), _EXTRA_DRAW[index % len(_EXTRA_DRAW)])


# --------------------------------------------------------------------------------------------
# background models
# --------------------------------------------------------------------------------------------


class MedianBackground:
    """Static background: the per-pixel median of sample frames.

    Parameters
    ----------
    frames : list of ndarray, shape (rows, cols, 3), uint8
        Sample frames spread over the tracked interval (debris should move between them).
    threshold : float, default 30
        A pixel is foreground when a colour channel differs from the background by more.
    """

    def __init__(self, frames: list[np.ndarray], threshold: float = 30.0) -> None:
        if not frames:
            raise UserError("no frames to build the median background from")
        self.image = np.median(np.stack(frames), axis=0).astype(np.uint8)
        self.threshold = threshold

    def foreground(self, frame: np.ndarray) -> np.ndarray:
        """Foreground mask (uint8, 255 = foreground) of a BGR frame."""
        cv2 = require_cv2()
        diff = cv2.absdiff(frame, self.image).max(axis=2)
        return np.where(diff > self.threshold, 255, 0).astype(np.uint8)


class MOG2Background:
    """Adaptive Gaussian-mixture background (OpenCV's MOG2), updated frame by frame.

    The model learns at the constant rate ``1 / history`` (OpenCV's default rate is fast over
    the first frames, which would absorb debris that is present from the start), so debris
    must not stay still for a large fraction of ``history`` frames.

    Parameters
    ----------
    threshold : float, default 16
        MOG2's ``varThreshold`` (squared Mahalanobis distance).
    history : int, default 500
        Number of frames the model remembers.
    initial : ndarray, shape (rows, cols, 3), uint8, optional
        Background image the model starts from (e.g. :class:`MedianBackground`'s ``image``);
        without it the model starts from the first frame, debris included.
    """

    def __init__(
        self, threshold: float = 16.0, history: int = 500, initial: np.ndarray | None = None
    ) -> None:
        cv2 = require_cv2()
        self.model = cv2.createBackgroundSubtractorMOG2(
            history=history, varThreshold=threshold, detectShadows=False
        )
        self.rate = 1.0 / history
        if initial is not None:
            self.model.apply(initial, learningRate=1.0)

    def foreground(self, frame: np.ndarray) -> np.ndarray:
        """Foreground mask (uint8, 255 = foreground) of a BGR frame; updates the model."""
        mask = self.model.apply(frame, learningRate=self.rate)
        return np.where(mask > 0, 255, 0).astype(np.uint8)


# --------------------------------------------------------------------------------------------
# blobs
# --------------------------------------------------------------------------------------------


def floor_mask(
    calibration: Calibration, shape: tuple[int, int], margin: float = 0.02
) -> np.ndarray:
    """Pixels that see the flume floor between the walls (and inside ``x_range``).

    Parameters
    ----------
    calibration : Calibration
    shape : tuple of int
        Frame ``(rows, cols)``.
    margin : float, default 0.02
        Extra band (m) outside the walls and the x range that is still searched.

    Returns
    -------
    ndarray, shape (rows, cols), uint8
        255 on the floor, 0 elsewhere (walls, beyond the horizon).
    """
    rows, cols = shape
    vv, uu = np.mgrid[0:rows, 0:cols]
    world, w = calibration.pixel_to_world_scale(np.stack([uu, vv], axis=-1).astype(float))
    side = np.sign(calibration.pixel_to_world_scale(calibration.pixel[:1])[1][0])
    y0, y1 = calibration.walls
    with np.errstate(invalid="ignore"):
        inside = (w * side > 0) & (world[..., 1] >= y0 - margin) & (world[..., 1] <= y1 + margin)
        if calibration.x_range is not None:
            x0, x1 = calibration.x_range
            inside &= (world[..., 0] >= x0 - margin) & (world[..., 0] <= x1 + margin)
    return np.where(inside, 255, 0).astype(np.uint8)


def clean_mask(mask: np.ndarray, opening: int) -> np.ndarray:
    """Morphological opening with an elliptical kernel of ``opening`` pixels (0: none)."""
    if opening <= 1:
        return mask
    cv2 = require_cv2()
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (opening, opening))
    return cv2.morphologyEx(mask, cv2.MORPH_OPEN, kernel)


def largest_blob(mask: np.ndarray, min_area: int) -> tuple[np.ndarray, np.ndarray] | None:
    """Pixels of the largest 8-connected blob of a mask.

    Parameters
    ----------
    mask : ndarray, shape (rows, cols), uint8
        Non-zero where the target may be.
    min_area : int
        Smallest accepted blob (pixels).

    Returns
    -------
    tuple of ndarray or None
        Columns ``u`` and rows ``v`` of the blob's pixels, or None when no blob is large
        enough.
    """
    cv2 = require_cv2()
    count, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if count <= 1:
        return None
    areas = stats[1:, cv2.CC_STAT_AREA]
    best = int(np.argmax(areas)) + 1
    if stats[best, cv2.CC_STAT_AREA] < max(min_area, 1):
        return None
    left, top = stats[best, cv2.CC_STAT_LEFT], stats[best, cv2.CC_STAT_TOP]
    width, height = stats[best, cv2.CC_STAT_WIDTH], stats[best, cv2.CC_STAT_HEIGHT]
    sub = labels[top : top + height, left : left + width] == best
    v, u = np.nonzero(sub)
    return u + left, v + top


def world_centroid(calibration: Calibration, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Centroid on the floor (m) of a blob of pixels, corrected for perspective.

    Each pixel is weighted by the floor area it sees, ``|det H| / |w|^3`` for the homography
    ``H`` (pixel → world) and the pixel's homogeneous scale ``w``, so the result is the area
    centroid of the blob's footprint on the floor, not the image of its pixel centroid.

    Parameters
    ----------
    calibration : Calibration
    u, v : ndarray, shape (n,)
        Pixel columns and rows of the blob.

    Returns
    -------
    ndarray, shape (2,)
        ``(x, y)`` in metres.
    """
    world, w = apply_homography(calibration.matrix, np.column_stack([u, v]).astype(float))
    weights = 1.0 / np.abs(w) ** 3
    return (world * weights[:, None]).sum(axis=0) / weights.sum()


class Detector:
    """Finds each target in a frame.

    Parameters
    ----------
    targets : list of Target
    calibration : Calibration
    roi : ndarray, shape (rows, cols), uint8, optional
        Search region (see :func:`floor_mask`); None: the whole frame.
    background : MedianBackground or MOG2Background, optional
        Background model; its foreground mask is combined with each target's colour mask.
    opening : int, default 3
        Size (pixels) of the morphological opening.
    min_area : int, default 20
        Smallest accepted blob (pixels).
    """

    def __init__(
        self,
        targets: list[Target],
        calibration: Calibration,
        *,
        roi: np.ndarray | None = None,
        background: MedianBackground | MOG2Background | None = None,
        opening: int = 3,
        min_area: int = 20,
    ) -> None:
        if any(t.colour is None for t in targets) and background is None:
            raise UserError("a target without a colour needs background subtraction")
        self.targets = targets
        self.calibration = calibration
        self.roi = roi
        self.background = background
        self.opening = opening
        self.min_area = min_area

    def detect(self, frame: np.ndarray) -> dict[str, np.ndarray | None]:
        """Floor position of each target in one BGR frame.

        Parameters
        ----------
        frame : ndarray, shape (rows, cols, 3), uint8

        Returns
        -------
        dict
            Target name → ``(x, y)`` in metres (ndarray, shape (2,)), or None when not found.
        """
        cv2 = require_cv2()
        hsv = cv2.cvtColor(frame, cv2.COLOR_BGR2HSV)
        fg = None if self.background is None else self.background.foreground(frame)
        found: dict[str, np.ndarray | None] = {}
        for target in self.targets:
            mask = fg.copy() if target.colour is None else target.colour.mask(hsv)
            if fg is not None and target.colour is not None:
                mask = cv2.bitwise_and(mask, fg)
            if self.roi is not None:
                mask = cv2.bitwise_and(mask, self.roi)
            blob = largest_blob(clean_mask(mask, self.opening), self.min_area)
            found[target.name] = None if blob is None else world_centroid(self.calibration, *blob)
        return found

