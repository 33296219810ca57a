"""``flotsim compare``: a measured trajectory against a fabricated simulation output."""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest

from flotsim.video import compare_trajectory, read_trajectory, write_trajectory
from flotsim.video.synthetic import path as true_path

DEBRIS_HEADER = "time,body,x,y,heading,u,v,omega,draft,grounded"


def _write_debris(run_dir, bodies: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]):
    """``run_dir/debris.csv`` in the simulator's long format (one row per body and time)."""
    rows = []
    for name, (t, x, y) in bodies.items():
        for k in range(len(t)):
            rows.append(dict(time=t[k], body=name, x=x[k], y=y[k], heading=0.1, u=0.5, v=0.0,
                             omega=0.0, draft=0.01, grounded=0))
    df = pd.DataFrame(rows).sort_values(["time", "body"], kind="stable")
    run_dir.mkdir(parents=True, exist_ok=True)
    df.to_csv(run_dir / "debris.csv", index=False)
    assert (run_dir / "debris.csv").read_text().splitlines()[0] == DEBRIS_HEADER
    return run_dir


def _measured(tmp_path, t, x, y, detected=None):
    detected = np.ones(len(t), int) if detected is None else detected
    df = pd.DataFrame(dict(time=t, x=x, y=y, pixel_u=100.0, pixel_v=200.0, detected=detected))
    df.loc[detected == 0, ["x", "y", "pixel_u", "pixel_v"]] = np.nan
    return write_trajectory(df, tmp_path / "traj.csv")


@pytest.fixture
def fabricated(tmp_path):
    """Measured at 50 fps from t = 0.5 s (video time); simulated every 0.1 s from the gate
    opening at video time 0.5 s, offset by (+3 cm, -4 cm) from the measurement."""
    t_video = 0.5 + np.arange(101) / 50.0
    t_sim = np.arange(0.0, 2.51, 0.1)
    xm, ym = 4.0 + 0.8 * (t_video - 0.5), 0.3 + 0.1 * (t_video - 0.5)
    traj = _measured(tmp_path, t_video, xm, ym)
    run = _write_debris(tmp_path / "run", {
        "log1": (t_sim, 4.0 + 0.8 * t_sim - 0.03, 0.3 + 0.1 * t_sim + 0.04),
        "log2": (t_sim, 5.0 + 0 * t_sim, 0.5 + 0 * t_sim),
    })
    return traj, run


def test_compare_prints_rms_and_final_errors(fabricated, run_cli, monkeypatch):
    monkeypatch.setitem(sys.modules, "cv2", None)  # comparing needs no OpenCV
    traj, run = fabricated
    code, out, err = run_cli("compare", traj, run, "--body", "log1", "--time-offset", "0.5")
    assert code == 0, err
    lines = {line.split()[0] + " " + line.split()[1]: line for line in out.splitlines()
             if line.startswith(("RMS", "final"))}
    assert lines["RMS error"].split()[2:] == ["0.0300", "0.0400", "0.0500"]
    assert lines["final error"].split()[2:] == ["+0.0300", "-0.0400", "0.0500"]
    assert "body log1: 101 measured points, t = 0.000 to 2.000 s" in out
    assert (run / "compare_log1.png").stat().st_size > 10_000


def test_compare_api_interpolates_the_simulation(fabricated, tmp_path):
    traj, run = fabricated
    result = compare_trajectory(traj, run, "log1", time_offset=0.5, out_dir=tmp_path / "figs")
    np.testing.assert_allclose(result.error, np.tile([0.03, -0.04], (101, 1)), atol=1e-9)
    assert result.rms == pytest.approx((0.03, 0.04, 0.05), abs=1e-9)
    assert result.final == pytest.approx((0.03, -0.04, 0.05), abs=1e-9)
    assert result.plot == tmp_path / "figs" / "compare_log1.png" and result.plot.is_file()
    # without the offset only the overlapping part (video 0.5-2.5 s = sim 0.5-2.5 s) is used
    shifted = compare_trajectory(traj, run, "log1", plot=False)
    assert shifted.time[0] == pytest.approx(0.5) and shifted.time[-1] == pytest.approx(2.5)
    assert shifted.rms[2] > 0.3


