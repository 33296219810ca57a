"""What the town's blocks cost the flow step (prints figures; a study, not a test).

    python benchmarks/study_town_walls.py [CELLS]      # default 4e6

The flow of ``bench_site.py``'s site (bed, blocks, 2 m cells) with the whole grid under 4 m
of water moving at 0.5 m/s, stepped with and without the blocks (the same bed and state),
alternately, 15 steps of 0.05 s after 5 of warm-up.  Prints the median step of each, the
number of wall faces, and the time to clear the wall-force arrays.
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np
from bench_site import bed_profile, site_side, town_blocks

from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure


def flooded_site(cells: float, with_blocks: bool) -> ShallowWaterModel:
    """The site's flow under 4 m of water moving east at 0.5 m/s."""
    side = site_side(cells, 2.0)
    grid = Grid(0.0, side, 0.0, side, 2.0)
    profile = np.array(bed_profile(side))
    bed = np.broadcast_to(np.interp(grid.x, profile[:, 0], profile[:, 1]),
                          (grid.ny, grid.nx)).copy()
    blocks = ([Structure(b["name"], np.array(b["polygon"])) for b in town_blocks(side)]
              if with_blocks else [])
    model = ShallowWaterModel(grid, bed, SWEParameters(manning=0.025), structures=blocks)
    model.set_state(np.full((grid.ny, grid.nx), 4.0), u=0.5)
    return model


def timed_step(model: ShallowWaterModel, dt: float = 0.05) -> float:
    t0 = time.perf_counter()
    model.time_step(dt)
    return time.perf_counter() - t0


def main() -> None:
    cells = float(sys.argv[1]) if len(sys.argv) > 1 else 4e6
    models = {"no blocks": flooded_site(cells, False), "blocks": flooded_site(cells, True)}
    for model in models.values():
        for _ in range(5):
            timed_step(model)
    times: dict[str, list[float]] = {k: [] for k in models}
    for _ in range(15):
        for name, model in models.items():
            times[name].append(timed_step(model))
    town = models["blocks"]
    faces = sum(a.size for a in town._faces.x_faces + town._faces.y_faces)
    print(f"{town.grid.cells:,} cells, {len(town.structures):,} blocks, {faces:,} wall faces, "
          f"{100 * float(np.mean(town.depth > 1e-6)):.0f} % wet")
    for name, values in times.items():
        print(f"  {name}: median {1e3 * statistics.median(values):.1f} ms a step")
    t0 = time.perf_counter()
    for _ in range(10):
        town._work.wall_x.fill(0.0)
        town._work.wall_y.fill(0.0)
    print(f"  clearing wall_x, wall_y: {1e3 * (time.perf_counter() - t0) / 10:.1f} ms")


if __name__ == "__main__":
    main()
