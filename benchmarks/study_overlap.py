"""Can a block of the grid with an overlap reproduce the serial flow bitwise? (prints figures)

    python benchmarks/study_overlap.py [--scheme unsplit|split|ctu] [--overlap W] [--dry-west]
                                       [--steps 200]

A study for issue 27 (MPI), in one process, with no MPI: the design it tests keeps the
decomposition outside the kernels.  A 160 x 120 grid of 1 m cells over a bumpy bed at
+250 m (a dam break west of x = 70 m, Manning n 0.02, an open east side) is stepped as one
model, the serial run.  Beside it, four block models, 2 x 2 (columns 0-79 and 80-159, rows
0-59 and 60-119), each over its block widened by ``W`` cells (the overlap) on its inner
sides, whose inner sides are open.  Every step all take the serial run's time step; after it
each block's overlap (and ghost cells) is set to the serial run's values, as a halo
exchange would do, and its own cells are compared with the serial run's.

``--dry-west`` dries the five westmost columns, so the rows' wet ranges start inside the
west blocks and the serial run's loops start there, while the east blocks' loops start at
their own west edge.

Prints the largest difference in level and unit discharges over the block cells and steps
(0: bitwise).  Findings are in ``docs/design/mpi-overlap-study.md``.
"""

from __future__ import annotations

import argparse

import numpy as np

from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

NX, NY, DX = 160, 120, 1.0
ARRAYS = ("_eta", "_qx", "_qy")


def serial_case(scheme: str, dry_west: bool):
    """The grid, bed, initial level, parameters and the serial model."""
    grid = Grid(0.0, NX * DX, 0.0, NY * DX, DX)
    xx, yy = np.meshgrid(grid.x, grid.y)
    bed = 250.0 + 0.3 * np.sin(xx / 7.0) * np.cos(yy / 5.0) + 0.002 * xx
    bed[60, 81] = 249.0  # the lowest bed (the datum) inside the windows of two blocks
    level = np.where((xx < 70.0) & (yy > 20.0), 253.0, 250.5)
    if dry_west:
        level[:, :5] = 0.0
    params = SWEParameters(scheme=scheme, manning=0.02)
    model = ShallowWaterModel(grid, bed, params, {"east": Boundary("open")})
    model.set_state(level)
    return grid, bed, level, params, model


def block_model(serial: ShallowWaterModel, bed, level, params, cols, rows):
    """The model of the window ``cols`` x ``rows`` (cell index ranges) of the serial grid,
    with open inner sides, the serial datum and the serial padded state in its window."""
    (c0, c1), (r0, r1) = cols, rows
    grid = Grid(c0 * DX, c1 * DX, r0 * DX, r1 * DX, DX)
    sides = {"west": Boundary("open") if c0 > 0 else Boundary("wall"),
             "east": Boundary("open"),
             "south": Boundary("open") if r0 > 0 else Boundary("wall"),
             "north": Boundary("open") if r1 < NY else Boundary("wall")}
    model = ShallowWaterModel(grid, bed[r0:r1, c0:c1], params, sides)
    model.set_state(level[r0:r1, c0:c1])
    window = (slice(r0, r1 + 2), slice(c0, c1 + 2))
    model.datum = serial.datum
    for name in ("_z", *ARRAYS):
        getattr(model, name)[...] = getattr(serial, name)[window]
    model._bind_kernels()
    model._speed_ratio = None
    return model, window


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scheme", default="unsplit", choices=("unsplit", "split", "ctu"))
    ap.add_argument("--overlap", type=int, default=8)
    ap.add_argument("--dry-west", action="store_true")
    ap.add_argument("--steps", type=int, default=200)
    args = ap.parse_args()
    w = args.overlap
    _, bed, level, params, serial = serial_case(args.scheme, args.dry_west)
    blocks = []
    for oc in ((0, 80), (80, NX)):
        for orow in ((0, 60), (60, NY)):
            cols = (max(oc[0] - w, 0), min(oc[1] + w, NX))
            rows = (max(orow[0] - w, 0), min(orow[1] + w, NY))
            model, window = block_model(serial, bed, level, params, cols, rows)
            own = (slice(1 + orow[0] - rows[0], 1 + orow[1] - rows[0]),
                   slice(1 + oc[0] - cols[0], 1 + oc[1] - cols[0]))
            serial_own = (slice(1 + orow[0], 1 + orow[1]), slice(1 + oc[0], 1 + oc[1]))
            blocks.append((model, window, own, serial_own))
    worst = 0.0
    for _ in range(args.steps):
        dt = serial.max_time_step(0.5)
        serial.time_step(dt)
        for model, window, own, serial_own in blocks:
            model.time_step(dt)
            for name in ARRAYS:
                mine, theirs = getattr(model, name), getattr(serial, name)
                worst = max(worst, float(np.abs(mine[own] - theirs[serial_own]).max()))
                kept = mine[own].copy()
                mine[...] = theirs[window]  # the halo exchange
                mine[own] = kept
    wet = float((serial.depth > 1e-3).mean())
    print(f"scheme {args.scheme}, overlap {w}, dry west {args.dry_west}: largest difference "
          f"{worst:.3g} over {args.steps} steps ({100 * wet:.0f} % of the cells wet; block "
          f"windows start at columns {sorted({b[1][1].start for b in blocks})})")


if __name__ == "__main__":
    main()
