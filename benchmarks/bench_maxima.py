"""Cost of tracking maxima.nc at every step, against the flow step alone.

The standard wet/dry dam break of ``flotsim bench`` (N x N cells, 1 m of water west of the
dam, dry east of it) is stepped with and without :class:`flotsim.swe.maxima.MaximaTracker`
updated after each step; steps alternate between the two in interleaved repeats so that the
machine's speed changes hit both alike.  Prints the medians and the relative extra cost.

    python benchmarks/bench_maxima.py [--cells N] [--steps S] [--repeats R] [--wet]
"""

from __future__ import annotations

import argparse
import statistics
import time

from numba import get_num_threads

from flotsim.benchmark import dam_break_model
from flotsim.swe.maxima import MaximaTracker


def _time_steps(model, steps: int, tracker: MaximaTracker | None) -> tuple[float, float]:
    """Mean seconds per step (flow + tracker) and of the tracker alone."""
    flow_s = track_s = 0.0
    for _ in range(steps):
        dt = model.max_time_step(0.5)
        t0 = time.perf_counter()
        model.time_step(dt)
        t1 = time.perf_counter()
        if tracker is not None:
            tracker.update()
        t2 = time.perf_counter()
        flow_s += t1 - t0
        track_s += t2 - t1
    return (flow_s + track_s) / steps, track_s / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cells", type=int, default=1000, help="cells per side (default 1000)")
    ap.add_argument("--steps", type=int, default=10, help="steps per repeat (default 10)")
    ap.add_argument("--repeats", type=int, default=5, help="repeats (default 5)")
    ap.add_argument("--wet", action="store_true", help="fully wet variant (0.5 m downstream)")
    a = ap.parse_args()
    model = dam_break_model(a.cells, downstream=0.5 if a.wet else 0.0)
    tracker = MaximaTracker(model)
    _time_steps(model, 2, tracker)  # compile
    plain, tracked, alone = [], [], []
    for _ in range(a.repeats):
        plain.append(_time_steps(model, a.steps, None)[0])
        total, part = _time_steps(model, a.steps, tracker)
        tracked.append(total)
        alone.append(part)
    p, t, k = (statistics.median(v) for v in (plain, tracked, alone))
    print(f"{a.cells}x{a.cells} cells, {'wet' if a.wet else 'wet/dry'} dam break, "
          f"{get_num_threads()} thread(s), medians of {a.repeats} repeats x {a.steps} steps")
    print(f"  step alone          {p * 1e3:8.3f} ms")
    print(f"  step + maxima       {t * 1e3:8.3f} ms   (+{100 * (t - p) / p:.1f} %)")
    print(f"  maxima update only  {k * 1e3:8.3f} ms   ({100 * k / p:.1f} % of a step)")


if __name__ == "__main__":
    main()
