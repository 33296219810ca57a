"""The work-precision benchmark (``benchmarks/work_precision.py``, issue 28): its Pareto front
and equal-error interpolation on synthetic points, and its two problems on coarse grids with
the default scheme (the error falls as the cells shrink)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from flotsim.validation.core import default_data_dir

BENCHMARKS = Path(__file__).resolve().parents[2] / "benchmarks"


@pytest.fixture(scope="module")
def wp():
    sys.path.insert(0, str(BENCHMARKS))
    try:
        import work_precision
    finally:
        sys.path.remove(str(BENCHMARKS))
    return work_precision


def test_pareto_front_keeps_only_undominated_points(wp):
    # (wall, error): 1 is beaten by 0 (slower, same error), 3 by 2, 5 by 4 (equal wall)
    points = [(1.0, 0.5), (2.0, 0.5), (2.0, 0.2), (3.0, 0.3), (4.0, 0.1), (4.0, 0.15),
              (0.5, 0.9)]
    assert wp.pareto_front(points) == [6, 0, 2, 4]
    assert wp.pareto_front([]) == []


def test_wall_at_error_interpolates_in_log_log_and_ignores_dominated_points(wp):
    # error = wall^-1/2 through (1, 1) and (100, 0.1); a dominated point in between
    curve = [(1.0, 1.0), (50.0, 1.2), (100.0, 0.1)]
    assert wp.wall_at_error(curve, math.sqrt(0.1)) == pytest.approx(10.0)
    assert math.isnan(wp.wall_at_error(curve, 0.05))  # finer than the curve reaches
    # PyClaw 4x slower than flotsim at every error: speed-up 4 at each interpolated point
    flot = [(1.0, 1.0), (10.0, 0.3), (100.0, 0.1)]
    claw = [(4.0 * w, e) for w, e in flot]
    assert wp.speedup(flot, claw) == pytest.approx([4.0] * 6)


def test_stoker_initial_depth_is_the_cell_average(wp):
    # on 4 m cells with the dam at 30 deg the volume behind the dam is exact to the sampling
    x = -wp.STOKER_HALF + (np.arange(30) + 0.5) * 4.0
    xx, yy = np.meshgrid(x, x)
    h = wp.stoker_depth(xx, yy, 4.0, 30.0)
    assert h.min() == wp.H_SHALLOW and h.max() == wp.H_DEEP
    partial = (h > wp.H_SHALLOW) & (h < wp.H_DEEP)
    assert partial.sum() > 20  # cells the dam line cuts
    # the box is centred on the dam line: half its area is deep
    mean = (wp.H_DEEP + wp.H_SHALLOW) / 2
    assert h.mean() == pytest.approx(mean, rel=1e-3)


def _errors(wp, problem, angle=0.0):
    out = []
    for cell in (4.0, 2.0):
        m, steps, wall, _ = wp.run_flotsim(problem, cell, "unsplit", "hllc", 0.5, "minmod",
                                           angle, 1)
        assert steps > 0 and wall > 0.0
        x, y = wp.grid_centres(problem, cell)
        if problem == "radial":
            out.append(wp.radial_errors(x, y, m.level))
        else:
            xx, yy = np.meshgrid(x, y)
            out.append(wp.stoker_error(xx, yy, m.depth, angle))
    return out


def test_default_scheme_converges_on_the_rotated_stoker_problem(wp):
    coarse, fine = _errors(wp, "stoker", 30.0)
    assert fine < 0.7 * coarse


def test_default_scheme_converges_on_the_radial_problem(wp):
    data = default_data_dir()
    path = data / "radial_dam_break_reference" / "wet_t2.csv" if data else None
    if path is None or not path.is_file():
        pytest.skip(f"radial dam-break reference not found at {path}")
    coarse, fine = _errors(wp, "radial")
    for measure in ("axis", "diagonal"):
        assert fine[measure] < 0.7 * coarse[measure], measure
