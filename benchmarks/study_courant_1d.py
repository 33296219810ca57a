"""How the Courant number moves the MUSCL-Hancock step's error in 1D (prints figures; not a test).

Issue 12 asks for a 2D step that is as accurate at a Courant number of 0.9 as PyClaw's. In
2D the circular dam break of ``bench_isotropy.py`` loses accuracy from 0.5 to 0.9 with the
MC limiter; this study asks whether the 1D step does too, so that the loss is the
predictor's and not the 2D coupling's.

The problem: a wet dam break on a flat frictionless bed, 10 m of water left of x = 100 m and
1 m right of it, 200 m long, open ends (the waves do not reach them), run to t = 4 s, HLL
fluxes.  For each cell size, limiter and Courant number it prints the L1 depth error (m)
against Stoker's exact solution (:func:`flotsim.analytic.dambreak.stoker`) and the steps.

    python benchmarks/study_courant_1d.py [--dx 1.0 0.5] [--cfl 0.5 0.9 1.0]
                                          [--limiter minmod mc superbee]
"""

from __future__ import annotations

import argparse

import numpy as np

from flotsim.analytic.dambreak import stoker
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

G = 9.81
LENGTH, DAM_X, END = 200.0, 100.0, 4.0
H_LEFT, H_RIGHT = 10.0, 1.0


def l1_error(dx: float, cfl: float, limiter: str) -> tuple[float, int]:
    """L1 depth error (m) against Stoker at ``END`` and the number of steps."""
    grid = Grid(0.0, LENGTH, 0.0, dx, dx, one_dimensional=True)
    sides = {"west": Boundary(type="open"), "east": Boundary(type="open")}
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(limiter=limiter, riemann="hll", gravity=G),
                              boundaries=sides)
    xx, _ = grid.centres()
    model.set_state(np.where(xx < DAM_X, H_LEFT, H_RIGHT))
    while model.time < END - 1e-12:
        model.time_step(min(model.max_time_step(cfl), END - model.time))
    exact, _ = stoker(xx[0], END, h_left=H_LEFT, h_right=H_RIGHT, x0=DAM_X, g=G)
    return float(np.mean(np.abs(model.depth[0] - exact))), model.steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--dx", type=float, nargs="+", default=[1.0, 0.5])
    parser.add_argument("--cfl", type=float, nargs="+", default=[0.5, 0.9, 1.0])
    parser.add_argument("--limiter", nargs="+", default=["minmod", "mc"])
    a = parser.parse_args()
    print(f"1D wet dam break {H_LEFT:g} | {H_RIGHT:g} m, t = {END:g} s, HLL: L1 depth error (m)")
    print(f"{'dx':>6} {'limiter':>9} " + " ".join(f"{'cfl ' + str(c):>18}" for c in a.cfl))
    for dx in a.dx:
        for limiter in a.limiter:
            cells = []
            for cfl in a.cfl:
                err, steps = l1_error(dx, cfl, limiter)
                cells.append(f"{err:.3e} ({steps:4d})")
            print(f"{dx:6.2f} {limiter:>9} " + " ".join(f"{c:>18}" for c in cells))


if __name__ == "__main__":
    main()
