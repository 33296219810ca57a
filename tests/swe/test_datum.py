"""Absolute levels against the model's internal datum (its lowest bed).

The model stores levels relative to its lowest bed.  Every place where an absolute level goes
in or comes out is checked here with beds far from zero: a river at +250 m and a harbour at
-30 m (and the issue's lake at level 0 over a bed at -0.1 m).
"""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.case.load import loads
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel
from flotsim.swe.structures import Structure
from flotsim.validation.core import run_to

G = 9.81
#: (bed, still level) pairs: the issue's lake, a river reach, a harbour
LAKES = [(-0.1, 0.0), (250.0, 251.5), (-30.0, 0.0)]


def _constant(kind: str, value: float) -> Boundary:
    return Boundary(kind, np.zeros(1), np.array([value]))


@pytest.mark.parametrize("bed, level", LAKES)
@pytest.mark.parametrize("kind", ["level", "wave"])
def test_lake_with_a_prescribed_level_side_stays_at_rest(bed, level, kind):
    grid = Grid(0.0, 2.0, 0.0, 1.0, 0.05)
    flow = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), bed),
                             boundaries={"west": _constant(kind, level)})
    flow.set_state(level)
    v0 = flow.volume
    run_to(flow, 5.0, 0.5)
    assert flow.steps > 50
    assert abs(flow.volume - v0) <= 1e-12 * v0
    assert np.max(np.abs(flow.level - level)) <= 1e-12 * max(1.0, abs(level))
    assert np.max(np.abs(flow.u)) <= 1e-12 and np.max(np.abs(flow.v)) <= 1e-12


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_level_side_raises_the_lake_to_the_prescribed_absolute_level(bed):
    """A level 0.2 m above the lake sends a bore into it that holds that level behind it."""
    grid = Grid(0.0, 20.0, 0.0, 1.0, 0.5, one_dimensional=True)
    flow = ShallowWaterModel(grid, np.full((1, grid.nx), bed),
                             boundaries={"west": _constant("level", bed + 1.2)})
    flow.set_state(bed + 1.0)
    run_to(flow, 3.0, 0.8)
    behind = flow.grid.x < 5.0  # the bore front is near x = 10 m at t = 3 s
    assert np.max(np.abs(flow.level[0, behind] - (bed + 1.2))) < 0.02
    assert np.max(np.abs(flow.level[0, flow.grid.x > 15.0] - (bed + 1.0))) < 1e-12
    # volume that came in equals the volume gained
    assert abs(flow.volume - 20.0 * 1.0 + flow.boundary_outflow) < 1e-10 * 20.0


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_level_hydrograph_and_initial_level_profile_are_absolute(bed):
    """A case file with a level hydrograph, a level_profile and a gauge, far from zero."""
    text = f"""
name = "datum"
[time]
end = 4.0
gauge_interval = 1.0
[grid]
x = [0.0, 10.0]
cell_size = 0.25
[bed]
profile = [[0.0, {bed}], [10.0, {bed + 0.5}]]
[[initial]]
level_profile = [[0.0, {bed + 1.0}], [10.0, {bed + 1.0}]]
[boundaries]
west = {{ type = "level", level = [[0.0, {bed + 1.0}], [100.0, {bed + 1.0}]] }}
[[gauges]]
name = "G"
x = 5.0
"""
    from flotsim.api import build_model

    case = loads(text)
    flow = build_model(case)
    assert np.allclose(flow.level, bed + 1.0, rtol=0, atol=1e-12)
    assert np.allclose(flow.depth, bed + 1.0 - flow.bed, rtol=0, atol=1e-12)
    run_to(flow, 4.0, 0.8)
    assert np.max(np.abs(flow.level - (bed + 1.0))) <= 1e-11
    assert np.max(np.abs(flow.u)) <= 1e-11


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_gauge_level_column_is_absolute(tmp_path, bed):
    import flotsim

    text = f"""
name = "datum-gauge"
[time]
end = 0.5
gauge_interval = 0.25
[grid]
x = [0.0, 4.0]
y = [0.0, 2.0]
cell_size = 0.5
[bed]
elevation = {bed}
[[initial]]
level = {bed + 0.8}
[boundaries]
west = {{ type = "level", level = {bed + 0.8} }}
[[gauges]]
name = "G"
x = 1.0
y = 1.0
[output]
fields = false
plots = false
"""
    res = flotsim.run(loads(text), out=tmp_path / "run", overwrite=True)
    gauges = res.gauges
    assert np.allclose(gauges["level"], bed + 0.8, rtol=0, atol=1e-12)
    assert np.allclose(gauges["depth"], 0.8, rtol=0, atol=1e-12)
    assert np.max(np.abs(gauges["u"])) <= 1e-12


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_hydrostatic_force_on_a_structure_far_from_zero(bed):
    """Lake of depth d: force rho g d^2 / 2 per metre on each face of a square structure."""
    grid = Grid(0.0, 4.0, 0.0, 4.0, 0.1)
    block = Structure("block", np.array([[1.5, 1.5], [2.5, 1.5], [2.5, 2.5], [1.5, 2.5]]))
    flow = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), bed),
                             boundaries={"west": _constant("level", bed + 0.5)},
                             structures=[block])
    flow.set_state(bed + 0.5)
    flow.update_diagnostics()
    # the net force is 0; the force on the west face alone is rho g d^2 / 2 * 1 m
    west = flow._ws.wall_x.ravel()[flow._faces.x_faces[0]]
    push = 1000.0 * grid.dy * west[west > 0].sum()
    assert abs(push - 1000.0 * G * 0.5**2 / 2 * 1.0) <= 1e-12 * push
    assert np.max(np.abs(flow.structure_forces())) <= 1e-9


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_bed_and_level_files_far_from_zero_stay_at_rest(tmp_path, bed):
    """A raster bed (a hill that emerges) and a raster initial level, with a level side."""
    from flotsim.api import build_model
    from flotsim.io.gis import write_grid_values as write_esri_ascii

    x = np.arange(0.1, 4.0, 0.2)
    y = np.arange(0.1, 2.0, 0.2)
    xx, yy = np.meshgrid(x, y)
    write_esri_ascii(tmp_path / "bed.asc", x, y, bed + 0.6 * np.exp(-((xx - 2) ** 2)))
    write_esri_ascii(tmp_path / "eta.asc", x, y, np.full(xx.shape, bed + 0.4))
    (tmp_path / "case.toml").write_text(f"""
[time]
end = 2.0
[grid]
x = [0.0, 4.0]
y = [0.0, 2.0]
cell_size = 0.2
[bed]
file = "bed.asc"
[[initial]]
level_file = "eta.asc"
[boundaries]
west = {{ type = "level", level = {bed + 0.4} }}
east = {{ type = "wave", level = {bed + 0.4} }}
""")
    from flotsim.case.load import load_case

    flow = build_model(load_case(tmp_path / "case.toml"))
    wet = flow.depth > 0
    assert wet.any() and not wet.all()  # the hill top is dry
    assert np.allclose(flow.level[wet], bed + 0.4, rtol=0, atol=1e-12)
    run_to(flow, 2.0, 0.5)
    assert np.max(np.abs(flow.level[wet] - (bed + 0.4))) <= 1e-11
    assert np.max(np.abs(flow.u)) <= 1e-11 and np.max(np.abs(flow.v)) <= 1e-11
