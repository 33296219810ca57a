"""The 2D SGN solver: its V-cycle is pyamg's cycle (without the residual norms), the solution
meets the relative tolerance it is given and its error against a tight solve is of that
order, and a hierarchy is renewed by the iteration counts alone."""

from __future__ import annotations

import numpy as np
import pyamg
import scipy.sparse.linalg as spla

from flotsim.grid import Grid
from flotsim.swe.dispersion import DispersionParameters
from flotsim.swe.dispersion.operator import SGNSolver, VCycle
from flotsim.swe.model import ShallowWaterModel, SWEParameters


def _system():
    """The SGN matrix and right-hand side of a hump of water over a 1:20 slope (bed +250 m),
    2,000 cells, after a few steps (the waves running)."""
    grid = Grid(0.0, 8.0, 0.0, 2.5, 0.1)
    x, y = grid.centres()
    bed = 249.0 + np.maximum(0.0, (x - 4.0) / 20.0)
    model = ShallowWaterModel(grid, bed, SWEParameters(dispersion=DispersionParameters()))
    model.set_state(250.0 + 0.05 * np.exp(-((x - 2.0) ** 2 + (y - 1.25) ** 2) / 0.3))
    for _ in range(5):
        model.time_step(model.max_time_step(0.8))
    d = model._dispersion
    return d._matrix.copy(), d._matrix @ d.solution


def test_the_v_cycle_is_pyamgs():
    a, b = _system()
    ml = pyamg.ruge_stuben_solver(a, max_coarse=50)
    assert len(ml.levels) > 2
    ours = VCycle(ml) @ b
    theirs = ml.aspreconditioner(cycle="V") @ b
    assert np.abs(ours - theirs).max() <= 1e-12 * np.abs(theirs).max()


def test_the_solution_meets_its_tolerance_and_its_error_is_of_that_order():
    """Relative residual <= rtol; the error against a solve to 1e-12 within 10 rtol
    (measured: 3.1, 2.1, 2.8 rtol at 1e-4, 1e-5, 1e-6 here; 0.55 to 0.8 rtol on the
    200,000 unknowns of benchmarks/bench_dispersion.py)."""
    a, b = _system()
    exact = spla.spsolve(a.tocsc(), b)
    for rtol in (1e-4, 1e-5, 1e-6):
        solver = SGNSolver(two_d=True, rtol=rtol)
        x = solver.solve(a, b, np.zeros_like(b), None)
        assert np.linalg.norm(b - a @ x) <= rtol * np.linalg.norm(b)
        error = np.linalg.norm(x - exact) / np.linalg.norm(exact)
        assert error < 10.0 * rtol, (rtol, error)
        assert solver.direct_solves == 0


def test_a_hierarchy_is_renewed_by_iteration_counts():
    solver = SGNSolver(two_d=True)
    solver._hierarchy = object()  # stands for a built hierarchy
    kept = []
    for age, its in enumerate([6, 3, 4, 4, 5, 4, 4, 5], start=1):
        solver._age = age
        solver._note(its)
        kept.append(solver._hierarchy is not None)
    # beyond the fewest (3): 0, 1, 1, 2, 1, 1 -> 6 after the 7th solve, 8 after the 8th
    assert kept == [True] * 7 + [False]
    solver._hierarchy, solver._age, solver._excess = object(), 1, 0
    solver._note(SGNSolver.rebuild_iterations + 1)  # one slow solve renews it at once
    assert solver._hierarchy is None
