"""The moonshot, measured: a generated coastal town hit by a tsunami, with 10,000 bodies.

    python benchmarks/bench_site.py [--cells 1e7] [--cell 2] [--bodies 10000] [--minutes 10]
                                    [--series-interval 1] [--threads T] [--out DIR]

Needs the ``gis`` extra (shapely places the generated bodies): ``pip install "flotsim[gis]"``.

The site (issue 28's moonshot), scaled to ``--cells`` cells of ``--cell`` m on a square:

- the sea to the west: the bed rises from -15 m at the west side to 0 m at 30 % of the
  width, then the land rises 1:200 to the east;
- a tsunami enters through a ``wave`` side on the west: the level rises from 0 to 4 m over
  the first 2 minutes and stays there;
- a town from 150 m inland, 1 km deep and the whole length of the coast minus 100 m at each
  end: 40 m x 24 m blocks (``[[structures]]``) with 16 m streets;
- ``--bodies`` cars (80 %) and 20 ft containers (20 %) from two ``[[debris_source]]``
  generators on the 120 m quay between the shore and the town, with the documented physical
  contact stiffnesses (``flotsim.dem.DEBRIS_STIFFNESS``) and two-way coupling;
- outputs as a user would ask for them: ``fields.nc`` every simulated minute, ``maxima.nc``,
  and ``debris.csv``, ``impacts.csv`` and ``structure_forces.csv`` every
  ``--series-interval`` s (default 1 s: at 10,000 bodies the default 0.01 s of the case file
  would write 10^6 debris rows a simulated second).

The case runs through the same calls as ``flotsim run`` (case from a dictionary, model,
scheduled outputs, :class:`flotsim.simulation.Simulation`), for ``--minutes`` simulated
minutes, after a run of a small site that compiles the kernels (or loads the cache).  It
prints the time to set the case up, then for the run: steps, wall time, cell updates per
second counted over all cells (``cells x steps / wall``) with everything on, the share of
each part of the wall time (flow, coupling, DEM, output, the rest), the peak resident
memory, and the wall time one simulated hour would take at this run's rate (the goal: under
one hour on 2 cores, about 125 M cell updates per second).  The later minutes of a tsunami
flood more of the town than the first, so runs shorter than 10 minutes extrapolate
optimistically; the extrapolation says from how many minutes it was made.
"""

from __future__ import annotations

import argparse
import math
import platform
import resource
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _extras import require_extra

from flotsim.benchmark import machine_description

#: the fraction of the width that is sea (m of the west side)
SEA_SHARE = 0.3
#: town blocks (m) and streets between them (m)
BLOCK = (40.0, 24.0)
STREET = 16.0
#: the tsunami's level (m) and rise time (s)
WAVE_HEIGHT = 4.0
WAVE_RISE = 120.0
#: the cars' and containers' size (m), density range (kg/m^3) and share of the bodies
CAR = {"length": 4.5, "width": 1.8, "height": 1.5, "density": [120.0, 220.0]}
CONTAINER = {"length": 6.06, "width": 2.44, "height": 2.59, "density": [250.0, 400.0]}
CAR_SHARE = 0.8


def site_side(cells: float, cell: float) -> float:
    """Side (m) of the square site of about ``cells`` cells of ``cell`` m."""
    return cell * round(math.sqrt(cells))


def bed_profile(side: float) -> list[list[float]]:
    """(x, z) points of the bed (m): -15 m at the west side, 0 m at the shore, 1:200 inland."""
    shore = SEA_SHARE * side
    return [[0.0, -15.0], [shore, 0.0], [side, (side - shore) / 200.0]]


def town_blocks(side: float, depth: float = 1000.0) -> list[dict]:
    """The town's blocks as ``[[structures]]`` entries, from 150 m inland, ``depth`` m deep
    (less on a small site), the length of the coast but 100 m at each end."""
    x0 = SEA_SHARE * side + 150.0
    x1 = min(x0 + depth, side - 50.0)
    bx, by = BLOCK
    blocks = []
    for x in np.arange(x0, x1 - bx, bx + STREET):
        for y in np.arange(100.0, side - 100.0 - by, by + STREET):
            xa, ya, xb, yb = float(x), float(y), float(x) + bx, float(y) + by
            blocks.append({"name": f"block{len(blocks)}",
                           "polygon": [[xa, ya], [xb, ya], [xb, yb], [xa, yb]]})
    return blocks


def quay(side: float) -> list[list[float]]:
    """The quay between the shore and the town (polygon, m), where the bodies stand."""
    x0 = SEA_SHARE * side + 20.0
    x1 = x0 + 120.0
    return [[x0, 100.0], [x1, 100.0], [x1, side - 100.0], [x0, side - 100.0]]


