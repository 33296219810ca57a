"""Synthetic run output folders (the files a flotsim run writes) for the plotting tests."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from flotsim.io.netcdf import FieldWriter
from flotsim.io.tables import CsvWriter

TIMES = np.linspace(0.0, 2.0, 6)
BODY_NAMES = ["log1", "log2", "disc"]


def _bodies_at(t: float) -> dict[str, np.ndarray]:
    return {
        "x": np.array([1.0, 1.5, 2.0]) + 0.8 * t,
        "y": np.array([0.3, 0.6, 0.45]),
        "heading": np.array([0.0, 0.4, 0.0]) + 0.3 * t,
        "u": np.full(3, 0.8),
        "v": np.zeros(3),
        "omega": np.array([0.3, 0.3, 0.0]),
        "draft": np.full(3, 0.02),
        "grounded": np.array([False, t > 1.5, False]),
    }


def _write_fields(run: Path, two_d: bool, bodies: bool) -> None:
    x = 0.05 + 0.1 * np.arange(60)
    y = 0.05 + 0.1 * np.arange(12) if two_d else None
    shape = (x.size,) if y is None else (y.size, x.size)
    bed = np.broadcast_to(0.01 * x, shape).copy()
    structures = [{"name": "block", "polygon": [[4.0, 0.3], [4.4, 0.3], [4.4, 0.7], [4.0, 0.7]]}]
    static = {
        "shape": ["cylinder", "box", "disc"],
        "length": [0.4, 0.3, 0.15],
        "width": [0.08, 0.1, 0.15],
    }
    with FieldWriter(
        run / "fields.nc",
        x,
        y,
        bed=bed,
        attrs={"title": "synthetic", "structures_json": json.dumps(structures) if two_d else ""},
        bodies=BODY_NAMES if bodies else None,
        body_static=static if bodies else None,
    ) as w:
        for t in TIMES:
            front = 2.0 + 1.5 * t
            depth = np.broadcast_to(np.where(x < front, 0.2 * (1 - x / 8.0), 0.0), shape)
            u = np.where(depth > 0, 1.0, 0.0)
            w.write(t, depth, depth + bed, u, 0.0 * u, bodies=_bodies_at(t) if bodies else None)


def _write_tables(run: Path, bodies: bool) -> None:
    with CsvWriter(run / "gauges.csv", ["time", "gauge", "depth", "level", "u", "v"]) as w:
        for t in TIMES:
            depth = np.array([0.2, 0.1 * t, 0.05 * t**2])
            w.write_columns(
                {
                    "time": t,
                    "gauge": ["G1", "G2", "3"],
                    "depth": depth,
                    "level": depth,
                    "u": 1.0,
                    "v": 0.0,
                }
            )
    with CsvWriter(
        run / "structure_forces.csv", ["time", "structure", "fx", "fy", "fx_impact"]
    ) as w:
        for t in TIMES:
            w.write_columns(
                {"time": t, "structure": ["block"], "fx": [10 * t], "fy": [-t], "fx_impact": [0.0]}
            )
    if bodies:
        header = ["time", "body", "x", "y", "heading", "u", "v", "omega", "draft", "grounded"]
        with CsvWriter(run / "debris.csv", header) as w:
            for t in TIMES:
                w.write_columns({"time": t, "body": BODY_NAMES, **_bodies_at(t)})


@pytest.fixture
def make_run(tmp_path):
    """Factory ``make_run(two_d, bodies, fields=True) -> Path`` of synthetic run folders."""

    def make(two_d: bool, bodies: bool, fields: bool = True) -> Path:
        run = tmp_path / f"run_{'2d' if two_d else '1d'}_{bodies}_{fields}"
        run.mkdir()
        if fields:
            _write_fields(run, two_d, bodies)
        _write_tables(run, bodies)
        return run

    return make


@pytest.fixture(
    params=[(False, False), (False, True), (True, False), (True, True)],
    ids=["1d", "1d-bodies", "2d", "2d-bodies"],
)
def run_dir(request, make_run) -> Path:
    """A run folder with fields.nc, gauges.csv, structure_forces.csv (and debris.csv)."""
    return make_run(*request.param)
