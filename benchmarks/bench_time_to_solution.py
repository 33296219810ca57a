"""Time to solution of a 2D wet dam break, flotsim against PyClaw (prints figures; not a test).

    python benchmarks/bench_time_to_solution.py [--n 1000] [--end 0.4] [--threads T]
                                                [--no-pyclaw] [--repeats R]
                                                [--schemes ctu split unsplit split+roe]

The problem (issue 12): an ``n x n`` grid over a 100 m square with walls, 10 m of still water
west of x = 50 m and 1 m east of it (a wet-bed dam break), flat frictionless bed, run to
``end`` seconds.  Each run prints its steps, wall time (s, the stepping loop only, after a
warm-up that compiles the kernels) and cell updates per second (cells x steps / wall time).

- flotsim, ``scheme = "ctu"`` (corner transport upwind) and ``"split"`` (alternating x-y /
  y-x sweeps) at their default Courant number 0.9, and ``scheme = "unsplit"`` at its
  default 0.5; minmod, HLLC, or the Riemann solver named after a ``+`` (``split+roe``);
- PyClaw (optional: ``pip install clawpack``, which needs gfortran), the classic
  wave-propagation solver unsplit with transverse corrections (``dimensional_split =
  False``, ``transverse_waves = 2``), Roe solver with entropy fix, MC limiter, Courant
  number 0.9 (``cfl_desired``; ``cfl_max`` 1.0), walls.  Skipped with a message when
  clawpack is not installed.

The water speeds are the same in both codes (same depths, gravity 9.81 m/s^2), so the step
counts compare the Courant numbers the schemes allow.
"""

from __future__ import annotations

import argparse
import contextlib
import statistics
import tempfile
import time

import numpy as np

G = 9.81
H_WEST, H_EAST, DAM_X, SIDE = 10.0, 1.0, 50.0, 100.0


def run_flotsim(n: int, end: float, spec: str) -> tuple[int, float]:
    """Steps and wall time (s) of flotsim to ``end``; ``spec`` is a scheme, or a scheme and a
    Riemann solver joined by ``+``."""
    scheme, _, riemann = spec.partition("+")
    from flotsim.grid import Grid
    from flotsim.swe.model import DEFAULT_CFL, ShallowWaterModel, SWEParameters

    def model():
        grid = Grid(0.0, SIDE, 0.0, SIDE, SIDE / n)
        m = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(limiter="minmod", riemann=riemann or "hllc",
                                            gravity=G, scheme=scheme))
        xx, _ = grid.centres()
        m.set_state(np.where(xx < DAM_X, H_WEST, H_EAST))
        return m

    cfl = DEFAULT_CFL[scheme]
    warm = model()
    for _ in range(2):  # compiles (or loads) the kernels
        warm.time_step(warm.max_time_step(cfl))
    m = model()
    start = time.perf_counter()
    while m.time < end - 1e-12:
        m.time_step(min(m.max_time_step(cfl), end - m.time))
    return m.steps, time.perf_counter() - start


def pyclaw_solver(pyclaw, riemann):
    """PyClaw's 2D solver of the comparisons: unsplit with transverse corrections
    (``transverse_waves = 2``), Roe with entropy fix, MC limiter, Courant number 0.9
    (``cfl_max`` 1.0), walls on every side."""
    solver = pyclaw.ClawSolver2D(riemann.shallow_roe_with_efix_2D)
    solver.limiters = pyclaw.limiters.tvd.MC
    solver.dimensional_split = False
    solver.transverse_waves = 2
    solver.cfl_desired = 0.9
    solver.cfl_max = 1.0
    solver.bc_lower = [pyclaw.BC.wall, pyclaw.BC.wall]
    solver.bc_upper = [pyclaw.BC.wall, pyclaw.BC.wall]
    return solver


