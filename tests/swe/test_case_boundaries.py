"""Case-file boundary inputs: hydrographs from CSV files, boundary segments, the wave side,
and the errors their mistakes give."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from flotsim.api import build_model
from flotsim.case.load import loads
from flotsim.errors import CaseError
from flotsim.validation.core import run_to

BASE = """
name = "segments"
[time]
end = 2.0
[grid]
x = [0.0, 4.0]
y = [0.0, 2.0]
cell_size = 0.1
[bed]
elevation = {bed}
[[initial]]
level = {level}
"""


def _case(tmp_path, extra: str, bed: float = 250.0, level: float = 250.3, name="case.toml"):
    path = tmp_path / name
    path.write_text(BASE.format(bed=bed, level=level) + extra)
    from flotsim.case.load import load_case

    return load_case(path)


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_discharge_through_a_segment_gives_exactly_that_inflow(tmp_path, bed):
    """q = 0.2 m^2/s over 0.6 m of the west side (6 cells); the rest of the side and the other
    sides are walls: the volume grows by exactly 0.12 m^3/s and nothing else enters."""
    case = _case(tmp_path, """
[[boundary_segments]]
side = "west"
from = 0.6
to = 1.2
type = "discharge"
q = 0.2
""", bed=bed, level=bed + 0.3)
    flow = build_model(case)
    v0 = flow.volume
    run_to(flow, 2.0, 0.5)
    inflow = -flow.boundary_outflow
    assert inflow == pytest.approx(0.2 * 0.6 * 2.0, rel=1e-12)
    assert flow.volume - v0 == pytest.approx(inflow, rel=1e-11)
    # the ghost cells of the segment only are inflow cells
    from flotsim.swe.kernels import INFLOW, SOLID

    ghosts = flow._kind[1:-1, 0]
    assert list(np.flatnonzero(ghosts == INFLOW)) == [6, 7, 8, 9, 10, 11]
    assert np.all(ghosts[ghosts != INFLOW] == SOLID)


def test_segment_keeps_the_side_condition_elsewhere(tmp_path):
    """An open east side with a wall segment: water leaves except through the segment."""
    case = _case(tmp_path, """
[boundaries]
east = "open"
[[boundary_segments]]
side = "east"
from = 0.0
to = 1.0
type = "wall"
[[initial]]
x = [0.0, 2.0]
level = 250.6
""")
    flow = build_model(case)
    from flotsim.swe.kernels import SOLID, TRANSMISSIVE

    ghosts = flow._kind[1:-1, -1]
    assert np.all(ghosts[:10] == SOLID) and np.all(ghosts[10:] == TRANSMISSIVE)
    v0 = flow.volume
    run_to(flow, 2.0, 0.5)
    assert flow.boundary_outflow > 0.0
    assert abs(flow.volume + flow.boundary_outflow - v0) <= 1e-12 * v0


def test_level_from_a_csv_file_with_column_and_offset(tmp_path):
    (tmp_path / "forcing").mkdir()
    (tmp_path / "forcing" / "tide.csv").write_text(
        "t_s,other,eta_m\n0.0,9,0.0\n1.0,9,0.1\n10.0,9,0.1\n")
    case = _case(tmp_path, """
[boundaries]
west = { type = "level", file = "forcing/tide.csv", column = "eta_m", offset = 250.3 }
east = { type = "wave", file = "forcing/tide.csv", column = "eta_m", offset = 250.3 }
""")
    flow = build_model(case)
    bc = flow.boundaries["west"]
    assert list(bc.times) == [0.0, 1.0, 10.0]
    assert np.allclose(bc.values, [250.3, 250.4, 250.4], atol=1e-12)
    assert flow.boundaries["east"].reference_level == pytest.approx(250.3)
    # the default column is the second one
    case = _case(tmp_path, """
[boundaries]
west = { type = "discharge", file = "forcing/tide.csv" }
""")
    assert list(build_model(case).boundaries["west"].values) == [9.0, 9.0, 9.0]


@pytest.mark.parametrize("content, key, words", [
    (None, "boundaries.west.file", "not found"),
    ("t,eta\n0,1\n1,2\n", "boundaries.west.column", "no column 'eta_m'"),
    ("t,eta_m\n0,1\n0,2\n", "boundaries.west.file", "increase strictly"),
    ("t,eta_m\n0,1\n1,nan\n", "boundaries.west.file", "not a finite number"),
    ("t,eta_m\n0,1\n1,\n", "boundaries.west.file", "not a finite number"),
])
def test_series_file_errors_name_the_key(tmp_path, content, key, words):
    if content is not None:
        (tmp_path / "s.csv").write_text(content)
    case = _case(tmp_path, """
[boundaries]
west = { type = "level", file = "s.csv", column = "eta_m" }
""")
    with pytest.raises(CaseError) as err:
        build_model(case)
    assert err.value.key == key
    assert key in str(err.value) and words in str(err.value)


@pytest.mark.parametrize("extra, key", [
    ('west = { type = "level", level = 1.0, file = "a.csv" }', "boundaries.west"),
    ('west = { type = "wave" }', "boundaries.west"),
    ('west = { type = "wave", level = 1.0, colour = 2 }', "boundaries.west.colour"),
])
def test_bad_boundary_keys(tmp_path, extra, key):
    with pytest.raises(CaseError) as err:
        _case(tmp_path, "[boundaries]\n" + extra + "\n")
    assert err.value.key == key


@pytest.mark.parametrize("segment, key", [
    ('side = "west"\nfrom = 1.0\nto = 0.5\ntype = "wall"', "boundary_segments[0]"),
    ('side = "up"\nfrom = 0.0\nto = 0.5\ntype = "wall"', "boundary_segments[0].side"),
    ('side = "west"\nto = 0.5\ntype = "discharge"\nq = 1.0', "boundary_segments[0].from"),
    ('side = "west"\nfrom = 0.0\nto = 0.5\ntype = "discharge"\nq = -1.0',
     "boundary_segments[0].q"),
])
def test_bad_segments(tmp_path, segment, key):
    with pytest.raises(CaseError) as err:
        _case(tmp_path, "[[boundary_segments]]\n" + segment + "\n")
    assert err.value.key == key


def test_segment_covering_no_cell(tmp_path):
    case = _case(tmp_path, """
[[boundary_segments]]
side = "north"
from = 1.01
to = 1.04
type = "wall"
""")
    with pytest.raises(CaseError) as err:
        build_model(case)
    assert err.value.key == "boundary_segments[0].from"


def test_cli_missing_series_file_exit_code_2_one_error_line(tmp_path):
    path = tmp_path / "case.toml"
    path.write_text(BASE.format(bed=0.0, level=0.3)
                    + '[boundaries]\nwest = { type = "wave", file = "missing.csv" }\n')
    out = tmp_path / "out"
    res = subprocess.run([sys.executable, "-m", "flotsim", "run", str(path), "--out", str(out),
                          "--quiet"], capture_output=True, text=True)
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:")
    assert "boundaries.west.file" in lines[0]
    assert not out.exists()


def test_inline_wave_and_segment_round_trip_through_replace(tmp_path):
    case = _case(tmp_path, """
[boundaries]
west = { type = "wave", level = [[0.0, 250.3], [5.0, 250.35]], still_level = 250.3 }
[[boundary_segments]]
side = "south"
from = 1.0
to = 2.0
type = "discharge"
q = 0.1
""")
    again = case.replace(time={"end": 1.0})
    assert again.spec.boundary_segments[0].from_ == 1.0
    assert again.spec.boundaries.west.still_level == 250.3
    text = loads(case.text).spec
    assert text == case.spec
