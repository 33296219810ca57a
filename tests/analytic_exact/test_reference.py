"""The ANUGA radial dam-break reference reader, against the shared data files.

The data folder is ``$FLOTSIM_DATA`` if set, else ``<repo root>/../shared/data``; the tests
that need it skip when ``radial_dam_break_reference/`` is not there.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pytest

from flotsim.analytic import RADIAL_DAM_BREAK_COLUMNS, radial_dam_break_reference
from flotsim.errors import UserError

G = 9.81
R_DAM, H_DAM, T_REF = 50.0, 10.0, 2.0  # column radius (m), depth (m), time of the profiles (s)


def _reference_dir() -> Path:
    env = os.environ.get("FLOTSIM_DATA")
    root = Path(env) if env else Path(__file__).resolve().parents[2].parent / "shared" / "data"
    folder = root / "radial_dam_break_reference"
    if not folder.is_dir():
        pytest.skip(f"radial dam-break reference data not found at {folder}")
    return folder


@pytest.mark.parametrize("name,h_far", [("wet_t2.csv", 1.0), ("dry_t2.csv", 0.0)])
def test_reads_reference_profiles(name, h_far):
    frame = radial_dam_break_reference(_reference_dir() / name)
    assert list(frame.columns) == list(RADIAL_DAM_BREAK_COLUMNS)
    assert frame.shape == (2000, 6)
    assert all(dtype == np.float64 for dtype in frame.dtypes)
    r = frame["r"].to_numpy()
    assert r[0] == 0.0 and r[-1] == pytest.approx(100.0)
    # columns in the documented order: stage = bed + depth, momentum = depth * velocity
    np.testing.assert_allclose(frame["stage"], frame["bed"] + frame["depth"], atol=1e-12)
    np.testing.assert_allclose(frame["momentum"], frame["depth"] * frame["velocity"], atol=1e-8)
    np.testing.assert_array_equal(frame["bed"], 0.0)
    assert frame["depth"].iloc[0] == pytest.approx(H_DAM, rel=1e-6)  # centre still undisturbed
    assert frame["depth"].iloc[-1] == pytest.approx(h_far, abs=1e-6)
    # volume of the axisymmetric profile equals the initial volume (radii are rounded to
    # 0.1 m in the file, hence the loose tolerance)
    volume = np.trapezoid(frame["depth"] * 2 * math.pi * r, r)
    initial = math.pi * R_DAM**2 * H_DAM + math.pi * (r[-1] ** 2 - R_DAM**2) * h_far
    assert volume == pytest.approx(initial, rel=5e-3)


def test_dry_front_is_behind_the_1d_ritter_front():
    frame = radial_dam_break_reference(_reference_dir() / "dry_t2.csv")
    wet = frame["depth"].to_numpy() > 1e-6
    front = frame["r"].to_numpy()[wet].max()
    ritter_front = R_DAM + 2 * math.sqrt(G * H_DAM) * T_REF
    assert 0.9 * ritter_front < front < ritter_front


def test_missing_or_malformed_files(tmp_path):
    with pytest.raises(UserError, match="not found"):
        radial_dam_break_reference(tmp_path / "absent.csv")
    bad = tmp_path / "five.csv"
    bad.write_text("0.0,1.0,0.0,0.0,1.0\n0.1,1.0,0.0,0.0,1.0\n")
    with pytest.raises(UserError, match="expected rows of 6"):
        radial_dam_break_reference(bad)
    text = tmp_path / "text.csv"
    text.write_text("r,stage,momentum,bed,depth,velocity\n0,1,0,0,1,0\n")
    with pytest.raises(UserError, match="cannot read"):
        radial_dam_break_reference(text)
    backwards = tmp_path / "backwards.csv"
    backwards.write_text("1.0,1,0,0,1,0\n0.5,1,0,0,1,0\n")
    with pytest.raises(UserError, match="increasing"):
        radial_dam_break_reference(backwards)
