"""``flotsim track`` end to end on the synthetic flume video."""

from __future__ import annotations

import re

import numpy as np
import pandas as pd
import pytest

from flotsim.video import load_calibration, preset_target, read_trajectory, track_video
from flotsim.video.synthetic import FPS, HEIGHT, LONG_GAP, N_FRAMES, SHORT_GAP, WIDTH, path

cv2 = pytest.importorskip("cv2")

HEADER = "time,body,x,y,yaw,detected,camera"


def _errors(flume, name: str, df: pd.DataFrame, rows) -> np.ndarray:
    """Distances (m) from the truth on the selected rows."""
    sel = df[rows]
    return np.hypot(*(sel[["x", "y"]].to_numpy() - flume.truth(name, sel["time"])).T)


def _rms(values: np.ndarray) -> float:
    return float(np.sqrt(np.mean(values**2)))


def test_track_red_log_within_1cm(flume, run_cli, tmp_path):
    out = tmp_path / "traj.csv"
    code, stdout, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                                "--out", out, "--colour", "red")
    assert code == 0, err
    assert out.read_text().splitlines()[0] == HEADER
    df = read_trajectory(out)
    assert len(df) == N_FRAMES
    np.testing.assert_allclose(df["time"], np.arange(N_FRAMES) / FPS)
    detected = df["detected"] == 1
    rms = _rms(_errors(flume, "red", df, detected))
    print(f"red log: RMS error {1000 * rms:.2f} mm over {detected.sum()} frames")
    assert rms < 0.01
    # one body named after its colour, seen by the default camera, its yaw the log's heading
    assert set(df["body"]) == {"red"} and set(df.loc[detected, "camera"]) == {"cam1"}
    _, _, heading = path("red", df.loc[detected, "time"])
    yaw_error = np.abs(df.loc[detected, "yaw"] - np.degrees(heading))
    print(f"red log: yaw error RMS {_rms(yaw_error):.2f}, max {yaw_error.max():.2f} degrees")
    # the log is 12-30 px long in this small video: a few degrees of pixel quantisation
    assert _rms(yaw_error) < 3.0 and yaw_error.max() < 8.0
    assert "red: 69 frames detected, 3 interpolated, 8 missing" in stdout
    # the calibration's reprojection error is reported in pixels and on the floor
    assert re.search(r"calibration: 16 points, reprojection error RMS 0\.\d\d px .* mm RMS",
                     stdout), stdout


def test_gaps_are_flagged_and_short_ones_interpolated(flume, tmp_path):
    result = track_video(flume.video, flume.calibration, [preset_target("red")], max_gap=5)
    df = result.trajectories["red"]
    hidden = np.zeros(N_FRAMES, bool)
    hidden[list(SHORT_GAP + LONG_GAP)] = True
    np.testing.assert_array_equal(df["detected"], (~hidden).astype(int))
    # the 3-frame gap is interpolated (detected = 0, interpolated = 1), close to the truth
    short = np.zeros(N_FRAMES, bool)
    short[list(SHORT_GAP)] = True
    np.testing.assert_array_equal(df["interpolated"], short.astype(int))
    assert _errors(flume, "red", df, short).max() < 0.02
    # the 8-frame gap is longer than --max-gap: kept, flagged, empty
    long = df.iloc[list(LONG_GAP)]
    assert long[["x", "y", "yaw"]].isna().all().all()
    # with a larger --max-gap it is filled too
    wide = track_video(flume.video, flume.calibration, [preset_target("red")], max_gap=8)
    assert wide.trajectories["red"]["interpolated"].sum() == len(SHORT_GAP) + len(LONG_GAP)
    # the CSV keeps undetected rows with empty fields
    path = tmp_path / "t.csv"
    from flotsim.video import write_trajectory

    write_trajectory(df, path)
    line = path.read_text().splitlines()[1 + LONG_GAP[0]]
    assert line == f"{LONG_GAP[0] / FPS:.6f},red,,,,0,"


