"""``flotsim drift FLOW.nc CASE --out DIR`` (issue 30): debris moved one-way through a stored
flow reproduces a one-way run's debris, the outputs are a run's, and bad input is one error
line."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from flotsim.api import run
from flotsim.case.load import loads
from flotsim.cli import main

CASE = """
name = "drift"
[time]
end = {end}
output_interval = {interval}
gauge_interval = 0.02
[grid]
x = [0.0, 4.0]
y = [0.0, 1.0]
cell_size = 0.05
[physics]
manning = 0.01
[bed]
elevation = {bed}
[[initial]]
level = {still}
[[initial]]
x = [0.0, 1.0]
level = {dam}
[boundaries]
east = "open"
[[structures]]
name = "pier"
polygon = [[3.0, 0.4], [3.1, 0.4], [3.1, 0.6], [3.0, 0.6]]
[debris_model]
two_way = {two_way}
[[debris]]
name = "log"
shape = "cylinder"
length = 0.2
radius = 0.03
density = 600.0
x = 1.5
y = 0.5
heading = 60.0
[[debris]]
name = "box"
shape = "box"
length = 0.15
width = 0.1
height = 0.06
density = 500.0
x = 1.4
y = 0.25
"""


def _case(bed: float, two_way: bool, end: float = 1.5, interval: float = 0.004) -> str:
    return CASE.format(end=end, interval=interval, bed=bed, still=bed + 0.05,
                       dam=bed + 0.25, two_way=str(two_way).lower())


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_drift_on_a_one_way_runs_flow_gives_its_debris(tmp_path, capsys, bed):
    """A one-way run writes its fields at every step (4 ms, under its CFL step); the drift
    through them makes the same steps and gives the same debris.csv to round-off (1e-9 m,
    the CSV's digits, after 1.5 s of a dam break carrying two bodies 1.2 m)."""
    text = _case(bed, two_way=False)
    ref = run(loads(text, source="oneway"), tmp_path / "run", overwrite=True)
    (tmp_path / "case.toml").write_text(text)
    rc = main(["drift", str(tmp_path / "run" / "fields.nc"), str(tmp_path / "case.toml"),
               "--out", str(tmp_path / "drift"), "--no-plots"])
    assert rc == 0
    assert "drift on" in capsys.readouterr().out
    a = pd.read_csv(tmp_path / "run" / "debris.csv")
    b = pd.read_csv(tmp_path / "drift" / "debris.csv")
    assert list(a.columns) == list(b.columns) and len(a) == len(b) > 100
    moved = a[a.time == a.time.max()].x.to_numpy() - np.array([1.5, 1.4])
    assert np.all(moved > 0.5)
    for col in ("x", "y", "u", "v", "heading"):
        assert np.max(np.abs(a[col] - b[col])) < 1e-9, col
    summary = json.loads((tmp_path / "drift" / "summary.json").read_text())
    assert summary["steps"] == ref.summary["steps"]
    assert summary["debris_two_way"] is False
    for name in ("impacts.csv", "structure_forces.csv", "fields.nc", "case.toml"):
        assert (tmp_path / "drift" / name).is_file(), name


def test_drift_interpolates_coarser_frames_in_time(tmp_path):
    """Frames every 0.05 s (about 5 steps each): the drift's bodies stay within 4 cm of the
    one-way run's over 1.5 s while they move 1.2 m (measured 2.5 cm: the dam-break front
    between frames is a blend of two frames, not a moving front)."""
    text = _case(0.0, two_way=False, interval=0.05)
    run(loads(text, source="oneway"), tmp_path / "run", overwrite=True)
    from flotsim.coupling.drift import run_drift

    summary = run_drift(tmp_path / "run" / "fields.nc", loads(text, source="d"),
                        tmp_path / "drift", plots=False)
    assert summary["status"] == "completed"
    a = pd.read_csv(tmp_path / "run" / "debris.csv")
    b = pd.read_csv(tmp_path / "drift" / "debris.csv")
    assert np.max(np.hypot(a.x - b.x, a.y - b.y)) < 0.04


def test_drift_past_the_end_of_the_flow_is_one_error_line(tmp_path, capsys):
    run(loads(_case(0.0, two_way=False, end=0.5, interval=0.1), source="short"),
        tmp_path / "run", overwrite=True)
    (tmp_path / "case.toml").write_text(_case(0.0, two_way=False, end=1.0))
    rc = main(["drift", str(tmp_path / "run" / "fields.nc"), str(tmp_path / "case.toml"),
               "--out", str(tmp_path / "drift"), "--quiet"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and "time.end" in err[0] and err[0].startswith("error:")
