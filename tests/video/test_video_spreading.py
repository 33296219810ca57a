"""``flotsim compare TRAJ.csv RUN_DIR --all``: every body, and the set's spreading."""

from __future__ import annotations

import sys

import numpy as np
import pandas as pd
import pytest

from flotsim.video import write_trajectory
from flotsim.video.spreading import compare_all
from flotsim.video.synthetic_lab import BODIES


def _debris(run_dir, bodies):
    rows = [dict(time=t, body=name, x=x, y=y, heading=0.0, u=0.0, v=0.0, omega=0.0,
                 draft=0.01, grounded=0)
            for name, (ts, xs, ys) in bodies.items() for t, x, y in zip(ts, xs, ys, strict=True)]
    run_dir.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).sort_values(["time", "body"], kind="stable").to_csv(
        run_dir / "debris.csv", index=False)
    return run_dir


def _tracked(path, bodies):
    frames = [pd.DataFrame(dict(time=t, body=name, x=x, y=y, yaw=np.nan, detected=1,
                                camera="cam1"))
              for name, (t, x, y) in bodies.items()]
    return write_trajectory(pd.concat(frames, ignore_index=True), path)


@pytest.fixture
def fanned(tmp_path):
    """Three bodies fanning out from x = 1 m at 0°, +10°, -20°; measured 1 cm to the side
    of the simulation; D3 is named alike, red-1 and red-2 are matched by their start."""
    t = np.arange(0.0, 2.001, 0.02)
    angles = {"D1": 0.0, "D2": 10.0, "D3": -20.0}
    starts = {"D1": 0.3, "D2": 0.5, "D3": 0.7}
    sim = {n: (t, 1.0 + 0.5 * t * np.cos(np.radians(a)),
               starts[n] + 0.5 * t * np.sin(np.radians(a))) for n, a in angles.items()}
    run = _debris(tmp_path / "run", sim)
    meas = {name: (t, sim[b][1], sim[b][2] + 0.01)
            for name, b in (("red-1", "D2"), ("red-2", "D1"), ("D3", "D3"))}
    return _tracked(tmp_path / "traj.csv", meas), run


def test_compare_all_matches_by_name_then_nearest_start(fanned, run_cli, monkeypatch):
    monkeypatch.setitem(sys.modules, "cv2", None)  # comparing needs no OpenCV
    traj, run = fanned
    code, out, err = run_cli("compare", traj, run, "--all")
    assert code == 0, err
    rows = {line.split()[0]: line.split() for line in out.splitlines()
            if line.startswith(("red-", "D3"))}
    assert rows["red-1"][1:4] == ["D2", "nearest", "start"]
    assert rows["red-2"][1] == "D1" and rows["D3"][1:3] == ["D3", "name"]
    assert all(float(r[5]) == pytest.approx(0.01, abs=1e-4) for r in rows.values())
    assert (run / "compare_all.png").stat().st_size > 10_000
    result = compare_all(traj, run, plot=False)
    stats = result.statistics()
    # angles -20, 0, 10 degrees: quartiles -10, 0, 5
    for who in ("measured", "simulated"):
        assert stats["angle"][who] == pytest.approx((-10.0, 0.0, 5.0), abs=1e-4)
    assert stats["dx"]["measured"][1] == pytest.approx(1.0 * np.cos(np.radians(10)), abs=1e-6)


def test_compare_all_user_errors(fanned, run_cli):
    traj, run = fanned
    code, _, err = run_cli("compare", traj, run, "--all", "--body", "D1")
    assert code == 2 and err.startswith("error: --all compares every body"), err
    code, _, err = run_cli("compare", traj, run, "--body", "D1")
    assert code == 2 and "holds 3 bodies" in err and "--tracked" in err and "--all" in err
    code, out, err = run_cli("compare", traj, run, "--tracked", "red-1", "--body", "D2")
    assert code == 0 and "RMS error" in out, err


def test_track_then_compare_all(lab, run_cli, tmp_path):
    """The eight tracked bodies against a 'simulation' that is their true motion, every
    0.04 s, under other names: each is matched by its start, the set's spreading agrees."""
    pytest.importorskip("cv2")
    traj = tmp_path / "traj.csv"
    code, _, err = run_cli("track", lab.video, "--calibration", lab.calibration, "--out", traj,
                           "--colour", "red", "--colour", "green", "--colour", "wood",
                           "--colour", "white", "--no-overlay")
    assert code == 0, err
    t = np.arange(0.0, 2.0, 0.04)
    sim = {f"body{k}": (t, *b.pose(t)[:2]) for k, b in enumerate(BODIES)}
    run = _debris(tmp_path / "run", sim)
    result = compare_all(traj, run, plot=False)
    assert {m.tracked: m.body for m in result.matches} == {
        b.name: f"body{k}" for k, b in enumerate(BODIES)}
    for m in result.matches:
        assert m.comparison.rms[2] < 0.015, m.tracked
    stats = result.statistics()
    print(result.table())
    for q_meas, q_sim in zip(stats["angle"]["measured"], stats["angle"]["simulated"],
                             strict=True):
        assert abs(q_meas - q_sim) < 1.0
    for q_meas, q_sim in zip(stats["dx"]["measured"], stats["dx"]["simulated"], strict=True):
        assert abs(q_meas - q_sim) < 0.01
