"""Fixtures of the video tests: a rendered synthetic flume experiment and a CLI runner.

Importing this file does not need OpenCV (the calibration and comparison tests run without
it); the ``flume`` fixture skips its tests when OpenCV is missing.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from flotsim.video.synthetic import (
    FPS,
    HEIGHT,
    N_FRAMES,
    WIDTH,
    camera_homography,
    floor_image,
    path,
    render_frame,
    tape_mark_pixels,
    write_tape_calibration,
)

# silence FFmpeg before this process first uses it (as flotsim does for its own first use):
# the unreadable-video tests would otherwise print "moov atom not found" into the log
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")


@dataclass
class Flume:
    """A rendered synthetic experiment."""

    video: Path
    calibration: Path
    homography: np.ndarray  # world → pixel, the truth
    names: tuple[str, ...]
    frames_dir: Path | None = None
    tape_pixels: dict = field(default_factory=dict)

    def truth(self, name: str, times: np.ndarray) -> np.ndarray:
        x, y, _ = path(name, times)
        return np.column_stack([x, y])


@pytest.fixture(scope="session")
def flume(tmp_path_factory) -> Flume:
    """An MJPG .avi (512 × 360, 50 fps, 80 frames) with red, green and wood logs, the first
    20 frames also as lossless PNGs, and a tape-mark calibration clicked with 0.3 px noise."""
    cv2 = pytest.importorskip("cv2")
    root = tmp_path_factory.mktemp("flume")
    h = camera_homography()
    rng = np.random.default_rng(42)
    base = floor_image(h)
    names = ("red", "green", "wood")
    video = root / "flume.avi"
    writer = cv2.VideoWriter(str(video), cv2.VideoWriter_fourcc(*"MJPG"), FPS, (WIDTH, HEIGHT))
    assert writer.isOpened()
    frames_dir = root / "frames"
    frames_dir.mkdir()
    for i in range(N_FRAMES):
        frame = render_frame(h, base, i, names, rng)
        writer.write(frame)
        if i < 20:
            cv2.imwrite(str(frames_dir / f"img_{i:03d}.png"), frame)
    writer.release()
    left, right = tape_mark_pixels(h, rng, sigma=0.3)
    calib = write_tape_calibration(root / "calib.toml", left, right)
    return Flume(video, calib, h, names, frames_dir, {"left": left, "right": right})


@pytest.fixture
def run_cli(capsys):
    """Run ``flotsim.cli.main`` and return (exit code, stdout, stderr)."""
    from flotsim.cli import main

    def run(*argv: str) -> tuple[int, str, str]:
        code = main([str(a) for a in argv])
        out, err = capsys.readouterr()
        return code, out, err

    return run


@dataclass
class Lab:
    """A rendered many-body laboratory scene (:mod:`flotsim.video.synthetic_lab`)."""

    video: Path
    calibration: Path
    renderer: object
    n_frames: int


@pytest.fixture(scope="session")
def lab(tmp_path_factory) -> Lab:
    """An MJPG .avi (768 × 540, 50 fps, 100 frames) of the eight bodies of
    :data:`~flotsim.video.synthetic_lab.BODIES` and the column, and its tape-mark
    calibration clicked with 0.3 px noise."""
    pytest.importorskip("cv2")
    from flotsim.video import synthetic_lab

    root = tmp_path_factory.mktemp("lab")
    renderer = synthetic_lab.Renderer(synthetic_lab.LAB_CAMERA)
    video = synthetic_lab.write_video(renderer, root / "lab.avi", 100)
    calib = synthetic_lab.write_calibration(synthetic_lab.LAB_CAMERA, root / "lab.toml",
                                            rng=np.random.default_rng(5))
    return Lab(video, calib, renderer, 100)


@dataclass
class LensLab:
    """Checkerboard photos and a flume video through a lens with known distortion."""

    camera: object
    boards: list
    video: Path
    root: Path
    n_frames: int


@pytest.fixture(scope="session")
def lens_lab(tmp_path_factory) -> LensLab:
    """Ten PNG photos of a 9 × 6 checkerboard and a 40-frame MJPG video of the eight bodies,
    both through :data:`~flotsim.video.synthetic_lab.BARREL` (768 × 540 px)."""
    cv2 = pytest.importorskip("cv2")
    from flotsim.video import synthetic_lab as sl

    root = tmp_path_factory.mktemp("lens")
    base = sl.LAB_CAMERA
    camera = sl.Camera(base.size, base.focal, base.centre, base.target, sl.BARREL)
    boards = []
    for i, view in enumerate(sl.board_views(camera, n_views=10)):
        boards.append(root / f"board_{i:02d}.png")
        cv2.imwrite(str(boards[-1]), view)
    video = sl.write_video(sl.Renderer(camera), root / "wide.avi", 40)
    return LensLab(camera, boards, video, root, 40)


@pytest.fixture(scope="session")
def tagged(tmp_path_factory) -> tuple[Path, Path, object]:
    """An MJPG .avi (640 × 480, 50 fps, 40 frames) of four boxes carrying DICT_4X4_50 tags
    (:data:`~flotsim.video.synthetic_lab.TAGGED`), its calibration and the renderer."""
    pytest.importorskip("cv2")
    from flotsim.video import synthetic_lab as sl

    root = tmp_path_factory.mktemp("tagged")
    renderer = sl.Renderer(sl.TAG_CAMERA, sl.TAGGED, column=False, tags="DICT_4X4_50")
    video = sl.write_video(renderer, root / "tags.avi", 40)
    calib = sl.write_calibration(sl.TAG_CAMERA, root / "tags.toml", rng=np.random.default_rng(1))
    return video, calib, renderer