def test_several_targets_and_overlay(flume, run_cli, tmp_path):
    out = tmp_path / "run" / "traj.csv"
    code, stdout, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                                "--out", out, "--colour", "red", "--colour", "green",
                                "--colour", "nude")
    assert code == 0, err
    table = read_trajectory(out)
    assert list(dict.fromkeys(table["body"])) == ["red", "green", "wood"]
    assert len(table) == 3 * N_FRAMES
    for name in ("red", "green", "wood"):
        df = table[table["body"] == name]
        rms = _rms(_errors(flume, name, df, df["detected"] == 1))
        print(f"{name} log: RMS error {1000 * rms:.2f} mm")
        assert rms < 0.01
    assert df["detected"].all()  # the wood log is never hidden
    overlay = cv2.imread(str(tmp_path / "run" / "traj_overlay.png"))
    assert overlay.shape == (HEIGHT, WIDTH, 3)
    # the grid line x = 6.0 m is drawn (cyan) where it crosses the middle of the floor
    cal = load_calibration(flume.calibration)
    u, v = np.round(cal.world_to_pixel([6.0, 0.5])).astype(int)
    patch = overlay[v - 1 : v + 2, u - 1 : u + 2].reshape(-1, 3).astype(int)
    assert np.min(np.abs(patch - [255, 255, 0]).sum(axis=1)) < 120


@pytest.mark.parametrize("method", ["median", "mog2"])
def test_background_subtraction(flume, method):
    result = track_video(flume.video, flume.calibration, [preset_target("red")],
                         background=method)
    df = result.trajectories["red"]
    rms = _rms(_errors(flume, "red", df, df["detected"] == 1))
    print(f"red log, {method} background: RMS error {1000 * rms:.2f} mm")
    assert rms < 0.01
    assert df["detected"].sum() == N_FRAMES - len(SHORT_GAP) - len(LONG_GAP)


def test_foreground_only_needs_background(flume):
    result = track_video(flume.video, flume.calibration, None, background="median",
                         min_area=40)
    df = result.trajectories["foreground"]
    # the largest moving blob of the first frame (the red log) is followed, not swapped for
    # another log while it is hidden
    detected = df["detected"] == 1
    assert detected.sum() == N_FRAMES - len(SHORT_GAP) - len(LONG_GAP)
    assert _rms(_errors(flume, "red", df, detected)) < 0.01


def test_start_end_and_fps(flume, run_cli, tmp_path):
    out = tmp_path / "window.csv"
    code, stdout, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                                "--out", out, "--colour", "green", "--start", "0.2",
                                "--end", "1.0", "--no-overlay")
    assert code == 0, err
    df = read_trajectory(out)
    np.testing.assert_allclose(df["time"], np.arange(10, 51) / FPS)
    assert not (tmp_path / "window_overlay.png").exists()
    # --fps overrides the container: the same frames at twice the time
    out2 = tmp_path / "slow.csv"
    code, _, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                           "--out", out2, "--colour", "green", "--fps", "25", "--end", "0.4")
    assert code == 0, err
    df2 = read_trajectory(out2)
    np.testing.assert_allclose(df2["time"], np.arange(11) / 25.0)
    # frame 10 is in both runs: at 0.2 s (50 fps) and at 0.4 s (25 fps)
    assert df2["x"].iloc[-1] == pytest.approx(df["x"].iloc[0], abs=1e-6)


def test_explicit_hsv_and_image_sequence(flume, run_cli, tmp_path):
    pattern = flume.frames_dir / "img_%03d.png"
    out = tmp_path / "seq.csv"
    code, _, err = run_cli("track", pattern, "--calibration", flume.calibration, "--out", out,
                           "--hsv", "172,120,100,8,255,255")
    assert code == 2 and "no frame rate" in err and "--fps" in err
    code, _, err = run_cli("track", pattern, "--calibration", flume.calibration, "--out", out,
                           "--hsv", "172,120,100,8,255,255", "--fps", "50")
    assert code == 0, err
    df = read_trajectory(out)
    assert len(df) == 20 and df["detected"].all()  # lossless PNG frames, no hiding before 30
    assert _rms(_errors(flume, "red", df, df["detected"] == 1)) < 0.01
