"""The ``track`` verb's user errors: bad calibration files, unreadable videos, no OpenCV.

Every mistake must end in exit code 2 with one ``error:`` line on stderr that says what is
wrong (naming the key of the calibration file), and never a traceback.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from flotsim.cli import build_parser
from flotsim.video.synthetic import FLUME_WIDTH, TAPE_X, camera_homography, project

pytest.importorskip("cv2")


def _assert_one_error_line(code: int, err: str, *needles: str) -> None:
    assert code == 2, err
    assert err.startswith("error: "), err
    assert "Traceback" not in err
    assert err.count("\n") == 1, err  # one line
    for needle in needles:
        assert needle in err, (needle, err)


def _points_toml(pixel, world) -> str:
    return "".join(
        f"[[points]]\npixel = [{u:.3f}, {v:.3f}]\nworld = [{x:g}, {y:g}]\n\n"
        for (u, v), (x, y) in zip(pixel, world, strict=True)
    )


def _tape_toml(x=TAPE_X, left=None, right=None, width: str = f"width = {FLUME_WIDTH}\n") -> str:
    h = camera_homography()
    x = np.asarray(x, float)
    left = project(h, np.column_stack([x, 0 * x])) if left is None else left
    right = project(h, np.column_stack([x, 0 * x + FLUME_WIDTH])) if right is None else right

    def rows(a):
        return ", ".join(f"[{u:.2f}, {v:.2f}]" for u, v in a)

    return (f"[tape_marks]\nx = [{', '.join(f'{v:g}' for v in x)}]\nleft = [{rows(left)}]\n"
            f"right = [{rows(right)}]\n{width}")


def _square(h=None):
    world = np.array([[4.5, 0.0], [4.5, 1.0], [6.5, 1.0], [6.5, 0.0]])
    return project(camera_homography() if h is None else h, world), world


def _swapped_mark_file() -> str:
    """A file whose mark at x = 5.5 m on the left wall was clicked at the 6.5 m mark."""
    h = camera_homography()
    left = project(h, np.column_stack([TAPE_X, 0 * TAPE_X]))
    i, j = list(TAPE_X).index(5.5), list(TAPE_X).index(6.5)
    left[i] = left[j]
    return _tape_toml(left=left)


BAD_CALIBRATIONS = {
    "too-few": (_points_toml(*(a[:3] for a in _square())), ["at least 4", "got 3"]),
    "collinear": (
        _points_toml(project(camera_homography(), [[x, 0.0] for x in (4, 5, 6, 7)]),
                     [[x, 0.0] for x in (4, 5, 6, 7)]),
        ["collinear"],
    ),
    "three-on-a-line": (
        _points_toml(project(camera_homography(), [[4, 0], [5, 0], [6, 0], [5, 1]]),
                     [[4, 0], [5, 0], [6, 0], [5, 1]]),
        ["degenerate"],
    ),
    "inconsistent-mark": (
        _swapped_mark_file(),
        ["inconsistent", "tape mark x = 5.5 m on the left wall", "max_reprojection_error"],
    ),
    "folded": (  # two corners swapped: a bow tie no camera can see
        _points_toml(_square()[0][[0, 2, 1, 3]], _square()[1]),
        ["inconsistent", "horizon"],
    ),
    "missing-world": (
        _points_toml(*_square()).replace("world = [6.5, 1]\n", "", 1),
        ["points[2]", "'world'"],
    ),
    "missing-tape-right": (
        "\n".join(line for line in _tape_toml().splitlines() if not line.startswith("right")),
        ["tape_marks", "'right'"],
    ),
    "missing-width": (_tape_toml(width=""), ["tape_marks", "'width'"]),
    "unknown-key": ("pionts = 3\n" + _points_toml(*_square()), ["unknown key 'pionts'"]),
    "pixel-not-a-pair": (
        _points_toml(*_square()).replace("pixel = [", "pixel = [1.0, ", 1),
        ["points[0].pixel", "pair of numbers"],
    ),
    "string-number": ("width = 'wide'\n" + _tape_toml(width=""), ["width must be"]),
    "negative-tolerance": (
        "max_reprojection_error = -1\n" + _tape_toml(), ["max_reprojection_error"]
    ),
    "mark-count": (_tape_toml().replace("x = [4, ", "x = [3.5, 4, "), ["tape_marks.left has 8"]),
    "bad-toml": ("[[points]]\npixel = [1, 2]\nworld = oops\n", ["TOML syntax error", "line 3"]),
    "empty": ("", ["no calibration points"]),
}


@pytest.mark.parametrize("case", list(BAD_CALIBRATIONS))
def test_bad_calibration_file_is_one_error_line(case, flume, run_cli, tmp_path):
    text, needles = BAD_CALIBRATIONS[case]
    calib = tmp_path / "calib.toml"
    calib.write_text(text)
    out = tmp_path / "traj.csv"
    code, stdout, err = run_cli("track", flume.video, "--calibration", calib, "--out", out,
                                "--colour", "red")
    _assert_one_error_line(code, err, f"calibration file {calib}", *needles)
    assert not out.exists()


def test_missing_calibration_file(flume, run_cli, tmp_path):
    code, _, err = run_cli("track", flume.video, "--calibration", tmp_path / "nope.toml",
                           "--out", tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "calibration file not found", "nope.toml")


def test_calibration_at_another_resolution(flume, run_cli, tmp_path):
    h = np.diag([2.0, 2.0, 1.0]) @ camera_homography()  # calibrated on a 1024 × 720 frame
    x = np.asarray(TAPE_X)
    left = project(h, np.column_stack([x, 0 * x]))
    right = project(h, np.column_stack([x, 0 * x + FLUME_WIDTH]))
    calib = tmp_path / "big.toml"
    calib.write_text(_tape_toml(left=left, right=right))
    code, _, err = run_cli("track", flume.video, "--calibration", calib,
                           "--out", tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "outside the 512 x 360 video frame", "resolution")


def _unreadable(tmp_path, kind: str):
    if kind == "missing":
        return tmp_path / "missing.avi", "video not found"
    if kind == "directory":
        return tmp_path, "is a directory"
    if kind == "text":
        path = tmp_path / "notes.avi"
        path.write_text("this is not a video\n")
    elif kind == "empty":
        path = tmp_path / "empty.mp4"
        path.write_bytes(b"")
    elif kind == "random":
        path = tmp_path / "random.mp4"
        path.write_bytes(np.random.default_rng(0).integers(0, 256, 20000, np.uint8).tobytes())
    elif kind == "no-sequence":
        return tmp_path / "img_%04d.png", "cannot read video"
    return path, "cannot read video"


@pytest.mark.parametrize("kind", ["missing", "directory", "text", "empty", "random",
                                  "no-sequence"])
def test_unreadable_video_is_one_error_line(kind, flume, run_cli, tmp_path):
    video, needle = _unreadable(tmp_path, kind)
    out = tmp_path / "traj.csv"
    code, _, err = run_cli("track", video, "--calibration", flume.calibration, "--out", out,
                           "--colour", "red", "--fps", "50")
    _assert_one_error_line(code, err, needle, video.name)
    assert not out.exists()


def test_unreadable_video_in_a_subprocess_prints_nothing_else(flume, tmp_path):
    """FFmpeg's own complaints (``moov atom not found``) must not precede the error line."""
    video, _ = _unreadable(tmp_path, "random")
    proc = subprocess.run(
        [sys.executable, "-m", "flotsim", "track", str(video), "--calibration",
         str(flume.calibration), "--out", str(tmp_path / "t.csv"), "--colour", "red"],
        capture_output=True, text=True, timeout=120,
    )
    _assert_one_error_line(proc.returncode, proc.stderr, "cannot read video")
    assert proc.stdout == ""


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        (["--hsv", "1,2,3"], "six integers"),
        (["--colour", "blue"], "unknown colour preset 'blue'"),
        ([], "nothing to track"),
        (["--colour", "red", "--start", "2", "--end", "1"], "--end"),
        (["--colour", "red", "--fps", "0"], "--fps must be positive"),
        (["--colour", "red", "--start", "10"], "no frames from 10 s"),
        (["--colour", "red", "--colour", "red"], "target given twice: red"),
    ],
)
def test_bad_track_options(options, needle, flume, run_cli, tmp_path):
    code, _, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                           "--out", tmp_path / "t.csv", *options)
    _assert_one_error_line(code, err, needle)


def test_argparse_errors_follow_the_convention(run_cli, capsys):
    with pytest.raises(SystemExit) as exc:
        run_cli("track", "video.avi", "--out", "t.csv")
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.splitlines()[-1].startswith("error: ") and "--calibration" in err


def test_without_opencv(monkeypatch, run_cli, tmp_path, flume):
    """The core CLI works without the ``video`` extra; ``track`` says how to install it."""
    monkeypatch.setitem(sys.modules, "cv2", None)  # ``import cv2`` raises ImportError
    verbs = build_parser()._subparsers._group_actions[0].choices
    assert {"track", "compare"} <= set(verbs)
    code, _, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                           "--out", tmp_path / "t.csv", "--colour", "red")
    _assert_one_error_line(code, err, "OpenCV", "pip install flotsim[video]")
