"""The time series of a coupled run (debris.csv, structure_forces.csv, gauges.csv) shorten no
step (issue 28): a 2D dam break at +250 m throwing four bodies against a column and each
other takes the same steps at any gauge interval, and the rows it shares between two
intervals agree; a body's heading is interpolated along the shorter turn."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from cli.test_resume import COUPLED  # tests/ is on sys.path (pytest's rootdir)

import flotsim
from flotsim.case.load import loads
from flotsim.outputs import DebrisOutput

#: the coupled resume case (a dam break at +250 m throwing four bodies against a column), with
#: the gauge interval left open and no checkpoints
CASE = (COUPLED.replace('name = "resume-coupled"', 'name = "series-coupled"')
        .replace("output_interval = 0.25", "output_interval = 0.5")
        .replace("gauge_interval = 0.02", "gauge_interval = {interval}")
        .replace("checkpoint_interval = 0.1\n", ""))

SERIES = {"debris.csv": ("body", ["x", "y", "heading", "u", "v", "omega", "draft"]),
          "structure_forces.csv": ("structure", ["fx", "fy", "fx_fluid", "fx_debris"]),
          "gauges.csv": ("gauge", ["depth", "level", "u", "v"])}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    root = tmp_path_factory.mktemp("series")
    return {interval: flotsim.run(loads(CASE.format(interval=interval)),
                                  out=root / f"run-{interval}", overwrite=True)
            for interval in (0.01, 0.1)}


def test_coupled_steps_do_not_depend_on_the_gauge_interval(runs):
    fine, coarse = runs[0.01], runs[0.1]
    assert fine.summary["steps"] == coarse.summary["steps"]
    assert fine.summary["debris_impacts"] == coarse.summary["debris_impacts"] > 0
    with xr.open_dataset(fine.out / "fields.nc") as a, \
            xr.open_dataset(coarse.out / "fields.nc") as b:
        for var in a.data_vars:
            if a[var].dtype.kind == "f":
                assert np.array_equal(a[var].values, b[var].values, equal_nan=True), var
    assert (fine.out / "impacts.csv").read_bytes() == (coarse.out / "impacts.csv").read_bytes()


@pytest.mark.parametrize("name", list(SERIES))
def test_coupled_series_rows_at_the_stated_times_agree(runs, name):
    """Rows at the stated times only; the 0.1 s rows equal the 0.01 s rows at those times
    (the same two states, the same weight, to the CSV's nine digits)."""
    key, columns = SERIES[name]
    fine = pd.read_csv(runs[0.01].out / name)
    coarse = pd.read_csv(runs[0.1].out / name)
    for table, interval in ((fine, 0.01), (coarse, 0.1)):
        times = np.unique(table["time"])
        assert np.array_equal(times, np.round(np.arange(len(times)) * interval, 6))
    both = coarse.merge(fine, on=["time", key], suffixes=("", "_fine"))
    assert len(both) == len(coarse)
    for col in columns:
        np.testing.assert_allclose(both[col], both[f"{col}_fine"], rtol=1e-8, atol=1e-9,
                                   err_msg=f"{name}: {col}")
    if name == "debris.csv":  # the bodies moved and turned
        assert np.ptp(fine.query("body == 'C'")["x"]) > 0.1
        assert np.ptp(fine["heading"]) > 1.0


def test_heading_is_interpolated_along_the_shorter_turn():
    """A body turning through +-pi (the model wraps the heading by 2 pi beyond |2 pi|), and
    grounded from the nearer of the two states."""
    two_pi = 2.0 * np.pi

    def sample(heading, grounded):
        n = len(heading)
        return {"names": np.array(["a", "b"], dtype=object), "active": np.ones(n, bool),
                "heading": np.array(heading), "grounded": np.array(grounded),
                **{k: np.zeros(n) for k in DebrisOutput.LINEAR}}

    before = sample([two_pi - 0.01, 1.0], [False, True])
    after = sample([0.03 - two_pi, 1.2], [True, True])  # wrapped: +0.04 rad, turned
    at = DebrisOutput.between(before, after, 0.5)
    np.testing.assert_allclose(np.mod(at["heading"], two_pi), [0.01, 1.1], rtol=0, atol=1e-12)
    assert DebrisOutput.between(before, after, 0.25)["grounded"].tolist() == [False, True]
    assert DebrisOutput.between(before, after, 0.75)["grounded"].tolist() == [True, True]
    assert DebrisOutput.between(before, after, 1.0) is after
