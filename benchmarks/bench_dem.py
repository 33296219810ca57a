"""Benchmark of the discrete element model alone (prints figures; not a test).

    python benchmarks/bench_dem.py [N] [SUBSTEPS] [REPEATS]

N discs (default 100,000) of radius 5 cm on a dense hexagonal lattice with 0.5 % overlap
between neighbours (every body touches six others), random velocities of 0.2 m/s, solid walls
around the lattice, no fluid forces.  Each repeat is one call of :func:`flotsim.dem.advance`
covering SUBSTEPS (default 40) contact sub-steps; a first call compiles (or loads the numba
cache) and is not timed.  Prints the median and best body sub-steps per second (N x sub-steps /
wall time) and the peak memory: resident set size of the process (resource) and the peak of
the Python-side allocations during the timed calls (tracemalloc; the compiled kernels'
scratch arrays are not seen by tracemalloc).

Target of issue 3: >= 5 million body sub-steps per second on 2 cores.
"""

from __future__ import annotations

import math
import resource
import statistics
import sys
import time
import tracemalloc

import numpy as np

from flotsim.dem import SHAPE_DISC, BodyState, DemParams, Walls, advance, stable_substep

RADIUS = 0.05  # m
THICKNESS = 0.05  # m
DENSITY = 600.0  # kg/m^3
OVERLAP = 0.005  # fraction of the diameter


def lattice(n: int, seed: int = 1) -> tuple[BodyState, Walls]:
    """N touching discs on a hexagonal lattice inside solid walls, random velocities."""
    spacing = 2.0 * RADIUS * (1.0 - OVERLAP)
    cols = int(math.ceil(math.sqrt(n * math.sqrt(3.0) / 2.0)))
    rows = int(math.ceil(n / cols))
    k = np.arange(n)
    row, col = k // cols, k % cols
    x = col * spacing + 0.5 * spacing * (row % 2)
    y = row * spacing * math.sqrt(3.0) / 2.0
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0.0, 2.0 * math.pi, n)
    speed = 0.2
    state = BodyState.from_arrays(
        np.full(n, SHAPE_DISC),
        np.tile([RADIUS, THICKNESS, 0.0], (n, 1)),
        x,
        y,
        density=DENSITY,
        u=speed * np.cos(ang),
        v=speed * np.sin(ang),
    )
    pad = RADIUS * (1.0 - OVERLAP)
    walls = Walls(
        float(x.min() - pad),
        float(x.max() + pad),
        float(y.min() - pad),
        float(y.max() + pad) if rows > 1 else float(y.max() + 2 * RADIUS),
    )
    return state, walls


def run(n: int = 100_000, substeps: int = 40, repeats: int = 5) -> dict[str, float]:
    """Time ``repeats`` calls of ``advance`` of ``substeps`` sub-steps each on ``n`` bodies."""
    state, walls = lattice(n)
    params = DemParams(restitution=0.5, friction=0.4)
    dt_sub = stable_substep(state, params)
    dt = substeps * dt_sub * (1.0 - 1e-6)
    t0 = time.perf_counter()
    rep = advance(state, params, None, None, None, dt, walls)  # compile / load cache
    warm = time.perf_counter() - t0
    assert rep.substeps == substeps, rep.substeps
    rates = []
    tracemalloc.start()
    for _ in range(repeats):
        t0 = time.perf_counter()
        rep = advance(state, params, None, None, None, dt, walls)
        elapsed = time.perf_counter() - t0
        rates.append(n * rep.substeps / elapsed)
    _, py_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024.0  # Linux: KiB
    contacts = int(np.sum(state.hist_count))
    return {
        "bodies": n,
        "substeps_per_call": rep.substeps,
        "first_call_s": warm,
        "median_rate": statistics.median(rates),
        "best_rate": max(rates),
        "peak_rss_mib": rss / 2**20,
        "python_peak_mib": py_peak / 2**20,
        "contacts_per_body": contacts / n,
        "max_overlap_ratio": rep.max_overlap_ratio,
    }


def main(argv: list[str]) -> None:
    args = [int(a) for a in argv[:3]]
    out = run(*args)
    import numba

    threads = numba.get_num_threads()
    print(f"DEM benchmark: {out['bodies']:,} touching discs, numba threads {threads}")
    print(f"  first call (compile or cache load): {out['first_call_s']:.1f} s")
    print(f"  sub-steps per call: {out['substeps_per_call']}")
    print(f"  contact-history entries per body: {out['contacts_per_body']:.2f}")
    print(f"  largest overlap / radius: {out['max_overlap_ratio']:.4f}")
    print(f"  median body sub-steps per second: {out['median_rate'] / 1e6:.2f} million")
    print(f"  best   body sub-steps per second: {out['best_rate'] / 1e6:.2f} million")
    print(
        f"  peak RSS: {out['peak_rss_mib']:.0f} MiB; Python-side peak: "
        f"{out['python_peak_mib']:.1f} MiB"
    )
    print("  target: >= 5 million body sub-steps per second on 2 cores")


if __name__ == "__main__":
    main(sys.argv[1:])
