"""Bodies carrying ArUco tags: identity and yaw from the marker (``--markers``).

Each body carries a square tag of an OpenCV ArUco dictionary; the tag's id is the body's
name.  :class:`cv2.aruco.ArucoDetector` finds the tags' four corners in each frame; the
corners go through the calibration (lens, then homography) to the floor, where the tag's
centre is the body's position and the direction of its +x (its top edge, corner 0 → corner
1, averaged with the other three edges turned into that direction) the body's yaw, known
over the full circle (no 180° ambiguity) and unwrapped over time.
"""

from __future__ import annotations

import numpy as np

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2
from flotsim.video.calibration import Calibration

#: ``--markers aruco`` means this dictionary.
DEFAULT_DICTIONARY = "DICT_4X4_50"


def dictionary_names() -> list[str]:
    """The ArUco (and AprilTag) dictionaries of the installed OpenCV, e.g. ``DICT_4X4_50``."""
    cv2 = require_cv2()
    return sorted(n for n in dir(cv2.aruco) if n.startswith("DICT_") and n.upper() == n)


def marker_dictionary(name: str):
    """The OpenCV dictionary called ``name``.

    Parameters
    ----------
    name : str
        ``aruco`` (:data:`DEFAULT_DICTIONARY`), an OpenCV name such as ``DICT_5X5_100``,
        or the same without ``DICT_`` (``5x5_100``), in any case.

    Returns
    -------
    cv2.aruco.Dictionary

    Raises
    ------
    UserError
        When no such dictionary exists.
    """
    cv2 = require_cv2()
    key = DEFAULT_DICTIONARY if name.lower() == "aruco" else name.upper()
    if not key.startswith("DICT_"):
        key = "DICT_" + key
    if key not in dictionary_names():
        raise UserError(f"unknown marker dictionary '{name}' (available: aruco = "
                        f"{DEFAULT_DICTIONARY}, {', '.join(dictionary_names())})")
    return cv2.aruco.getPredefinedDictionary(getattr(cv2.aruco, key))


class MarkerTracker:
    """Every tag of one dictionary through a video, frame by frame.

    Parameters
    ----------
    name : str
        The dictionary (see :func:`marker_dictionary`).
    calibration : Calibration
    """

    def __init__(self, name: str, calibration: Calibration) -> None:
        cv2 = require_cv2()
        self.name = name
        self.dictionary = marker_dictionary(name)
        params = cv2.aruco.DetectorParameters()
        params.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
        self.detector = cv2.aruco.ArucoDetector(self.dictionary, params)
        self.calibration = calibration
        self.frames = 0
        self.seen: dict[int, list[tuple[int, float, float, float]]] = {}

    def detect(self, frame: np.ndarray) -> dict[int, tuple[np.ndarray, float]]:
        """Tags in one BGR frame: id → (centre (2,) on the floor in m, yaw in rad)."""
        cv2 = require_cv2()
        grey = cv2.cvtColor(frame, cv2.COLOR_BGR2GRAY)
        corners, ids, _ = self.detector.detectMarkers(grey)
        found = {}
        if ids is None:
            return found
        for quad, tag in zip(corners, ids.ravel(), strict=True):
            floor = self.calibration.pixel_to_world(quad.reshape(4, 2).astype(float))
            if not np.all(np.isfinite(floor)):
                continue
            # the tag's +x from its two horizontal edges and, turned by 90°, its two
            # vertical ones (its rows run clockwise from +x, seen from above)
            along = floor[1] - floor[0] + floor[2] - floor[3]
            down = floor[3] - floor[0] + floor[2] - floor[1]
            edge = along + np.array([-down[1], down[0]])
            found[int(tag)] = (floor.mean(axis=0), float(np.arctan2(edge[1], edge[0])))
        return found

    def step(self, frame: np.ndarray) -> None:
        """Find the tags of one frame and record them."""
        for tag, (xy, yaw) in self.detect(frame).items():
            self.seen.setdefault(tag, []).append((self.frames, float(xy[0]), float(xy[1]), yaw))
        self.frames += 1

    def bodies(self) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """Tag id (as the body's name) → (positions (frames, 2) in m, yaw (frames,) in rad,
        unwrapped over the frames it was seen), NaN where not seen; ids in increasing order.

        Raises
        ------
        UserError
            When no tag was found in any frame.
        """
        if not self.seen:
            raise UserError(f"no marker of the dictionary '{self.name}' found in any frame "
                            "(check --markers and the tags' size in the image)")
        out = {}
        for tag in sorted(self.seen):
            rows = np.array(self.seen[tag])
            index = rows[:, 0].astype(int)
            xy = np.full((self.frames, 2), np.nan)
            yaw = np.full(self.frames, np.nan)
            xy[index] = rows[:, 1:3]
            yaw[index] = np.unwrap(rows[:, 3])
            out[str(tag)] = (xy, yaw)
        return out
