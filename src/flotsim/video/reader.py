"""Reading video frames through OpenCV's ``cv2.VideoCapture``.

A video is a container file OpenCV can decode (``.avi``, ``.mp4``, ...) or an image
sequence given as a ``printf`` pattern such as ``frames/img_%04d.png``; an image sequence
has no frame rate of its own.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from flotsim.errors import UserError
from flotsim.video._cv import require_cv2


def is_image_sequence(path: str | Path) -> bool:
    """Whether ``path`` is an image-sequence pattern (contains a ``%`` format)."""
    return "%" in Path(path).name


class VideoReader:
    """A video opened for sequential reading.

    Parameters
    ----------
    path : str or Path
        Video file or image-sequence pattern.

    Raises
    ------
    UserError
        Missing file, or a file OpenCV cannot open or decode.
    """

    def __init__(self, path: str | Path) -> None:
        cv2 = require_cv2()
        self.path = Path(path)
        if self.path.is_dir():
            raise UserError(
                f"cannot read video {self.path}: it is a directory (for an image sequence give "
                "a pattern such as frames/img_%04d.png)"
            )
        if not is_image_sequence(self.path) and not self.path.is_file():
            raise UserError(f"video not found: {self.path}")
        self._cap = cv2.VideoCapture(str(self.path))
        if not self._cap.isOpened():
            raise UserError(f"cannot read video {self.path}: OpenCV cannot open it as a video")

    def __enter__(self) -> VideoReader:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Release the capture."""
        self._cap.release()

    @property
    def fps(self) -> float | None:
        """float or None: frame rate (frames per second) stored in the container."""
        if is_image_sequence(self.path):
            return None
        value = self._cap.get(require_cv2().CAP_PROP_FPS)
        return float(value) if math.isfinite(value) and value > 0 else None

    def frames(self, first: int = 0, last: int | None = None) -> Iterator[tuple[int, np.ndarray]]:
        """Yield the frames ``first .. last`` (inclusive; None: to the end).

        Call it once per reader: frames are read sequentially from the current position,
        which starts at frame 0.

        Parameters
        ----------
        first : int
            Index of the first frame to yield.
        last : int, optional
            Index of the last frame to yield.

        Yields
        ------
        index : int
            Frame index (0 = first frame of the video).
        frame : ndarray, shape (rows, cols, 3), uint8
            The frame in BGR.
        """
        index = 0
        while last is None or index <= last:
            if index < first:
                ok = self._cap.grab()
                frame = None
            else:
                ok, frame = self._cap.read()
            if not ok:
                if index == 0:
                    raise UserError(f"cannot read video {self.path}: no frame could be decoded")
                return
            if frame is not None:
                yield index, _as_bgr(frame)
            index += 1


def _as_bgr(frame: np.ndarray) -> np.ndarray:
    """Colour frames pass through; grey frames become three-channel."""
    if frame.ndim == 2:
        return np.repeat(frame[:, :, None], 3, axis=2)
    return frame[:, :, :3]