def site_case(cells: float, cell: float, bodies: int, minutes: float,
              series_interval: float) -> dict:
    """The site's case file as a dictionary (the parsed TOML)."""
    from flotsim.dem import DEBRIS_STIFFNESS

    side = site_side(cells, cell)
    end = 60.0 * minutes
    n_cars = int(round(CAR_SHARE * bodies))
    sources = []
    for name, n, dims, k, seed in (("car", n_cars, CAR, DEBRIS_STIFFNESS["car"], 1),
                                   ("container", bodies - n_cars, CONTAINER,
                                    DEBRIS_STIFFNESS["container_20ft"], 2)):
        if n > 0:
            sources.append({"name": name, "count": n, "polygon": quay(side), "shape": "box",
                            "heading": "random", "contact_stiffness": k, "spacing": 0.5,
                            "seed": seed, **dims})
    return {
        "name": "site",
        "description": "generated coastal town, tsunami through a wave side, cars and "
                       "containers (benchmarks/bench_site.py)",
        "time": {"end": end, "output_interval": min(60.0, end),
                 "gauge_interval": series_interval},
        "grid": {"x": [0.0, side], "y": [0.0, side], "cell_size": cell},
        "physics": {"manning": 0.025},
        "bed": {"profile": bed_profile(side)},
        "initial": [{"x": [0.0, SEA_SHARE * side], "level": 0.0}],
        "boundaries": {"west": {"type": "wave", "still_level": 0.0,
                                "level": [[0.0, 0.0], [WAVE_RISE, WAVE_HEIGHT],
                                          [max(end, WAVE_RISE) + 1.0, WAVE_HEIGHT]]}},
        "structures": town_blocks(side),
        "output": {"fields": True, "maxima": True, "plots": False},
        "debris_source": sources,
    }


