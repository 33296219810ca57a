"""``flotsim track --markers``: bodies carrying ArUco tags, their ids and yaw."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.video import read_trajectory
from flotsim.video.synthetic_lab import TAGGED

cv2 = pytest.importorskip("cv2")


def _rms(values) -> float:
    return float(np.sqrt(np.mean(np.square(values))))


def test_ids_and_yaw_of_every_tag_in_every_frame(tagged, run_cli, tmp_path):
    video, calib, _ = tagged
    out = tmp_path / "tags.csv"
    code, stdout, err = run_cli("track", video, "--calibration", calib, "--out", out,
                                "--markers", "aruco")
    assert code == 0, err
    df = read_trajectory(out)
    assert list(dict.fromkeys(df["body"])) == ["3", "7", "12", "21"]
    for body in TAGGED:
        rows = df[df["body"] == body.name]
        assert len(rows) == 40 and rows["detected"].all(), body.name
        x, y, heading = body.pose(rows["time"].to_numpy())
        err_xy = np.hypot(rows["x"] - x, rows["y"] - y)
        # the tag's yaw is known over the full circle: no 180-degree ambiguity, unwrapped
        err_yaw = rows["yaw"].to_numpy() - np.degrees(heading)
        print(f"tag {body.name}: position max {1000 * err_xy.max():.1f} mm, yaw RMS "
              f"{_rms(err_yaw):.2f}, max {np.abs(err_yaw).max():.2f} degrees")
        assert err_xy.max() < 0.01
        assert _rms(err_yaw) < 1.5 and np.abs(err_yaw).max() < 3.5
    # tag 21 heads at -166 degrees, tag 7 at 160: unwrapped, no jump of 360 degrees
    for name in ("7", "21"):
        assert np.abs(np.diff(df.loc[df["body"] == name, "yaw"].to_numpy())).max() < 5.0


def test_tags_and_colours_together(tagged, run_cli, tmp_path):
    video, calib, _ = tagged
    out = tmp_path / "both.csv"
    code, _, err = run_cli("track", video, "--calibration", calib, "--out", out,
                           "--markers", "DICT_4X4_50", "--colour", "white", "--count", "4",
                           "--no-overlay")
    assert code == 0, err
    names = set(read_trajectory(out)["body"])
    assert {"3", "7", "12", "21"} <= names


@pytest.mark.parametrize(("markers", "needle"), [
    ("DICT_9X9_50", "unknown marker dictionary 'DICT_9X9_50'"),
    ("qr", "unknown marker dictionary 'qr'"),
    ("DICT_5X5_50", "no marker of the dictionary 'DICT_5X5_50' found in any frame"),
])
def test_bad_marker_dictionary(tagged, run_cli, tmp_path, markers, needle):
    video, calib, _ = tagged
    code, _, err = run_cli("track", video, "--calibration", calib, "--out", tmp_path / "t.csv",
                           "--markers", markers, "--end", "0.1")
    assert code == 2 and err.startswith("error: ") and err.count("\n") == 1, err
    assert needle in err and "Traceback" not in err
