"""Many bodies of one colour: identities through crossings and occlusion, positions, yaw."""

from __future__ import annotations

import math

import numpy as np
import pytest

from flotsim.video import read_trajectory
from flotsim.video.multitrack import Blob, BodyTrack, ColourTracker, assign
from flotsim.video.synthetic_lab import BODIES

cv2 = pytest.importorskip("cv2")

TRUTH = {b.name: b for b in BODIES}


def _rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


@pytest.fixture(scope="module")
def tracked(lab, tmp_path_factory):
    from flotsim.cli import main

    out = tmp_path_factory.mktemp("multi") / "traj.csv"
    code = main(["track", str(lab.video), "--calibration", str(lab.calibration), "--out",
                 str(out), "--colour", "red", "--colour", "green", "--colour", "wood",
                 "--colour", "white"])
    assert code == 0
    return out, read_trajectory(out)


def test_eight_bodies_keep_their_names_positions_and_yaw(tracked, lab):
    out, df = tracked
    assert out.read_text().splitlines()[0] == "time,body,x,y,yaw,detected,camera"
    assert list(dict.fromkeys(df["body"])) == [b.name for b in BODIES]
    assert len(df) == len(BODIES) * lab.n_frames
    for name, body in TRUTH.items():
        rows = df[(df["body"] == name) & (df["detected"] == 1)]
        t = rows["time"].to_numpy()
        x, y, heading = body.pose(t)
        err = np.hypot(rows["x"] - x, rows["y"] - y)
        # no identity swap: on every detected frame the nearest true body is this one
        others = [b for b in BODIES if b.paint == body.paint]
        dist = np.array([np.hypot(rows["x"] - b.pose(t)[0], rows["y"] - b.pose(t)[1])
                         for b in others])
        assert np.all(np.array([b.name for b in others])[dist.argmin(axis=0)] == name), name
        line = f"{name}: {len(rows)} frames, RMS {1000 * _rms(err):.1f} mm"
        assert _rms(err) <= 0.015, line
        if body.elongated:
            yaw_err = rows["yaw"].to_numpy() - np.degrees(heading)
            line += f", yaw RMS {_rms(yaw_err):.2f}, max {np.abs(yaw_err).max():.2f} deg"
            assert _rms(yaw_err) <= 3.0 and np.abs(yaw_err).max() <= 5.0, line
        print(line)
    assert set(df.loc[df["detected"] == 1, "camera"]) == {"cam1"}


def test_crossing_and_column_are_coasted_through(tracked, lab):
    _, df = tracked
    # red-1 and red-2 touch near t = 1.2 s: their merged blob updates neither
    for name in ("red-1", "red-2"):
        rows = df[df["body"] == name]
        merged = rows[(rows["time"] > 1.1) & (rows["time"] < 1.3)]
        assert (merged["detected"] == 0).all(), name
        assert rows.loc[rows["time"] > 1.7, "detected"].all(), name
    # green-1 passes behind the column: hidden frames are not detected, it is found after
    rows = df[df["body"] == "green-1"].reset_index(drop=True)
    visible = np.array([lab.renderer.visible(TRUTH["green-1"], t) for t in rows["time"]])
    hidden = visible < 0.7
    print(f"green-1: {np.sum(visible == 0)} frames hidden, {np.sum(hidden)} under 70 % visible, "
          f"{np.sum(rows['detected'] == 0)} not detected")
    assert np.sum(visible == 0) >= 3
    assert (rows.loc[hidden, "detected"] == 0).all()
    assert rows.loc[int(np.flatnonzero(visible < 1).max()) + 1 :, "detected"].all()


def test_count_larger_than_the_bodies_found(lab, run_cli, tmp_path):
    code, _, err = run_cli("track", lab.video, "--calibration", lab.calibration, "--out",
                           tmp_path / "t.csv", "--colour", "red", "--count", "4", "--end",
                           "0.2")
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert "--count 4 is larger than the red bodies found: at most 3" in err
    code, out, err = run_cli("track", lab.video, "--calibration", lab.calibration, "--out",
                             tmp_path / "t.csv", "--colour", "red", "--count", "red=2",
                             "--end", "0.2", "--no-overlay")
    assert code == 0, err
    assert set(read_trajectory(tmp_path / "t.csv")["body"]) == {"red-1", "red-2"}
    code, _, err = run_cli("track", lab.video, "--calibration", lab.calibration, "--out",
                           tmp_path / "t.csv", "--colour", "red", "--count", "blue=2")
    assert code == 2 and "--count names blue" in err


