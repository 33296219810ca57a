"""Bridges and culverts in one run over MPI (issues 27 and 29) against the serial run.

``mpi_structures.toml``: a dam break on a bed from +250.4 to +250 m submerges a bridge deck
with two piers (free at first, then pressure flow and overtopping), and a culvert carries
water from the reservoir in the south-west to the tailwater in the north-east, so that its
inlet and outlet lie on different ranks both for strips of rows (``[1, 2]``) and for a cut
of the columns (``[2, 1]``).  Every output is compared with the serial run's.
"""

from __future__ import annotations

import filecmp
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from .test_mpi_run import (
    _interrupt_after,
    _mpiexec,
    _run,
    _same_outputs,
    _scaled_difference,
    _skip_reason,
)

CASE = Path(__file__).with_name("mpi_structures.toml")
pytestmark = pytest.mark.mpi
if (_reason := _skip_reason()) is not None:
    pytestmark = [pytest.mark.mpi, pytest.mark.skip(reason=_reason)]

#: six logs: five carried onto the deck (their tops reach the soffit), one held at the
#: culvert's inlet (it blocks part of the barrel at the start)
LOGS = "".join(f"""
[[debris]]
name = "{name}"
shape = "cylinder"
length = {length}
radius = {radius}
density = 600.0
x = {x}
y = {y}
heading = {heading}
""" for name, length, radius, x, y, heading in (
    ("log1", 2.0, 0.2, 30.0, 6.0, 90.0), ("log2", 2.0, 0.2, 30.0, 14.0, 80.0),
    ("log3", 2.0, 0.2, 30.0, 26.0, 100.0), ("log4", 2.0, 0.2, 33.0, 10.0, 90.0),
    ("log5", 2.0, 0.2, 33.0, 22.0, 90.0), ("at_inlet", 1.5, 0.15, 8.0, 6.0, 90.0)))


def _write(folder: Path, name: str, extra: str = "",
           ranks: tuple[int, int] | None = None) -> Path:
    text = CASE.read_text(encoding="utf-8") + extra
    if ranks is not None:
        text += f"\n[parallel]\nranks = [{ranks[0]}, {ranks[1]}]\n"
    path = folder / f"{name}.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _serial(tmp_path_factory, name: str, extra: str = "") -> Path:
    folder = tmp_path_factory.mktemp(name)
    out = folder / "out"
    res = _run(["run", str(_write(folder, name, extra)), "--out", str(out), "--no-plots",
                "--quiet"], 1)
    assert res.returncode == 0, res.stderr
    return out


@pytest.fixture(scope="module")
def serial(tmp_path_factory) -> Path:
    return _serial(tmp_path_factory, "structures")


def _end_ranks(ranks: tuple[int, int]) -> tuple[int, int]:
    """The ranks owning the culvert's inlet (centre 8, 6 m) and outlet (56.2, 26.2 m)."""
    from flotsim.case.build import build_flow_parts
    from flotsim.case.load import load_case
    from flotsim.parallel.build import highest_level
    from flotsim.parallel.decomposition import choose_process_grid, work_weight
    from flotsim.swe.structures import rasterise_structures

    parts = build_flow_parts(load_case(CASE))
    solid = rasterise_structures(parts.grid, parts.structures) > 0
    weight = work_weight(parts.bed, np.maximum(parts.level - parts.bed, 0.0),
                         highest_level(parts), solid)
    blocks = choose_process_grid(weight, 2, ranks).blocks

    def owner(row: int, col: int) -> int:
        return next(b.rank for b in blocks if b.rows[0] <= row < b.rows[1]
                    and b.cols[0] <= col < b.cols[1])

    return owner(12, 16), owner(52, 112)


def _same_structures(a: Path, b: Path) -> None:
    """culverts.csv byte for byte, the decks' and culverts' figures of summary.json
    exactly."""
    assert filecmp.cmp(a / "culverts.csv", b / "culverts.csv", shallow=False)
    sa = json.loads((a / "summary.json").read_text())
    sb = json.loads((b / "summary.json").read_text())
    assert sa["impulse_on_bridges"] == sb["impulse_on_bridges"]
    assert sa["culverts"] == sb["culverts"]


