"""Two cameras with overlapping views and a time offset, merged into one track per body."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.video import read_trajectory
from flotsim.video.synthetic_lab import (
    DOWNSTREAM_CAMERA,
    LAB_CAMERA,
    TRAVELLERS,
    Camera,
    Renderer,
    write_cameras,
    write_video,
)

cv2 = pytest.importorskip("cv2")

#: video time of the common zero (the gate opening) in each camera: the downstream camera
#: started 0.31 s after the upstream one (not a whole number of frames).
OFFSETS = {"up": 0.10, "down": -0.21}
N_FRAMES = 90


@pytest.fixture(scope="module")
def two_cameras(tmp_path_factory):
    root = tmp_path_factory.mktemp("cameras")
    up = write_video(Renderer(LAB_CAMERA, TRAVELLERS, column=False), root / "up.avi",
                     N_FRAMES, t0=-OFFSETS["up"])
    down = write_video(Renderer(DOWNSTREAM_CAMERA, TRAVELLERS, column=False),
                       root / "down.avi", N_FRAMES, t0=-OFFSETS["down"], seed=8)
    calib = write_cameras(root / "cameras.toml",
                          [("up", LAB_CAMERA, OFFSETS["up"]),
                           ("down", DOWNSTREAM_CAMERA, OFFSETS["down"])],
                          rng=np.random.default_rng(3))
    return up, down, calib, root


def _error_line(code, err, *needles):
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    for needle in needles:
        assert needle in err, err


def test_one_merged_track_per_body(two_cameras, run_cli, tmp_path):
    up, down, calib, _ = two_cameras
    out = tmp_path / "traj.csv"
    code, stdout, err = run_cli("track", up, down, "--calibration", calib, "--out", out,
                                "--colour", "red", "--colour", "green")
    assert code == 0, err
    df = read_trajectory(out)
    assert list(dict.fromkeys(df["body"])) == [b.name for b in TRAVELLERS]
    for body in TRAVELLERS:
        rows = df[df["body"] == body.name]
        # one row per frame of the first camera on the common clock, both videos' span
        np.testing.assert_allclose(np.diff(rows["time"]), 0.02, atol=1e-6)
        assert rows["time"].iloc[0] == pytest.approx(-0.10)
        assert rows["time"].iloc[-1] == pytest.approx(1.98, abs=0.021)
        x, y, _ = body.pose(rows["time"].to_numpy())
        err_xy = np.column_stack([rows["x"] - x, rows["y"] - y])
        seen = rows["detected"].to_numpy() == 1
        dist = np.hypot(*err_xy[seen].T)
        jumps = np.hypot(*np.diff(err_xy[seen], axis=0).T)
        cams = rows["camera"].value_counts().to_dict()
        print(f"{body.name}: RMS {1000 * np.sqrt(np.mean(dist**2)):.1f} mm, max "
              f"{1000 * dist.max():.1f} mm, largest jump {1000 * jumps.max():.1f} mm, {cams}")
        assert seen.sum() >= N_FRAMES + 10
        assert np.sqrt(np.mean(dist**2)) < 0.015
        assert jumps.max() < 0.01  # continuous through the overlap
        assert cams.get("up+down", 0) >= 10 and cams.get("up", 0) and cams.get("down", 0)


def test_window_on_the_common_clock(two_cameras, run_cli, tmp_path):
    up, down, calib, _ = two_cameras
    out = tmp_path / "window.csv"
    code, _, err = run_cli("track", up, down, "--calibration", calib, "--out", out,
                           "--colour", "green", "--start", "0.5", "--end", "1.0",
                           "--no-overlay")
    assert code == 0, err
    df = read_trajectory(out)
    assert df["time"].min() == pytest.approx(0.5, abs=0.011)
    assert df["time"].max() == pytest.approx(1.0, abs=0.011)
    assert (df["detected"] == 1).all()


def test_camera_calibration_errors(two_cameras, run_cli, tmp_path):
    up, down, calib, root = two_cameras
    out = tmp_path / "t.csv"
    code, _, err = run_cli("track", up, "--calibration", calib, "--out", out, "--colour",
                           "red")
    _error_line(code, err, "holds 2 camera(s) (up, down) but 1 video(s)")
    single = root / "single.toml"
    single.write_text(calib.read_text().split("[[cameras]]")[1].replace("cameras.", "")
                      .replace('name = "up"\ntime_offset = 0.1\n', ""))
    code, _, err = run_cli("track", up, down, "--calibration", single, "--out", out,
                           "--colour", "red")
    _error_line(code, err, "2 videos need a calibration file with one [[cameras]]")
    # a second camera far downstream: no common stretch of floor with the first
    far = Camera(LAB_CAMERA.size, LAB_CAMERA.focal, (9.0, 0.5, 1.4), (10.5, 0.5, 0.0))
    gap = write_cameras(root / "gap.toml", [("up", LAB_CAMERA, 0.0), ("far", far, 0.0)],
                        rng=np.random.default_rng(0))
    code, _, err = run_cli("track", up, down, "--calibration", gap, "--out", out, "--colour",
                           "red")
    _error_line(code, err, "cameras 'up'", "'far'", "do not overlap")
    twice = root / "twice.toml"
    twice.write_text(calib.read_text().replace('name = "down"', 'name = "up"'))
    code, _, err = run_cli("track", up, down, "--calibration", twice, "--out", out,
                           "--colour", "red")
    _error_line(code, err, "camera name 'up' is used twice")
    code, _, err = run_cli("track-front", up, "--calibration", calib, "--out", out)
    _error_line(code, err, "holds 2 [[cameras]]")
