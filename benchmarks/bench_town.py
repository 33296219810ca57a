"""Real-terrain speed without data: a generated town on a slope hit by a bore (prints figures;
not a test).

    python benchmarks/bench_town.py [--cell 0.5] [--steps 40] [--repeats 3] [--scheme unsplit]
                                    [--angle 30]

A 400 m x 300 m coast (issue 12, item 3): the bed rises 1:100 from -1 m at the west side to
3 m at the east side, the sea stands at 0 m, and a 3 m bore (level 3 m for x < 60 m) runs up
into a town of 20 m x 12 m blocks with 10 m streets between x = 150 and 330 m, the grid of
streets turned by ``--angle`` degrees (so the flow runs diagonally to the cells in part of
the town).  The blocks are structures (solid cells with their own faces), so the run has
what real cases have: wet/dry fronts over dry land, faces at walls, skipped dry cells.

After a warm-up (compilation and the bore's first 20 steps) it times ``--repeats`` batches of
``--steps`` steps and prints the median cell updates per second, then the same for the
fully wet dam break of ``flotsim bench`` on a grid of the same number of cells, and the
ratio (issue 12 asks real cases for at least 80 % of the fully wet figure).
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from dataclasses import replace

import numpy as np
from numba import get_num_threads

from flotsim.benchmark import dam_break_model
from flotsim.grid import Grid
from flotsim.swe.model import DEFAULT_CFL, ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure


def _rotated(x0: float, y0: float, x1: float, y1: float, angle: float,
             centre: tuple[float, float]) -> np.ndarray:
    """The corners (m) of the rectangle ``x0..x1 x y0..y1`` turned by ``angle`` degrees
    (counter-clockwise) about ``centre``, shape (4, 2), in the order and with the rounding of
    ``shapely.affinity.rotate(shapely.geometry.box(x0, y0, x1, y1), angle, origin=centre)``
    (so the town is the same without shapely)."""
    r = angle * math.pi / 180.0
    c, s = math.cos(r), math.sin(r)
    c = 0.0 if abs(c) < 2.5e-16 else c
    s = 0.0 if abs(s) < 2.5e-16 else s
    cx, cy = centre
    x = np.array([x1, x1, x0, x0])
    y = np.array([y0, y1, y1, y0])
    xoff = cx - cx * c + cy * s
    yoff = cy - cx * s - cy * c
    return np.stack([c * x + -s * y + xoff, s * x + c * y + yoff]).T


def town_blocks(angle: float) -> list[Structure]:
    """The town's blocks: 20 m x 12 m with 10 m streets, turned by ``angle`` degrees about
    the town's centre, kept where they lie inside x = 150..330 m, y = 20..280 m."""
    blocks = []
    centre = (240.0, 150.0)
    for x in np.arange(60.0, 420.0, 30.0):
        for y in np.arange(-60.0, 360.0, 22.0):
            b = _rotated(float(x), float(y), float(x) + 20.0, float(y) + 12.0, angle, centre)
            # a convex area contains the rectangle if it contains its corners
            if (b[:, 0].min() >= 150.0 and b[:, 0].max() <= 330.0 and b[:, 1].min() >= 20.0
                    and b[:, 1].max() <= 280.0):
                blocks.append(Structure(f"block{len(blocks)}", b))
    return blocks


def town_model(cell: float, angle: float, scheme: str) -> ShallowWaterModel:
    """The town model at its initial state (bore at rest, the sea at 0 m)."""
    grid = Grid(0.0, 400.0, 0.0, 300.0, cell)
    xx, _ = grid.centres()
    bed = -1.0 + 0.01 * xx
    model = ShallowWaterModel(grid, bed, SWEParameters(manning=0.02, scheme=scheme),
                              structures=town_blocks(angle))
    model.set_state(np.where(xx < 60.0, 3.0, 0.0))
    return model


def timed(model, cfl: float, steps: int, repeats: int) -> float:
    """Median cell updates per second over ``repeats`` batches of ``steps`` steps."""
    for _ in range(20):
        model.time_step(model.max_time_step(cfl))
    per_step = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            model.time_step(model.max_time_step(cfl))
        per_step.append((time.perf_counter() - t0) / steps)
    return model.grid.cells / statistics.median(per_step)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cell", type=float, default=0.5)
    parser.add_argument("--steps", type=int, default=40)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--scheme", default="unsplit")
    parser.add_argument("--angle", type=float, default=30.0)
    args = parser.parse_args()
    cfl = DEFAULT_CFL[args.scheme]
    town = town_model(args.cell, args.angle, args.scheme)
    n_blocks = len(town.structures)
    rate = timed(town, cfl, args.steps, args.repeats)
    wet_fraction = float((town.depth > town.parameters.dry_depth).mean())
    print(f"town: {town.grid.nx} x {town.grid.ny} = {town.grid.cells:,} cells, {n_blocks} "
          f"blocks, scheme {args.scheme}, cfl {cfl}, {get_num_threads()} threads")
    print(f"  after {town.steps} steps (t = {town.time:.1f} s): {100 * wet_fraction:.0f} % "
          f"of the cells wet; {rate / 1e6:.1f} M cell updates/s (median)")
    n = int(round(town.grid.cells ** 0.5))
    wet = dam_break_model(n, downstream=0.5)
    if args.scheme != wet.parameters.scheme:  # the same scheme as the town
        wet = ShallowWaterModel(wet.grid, wet.bed, replace(wet.parameters, scheme=args.scheme))
        xx, _ = wet.grid.centres()
        wet.set_state(np.where(xx < 50.0, 1.0, 0.5))
    wet_rate = timed(wet, cfl, args.steps, args.repeats)
    print(f"fully wet dam break, {n} x {n} cells: {wet_rate / 1e6:.1f} M cell updates/s")
    print(f"town / fully wet: {100 * rate / wet_rate:.0f} %")


if __name__ == "__main__":
    main()