def pyclaw_controller(pyclaw, state, domain, solver, end: float, keep_copy: bool):
    """A quiet PyClaw controller that runs ``solver`` on ``state`` to ``end`` in one output
    interval, writing no files (``keep_copy``: keep the final frame in memory)."""
    claw = pyclaw.Controller()
    claw.tfinal = end
    claw.solution = pyclaw.Solution(state, domain)
    claw.solver = solver
    claw.output_format = None
    claw.keep_copy = keep_copy
    claw.num_output_times = 1
    claw.verbosity = 0
    return claw


def run_pyclaw(n: int, end: float) -> tuple[int, float] | str:
    """Steps and wall time (s) of PyClaw to ``end``, or why it was skipped."""
    try:
        # PyClaw writes pyclaw.log into the working folder when imported and when it runs
        with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
            from clawpack import pyclaw, riemann
    except ImportError:
        return ("PyClaw skipped: clawpack is not installed (pip install clawpack; it builds "
                "its Fortran solvers with gfortran)")

    def controller():
        solver = pyclaw_solver(pyclaw, riemann)
        x = pyclaw.Dimension(0.0, SIDE, n, name="x")
        y = pyclaw.Dimension(0.0, SIDE, n, name="y")
        domain = pyclaw.Domain([x, y])
        state = pyclaw.State(domain, 3)
        state.problem_data["grav"] = G
        xc, _ = state.p_centers
        state.q[0] = np.where(xc < DAM_X, H_WEST, H_EAST)
        state.q[1] = 0.0
        state.q[2] = 0.0
        return pyclaw_controller(pyclaw, state, domain, solver, end, keep_copy=False)

    claw = controller()
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
        start = time.perf_counter()
        claw.run()
        wall = time.perf_counter() - start
    return int(claw.solver.status["numsteps"]), wall


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=1000)
    parser.add_argument("--end", type=float, default=0.4)
    parser.add_argument("--threads", type=int, default=None, help="numba threads of flotsim")
    parser.add_argument("--no-pyclaw", action="store_true")
    parser.add_argument("--schemes", nargs="+", default=["ctu", "split", "unsplit"])
    parser.add_argument("--repeats", type=int, default=1,
                        help="rounds of every run in turn (default 1); with more, the "
                             "ratios of each round and their medians")
    args = parser.parse_args()
    if args.threads:
        from numba import set_num_threads

        set_num_threads(args.threads)
    from numba import get_num_threads

    cells = args.n * args.n
    print(f"wet dam break {H_WEST:g} m | {H_EAST:g} m, {args.n} x {args.n} cells, "
          f"t = {args.end:g} s")
    from flotsim.benchmark import machine_description

    print(f"machine: {machine_description()}")
    print(f"{'run':<42} {'steps':>6} {'wall s':>8} {'M cell updates/s':>17}")
    ratios: dict[str, list[float]] = {scheme: [] for scheme in args.schemes}
    for _ in range(max(1, args.repeats)):
        results = {}
        for scheme in args.schemes:
            steps, wall = run_flotsim(args.n, args.end, scheme)
            results[scheme] = wall
            label = f"flotsim {scheme} ({get_num_threads()} threads)"
            print(f"{label:<42} {steps:6d} {wall:8.2f} {cells * steps / wall / 1e6:17.1f}")
        if args.no_pyclaw:
            continue
        claw = run_pyclaw(args.n, args.end)
        if isinstance(claw, str):
            print(claw)
            return
        steps, wall = claw
        print(f"{'PyClaw unsplit, transverse, Roe, MC (cfl 0.9)':<42} {steps:6d} {wall:8.2f} "
              f"{cells * steps / wall / 1e6:17.1f}")
        for scheme, t in results.items():
            ratios[scheme].append(wall / t)
            print(f"time to solution, PyClaw / flotsim {scheme}: {wall / t:.1f}x")
    if args.repeats > 1 and not args.no_pyclaw:
        # the machine's speed drifts between runs; the ratio of runs made one after the
        # other, round by round, is steadier than a ratio of medians taken minutes apart
        for scheme, r in ratios.items():
            print(f"PyClaw / flotsim {scheme}, round by round: "
                  f"{', '.join(f'{x:.1f}x' for x in r)}; median {statistics.median(r):.1f}x")


if __name__ == "__main__":
    main()
