"""Cost of the debris coupling on top of the flow step (prints figures; not a test).

    python benchmarks/bench_coupled.py [N] [BODIES] [STEPS] [REPEATS]
        [--scenario dam|idle|bore] [--scale lab|field] [--contact-substeps]

An ``N x N`` grid (default 1000 x 1000 cells) carrying ``BODIES`` floating bodies (default
1,000) on a jittered lattice, a third each logs, boxes and discs.  Two scales:

* ``--scale lab`` (default): 100 m x 100 m (10 cm cells for N = 1000), bodies of 0.6-1.4 m in
  x 45-95 m, y 5-95 m (about 70 cells under each body);
* ``--scale field``: 2 m cells (2 km x 2 km for N = 1000), cars (4.5 x 1.8 x 1.5 m boxes),
  containers (6.1 x 2.44 x 2.59 m boxes) and 8 m logs over the middle 80 % of the domain
  (a few cells under each body), as at a real site.

Three flows (``--scenario``), over a bed at +250 m with gentle bumps:

* ``dam`` (default): a wet dam break, twice the depth west of the middle, at rest: the bore
  reaches the bodies east of the dam over the timed steps, the others lie in still water;
* ``idle``: a lake at rest; every body at rest in still water (the bodies mostly idle);
* ``bore``: the dam break with the whole domain also moving east at 1 m/s (lab) or 2 m/s
  (field): every body is moved by the flow from the first step.

The flow alone and the coupled model (two-way, Eqs. 4-7) are stepped from the same state with
the same time steps; after a warm-up (compilation) each is timed over ``STEPS`` steps,
``REPEATS`` times, interleaved so that a busy machine slows both alike.  The coupled model's
own clock of its parts (fluid forces with the footprint exchange, counter-force spreading
with the drying shares after the flow step, flow step, DEM step) gives the *coupling share*:
(forces + counter-forces) over its own flow steps, which is what issue 28's target of <= 20 %
counts (the DEM is reported apart).

``--contact-substeps`` makes the DEM run its contact sub-steps in every step (as if a contact
were always possible), instead of one sub-step in steps where no contact can occur.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from numba import get_num_threads

from flotsim.benchmark import machine_description
from flotsim.coupling import CoupledModel, CouplingParams
from flotsim.dem import BodyState, DemParams
from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel, SWEParameters

#: bed level (m) of the benchmark: far from zero, as at a real site
BED = 250.0

#: body dimensions per scale: (disc or log, box 1, box 2) as (shape code, dims)
_KINDS = {
    "lab": ((0, (0.35, 0.3, 0.0)), (1, (1.4, 0.12, 0.0)), (2, (1.0, 0.6, 0.5))),
    "field": ((1, (8.0, 0.25, 0.0)), (2, (4.5, 1.8, 1.5)), (2, (6.1, 2.44, 2.59))),
}
#: density range (kg/m^3) per scale (every body floats in the benchmark's water)
_DENSITY = {"lab": (400.0, 800.0), "field": (150.0, 450.0)}


def bodies_on_lattice(n: int, seed: int = 1, region: tuple[float, float, float, float] = (
        45.0, 95.0, 5.0, 95.0), scale: str = "lab") -> BodyState:
    """``n`` floating bodies on a jittered lattice over ``region`` (x0, x1, y0, y1 in m), a third
    of each of the scale's three kinds, random headings."""
    rng = np.random.default_rng(seed)
    x0, x1, y0, y1 = region
    cols = int(np.ceil(np.sqrt(n * (x1 - x0) / (y1 - y0))))
    rows = int(np.ceil(n / cols))
    gx = np.linspace(x0, x1, cols)
    gy = np.linspace(y0, y1, rows)
    jitter = 0.1 * min(gx[1] - gx[0] if cols > 1 else 1.0, gy[1] - gy[0] if rows > 1 else 1.0)
    xx, yy = np.meshgrid(gx, gy)
    x = xx.ravel()[:n] + rng.uniform(-jitter, jitter, n)
    y = yy.ravel()[:n] + rng.uniform(-jitter, jitter, n)
    kind = np.arange(n) % 3
    kinds = _KINDS[scale]
    shape = np.array([kinds[k][0] for k in kind], dtype=np.int64)
    dims = np.array([kinds[k][1] for k in kind], dtype=float)
    heading = rng.uniform(0.0, np.pi, n)
    lo, hi = _DENSITY[scale]
    return BodyState.from_arrays(shape, dims, x, y, density=rng.uniform(lo, hi, n),
                                 heading=heading)


def flow_model(n: int, scenario: str, scale: str) -> ShallowWaterModel:
    """The benchmark's flow on ``n x n`` cells in its initial state (module docstring)."""
    cell = 100.0 / n if scale == "lab" else 2.0
    side = n * cell
    grid = Grid(0.0, side, 0.0, side, cell)
    xx, yy = grid.centres()
    depth = 0.5 if scale == "lab" else 2.0
    bumps = 0.05 * depth * np.sin(2 * np.pi * xx / (0.13 * side)) * np.cos(
        2 * np.pi * yy / (0.17 * side))
    model = ShallowWaterModel(grid, BED + bumps, SWEParameters(limiter="minmod",
                                                               riemann="hllc"))
    level = BED + depth
    if scenario in ("dam", "bore"):
        level = np.where(xx < 0.5 * side, BED + 2.0 * depth, level)
    speed = 0.0 if scenario != "bore" else (1.0 if scale == "lab" else 2.0)
    model.set_state(np.broadcast_to(level, xx.shape), u=speed)
    return model


