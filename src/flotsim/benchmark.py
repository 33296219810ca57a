"""Throughput benchmark of the shallow-water step: a standard 2D wet/dry dam break.

A square 100 m x 100 m basin with walls, water 1 m deep west of x = 50 m and a dry bed east
of it, second order (MUSCL-Hancock, minmod, HLLC), Courant number 0.5.  After a warm-up
(compilation and 20 steps) the time of ``steps`` steps is measured ``repeats`` times; the
median gives cell updates per second.  The memory is reported per cell: the bytes of the
arrays the model holds (:func:`array_bytes`) and the peak resident memory of the process.
"""

from __future__ import annotations

import dataclasses
import platform
import resource
import statistics
import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import get_num_threads

from flotsim.grid import Grid
from flotsim.swe.model import ShallowWaterModel, SWEParameters


def _read(path: str) -> str:
    try:
        with open(path) as f:
            return f.read()
    except OSError:
        return ""


def machine_description() -> str:
    """The machine in one line, for benchmark reports: CPU model, logical CPUs, and on Linux
    the L2 and L3 cache sizes (speed ratios between codes depend on them; a grid that fits in
    the last-level cache runs faster), e.g. ``"Intel(R) Xeon(R) Processor, 2 CPUs, L2 2048K,
    L3 491520K"``.  Falls back to :func:`platform.machine` where nothing more is known."""
    import os

    model = ""
    for line in _read("/proc/cpuinfo").splitlines():
        if line.lower().startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    parts = [model or platform.processor() or platform.machine(), f"{os.cpu_count()} CPUs"]
    base = "/sys/devices/system/cpu/cpu0/cache"
    for index in range(8):
        level = _read(f"{base}/index{index}/level").strip()
        kind = _read(f"{base}/index{index}/type").strip()
        size = _read(f"{base}/index{index}/size").strip()
        if level in ("2", "3") and kind in ("Unified", "Data") and size:
            parts.append(f"L{level} {size}")
    return ", ".join(parts)


def _root(a: np.ndarray) -> np.ndarray:
    """The array that owns the memory of ``a`` (``a`` itself unless it is a view)."""
    while isinstance(a.base, np.ndarray):
        a = a.base
    return a


def array_bytes(obj: Any) -> dict[str, int]:
    """The NumPy arrays that ``obj`` holds, and their sizes (bytes).

    Walks the attributes of ``obj`` (e.g. a :class:`~flotsim.swe.model.ShallowWaterModel`)
    and, inside them, tuples (named ones included), lists, dicts and dataclasses.  Each
    block of memory is counted once, as its owning array's ``nbytes``, under the first
    attribute path that reaches it (views such as ``model.source_x`` count as the array they
    view; one stand-in array shared by several kernel arguments counts once).

    Parameters
    ----------
    obj : object
        The object to measure.

    Returns
    -------
    dict
        Attribute path (e.g. ``"_eta"``, ``"_ws.wall_x"``) -> bytes, largest first.
    """
    found: dict[int, tuple[str, int]] = {}
    seen: set[int] = set()

    def walk(value: Any, path: str) -> None:
        if isinstance(value, np.ndarray):
            root = _root(value)
            if id(root) not in found:
                found[id(root)] = (path, int(root.nbytes))
            return
        if id(value) in seen or isinstance(value, str | bytes | int | float | complex):
            return
        seen.add(id(value))
        if isinstance(value, tuple) and hasattr(value, "_fields"):  # a NamedTuple
            for name in value._fields:
                walk(getattr(value, name), f"{path}.{name}")
        elif isinstance(value, tuple | list):
            for k, v in enumerate(value):
                walk(v, f"{path}[{k}]")
        elif isinstance(value, dict):
            for k, v in value.items():
                walk(v, f"{path}[{k!r}]")
        elif dataclasses.is_dataclass(value) and not isinstance(value, type):
            for f in dataclasses.fields(value):
                walk(getattr(value, f.name), f"{path}.{f.name}")

    seen.add(id(obj))
    for name, value in vars(obj).items():
        walk(value, name)
    return dict(sorted(found.values(), key=lambda item: -item[1]))


