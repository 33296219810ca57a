"""Debris trajectories from laboratory video, and their comparison with simulations.

Perspective calibration (a floor-plane homography fitted to pixel ↔ flume point pairs,
after the lens's distortion is undone), tracking of many debris bodies through a video by
colour or by ArUco tag (OpenCV, the optional ``video`` extra), and the
comparison of a measured trajectory with a simulated body.

Public API (imported lazily, so ``import flotsim.video`` works without OpenCV):

- :func:`load_calibration`, :func:`fit_homography`, :func:`tape_mark_pairs`,
  :class:`Calibration` (``pixel_to_world``, ``world_to_pixel``, ``reprojection_px``,
  ``reprojection_m``), :class:`CalibrationError`
- :class:`Target`, :class:`HSVRange`, :func:`preset_target`, :func:`parse_hsv`,
  :data:`COLOUR_PRESETS`
- :func:`track_video` → :class:`TrackResult` (many bodies per colour, ArUco tags),
  :func:`fill_gaps`, :func:`write_trajectory`, :func:`read_trajectory`,
  :func:`split_bodies`, :func:`interpolated_rows`, :data:`TRAJECTORY_COLUMNS`,
  :func:`draw_overlay`
- :class:`Lens`, :func:`calibrate_lens`, :func:`load_lens` (lens distortion)
- :func:`compare_trajectory` → :class:`Comparison`, :func:`read_debris`,
  :func:`compare_all` (every body and the set's spreading)
- :func:`read_cameras`, :func:`track_cameras` (several cameras merged),
  :func:`track_front` (the bore front)
"""

from __future__ import annotations

import importlib

_EXPORTS = {
    "Calibration": "calibration",
    "CalibrationError": "calibration",
    "fit_homography": "calibration",
    "load_calibration": "calibration",
    "tape_mark_pairs": "calibration",
    "COLOUR_PRESETS": "detection",
    "HSVRange": "detection",
    "Target": "detection",
    "parse_hsv": "detection",
    "preset_target": "detection",
    "TRAJECTORY_COLUMNS": "trajectory",
    "TrackResult": "tracking",
    "fill_gaps": "tracking",
    "interpolated_rows": "trajectory",
    "read_trajectory": "trajectory",
    "split_bodies": "trajectory",
    "track_video": "tracking",
    "write_trajectory": "trajectory",
    "Lens": "lens",
    "calibrate_lens": "lens",
    "load_lens": "lens",
    "draw_overlay": "overlay",
    "compare_all": "spreading",
    "track_cameras": "cameras",
    "read_cameras": "cameras",
    "track_front": "front",
    "Comparison": "compare",
    "compare_trajectory": "compare",
    "read_debris": "compare",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    """Import the public names on first use."""
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