def run_benchmark(n: int = 1000, bodies: int = 1000, steps: int = 10, repeats: int = 5,
                  adaptive: bool = True, scenario: str = "dam", scale: str = "lab") -> dict:
    """Median seconds per step of the flow alone and of the coupled model, and the parts."""
    flow = flow_model(n, scenario, scale)
    alone = flow_model(n, scenario, scale)
    side = flow.grid.x1
    region = ((0.45 * side, 0.95 * side, 0.05 * side, 0.95 * side) if scale == "lab"
              else (0.1 * side, 0.9 * side, 0.1 * side, 0.9 * side))
    state = bodies_on_lattice(bodies, region=region, scale=scale)
    model = CoupledModel(flow, state, DemParams(), CouplingParams(adaptive_substeps=adaptive))
    for _ in range(3):  # warm-up: compilation
        dt = model.max_time_step(0.5)
        model.time_step(dt)
        alone.time_step(dt)
    t_flow, t_coupled = [], []
    sub0 = model.dem_substeps
    per_step: dict[str, list[float]] = {k: [] for k in model.phase_seconds}
    for _ in range(repeats):
        dts = []
        t0 = time.perf_counter()
        for _ in range(steps):
            before = dict(model.phase_seconds)
            dt = model.max_time_step(0.5)
            model.time_step(dt)
            dts.append(dt)
            for k, v in model.phase_seconds.items():
                per_step[k].append(v - before[k])
        t_coupled.append((time.perf_counter() - t0) / steps)
        t0 = time.perf_counter()
        for dt in dts:
            alone.max_time_step(0.5)
            alone.time_step(dt)
        t_flow.append((time.perf_counter() - t0) / steps)
    phases = {k: statistics.median(v) for k, v in per_step.items()}
    forces = model.fluid_forces(0.0)
    speed = np.hypot(state.u, state.v)[state.active]
    return {
        "cells": flow.grid.cells, "cell": flow.grid.dx, "bodies": bodies, "steps": steps,
        "repeats": repeats, "scenario": scenario, "scale": scale,
        "flow": t_flow, "coupled": t_coupled, "threads": get_num_threads(),
        "substeps_per_step": (model.dem_substeps - sub0) / (steps * repeats),
        "phases": phases, "moving": int(np.sum(speed > 0.0)),
        "active": int(state.active.sum()), "grounded": int(forces.grounded.sum()),
        "entries": int(getattr(model, "_n_touched", 0)),
    }


def print_report(r: dict) -> None:
    """Print the figures of :func:`run_benchmark`."""
    f = statistics.median(r["flow"])
    c = statistics.median(r["coupled"])
    print(f"flotsim coupled benchmark: {r['scenario']}, {r['scale']} scale, two-way")
    print(f"  machine         {machine_description()}")
    print(f"  grid            {r['cells']:,} cells of {r['cell']:g} m, {r['threads']} numba "
          "threads")
    print(f"  bodies          {r['bodies']:,} ({r['grounded']} grounded, {r['moving']} moving "
          f"at the end), {r['substeps_per_step']:.1f} DEM sub-steps per step")
    print("  flow alone      " + ", ".join(f"{1e3 * s:.2f}" for s in r["flow"]) + " ms/step")
    print("  coupled         " + ", ".join(f"{1e3 * s:.2f}" for s in r["coupled"])
          + " ms/step")
    ph = r["phases"]
    print("  coupled step    " + ", ".join(f"{k} {1e3 * v:.3f}" for k, v in ph.items())
          + " ms (medians)")
    share = (ph["forces"] + ph["counter_forces"]) / ph["flow"]
    print(f"  coupling share  {100.0 * share:.1f} % of the coupled run's own flow steps "
          "(forces + footprint exchange + counter-forces; target <= 20 %)")
    print(f"  with the DEM    {100.0 * (share + ph['dem'] / ph['flow']):.1f} %; step against "
          f"step {100.0 * (c / f - 1.0):+.1f} % (median {1e3 * c:.2f} vs {1e3 * f:.2f} ms)")


def main() -> None:
    """Command line: see the module docstring."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("n", nargs="?", type=int, default=1000, help="cells per side")
    ap.add_argument("bodies", nargs="?", type=int, default=1000)
    ap.add_argument("steps", nargs="?", type=int, default=10)
    ap.add_argument("repeats", nargs="?", type=int, default=5)
    ap.add_argument("--scenario", choices=("dam", "idle", "bore"), default="dam")
    ap.add_argument("--scale", choices=("lab", "field"), default="lab")
    ap.add_argument("--contact-substeps", action="store_true")
    a = ap.parse_args()
    print_report(run_benchmark(a.n, a.bodies, a.steps, a.repeats, not a.contact_substeps,
                               a.scenario, a.scale))


if __name__ == "__main__":
    main()
