"""Field-scale two-way coupling: the valley flood with hundreds of parked cars.

Runs :class:`flotsim.scenarios.valley.ValleyFlood` (a 600 x 400 m valley at +250 m, a dam-break
reservoir, cars of several densities with random positions and headings on dry ground) in
two-way and in one-way coupling and prints, for each: steps, wall time, the smallest stable
time step (the CFL and body-Courant step, not clipped to the end time), mass error, the
exchange residual of the momentum ledger, how often the exchange bound acted, the wall
time of each phase, and the DEM's work: steps with contact sub-steps, sub-steps per flow step
(the largest group's) and body sub-steps per flow step (summed over the bodies).

    python benchmarks/bench_field.py                       # 100 and 1000 cars, 2 m cells, 60 s
    python benchmarks/bench_field.py --cars 300 --cell 1 --end 30
    python benchmarks/bench_field.py --cars 1000 --stiffness car   # the cars' physical k

``--stiffness``: the cars' contact stiffness, ``auto`` (the default: the automatic,
numerical stiffness the README's field-scale table was measured with), ``car``
(``flotsim.dem.DEBRIS_STIFFNESS["car"]``, 1e6 N/m) or a value in N/m.  The DEM sub-steps
follow from it, and at 1,000 cars they take most of the run with the automatic one.
"""

from __future__ import annotations

import argparse
import math
import platform
import time

import numpy as np

from flotsim.benchmark import machine_description
from flotsim.dem import DEBRIS_STIFFNESS
from flotsim.scenarios.valley import ValleyFlood

#: x extent of the valley of :class:`ValleyFlood` (m), lengthened to hold the parking area
VALLEY_LENGTH = 600.0
#: valley (m) left below the parking area, where the flood carries the cars
RUN_OUT = 150.0


def scenario(cars: int, cell: float, two_way: bool, seed: int,
             stiffness: float | None = None) -> ValleyFlood:
    """A parking area sized for ``cars`` (about 30 m^2 per car); ``stiffness``: the cars'
    contact stiffness (N/m; None: automatic)."""
    side = math.sqrt(30.0 * cars)
    x0, y0 = 240.0, 200.0 - 0.5 * min(side, 260.0)
    width = min(side, 260.0)
    length = 30.0 * cars / width
    return ValleyFlood(cars=cars, cell_size=cell, two_way=two_way, seed=seed,
                       densities=(150.0, 300.0, 500.0, 700.0),
                       x_range=(x0, x0 + length), y_range=(y0, y0 + width),
                       contact_stiffness=stiffness,
                       length=max(VALLEY_LENGTH, x0 + length + RUN_OUT))


def run(sc: ValleyFlood, end: float) -> dict:
    model = sc.build()
    flow = model.flow
    v0 = flow.volume
    start_x = model.bodies.x.copy()
    dt_min = math.inf
    steps = 0
    grounded = refloated = 0
    was = None
    body_substeps = 0
    t0 = time.perf_counter()
    while model.time < end:
        dt = model.max_time_step(0.5)
        dt_min = min(dt_min, dt)
        active = int(np.count_nonzero(model.bodies.active))
        model.time_step(min(dt, end - model.time))
        steps += 1
        rep = model.last_report
        body_substeps += getattr(rep, "body_substeps", 0) or rep.substeps * active
        g = model.last_forces.grounded & model.bodies.active
        if was is not None:
            refloated += int(np.sum(was & ~g & model.bodies.active))
        grounded += int(g.sum())
        was = g
    wall = time.perf_counter() - t0
    led = model.momentum_ledger()
    fluid = np.abs(led["fluid_impulse_on_bodies"]).sum()
    return {"steps": steps, "wall_s": wall, "dt_min_s": dt_min,
            "mass_error": abs(flow.volume - v0 + flow.boundary_outflow) / v0,
            "exchange_residual": led["relative_exchange_residual"],
            "limited_share_of_impulse": (np.abs(led["exchange_limited_impulse"]).sum() / fluid
                                         if fluid else 0.0),
            "limited_body_steps": led["exchange_limited_body_steps"],
            "refloat_events": refloated,
            "moved_over_20m": int(np.sum(np.abs(model.bodies.x - start_x) > 20.0)),
            "max_flow_speed": float(np.hypot(flow.u, flow.v).max()),
            "phases_s": {k: round(v, 2) for k, v in model.phase_seconds.items()},
            "contact_steps": model.contact_steps,
            "substeps_per_step": round(model.dem_substeps / max(steps, 1), 1),
            "body_substeps_per_step": round(body_substeps / max(steps, 1), 1),
            "active_bodies_at_end": int(np.count_nonzero(model.bodies.active))}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cars", type=int, nargs="+", default=[100, 1000])
    ap.add_argument("--cell", type=float, default=2.0)
    ap.add_argument("--end", type=float, default=60.0)
    ap.add_argument("--seed", type=int, default=2026)
    ap.add_argument("--stiffness", default="auto",
                    help="cars' contact stiffness: auto, car or N/m (default auto)")
    args = ap.parse_args()
    if args.stiffness == "auto":
        stiffness = None
    elif args.stiffness == "car":
        stiffness = DEBRIS_STIFFNESS["car"]
    else:
        try:
            stiffness = float(args.stiffness)
        except ValueError:
            ap.error(f"--stiffness: {args.stiffness!r} is not auto, car or a number (N/m)")
        if not stiffness > 0.0:
            ap.error("--stiffness: must be > 0 N/m")
    print(f"machine: {machine_description()}, python "
          f"{platform.python_version()}")
    run(scenario(4, 8.0, True, 1), 2.0)  # compile outside the timings
    for cars in args.cars:
        sc = scenario(cars, args.cell, True, args.seed, stiffness)
        if sc.length > VALLEY_LENGTH:
            print(f"note: the valley is lengthened to {sc.length:.0f} m (from "
                  f"{VALLEY_LENGTH:.0f} m) to hold the parking area for {cars} cars "
                  f"(x = {sc.x_range[0]:.0f}-{sc.x_range[1]:.0f} m) with {RUN_OUT:.0f} m "
                  f"below it: {sc.flow().grid.cells:,} cells")
        figures = {}
        for two_way in (True, False):
            figures[two_way] = run(scenario(cars, args.cell, two_way, args.seed, stiffness),
                                   args.end)
            label = "two-way" if two_way else "one-way"
            print(f"{cars} cars, {args.cell} m cells, {args.end} s, {label}, stiffness "
                  f"{args.stiffness}: {figures[two_way]}")
        ratio = figures[False]["dt_min_s"] / figures[True]["dt_min_s"]
        print(f"{cars} cars: smallest stable step one-way / two-way = {ratio:.3f}")


if __name__ == "__main__":
    main()
