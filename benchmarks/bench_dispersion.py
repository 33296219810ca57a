"""Cost of the SGN dispersive correction against the hydrostatic step (prints figures).

    python benchmarks/bench_dispersion.py [CELLS ...] [--steps N] [--amg sa|rs] [--rtol R]

For each size (default 1e5 and 1e6 cells) a 2D basin twice as long as wide, 1 m deep
offshore, on a 1:50 slope rising to the east (bed at +250 m; at 1e6 cells its last 15 % are
dry) with a Gaussian hump of water (0.1 m, 4 m wide at 1e5 cells, scaled with the grid) is
stepped with ``dispersion = "none"`` and with ``"sgn"`` from the same state, each for ``N``
steps after one warm-up step (compilation, the first hierarchy).  Printed per step (means,
and in brackets the fastest step): the
hydrostatic step, the SGN step, the correction's assembly (flags, matrix, right-hand side,
update) and its solve (with the solve's share of the SGN step), the BiCGSTAB iterations per
solve and the multigrid hierarchies built, and the ratio SGN step / hydrostatic step.  Then
the floor of the solve: one product with the matrix, one V-cycle of the preconditioner, one
hierarchy build, each against the fastest hydrostatic step (each the best of a few runs).

Run it on a quiet machine: the compiled kernels run in threads (``NUMBA_NUM_THREADS``) that a
busy machine slows far more than the solver's one thread.  On a shared machine,
``NUMBA_NUM_THREADS=1 ... --clock cpu`` times everything in one thread by the process's CPU
time, which other processes' load does not stretch: the cost of the work on one core.
"""

from __future__ import annotations

import argparse
import time
import types

import numpy as np

import flotsim.swe.dispersion.step as sgn_step
from flotsim.grid import Grid
from flotsim.swe.dispersion import DispersionParameters
from flotsim.swe.dispersion.operator import SGNSolver, VCycle, _one_blas_thread
from flotsim.swe.model import ShallowWaterModel, SWEParameters

#: the clock of the timings (``--clock``): wall time, or the process's CPU time
CLOCK = time.perf_counter


def basin(cells: int, dispersion: DispersionParameters | None) -> ShallowWaterModel:
    """The benchmark's basin of about ``cells`` cells."""
    ny = int(round(np.sqrt(cells / 2.0)))
    dx = 0.1  # 10 cm cells: 1e5 cells on 44.8 m x 22.4 m
    grid = Grid(0.0, 2 * ny * dx, 0.0, ny * dx, dx)
    x, y = grid.centres()
    length = grid.x1
    bed = 250.0 - 1.0 + np.maximum(0.0, (x - 0.5 * length) / 50.0)
    model = ShallowWaterModel(grid, bed, SWEParameters(scheme="split", dispersion=dispersion))
    width = 4.0 * grid.y1 / 22.4
    model.set_state(250.0 + 0.1 * np.exp(-((x - 0.3 * length) ** 2 + (y - 0.5 * grid.y1) ** 2)
                                         / width**2))
    return model


def best_of(func, runs: int = 5) -> float:
    """The shortest of ``runs`` calls of ``func()`` (s)."""
    out = np.inf
    for _ in range(runs):
        t = CLOCK()
        func()
        out = min(out, CLOCK() - t)
    return out


def floor(sgn: ShallowWaterModel, t_hydro: float) -> None:
    """One matrix product, one V-cycle, one hierarchy build of the last system, printed
    against the hydrostatic step ``t_hydro`` (s)."""
    d = sgn._dispersion
    s = d.solver
    a, b = d._matrix, d._matrix @ d.solution
    with _one_blas_thread():
        t_mv = best_of(lambda: a @ b, 10)
        t_build = best_of(lambda: s._build(a), 2)
        m = VCycle(s._hierarchy)
        t_v = best_of(lambda: m @ b, 10)
    ml = s._hierarchy
    print(f"    floor: one product with the matrix {1e3 * t_mv:.2f} ms "
          f"({t_mv / t_hydro:.2f} hydrostatic steps), one V-cycle {1e3 * t_v:.2f} ms "
          f"({t_v / t_hydro:.2f}), one hierarchy build {1e3 * t_build:.0f} ms "
          f"({t_build / t_hydro:.1f}); {len(ml.levels)} levels, operator complexity "
          f"{ml.operator_complexity():.2f}; {a.shape[0]:,d} unknowns, "
          f"{int(np.count_nonzero(d.active)):,d} active cells")


def steps_of(model: ShallowWaterModel, dt: float, steps: int) -> np.ndarray:
    """Wall time (s) of each of ``steps`` steps of ``dt``."""
    out = np.empty(steps)
    for n in range(steps):
        t = CLOCK()
        model.time_step(dt)
        out[n] = CLOCK() - t
    return out


def measure(cells: int, steps: int, parameters: DispersionParameters) -> None:
    """Print the figures of one size (see the module docstring): means over the steps, and
    in brackets the fastest step (on a shared machine, the nearer to a quiet one's)."""
    hydro = basin(cells, None)
    sgn = basin(cells, parameters)
    dt = 0.5 * hydro.max_time_step(0.9)
    for m in (hydro, sgn):
        m.time_step(dt)  # compile, first hierarchy
    d = sgn._dispersion
    d.seconds = {"assemble": 0.0, "solve": 0.0}
    s = d.solver
    its0, builds0, solves0 = s.iterations, s.builds, s.solves
    t_hydro = steps_of(hydro, dt, steps)
    t_sgn = steps_of(sgn, dt, steps)
    solves = max(s.solves - solves0, 1)
    t_solve = d.seconds["solve"] / steps
    h, g = t_hydro.mean(), t_sgn.mean()
    print(f"{hydro.grid.cells:>9,d} cells: hydrostatic {1e3 * h:.2f} ({1e3 * t_hydro.min():.2f})"
          f" ms/step; SGN step {1e3 * g:.2f} ({1e3 * t_sgn.min():.2f}) ms: assembly "
          f"{1e3 * d.seconds['assemble'] / steps:.2f} ms, solve {1e3 * t_solve:.2f} ms = "
          f"{t_solve / g:.0%} of the step, {(s.iterations - its0) / solves:.1f} BiCGSTAB "
          f"iterations a solve, {s.builds - builds0} hierarchies in {steps} steps; ratio "
          f"{g / h:.2f} ({t_sgn.min() / t_hydro.min():.2f})")
    floor(sgn, t_hydro.min())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("cells", nargs="*", type=float, default=[1e5, 1e6])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--amg", choices=("sa", "rs"), default=None,
                    help="multigrid of the preconditioner (default: the solver's)")
    ap.add_argument("--rtol", type=float, default=None,
                    help="relative residual of the solves (default: DispersionParameters')")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall time, or the process's CPU time (with NUMBA_NUM_THREADS=1)")
    args = ap.parse_args()
    if args.clock == "cpu":
        global CLOCK
        CLOCK = time.process_time
        sgn_step.time = types.SimpleNamespace(perf_counter=time.process_time)
    if args.amg:
        SGNSolver.amg = args.amg
    parameters = DispersionParameters() if args.rtol is None else DispersionParameters(
        rtol=args.rtol)
    for cells in args.cells:
        measure(int(cells), args.steps, parameters)


if __name__ == "__main__":
    main()
