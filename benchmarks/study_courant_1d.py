"""How the Courant number moves the MUSCL-Hancock step's error in 1D (prints figures; not a test).

Issue 12 asks for a 2D step that is as accurate at a Courant number of 0.9 as PyClaw's. In
2D the circular dam break of ``bench_isotropy.py`` loses accuracy from 0.5 to 0.9 with the
MC limiter; this study asks whether the 1D step does too, so that the loss is the
predictor's and not the 2D coupling's.

The problem: a wet dam break on a flat frictionless bed, 10 m of water left of x = 100 m and
1 m right of it, 200 m long, open ends (the waves do not reach them), run to t = 4 s, with
each of flotsim's ``--riemann`` solvers (HLL and Roe by default).  For each cell size,
limiter and Courant number it prints the L1 depth error (m) against Stoker's exact solution
(:func:`flotsim.analytic.dambreak.stoker`) and the steps.

With clawpack installed (optional, as in ``bench_time_to_solution.py``) it also runs PyClaw's
1D wave-propagation step on the same problem (Roe solver with entropy fix, the same
limiters applied to the waves, ``cfl_desired`` the Courant number, extrapolated ends): a
Lax-Wendroff-type step with limited waves, for comparison with MUSCL-Hancock.

    python benchmarks/study_courant_1d.py [--dx 1.0 0.5] [--cfl 0.5 0.9 1.0]
                                          [--limiter minmod mc superbee] [--no-pyclaw]
"""

from __future__ import annotations

import argparse
import contextlib
import tempfile

import numpy as np
from bench_time_to_solution import pyclaw_controller

from flotsim.analytic.dambreak import stoker
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

G = 9.81
LENGTH, DAM_X, END = 200.0, 100.0, 4.0
H_LEFT, H_RIGHT = 10.0, 1.0


def l1_error(dx: float, cfl: float, limiter: str, riemann: str = "hll") -> tuple[float, int]:
    """L1 depth error (m) against Stoker at ``END`` and the number of steps."""
    grid = Grid(0.0, LENGTH, 0.0, dx, dx, one_dimensional=True)
    sides = {"west": Boundary(type="open"), "east": Boundary(type="open")}
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(limiter=limiter, riemann=riemann, gravity=G),
                              boundaries=sides)
    xx, _ = grid.centres()
    model.set_state(np.where(xx < DAM_X, H_LEFT, H_RIGHT))
    while model.time < END - 1e-12:
        model.time_step(min(model.max_time_step(cfl), END - model.time))
    exact, _ = stoker(xx[0], END, h_left=H_LEFT, h_right=H_RIGHT, x0=DAM_X, g=G)
    return float(np.mean(np.abs(model.depth[0] - exact))), model.steps


def pyclaw_l1_error(dx: float, cfl: float, limiter: str) -> tuple[float, int] | None:
    """:func:`l1_error` of PyClaw's 1D step, or None without clawpack (or that limiter)."""
    try:
        # PyClaw writes pyclaw.log into the working folder when imported and when it runs
        with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
            from clawpack import pyclaw, riemann
    except ImportError:
        return None
    limiters = {"minmod": pyclaw.limiters.tvd.minmod, "mc": pyclaw.limiters.tvd.MC,
                "superbee": pyclaw.limiters.tvd.superbee, "vanleer": pyclaw.limiters.tvd.vanleer}
    if limiter not in limiters:
        return None
    solver = pyclaw.ClawSolver1D(riemann.shallow_roe_with_efix_1D)
    solver.limiters = limiters[limiter]
    solver.cfl_desired = cfl
    solver.cfl_max = max(1.0, 1.05 * cfl)
    solver.bc_lower[0] = pyclaw.BC.extrap
    solver.bc_upper[0] = pyclaw.BC.extrap
    x = pyclaw.Dimension(0.0, LENGTH, int(round(LENGTH / dx)), name="x")
    domain = pyclaw.Domain([x])
    state = pyclaw.State(domain, 2)
    state.problem_data["grav"] = G
    xc = state.grid.x.centers
    state.q[0] = np.where(xc < DAM_X, H_LEFT, H_RIGHT)
    state.q[1] = 0.0
    claw = pyclaw_controller(pyclaw, state, domain, solver, END, keep_copy=True)
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
        claw.run()
    exact, _ = stoker(xc, END, h_left=H_LEFT, h_right=H_RIGHT, x0=DAM_X, g=G)
    depth = claw.frames[-1].state.q[0]
    return float(np.mean(np.abs(depth - exact))), int(solver.status["numsteps"])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[1.0, 0.5])
    parser.add_argument("--cfl", type=float, nargs="+", default=[0.5, 0.9, 1.0])
    parser.add_argument("--limiter", nargs="+", default=["minmod", "mc"])
    parser.add_argument("--riemann", nargs="+", default=["hll", "roe"],
                        help="flotsim's Riemann solvers (hll, hllc, roe)")
    parser.add_argument("--no-pyclaw", action="store_true")
    a = parser.parse_args()
    print(f"1D wet dam break {H_LEFT:g} | {H_RIGHT:g} m, t = {END:g} s, HLL: L1 depth error (m)")
    print(f"{'code':>12} {'dx':>6} {'limiter':>9} "
          + " ".join(f"{'cfl ' + str(c):>18}" for c in a.cfl))
    runs = [(f"flotsim {r}", lambda dx, c, lim, r=r: l1_error(dx, c, lim, r))
            for r in a.riemann]
    runs += [] if a.no_pyclaw else [("PyClaw", pyclaw_l1_error)]
    for dx in a.dx:
        for limiter in a.limiter:
            for code, run in runs:
                cells = []
                for cfl in a.cfl:
                    out = run(dx, cfl, limiter)
                    cells.append("-" if out is None else f"{out[0]:.3e} ({out[1]:4d})")
                if any(c != "-" for c in cells):
                    print(f"{code:>12} {dx:6.2f} {limiter:>9} "
                          + " ".join(f"{c:>18}" for c in cells))


if __name__ == "__main__":
    main()