def test_undetected_and_interpolated_frames(tmp_path):
    t = np.arange(20) / 10.0
    detected = np.ones(20, int)
    detected[[5, 6, 15]] = 0
    traj = _measured(tmp_path, t, 1.0 + t, 0.5 + 0 * t, detected)
    df = read_trajectory(traj)
    df.loc[[5, 6], ["x", "y"]] = [[1.5, 0.5], [1.6, 0.5]]  # as `track` fills a short gap
    write_trajectory(df, traj)
    assert read_trajectory(traj)["interpolated"].tolist() == [int(i in (5, 6)) for i in range(20)]
    run = _write_debris(tmp_path / "run", {"b": (t, 1.0 + t, 0.5 + 0 * t)})
    assert len(compare_trajectory(traj, run, plot=False).time) == 17  # detected only
    both = compare_trajectory(traj, run, plot=False, include_interpolated=True)
    assert len(both.time) == 19


@pytest.mark.parametrize(
    ("args", "needles"),
    [
        (["--body", "nope"], ["unknown body 'nope'", "available: log1, log2"]),
        ([], ["2 bodies", "--body"]),
        (["--body", "log1", "--time-offset", "100"], ["do not overlap"]),
    ],
)
def test_compare_user_errors(fabricated, run_cli, args, needles):
    traj, run = fabricated
    code, _, err = run_cli("compare", traj, run, *args)
    assert code == 2 and err.startswith("error: ") and "Traceback" not in err
    assert err.count("\n") == 1
    for needle in needles:
        assert needle in err, err


def test_compare_missing_and_malformed_files(fabricated, run_cli, tmp_path):
    traj, run = fabricated
    bad_header = tmp_path / "bad.csv"
    bad_header.write_text("t,x,y\n0,1,2\n")
    no_debris = tmp_path / "empty_run"
    no_debris.mkdir()
    wrong_columns = tmp_path / "wrong_run"
    wrong_columns.mkdir()
    (wrong_columns / "debris.csv").write_text("time,name,x\n0,a,1\n")
    cases = [
        ((tmp_path / "none.csv", run), "trajectory file not found"),
        ((bad_header, run), "header must be time,body,x,y,yaw,detected,camera"),
        ((traj, tmp_path / "no_run"), "run directory not found"),
        ((traj, no_debris), "no debris.csv"),
        ((traj, wrong_columns), "lacks the column(s) body, y"),
    ]
    for (t, r), needle in cases:
        code, _, err = run_cli("compare", t, r, "--body", "log1")
        assert code == 2 and err.startswith("error: ") and "Traceback" not in err, err
        assert needle in err, err


def test_track_then_compare_end_to_end(flume, run_cli, tmp_path):
    """Track the red log, compare with a 'simulation' that is the true path (every 0.05 s)."""
    traj = tmp_path / "traj.csv"
    code, _, err = run_cli("track", flume.video, "--calibration", flume.calibration,
                           "--out", traj, "--colour", "red", "--no-overlay")
    assert code == 0, err
    t_sim = np.arange(0.0, 1.61, 0.05)
    x, y, _ = true_path("red", t_sim)
    xg, yg, _ = true_path("green", t_sim)
    run = _write_debris(tmp_path / "run", {"red_log": (t_sim, x, y), "green_log": (t_sim, xg, yg)})
    code, out, err = run_cli("compare", traj, run, "--body", "red_log")
    assert code == 0, err
    rms = float(next(ln for ln in out.splitlines() if ln.startswith("RMS")).split()[-1])
    final = float(next(ln for ln in out.splitlines() if ln.startswith("final")).split()[-1])
    print(f"track → compare: RMS {1000 * rms:.2f} mm, final {1000 * final:.2f} mm")
    # the simulation is linearly interpolated between 0.05 s outputs: ≲ 1 mm extra
    assert rms < 0.01 and final < 0.02
    assert "69 measured points" in out