def _peak_rss_mib() -> float:
    """Peak resident memory of this process so far (MiB; Linux reports KiB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


@dataclass
class BenchmarkResult:
    """Figures of one benchmark run.

    ``peak_memory_mib`` is the peak resident memory of the process (MiB), ``rss_before_mib``
    the same before the model was made (the interpreter, NumPy, Numba; MiB) and
    ``model_bytes`` the bytes of the arrays the model holds (:func:`array_bytes`).
    """

    cells: int
    steps: int
    repeats: int
    seconds_per_step: list[float]
    peak_memory_mib: float
    threads: int
    model_bytes: int = 0
    rss_before_mib: float = 0.0

    @property
    def median_updates_per_second(self) -> float:
        """Median cell updates per second."""
        return self.cells / statistics.median(self.seconds_per_step)

    @property
    def model_bytes_per_cell(self) -> float:
        """Bytes of the model's arrays per cell (B)."""
        return self.model_bytes / self.cells

    @property
    def peak_bytes_per_cell(self) -> float:
        """Peak resident memory of the process per cell (B)."""
        return self.peak_memory_mib * 2.0**20 / self.cells

    @property
    def peak_above_start_bytes_per_cell(self) -> float:
        """Peak resident memory above that before the model was made, per cell (B)."""
        return (self.peak_memory_mib - self.rss_before_mib) * 2.0**20 / self.cells


def dam_break_model(n: int, downstream: float = 0.0) -> ShallowWaterModel:
    """The benchmark's model on ``n x n`` cells, set to its initial state.

    ``downstream`` is the initial depth (m) east of the dam: 0 for the standard wet/dry
    benchmark, > 0 for a fully wet variant.
    """
    grid = Grid(0.0, 100.0, 0.0, 100.0, 100.0 / n)
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(limiter="minmod", riemann="hllc"))
    # the levels of the cells' centres, from the row of x (no whole-grid coordinate arrays)
    model.set_state(np.broadcast_to(np.where(grid.x < 50.0, 1.0, downstream),
                                    (grid.ny, grid.nx)))
    return model


def run_benchmark(n: int = 1000, steps: int = 20, repeats: int = 3,
                  downstream: float = 0.0) -> BenchmarkResult:
    """Time ``repeats`` batches of ``steps`` steps on ``n x n`` cells (see
    :func:`dam_break_model` for ``downstream``)."""
    before = _peak_rss_mib()
    model = dam_break_model(n, downstream)
    for _ in range(20):
        model.time_step(model.max_time_step(0.5))
    per_step = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(steps):
            model.time_step(model.max_time_step(0.5))
        per_step.append((time.perf_counter() - t0) / steps)
    return BenchmarkResult(model.grid.cells, steps, repeats, per_step, _peak_rss_mib(),
                           get_num_threads(), sum(array_bytes(model).values()), before)


def print_report(r: BenchmarkResult) -> None:
    """Print the figures of a benchmark run."""
    side = int(round(r.cells ** 0.5))
    print("flotsim bench: 2D wet/dry dam break, second order (MUSCL-Hancock, HLLC, minmod)")
    print(f"  grid            {side} x {side} = {r.cells:,} cells")
    print(f"  machine         {machine_description()}, {r.threads} numba threads")
    print("  per step        " + ", ".join(f"{1e3 * s:.1f}" for s in r.seconds_per_step)
          + " ms (mean of "
          f"{r.steps} steps per repeat; the throughput below is their median)")
    print(f"  throughput      {r.median_updates_per_second / 1e6:.1f} M cell updates/s (median)")
    print(f"  peak memory     {r.peak_memory_mib:.0f} MiB (resident; {r.rss_before_mib:.0f} MiB "
          "before the model was made)")
    print(f"  bytes per cell  {r.model_bytes_per_cell:.1f} B in the model's arrays; peak "
          f"resident {r.peak_bytes_per_cell:.0f} B, {r.peak_above_start_bytes_per_cell:.0f} B "
          "above that before the model")