def _blob(x, y, theta=math.nan, area=1.0):
    return Blob(np.array([x, y]), area, theta, 3.0 if not math.isnan(theta) else 1.0, 100)


def test_prediction_carries_identities_through_a_merge():
    """Two bodies cross at the same point; their merged blob (twice the area) is refused
    and each coasts on its constant-velocity prediction."""
    dt = 0.02
    tracker = ColourTracker("red", None, dt)
    for k in range(60):
        t = k * dt
        a, b = (1.0 + 0.5 * t, 0.2 + 0.5 * t), (1.0 + 0.5 * t, 0.8 - 0.5 * t)
        if abs(t - 0.6) < 0.08:  # merged
            blobs = [_blob(1.0 + 0.5 * t, 0.5, area=2.0)]
        else:
            blobs = [_blob(*a), _blob(*b)]
        tracker.step(blobs)
    bodies = tracker.bodies()
    assert list(bodies) == ["red-1", "red-2"]
    xy1, _ = bodies["red-1"]
    xy2, _ = bodies["red-2"]
    assert np.isnan(xy1[30]).all() and np.isnan(xy2[30]).all()
    assert xy1[-1, 1] > 0.7 and xy2[-1, 1] < 0.3  # red-1 started at y = 0.2 and went up


def test_yaw_is_unwrapped_past_90_degrees():
    track = BodyTrack(_blob(0.0, 0.0, 0.0), 0.02)
    yaws = []
    for k in range(1, 200):
        true = 0.03 * k  # 1.5 rad/s, to 340 degrees
        wrapped = (true + math.pi / 2) % math.pi - math.pi / 2
        track.predict()
        yaws.append(track.update(_blob(0.0, 0.0, wrapped)))
    np.testing.assert_allclose(yaws, 0.03 * np.arange(1, 200), atol=1e-9)


def test_assign_respects_the_gate():
    track = BodyTrack(_blob(0.0, 0.0), 0.02)
    assert assign([track], [_blob(0.5, 0.0)], gate=0.1) == [None]


def test_a_body_entering_the_view_is_picked_up():
    """Automatic counting: a blob that appears away from every body becomes one after
    BIRTH_FRAMES frames, its history kept from its first frame; names follow first x."""
    tracker = ColourTracker("red", None, 0.02)
    for k in range(30):
        blobs = [_blob(2.0 + 0.01 * k, 0.5)]
        if k >= 10:
            blobs.append(_blob(1.0 + 0.01 * k, 0.2))
        if k == 20:
            blobs.append(_blob(3.0, 0.9))  # one frame of noise: never a body
        tracker.step(blobs)
    bodies = tracker.bodies()
    assert list(bodies) == ["red-1", "red-2"]
    xy_new, _ = bodies["red-1"]  # first seen at x = 1.1 m, upstream of the other
    assert np.isnan(xy_new[:10]).all() and np.isfinite(xy_new[10:]).all()
    assert np.isfinite(bodies["red-2"][0]).all()
    with_count = ColourTracker("red", 1, 0.02)
    for k in range(30):
        with_count.step([_blob(2.0 + 0.01 * k, 0.5)] + ([_blob(1.0, 0.2)] if k > 5 else []))
    assert list(with_count.bodies()) == ["red"]


def test_calibration_that_misses_the_tracked_area(lab, run_cli, tmp_path):
    calib = tmp_path / "elsewhere.toml"
    calib.write_text("x_range = [20.0, 30.0]\n" + lab.calibration.read_text())
    code, _, err = run_cli("track", lab.video, "--calibration", calib, "--out",
                           tmp_path / "t.csv", "--colour", "red")
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert "sees none of the flume floor" in err and "does not overlap" in err
