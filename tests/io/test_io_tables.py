"""CsvWriter and write_summary."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from flotsim.io.tables import CsvWriter, write_summary

HEADER = ["time", "gauge", "depth", "level", "u", "v"]


def test_rows_from_columns_read_back_with_pandas(tmp_path):
    path = tmp_path / "gauges.csv"
    names = np.array(["G1", "G,2"])  # a comma must be quoted
    with CsvWriter(path, HEADER) as w:
        for k, t in enumerate([0.0, 0.123456789]):
            depth = np.array([0.1234567891234, 1e-7]) * (k + 1)
            w.write_columns(
                {
                    "time": t,
                    "gauge": names,
                    "depth": depth,
                    "level": depth + 1.0,
                    "u": np.array([np.nan, -2.5]),
                    "v": 0.0,
                }
            )
        assert w.n_rows == 4
    table = pd.read_csv(path, dtype={"gauge": str})
    assert list(table.columns) == HEADER
    assert list(table["gauge"]) == ["G1", "G,2", "G1", "G,2"]
    np.testing.assert_array_equal(table["time"], [0.0, 0.0, 0.123457, 0.123457])
    np.testing.assert_allclose(table["depth"][:2], [0.1234567891234, 1e-7], rtol=1e-9)
    assert np.isnan(table["u"][0]) and table["u"][1] == -2.5
    assert path.read_text().splitlines()[1] == "0.000000,G1,0.123456789,1.12345679,nan,0"


def test_each_write_is_flushed(tmp_path):
    path = tmp_path / "debris.csv"
    w = CsvWriter(path, ["time", "body", "x", "grounded", "step"])
    w.write_columns(
        {
            "time": 1.5,
            "body": ["a", "b"],
            "x": [0.5, 1.0],
            "grounded": np.array([True, False]),
            "step": 7,
        }
    )
    table = pd.read_csv(path)  # not closed yet
    assert len(table) == 2
    assert list(table["grounded"]) == [1, 0] and list(table["step"]) == [7, 7]
    w.close()


def test_column_mismatches_are_rejected(tmp_path):
    with CsvWriter(tmp_path / "t.csv", ["time", "a"]) as w:
        with pytest.raises(ValueError, match="missing columns \\['a'\\]"):
            w.write_columns({"time": 0.0})
        with pytest.raises(ValueError, match="unknown \\['b'\\]"):
            w.write_columns({"time": 0.0, "a": 1.0, "b": 2.0})
        with pytest.raises(ValueError, match="different lengths"):
            w.write_columns({"time": [0.0, 1.0], "a": [1.0, 2.0, 3.0]})


def test_summary_is_strict_pretty_json(tmp_path):
    summary = {
        "steps": np.int64(12),
        "max_depth": np.float32(0.5),
        "ok": np.bool_(True),
        "gauges": {"G1": np.array([0.25, np.nan])},
        "wall_time": float("inf"),
        "case": tmp_path / "case.toml",
    }
    path = write_summary(tmp_path / "summary.json", summary)
    text = path.read_text()
    assert text.startswith('{\n  "steps": 12,')
    data = json.loads(text)
    assert data == {
        "steps": 12,
        "max_depth": 0.5,
        "ok": True,
        "gauges": {"G1": [0.25, None]},
        "wall_time": None,
        "case": str(tmp_path / "case.toml"),
    }
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind
