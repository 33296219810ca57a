"""Lazy access to OpenCV, the optional dependency of :mod:`flotsim.video`."""

from __future__ import annotations

import os
from types import ModuleType

from flotsim.errors import UserError

#: message of the error raised when OpenCV is not installed.
MISSING_OPENCV = (
    "video support needs OpenCV (opencv-python-headless), the optional 'video' extra: "
    "pip install flotsim[video]"
)


def require_cv2() -> ModuleType:
    """Import and return :mod:`cv2`.

    FFmpeg's own console messages (``moov atom not found`` and the like, printed when a file
    cannot be decoded) are silenced unless ``OPENCV_FFMPEG_LOGLEVEL`` is set: flotsim reports
    an unreadable video as one ``error:`` line of its own.

    Returns
    -------
    module
        The OpenCV module.

    Raises
    ------
    UserError
        When OpenCV (``opencv-python-headless``) is not installed.
    """
    os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")  # AV_LOG_QUIET
    try:
        import cv2
    except ImportError as exc:
        raise UserError(MISSING_OPENCV) from exc
    return cv2