class PartClock:
    """Wall time (s) spent inside the outputs' and observers' calls, by output."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}

    def wrap(self, obj, name: str) -> None:
        """Time every call of ``obj``'s write, sample, record, after_step and close."""
        for method in ("write", "sample", "record", "after_step", "close"):
            if hasattr(obj, method):
                setattr(obj, method, self._timed(getattr(obj, method), name))

    def _timed(self, fn, name: str):
        self.seconds.setdefault(name, 0.0)

        def call(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.seconds[name] += time.perf_counter() - t0

        return call


def part_seconds(model, clock: PartClock, wall: float) -> tuple[dict, dict]:
    """Wall seconds so far of the run's parts (flow, coupling, DEM, output), from the coupled
    model's clock of its phases and ``clock``'s of the outputs, and the coupling's phases."""
    phases = dict(getattr(model, "phase_seconds", {}))
    output = sum(clock.seconds.values())
    flow = phases.pop("flow", wall - output)
    dem = phases.pop("dem", 0.0)
    return {"flow": flow, "coupling": sum(phases.values()), "DEM": dem, "output": output}, phases


class MinuteReport:
    """An observer that prints, at every simulated minute, the wall time so far, the rate and
    the parts' shares so far (so a long run shows how its cost grows as the town floods)."""

    def __init__(self, clock: PartClock, cells: int) -> None:
        self.clock = clock
        self.cells = cells
        self.next = 60.0
        self.steps = 0
        self.start = time.perf_counter()

    def after_step(self, model) -> None:
        self.steps += 1
        if model.time + 1e-9 < self.next:
            return
        self.next += 60.0
        wall = time.perf_counter() - self.start
        parts, _ = part_seconds(model, self.clock, wall)
        wet = float(np.mean(model.flow.depth > model.flow.parameters.dry_depth))
        moving = int(np.count_nonzero(np.hypot(model.bodies.u, model.bodies.v) > 0.0))
        print(f"  t = {model.time / 60.0:4.1f} min: wall {wall:7.1f} s, {self.steps:,} steps, "
              f"{self.cells * self.steps / wall / 1e6:.1f} M cell updates/s, "
              + ", ".join(f"{k} {100 * v / wall:.1f} %" for k, v in parts.items())
              + f"; {100 * wet:.1f} % wet, {moving:,} bodies moving", flush=True)

    def close(self) -> None:
        pass


def run_site(cells: float, cell: float, bodies: int, minutes: float, series_interval: float,
             out: Path, report: bool = False) -> dict:
    """Set up and run the site into ``out``; the figures of the run."""
    from flotsim.case.build import build_model
    from flotsim.case.load import from_dict
    from flotsim.outputs import scheduled_outputs, step_observers
    from flotsim.simulation import Simulation

    t0 = time.perf_counter()
    case = from_dict(site_case(cells, cell, bodies, minutes, series_interval), source="site")
    model = build_model(case)
    out.mkdir(parents=True, exist_ok=True)
    clock = PartClock()
    outputs = scheduled_outputs(case, model, out)
    observers = step_observers(case, model, out)
    for o in outputs + observers:
        clock.wrap(o, Path(o.path).name if hasattr(o, "path") else type(o).__name__)
    setup = time.perf_counter() - t0
    if report:
        observers = [*observers, MinuteReport(clock, model.flow.grid.cells)]
    sim = Simulation(model, case.spec.time.end, case.spec.time.cfl, outputs,
                     cells=model.flow.grid.cells, progress=False, observers=observers)
    t0 = time.perf_counter()
    stats = sim.run()
    wall = time.perf_counter() - t0
    parts, phases = part_seconds(model, clock, wall)
    flow_grid = model.flow
    return {"side": flow_grid.grid.x1 - flow_grid.grid.x0, "cells": flow_grid.grid.cells,
            "bodies": len(model.body_names), "structures": len(case.spec.structures),
            "setup_s": setup, "steps": stats.steps, "wall_s": wall,
            "rate": flow_grid.grid.cells * stats.steps / wall,
            "parts": {**parts, "rest": wall - sum(parts.values())},
            "outputs": dict(clock.seconds), "coupling_phases": phases,
            "wet_share": float(np.mean(flow_grid.depth > flow_grid.parameters.dry_depth)),
            "active_bodies": int(np.count_nonzero(model.bodies.active)),
            "moved_bodies": int(np.count_nonzero(np.hypot(model.bodies.u, model.bodies.v)
                                                 > 0.0)),
            "min_dt": stats.min_time_step}


def peak_rss_mib() -> float:
    """Peak resident set size of this process (MiB; Linux counts in KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def report(fig: dict, minutes: float) -> None:
    """Print the figures of :func:`run_site`."""
    print(f"site: {fig['side']:.0f} m square, {fig['cells']:,} cells, {fig['structures']:,} "
          f"blocks, {fig['bodies']:,} bodies; set-up {fig['setup_s']:.1f} s")
    print(f"run: {minutes:g} simulated min, {fig['steps']:,} steps (smallest stable step "
          f"{fig['min_dt']:.3g} s), wall {fig['wall_s']:.1f} s, "
          f"{fig['rate'] / 1e6:.1f} M cell updates/s over all cells with everything on")
    wall = fig["wall_s"]
    print("  parts: " + ", ".join(f"{k} {v:.1f} s ({100 * v / wall:.1f} %)"
                                  for k, v in fig["parts"].items()))
    print("  coupling: " + ", ".join(f"{k} {v:.1f} s" for k, v in fig["coupling_phases"].items()))
    print("  outputs: " + ", ".join(f"{k} {v:.1f} s" for k, v in fig["outputs"].items()))
    print(f"  at the end: {100 * fig['wet_share']:.1f} % of the cells wet, "
          f"{fig['active_bodies']:,} bodies in the domain, {fig['moved_bodies']:,} moving")
    print(f"  peak memory (RSS): {peak_rss_mib():,.0f} MiB")
    hour = wall * 60.0 / minutes
    print(f"one simulated hour at this rate: {hour / 3600.0:.2f} h of wall time "
          f"(extrapolated from {minutes:g} min; goal: under 1 h, ~125 M cell updates/s)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=float, default=1e7)
    ap.add_argument("--cell", type=float, default=2.0, help="cell size (m)")
    ap.add_argument("--bodies", type=int, default=10_000)
    ap.add_argument("--minutes", type=float, default=10.0, help="simulated minutes")
    ap.add_argument("--series-interval", type=float, default=1.0,
                    help="interval (s) of debris.csv, impacts.csv, structure_forces.csv")
    ap.add_argument("--threads", type=int, default=None, help="Numba threads")
    ap.add_argument("--out", type=Path, default=None,
                    help="keep the outputs in this (new or empty) folder")
    args = ap.parse_args()
    require_extra(__file__, "gis", "shapely")
    if not (args.cells >= 1e4 and args.cell > 0 and args.bodies >= 0 and args.minutes > 0
            and args.series_interval > 0):
        ap.error("need --cells >= 1e4 and positive --cell, --minutes, --series-interval")
    if args.threads is not None:
        from numba import set_num_threads

        set_num_threads(args.threads)
    from numba import get_num_threads

    print(f"machine: {machine_description()}, python {platform.python_version()}, "
          f"{get_num_threads()} Numba threads")
    with tempfile.TemporaryDirectory(prefix="bench-site-") as tmp:
        t0 = time.perf_counter()
        run_site(4e4, 10.0, 20, 0.5, 1.0, Path(tmp) / "warm")  # compile or load the cache
        print(f"warm-up (compile or load the kernels): {time.perf_counter() - t0:.1f} s")
        out = args.out or Path(tmp) / "site"
        if out.exists() and any(out.iterdir()):
            sys.exit(f"error: --out: {out} is not empty")
        fig = run_site(args.cells, args.cell, args.bodies, args.minutes,
                       args.series_interval, out, report=True)
    report(fig, args.minutes)


if __name__ == "__main__":
    main()