@pytest.mark.parametrize("grid", [(1, 2), (2, 1)])
def test_bridge_and_culvert_are_the_serial_runs(serial, tmp_path, grid):
    """A deck under pressure flow and overtopped, and a culvert whose ends lie on different
    ranks: every output file is the serial run's, bit for bit (fields.nc, maxima.nc,
    gauges.csv, structure_forces.csv with the deck's uplift, culverts.csv, the decks' and
    culverts' impulses in summary.json)."""
    inlet, outlet = _end_ranks(grid)
    assert inlet != outlet
    out = tmp_path / "out"
    res = _run(["run", str(_write(tmp_path, "case", ranks=grid)), "--out", str(out),
                "--no-plots", "--quiet"], 2)
    assert res.returncode == 0, res.stderr
    _same_outputs(serial, out)
    _same_structures(serial, out)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["parallel"]["ranks"] == list(grid)
    assert summary["relative_mass_error"] < 1e-13
    # what the run went through: a free deck, then under pressure and overtopped; a culvert
    # carrying water all along
    forces = pd.read_csv(out / "structure_forces.csv")
    road = forces[forces.structure == "road"]
    assert road.fz.iloc[0] == 0.0 and road.fz.max() > 1e5
    import xarray as xr

    with xr.open_dataset(out / "maxima.nc") as m:
        over_deck = m["max_level"].sel(x=slice(36.0, 40.0)).values
    assert np.nanmax(over_deck) > 251.4 + 0.1  # the deck top, overtopped
    culverts = pd.read_csv(out / "culverts.csv")
    assert (culverts.discharge.iloc[1:] > 0.5).all()
    assert {"inlet", "outlet"} <= set(culverts.control)


def test_logs_at_the_bridge_are_the_serial_runs(tmp_path_factory, tmp_path):
    """Six logs: five carried against the deck (its soffit is an obstacle at the logs'
    tops, which the owner of each log's cell computes), one blocking the culvert's inlet.
    On strips of rows the flow and the logs are the serial run's to 1e-12 of the largest
    value (bitwise in the runs so far), and so are jams.csv, the impacts, culverts.csv,
    structure_forces.csv and the momentum ledger's bridge and culvert terms."""
    import xarray as xr

    one = _serial(tmp_path_factory, "logs", LOGS)
    two = tmp_path / "two"
    res = _run(["run", str(_write(tmp_path, "logs", LOGS, (1, 2))), "--out", str(two),
                "--no-plots", "--quiet"], 2)
    assert res.returncode == 0, res.stderr
    with xr.open_dataset(one / "fields.nc") as x, xr.open_dataset(two / "fields.nc") as y:
        for var in x.data_vars:
            if x[var].dtype.kind == "f":
                assert _scaled_difference(x[var].values, y[var].values) <= 1e-12, var
    impacts = pd.read_csv(one / "impacts.csv")
    assert (impacts.target == "road").sum() >= 5  # the logs hit the deck
    for name in ("jams.csv", "impacts.csv", "culverts.csv", "structure_forces.csv",
                 "debris.csv"):
        a, b = pd.read_csv(one / name), pd.read_csv(two / name)
        assert a.shape == b.shape, name
        for col in a.columns:
            if a[col].dtype.kind == "f":
                assert _scaled_difference(a[col].to_numpy(), b[col].to_numpy()) <= 1e-12, \
                    f"{name}:{col}"
            else:
                assert a[col].equals(b[col]), f"{name}:{col}"
    jams = pd.read_csv(two / "jams.csv")
    assert jams[jams.structure == "road"].bodies.max() >= 2
    assert pd.read_csv(two / "culverts.csv").blocked_fraction.max() > 0.1
    la = json.loads((one / "summary.json").read_text())["debris_momentum_ledger"]
    lb = json.loads((two / "summary.json").read_text())["debris_momentum_ledger"]
    for key in ("impulse_on_bridges", "impulse_through_culverts", "body_momentum_change",
                "obstacle_contact_impulse_on_bodies"):
        assert np.allclose(la[key], lb[key], rtol=1e-12, atol=1e-12 * abs(la[key][0])), key


def test_checkpoint_with_structures_resumes_bitwise(serial, tmp_path, monkeypatch):
    """The run on 2 ranks stopped by SIGTERM while its first checkpoint is written, resumed
    on 2 ranks: every output is the uninterrupted serial run's, bit for bit, the decks'
    impulse and the culverts' state included (the checkpoint is a serial one)."""
    from flotsim.io.checkpoint import PAUSE_ENV

    case = _write(tmp_path, "ck", "\ncheckpoint_interval = 3.0\n")  # into [output]
    assert "[output]\nmaxima = true\n\ncheckpoint_interval" in case.read_text()
    out = tmp_path / "out"
    monkeypatch.setenv(PAUSE_ENV, "2")  # the signal lands while rank 0 writes
    cmd = [_mpiexec(), "-n", "2", sys.executable, "-m", "flotsim", "run", str(case), "--out",
           str(out), "--no-plots"]
    res = _interrupt_after(cmd, out / ".checkpoint.npz.tmp", 0.5)
    assert res.returncode == 143, res.stderr
    assert json.loads((out / "summary.json").read_text())["simulated_time"] < 6.0
    monkeypatch.delenv(PAUSE_ENV)
    res = _run(["run", str(case), "--out", str(out), "--resume", "--quiet", "--no-plots"], 2)
    assert res.returncode == 0, res.stderr
    _same_outputs(serial, out)
    _same_structures(serial, out)
