"""Cost of a jam: 1,000 bodies held against a rack against 1,000 floating free (prints figures;
not a test).

    python benchmarks/bench_jam.py [BODIES] [STEPS] [REPEATS] [--settle S] [--unfrozen]

A channel 120 m x 40 m in 0.5 m cells (19,200 cells) on a bed at +250 m, fed with 1.5 m^2/s
through its west side and held at 1.5 m deep at its east side (about 1 m/s), with a rack of
0.3 m bars at 0.8 m centres across it at x = 100 m (``[[racks]]``; gaps of 0.5 m, narrower
than the discs).  Two cases of the same flow, rack and bodies (discs of 0.3 m radius, 0.2 m
thick, 500 kg/m^3):

* **held**: the discs packed on a lattice against the rack (touching each other and the
  bars), where the flow pushes them: a jam from the first step, which freezes once it rests
  (:mod:`flotsim.coupling.freeze`, ``debris_model.freeze_jams``, default true);
* **floating**: the same discs spread at twice the spacing upstream (front row at x = 60 m),
  drifting with the flow and touching nothing over the timed steps.

``--unfrozen`` adds the held case with ``freeze_jams = false`` (every jam sub-stepped).

Each case is stepped ``S`` simulated seconds first (compilation, and the jam settles), then
``STEPS`` flow steps are timed, ``REPEATS`` times, the two cases interleaved so that a busy
machine slows both alike.  Issue 29's target: the held jam costs no more than the floating
bodies.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from flotsim.benchmark import machine_description

BED = 250.0
RADIUS = 0.3
RACK_X = 100.0

_CASE = """
name = "jam benchmark, {label}"
[time]
end = 1000.0
[grid]
x = [0.0, 120.0]
y = [0.0, 40.0]
cell_size = 0.5
[bed]
elevation = {bed}
[physics]
manning = 0.02
[[initial]]
level = {level}
u = 1.0
[boundaries]
west = {{ type = "discharge", q = 1.5 }}
east = {{ type = "level", level = {level} }}
[[racks]]
name = "rack"
start = [{rack}, 0.0]
end = [{rack}, 40.0]
bar_width = 0.3
spacing = 0.8
[debris_model]
stiffness = 2.0e6
freeze_jams = {freeze}
{bodies}
"""


def _lattice(n: int, x1: float, spacing: float) -> tuple[np.ndarray, np.ndarray]:
    """``n`` points on a staggered lattice of ``spacing`` (m) across the channel, its
    downstream row at ``x1`` (m), filling rows towards the west."""
    per_row = int((40.0 - 2.0 * RADIUS) // spacing)
    k = np.arange(n)
    row, col = k // per_row, k % per_row
    x = x1 - row * spacing * np.sqrt(0.75)
    y = RADIUS + 0.5 * spacing + col * spacing + 0.5 * spacing * (row % 2) - 0.25 * spacing
    return x, np.clip(y, RADIUS + 0.01, 40.0 - RADIUS - 0.01)


def case_text(label: str, n: int) -> str:
    """The case file of the ``held``, ``unfrozen`` (held, ``freeze_jams = false``) or
    ``floating`` case with ``n`` discs."""
    if label in ("held", "unfrozen"):
        x, y = _lattice(n, RACK_X - 0.15 - RADIUS - 0.01, 2.0 * RADIUS + 0.005)
    else:
        x, y = _lattice(n, 60.0, 4.0 * RADIUS)
    bodies = "\n".join(
        f'[[debris]]\nname = "d{k}"\nshape = "disc"\nradius = {RADIUS}\nthickness = 0.2\n'
        f"density = 500.0\nx = {xk:.4f}\ny = {yk:.4f}\n"
        for k, (xk, yk) in enumerate(zip(x, y, strict=True)))
    return _CASE.format(label=label, bed=BED, level=BED + 1.5, rack=RACK_X, bodies=bodies,
                        freeze="false" if label == "unfrozen" else "true")


def run_benchmark(n: int = 1000, steps: int = 20, repeats: int = 5,
                  settle: float = 20.0, unfrozen: bool = False) -> dict:
    """Seconds per step of each case, their DEM sub-steps and held and frozen counts."""
    from flotsim.api import build_model
    from flotsim.case.load import loads

    labels = ("held", "floating", "unfrozen") if unfrozen else ("held", "floating")
    models = {label: build_model(loads(case_text(label, n))) for label in labels}
    for model in models.values():
        while model.time < settle:
            model.time_step(model.max_time_step(model.default_cfl))
    times: dict[str, list[float]] = {k: [] for k in models}
    sub = {k: m.dem_substeps for k, m in models.items()}
    for _ in range(repeats):
        for label, model in models.items():
            t0 = time.perf_counter()
            for _ in range(steps):
                model.time_step(model.max_time_step(model.default_cfl))
            times[label].append((time.perf_counter() - t0) / steps)
    out = {"bodies": n, "steps": steps, "repeats": repeats, "times": times,
           "substeps": {k: (m.dem_substeps - sub[k]) / (steps * repeats)
                        for k, m in models.items()}}
    for label, model in models.items():
        b = model.bodies
        speed = np.hypot(b.u, b.v)[b.active]
        out[f"{label}_slow"] = int(np.sum(speed < 0.05))
        out[f"{label}_active"] = int(b.active.sum())
        freezer = model._freezer
        out[f"{label}_frozen"] = 0 if freezer is None else int(freezer.frozen.sum())
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bodies", nargs="?", type=int, default=1000)
    ap.add_argument("steps", nargs="?", type=int, default=20)
    ap.add_argument("repeats", nargs="?", type=int, default=5)
    ap.add_argument("--settle", type=float, default=20.0, help="simulated seconds first")
    ap.add_argument("--unfrozen", action="store_true",
                    help="also the held case with freeze_jams = false")
    a = ap.parse_args()
    r = run_benchmark(a.bodies, a.steps, a.repeats, a.settle, a.unfrozen)
    print("flotsim jam benchmark: bodies held at a rack against bodies floating free")
    print(f"  machine    {machine_description()}")
    for label in r["times"]:
        ms = ", ".join(f"{1e3 * s:.1f}" for s in r["times"][label])
        print(f"  {label:9s}  {ms} ms/step; {r['substeps'][label]:.1f} DEM sub-steps per "
              f"step; {r[f'{label}_slow']} of {r[f'{label}_active']} bodies slower than "
              f"0.05 m/s, {r[f'{label}_frozen']} frozen")
    held = statistics.median(r["times"]["held"])
    free = statistics.median(r["times"]["floating"])
    print(f"  held / floating  {held / free:.2f} (median {1e3 * held:.1f} vs {1e3 * free:.1f} "
          "ms/step; target <= 1)")


if __name__ == "__main__":
    main()
