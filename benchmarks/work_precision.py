"""Work-precision diagrams of the 2D schemes, and flotsim against PyClaw (issue 28).

    python benchmarks/work_precision.py [--out DIR] [--quick] [--problems radial stoker]
                                        [--seaside] [--no-pyclaw] [--threads 1 [2]]
                                        [--combos unsplit:hllc:0.5 ctu:roe:0.9 ...]
                                        [--repeats 3] [--replot]

Error against wall time, one curve per combination across resolutions, for:

- ``radial``: the circular dam break of ``bench_isotropy.py`` (10 m column of radius 50 m
  into 1 m of still water, 200 m box with walls, to t = 2 s; cells 2, 1, 0.5, 0.25 m): the
  L1 stage error (m) against the 1D radial reference (``$FLOTSIM_DATA/
  radial_dam_break_reference/wet_t2.csv``) along the x axis (measure ``axis``) and along the
  diagonal (``diagonal``), 300 radii over 1-95 m, bilinear between cell centres;
- ``stoker``: Stoker's wet dam break (10 m into 1 m) in 2D with the dam line through the
  centre of a 120 m box (walls) and its normal at 30 deg (``stoker30``) and 45 deg
  (``stoker45``) to the x axis, to t = 2 s, cells 2, 1, 0.5, 0.25 m.  The initial depth is
  the exact cell average (the fraction of each cell behind the dam, 16 x 16 sub-points), the
  same in both codes.  Measure: the L1 depth error (m) over the cells of a band 25 m either
  side of the dam and 20 m along it, against :func:`flotsim.analytic.stoker` along the
  normal; no wave reflected by a wall reaches the band by 2 s (it lies >= 28.2 m from every
  wall; the fastest signal, u + c = 13.6 m/s in the middle state, goes 27.1 m);
- ``seaside`` (``--seaside``; needs the gis extra, and about 20-30 minutes on two cores):
  the Seaside case of ``flotsim validate`` on 20, 15 and 10 cm cells, NRMSE of depth
  (``seaside_depth``) and of h u^2 (``seaside_hu2``) at B1, B4, B6 and B9 over 20-40 s (mean
  of the four gauges) against ONE 5 cm run: that of the former default (unsplit, HLLC,
  Courant number 0.5; Roe is the default since this sweep); the sensitivity to that choice
  is shown by the same errors against the 5 cm run of CTU + HLLC at 0.9 (measures
  ``*_refctu``).  flotsim only: no PyClaw set-up of
  the wet/dry Seaside basin exists here.

Combinations: ``scheme`` unsplit / split / ctu x ``riemann`` hllc / roe x Courant number
(unsplit 0.4, 0.5 -- it is unstable above about 0.5; split and CTU 0.5, 0.7, 0.9),
minmod limiter (the default; ``--combos ctu:roe:0.9:mc`` names another); and PyClaw
(optional extra ``pyclaw``; skipped with a message when clawpack is absent): the classic
wave-propagation solver unsplit with transverse corrections (``transverse_waves = 2``), Roe
with entropy fix, MC limiter, Courant number 0.9 (``cfl_max`` 1.0), walls, at the same cells
(the setup of ``bench_time_to_solution.py``).
Both codes define the 2D Courant number the same way: ``dt max(|u| + c, |v| + c) / dx``.

Timing: the stepping loop only (flotsim after a warm-up that compiles the kernels; PyClaw's
``Controller.run``, after one warm-up run), the minimum over ``--repeats`` runs (fewer for
long runs: 1 above 10 s, 2 above 3 s), resolution by resolution so the codes run side by
side while the shared machine's speed drifts.  Single-threaded by default (numba threads 1;
PyClaw is serial Fortran); ``--threads 1 2`` adds flotsim on 2 threads.  Process CPU time
is recorded next to wall time.

Output in ``--out`` (default ``benchmarks/results/work_precision``): ``work_precision.csv``
(problem, measure, code, scheme, riemann, courant, limiter, threads, cell, steps, wall_s, cpu_s,
error, mirror), one ``<measure>.png`` per error measure (log-log error against wall time,
PyClaw in black), ``work_precision.png`` (all panels), and on stdout the Pareto front per
measure, how often each combination is on it, and the figure of merit: PyClaw's wall time
divided by flotsim's at equal error (``speed-up``; interpolated in log wall against log
error along each curve), for the best flotsim combination and for each candidate default.
``mirror``: max |h - h^T| (m) of the radial run (0 for a scheme that keeps the mirror
symmetry about the diagonal).  ``--replot`` redraws and re-reports from the CSV.
``--quick``: a smoke run of a few seconds (coarse cells, three combinations, no Seaside).
"""

from __future__ import annotations

import argparse
import contextlib
import csv
import math
import os
import sys
import tempfile
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from _extras import missing, require_extra  # this script's folder is on sys.path
from bench_time_to_solution import pyclaw_controller, pyclaw_solver

G = 9.81
END = 2.0  # s, radial and Stoker
H_DEEP, H_SHALLOW = 10.0, 1.0
RADII = np.linspace(1.0, 95.0, 300)
RADIAL_HALF = 100.0  # m, half side of the radial box
STOKER_HALF = 60.0  # m, half side of the Stoker box
STOKER_BAND = (25.0, 20.0)  # m, half width across and along the dam of the measured band
STOKER_ANGLES = (30.0, 45.0)  # deg, the dam normal against the x axis
CELLS = {"radial": (2.0, 1.0, 0.5, 0.25), "stoker": (2.0, 1.0, 0.5, 0.25),
         "seaside": (0.2, 0.15, 0.1)}
QUICK_CELLS = {"radial": (4.0, 2.0), "stoker": (4.0, 2.0)}
SEASIDE_REF_CELL = 0.05
SEASIDE_REFS = {"": ("unsplit", "hllc", 0.5, "minmod"), "_refctu": ("ctu", "hllc", 0.9, "minmod")}
COURANTS = {"unsplit": (0.4, 0.5), "split": (0.5, 0.7, 0.9), "ctu": (0.5, 0.7, 0.9)}
RIEMANNS = ("hllc", "roe")
QUICK_COMBOS = (("unsplit", "hllc", 0.5, "minmod"), ("ctu", "hllc", 0.9, "minmod"),
                ("split", "roe", 0.9, "minmod"))
#: the former default (HLLC), then the candidates the README weighs (unsplit + Roe, the
#: default since 2026-12-24, second)
CANDIDATES = tuple((s, r, c, "minmod") for s, r, c in (
    ("unsplit", "hllc", 0.5), ("unsplit", "roe", 0.5), ("ctu", "hllc", 0.9), ("ctu", "roe", 0.9),
    ("split", "hllc", 0.9), ("split", "roe", 0.9)))
PYCLAW = ("pyclaw", "roe", 0.9, "mc")
FIELDS = ("problem", "measure", "code", "scheme", "riemann", "courant", "limiter", "threads",
          "cell",
          "steps", "wall_s", "cpu_s", "error", "mirror")


@dataclass
class Row:
    problem: str
    measure: str
    code: str
    scheme: str
    riemann: str
    courant: float
    limiter: str
    threads: int
    cell: float
    steps: int
    wall_s: float
    cpu_s: float
    error: float
    mirror: float = float("nan")

    @property
    def key(self) -> tuple:
        """What identifies the run and measure (rows of a rerun replace those of the same
        key)."""
        return (self.measure, self.code, self.scheme, self.riemann, self.courant,
                self.limiter, self.threads, self.cell)

    @property
    def combo(self) -> str:
        if self.code == "pyclaw":
            return "PyClaw"
        return f"{self.scheme} {self.riemann} {self.courant:g}" + (
            f" {self.limiter}" if self.limiter != "minmod" else "") + (
            f" ({self.threads} thr)" if self.threads != 1 else "")


# ------------------------------------------------------------------ problems (initial states)
def radial_depth(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Initial depth of the circular dam break at cell centres (as bench_isotropy.py)."""
    return np.where(np.hypot(x, y) <= 50.0, H_DEEP, H_SHALLOW)


def stoker_depth(x: np.ndarray, y: np.ndarray, dx: float, angle: float) -> np.ndarray:
    """Initial depth of the rotated Stoker problem: the exact cell average of 10 m behind
    (normal coordinate s < 0) and 1 m in front of the dam line through the origin (16 x 16
    sub-points per cell)."""
    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    offs = (np.arange(16) + 0.5) / 16 - 0.5
    frac = np.zeros_like(x, dtype=float)
    for ox in offs:
        for oy in offs:
            frac += ((x + ox * dx) * c + (y + oy * dx) * s < 0.0)
    frac /= 16 * 16
    return H_SHALLOW + (H_DEEP - H_SHALLOW) * frac


def radial_reference(r: np.ndarray) -> np.ndarray:
    """Stage (m) of the 1D radial reference at radii ``r``, t = 2 s."""
    from flotsim import analytic
    from flotsim.validation.core import default_data_dir

    ref = analytic.radial_dam_break_reference(
        default_data_dir() / "radial_dam_break_reference" / "wet_t2.csv")
    r_ref = ref.iloc[:, 0].to_numpy()
    order = np.argsort(r_ref, kind="stable")
    return np.interp(r, r_ref[order], ref.iloc[:, 1].to_numpy()[order])


def radial_errors(x: np.ndarray, y: np.ndarray, level: np.ndarray) -> dict[str, float]:
    """L1 stage error (m) along the axis and along the diagonal; ``level`` is (ny, nx) on
    cell centres ``x`` (nx), ``y`` (ny)."""
    from scipy.interpolate import RegularGridInterpolator

    f = RegularGridInterpolator((y, x), level, bounds_error=False, fill_value=None)
    d = RADII / np.sqrt(2.0)
    ref = radial_reference(RADII)
    axis = f(np.column_stack([np.zeros_like(RADII), RADII]))
    diag = f(np.column_stack([d, d]))
    return {"axis": float(np.mean(np.abs(axis - ref))),
            "diagonal": float(np.mean(np.abs(diag - ref)))}


def stoker_error(xx: np.ndarray, yy: np.ndarray, depth: np.ndarray, angle: float) -> float:
    """L1 depth error (m) over the band's cells against Stoker's exact solution at t = 2 s."""
    from flotsim.analytic import stoker

    c, s = math.cos(math.radians(angle)), math.sin(math.radians(angle))
    normal = xx * c + yy * s
    along = -xx * s + yy * c
    band = (np.abs(normal) <= STOKER_BAND[0]) & (np.abs(along) <= STOKER_BAND[1])
    h, _ = stoker(normal[band], END, h_left=H_DEEP, h_right=H_SHALLOW, x0=0.0, g=G)
    return float(np.mean(np.abs(depth[band] - h)))


# ------------------------------------------------------------------ the two codes
def _timed(run, repeats: int):
    """Call ``run()`` (returns (result, wall, cpu)) up to ``repeats`` times (1 if it took
    over 10 s, 2 over 3 s); the last result and the minimum wall and CPU times."""
    walls, cpus = [], []
    for k in range(max(1, repeats)):
        result, wall, cpu = run()
        walls.append(wall)
        cpus.append(cpu)
        if (wall > 10.0) or (wall > 3.0 and k >= 1):
            break
    return result, min(walls), min(cpus)


def flotsim_model(problem: str, cell: float, scheme: str, riemann: str, angle: float = 0.0,
                  limiter: str = "minmod"):
    from flotsim.grid import Grid
    from flotsim.swe.model import ShallowWaterModel, SWEParameters

    half = RADIAL_HALF if problem == "radial" else STOKER_HALF
    grid = Grid(-half, half, -half, half, cell)
    xx, yy = grid.centres()
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)),
                              SWEParameters(gravity=G, scheme=scheme, riemann=riemann,
                                            limiter=limiter))
    model.set_state(radial_depth(xx, yy) if problem == "radial"
                    else stoker_depth(xx, yy, cell, angle))
    return model


_WARM: set = set()
#: before each run, wait while this file exists (``--pause-file``)
PAUSE: list[Path] = []


def _pause() -> None:
    while PAUSE and PAUSE[0].exists():
        time.sleep(10.0)


def _warm_up(model) -> None:
    """Compile (or load) the kernels ``model`` runs: two steps of it, once per scheme, solver,
    limiter and kernel family (serial below ``kernels.SERIAL_CELLS`` cells, block-parallel
    above: each compiles on its first call)."""
    from flotsim.swe import kernels

    p = model.parameters
    key = (p.scheme, p.riemann, p.limiter, model.grid.cells >= kernels.SERIAL_CELLS)
    if key in _WARM:
        return
    for _ in range(2):
        model.time_step(model.max_time_step(0.5))
    _WARM.add(key)


def run_flotsim(problem: str, cell: float, scheme: str, riemann: str, courant: float,
                limiter: str, angle: float, repeats: int):
    """Final model, steps, wall and CPU seconds (the stepping loop) of one flotsim run."""
    from flotsim.validation.core import run_to

    _warm_up(flotsim_model(problem, cell, scheme, riemann, angle, limiter))

    def once():
        _pause()
        m = flotsim_model(problem, cell, scheme, riemann, angle, limiter)
        w, c = time.perf_counter(), time.process_time()
        run_to(m, END, courant)
        return m, time.perf_counter() - w, time.process_time() - c

    m, wall, cpu = _timed(once, repeats)
    if not np.all(np.isfinite(m.depth)):
        raise FloatingPointError("non-finite depth")
    return m, m.steps, wall, cpu


def pyclaw_modules():
    """``(pyclaw, riemann)`` of clawpack, imported in a scratch folder (PyClaw writes
    pyclaw.log where it is imported and run)."""
    with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
        from clawpack import pyclaw, riemann
    return pyclaw, riemann


def run_pyclaw(problem: str, cell: float, angle: float, repeats: int):
    """Depth (ny, nx), steps, wall and CPU seconds (``Controller.run``) of one PyClaw run:
    unsplit with transverse corrections, Roe with entropy fix, MC, Courant number 0.9."""
    pyclaw, riemann = pyclaw_modules()
    half = RADIAL_HALF if problem == "radial" else STOKER_HALF
    n = int(round(2 * half / cell))

    def controller(n_cells: int, h_cell: float):
        solver = pyclaw_solver(pyclaw, riemann)
        domain = pyclaw.Domain([pyclaw.Dimension(-half, half, n_cells, name="x"),
                                pyclaw.Dimension(-half, half, n_cells, name="y")])
        state = pyclaw.State(domain, 3)
        state.problem_data["grav"] = G
        xc, yc = state.p_centers  # (nx, ny)
        state.q[0] = (radial_depth(xc, yc) if problem == "radial"
                      else stoker_depth(xc, yc, h_cell, angle))
        state.q[1] = 0.0
        state.q[2] = 0.0
        return pyclaw_controller(pyclaw, state, domain, solver, END, keep_copy=False)

    def once():
        _pause()
        claw = controller(n, cell)
        with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
            w, c = time.perf_counter(), time.process_time()
            claw.run()
            wall, cpu = time.perf_counter() - w, time.process_time() - c
        return claw, wall, cpu

    if not _WARM.issuperset({"pyclaw"}):
        with tempfile.TemporaryDirectory() as tmp, contextlib.chdir(tmp):
            controller(20, 2 * half / 20).run()
        _WARM.add("pyclaw")
    claw, wall, cpu = _timed(once, repeats)
    t = float(claw.solution.t)
    if abs(t - END) > 1e-9:
        raise RuntimeError(f"PyClaw stopped at t = {t}")
    return (claw.solution.state.q[0].T.copy(), int(claw.solver.status["numsteps"]), wall, cpu)


def grid_centres(problem: str, cell: float) -> tuple[np.ndarray, np.ndarray]:
    half = RADIAL_HALF if problem == "radial" else STOKER_HALF
    n = int(round(2 * half / cell))
    c = -half + (np.arange(n) + 0.5) * cell
    return c, c


def measure_rows(problem: str, code: str, scheme: str, riemann: str, courant: float,
                 limiter: str, threads: int, cell: float, steps: int, wall: float, cpu: float,
                 depth: np.ndarray, angle: float) -> list[Row]:
    """The rows of one run: one per error measure of its problem."""
    x, y = grid_centres(problem, cell)
    base = dict(problem=problem, code=code, scheme=scheme, riemann=riemann, courant=courant,
                limiter=limiter, threads=threads, cell=cell, steps=steps, wall_s=wall, cpu_s=cpu)
    if problem == "radial":
        mirror = float(np.abs(depth - depth.T).max())
        return [Row(measure=k, error=v, mirror=mirror, **base)
                for k, v in radial_errors(x, y, depth).items()]  # flat bed: stage = depth
    xx, yy = np.meshgrid(x, y)
    return [Row(measure=f"stoker{angle:g}", error=stoker_error(xx, yy, depth, angle), **base)]


# ------------------------------------------------------------------ Seaside
def seaside_run(folder: Path, cell: float, scheme: str, riemann: str, courant: float,
                limiter: str):
    """One Seaside run (the set-up of ``flotsim validate``): result, wall and CPU seconds of
    the stepping loop (gauge sampling included)."""
    from flotsim.validation import nthmp

    if limiter != "minmod":
        raise ValueError("the Seaside set-up takes the default limiter only")
    _warm_up(nthmp.seaside_model(folder, cell, scheme=scheme, riemann=riemann))
    _pause()
    model = nthmp.seaside_model(folder, cell, scheme=scheme, riemann=riemann)
    table = nthmp.seaside_gauges(folder)
    rec = nthmp.PointSeries.at(model, table[["x_m", "y_m"]].to_numpy(dtype=float))
    w, c = time.perf_counter(), time.process_time()
    steps = nthmp.run_recording(model, nthmp.SEASIDE_END, courant, rec.sample)
    wall, cpu = time.perf_counter() - w, time.process_time() - c
    t, depth = rec.series("depth")
    _, level = rec.series("level")
    _, u = rec.series("u")
    res = nthmp.SeasideResult(list(table["gauge"]), t, depth, level, u, steps,
                              model.grid.cells, model.redone_steps)
    return res, wall, cpu


def seaside_distance(run, ref, gauge: str, what: str) -> float:
    """NRMSE over 20-40 s of ``run`` against ``ref`` at ``gauge`` (normalised by the
    reference's range), as ``seaside_schemes.py``."""
    from flotsim.validation import nthmp

    def series(res):
        k = res.names.index(gauge)
        h = res.depth[:, k]
        return res.t, (h if what == "depth" else h * res.u[:, k] ** 2)

    t, r = series(ref)
    keep = (t >= nthmp.SEASIDE_WINDOW[0]) & (t <= nthmp.SEASIDE_WINDOW[1])
    tr, v = series(run)
    return nthmp.nrmse(np.interp(t[keep], tr, v), r[keep])


def seaside_sweep(folder: Path, combos, threads: int, log) -> list[Row]:
    from flotsim.validation import nthmp

    refs = {}
    for tag, (scheme, riemann, courant, limiter) in SEASIDE_REFS.items():
        res, wall, _ = seaside_run(folder, SEASIDE_REF_CELL, scheme, riemann, courant,
                                   limiter)
        refs[tag] = res
        log(f"seaside reference {scheme} {riemann} {courant:g}, 5 cm: {res.steps} steps, "
            f"{wall:.1f} s")
    rows = []
    for cell in CELLS["seaside"]:
        for scheme, riemann, courant, limiter in combos:
            try:
                res, wall, cpu = seaside_run(folder, cell, scheme, riemann, courant, limiter)
            except Exception as exc:  # a blow-up is a result here
                log(f"seaside {scheme} {riemann} {courant:g} {cell:g} m failed: {exc}")
                continue
            for tag, ref in refs.items():
                for what, name in (("depth", "seaside_depth"), ("flux", "seaside_hu2")):
                    err = float(np.mean([seaside_distance(res, ref, g, what)
                                         for g in nthmp.SEASIDE_STREET_GAUGES]))
                    rows.append(Row("seaside", name + tag, "flotsim", scheme, riemann,
                                    courant, limiter, threads, cell, res.steps, wall, cpu, err))
            log(f"seaside {scheme:7s} {riemann:4s} {courant:3g} {cell:5g} m "
                f"{res.steps:6d} steps {wall:7.2f} s")
    return rows


# ------------------------------------------------------------------ analysis
def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the points ``(wall, error)`` that no other point beats in both (no other
    point has wall <= and error <= with one of them strictly less), by increasing wall."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front


def wall_at_error(curve: list[tuple[float, float]], error: float) -> float:
    """Wall time (s) of a curve ``[(wall, error), ...]`` at ``error``, interpolated linearly
    in log wall against log error between its Pareto points (the curve's points that no
    other of its points beats); NaN outside their error range."""
    front = [curve[i] for i in pareto_front(curve)]  # wall up, error down
    if not front:
        return math.nan
    le = np.log([e for _, e in front])[::-1]
    lw = np.log([w for w, _ in front])[::-1]
    x = math.log(error)
    if x < le[0] - 1e-12 or x > le[-1] + 1e-12:
        return math.nan
    return float(np.exp(np.interp(x, le, lw)))


def wall_at_error_extrapolated(curve: list[tuple[float, float]],
                               error: float) -> tuple[float, bool]:
    """:func:`wall_at_error`, or beyond the curve's error range the line through its two
    nearest Pareto points (log-log); and whether it was extrapolated."""
    w = wall_at_error(curve, error)
    if w == w:
        return w, False
    front = [curve[i] for i in pareto_front(curve)]
    if len(front) < 2:
        return math.nan, True
    (w0, e0), (w1, e1) = (front[-2:] if error < front[-1][1] else front[:2])
    slope = math.log(w1 / w0) / math.log(e1 / e0)
    return float(w1 * math.exp(slope * math.log(error / e1))), True


def speedup(flot: list[tuple[float, float]], claw: list[tuple[float, float]]) -> list[float]:
    """PyClaw's wall time / flotsim's at equal error, at each PyClaw point whose error lies
    on flotsim's curve and at each flotsim point on PyClaw's."""
    out = []
    for w, e in claw:
        f = wall_at_error(flot, e)
        if f == f:
            out.append(w / f)
    for w, e in flot:
        c = wall_at_error(claw, e)
        if c == c:
            out.append(c / w)
    return out


def curves(rows: list[Row], measure: str) -> dict[str, list[Row]]:
    out: dict[str, list[Row]] = {}
    for r in rows:
        if r.measure == measure and math.isfinite(r.error):
            out.setdefault(r.combo, []).append(r)
    for v in out.values():
        v.sort(key=lambda r: -r.cell)
    return out


def report(rows: list[Row], log, clock: str = "wall_s") -> None:
    """Print, per measure, the Pareto front (single-threaded runs) and the flotsim-only one,
    and the speed-up at equal error against PyClaw, on ``clock`` (``wall_s`` or ``cpu_s``:
    process CPU time, which a shared machine's other load inflates less)."""
    what = "wall" if clock == "wall_s" else "CPU"
    measures = list(dict.fromkeys(r.measure for r in rows))
    on_front: dict[str, int] = {}
    points_on_front: dict[str, int] = {}
    table: dict[str, dict[str, float]] = {}
    for measure in measures:
        cs = curves(rows, measure)
        pts = [(getattr(r, clock), r.error, name, r.cell) for name, rs in cs.items() for r in rs
               if r.threads == 1]
        log(f"\n== {measure}: Pareto front, {what} time (single-threaded; s, error, "
            "combination, cell)")
        for i in pareto_front([(p[0], p[1]) for p in pts]):
            w, e, name, cell = pts[i]
            log(f"   {w:9.3f} {e:9.5f}  {name:22s} {cell:g} m")
        flot = [p for p in pts if p[2] != "PyClaw"]
        fi = pareto_front([(p[0], p[1]) for p in flot])
        for n in {flot[i][2] for i in fi}:
            on_front[n] = on_front.get(n, 0) + 1
        for i in fi:
            points_on_front[flot[i][2]] = points_on_front.get(flot[i][2], 0) + 1
        log("   flotsim-only front: " + ", ".join(
            f"{flot[i][2]} @ {flot[i][3]:g} m" for i in fi))
        if "PyClaw" not in cs:
            continue
        claw = [(getattr(r, clock), r.error) for r in cs["PyClaw"]]
        log(f"   speed-up at equal error (PyClaw {what} / flotsim {what}; median [min-max] of "
            "the interpolated points):")
        best = None
        for name, rs in cs.items():
            if name == "PyClaw":
                continue
            sp = speedup([(getattr(r, clock), r.error) for r in rs], claw)
            if not sp:
                continue
            med = float(np.median(sp))
            if best is None or med > best[1]:
                best = (name, med)
            cand = tuple(getattr(rs[0], k) for k in ("scheme", "riemann", "courant", "limiter"))
            if cand in CANDIDATES or "thr" in name or rs[0].limiter != "minmod":
                # at the errors of PyClaw's two finest runs (the resolved regime)
                at = []
                for r in sorted(cs["PyClaw"], key=lambda r: r.cell)[:2]:
                    f, extra = wall_at_error_extrapolated(
                        [(getattr(q, clock), q.error) for q in rs], r.error)
                    at.append(f"{getattr(r, clock) / f:5.1f}x{'*' if extra else ' '} "
                              f"@{r.cell:g} m")
                    table.setdefault(name, {})[f"{measure} @{r.cell:g}"] = (
                        getattr(r, clock) / f, extra)
                log(f"     {name:24s} {med:6.1f}x [{min(sp):.1f}-{max(sp):.1f}] "
                    f"({len(sp)} pts); at PyClaw's finest errors: " + ", ".join(at))
        if best:
            log(f"     best (median): {best[0]} {best[1]:.1f}x")
    log(f"\nflotsim-only fronts ({what} time): measures on which each combination has a "
        "point, and its points on them")
    for n, k in sorted(on_front.items(), key=lambda kv: (-kv[1], -points_on_front[kv[0]])):
        log(f"   {n:24s} {k} of {len(measures)} measures, {points_on_front[n]} points")
    if table:
        ms = list(dict.fromkeys(k for v in table.values() for k in v))
        log(f"\nspeed-up over PyClaw ({what} time / flotsim's at PyClaw's error, PyClaw's "
            "two finest runs; * extrapolated beyond flotsim's finest run):")
        log(f"   {'':22s} " + " ".join(f"{m:>15s}" for m in ms))
        for n, v in table.items():
            log(f"   {n:22s} " + " ".join(
                f"{v[m][0]:14.1f}{'*' if v[m][1] else 'x'}" if m in v else f"{'-':>15s}"
                for m in ms))


def plot(rows: list[Row], out: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    measures = list(dict.fromkeys(r.measure for r in rows))
    styles = {"unsplit": "-", "split": "--", "ctu": ":"}
    colors = {("hllc", 0.3): "#9ecae1", ("hllc", 0.4): "#4292c6", ("hllc", 0.5): "#08519c",
              ("hllc", 0.7): "#6baed6", ("hllc", 0.9): "#08306b",
              ("roe", 0.3): "#fdae6b", ("roe", 0.4): "#f16913", ("roe", 0.5): "#d94801",
              ("roe", 0.7): "#fd8d3c", ("roe", 0.9): "#7f2704",
              ("hll", 0.5): "#74c476", ("hll", 0.7): "#41ab5d", ("hll", 0.9): "#005a32"}
    markers = {0.3: "v", 0.4: "<", 0.5: "o", 0.7: "s", 0.9: "^"}

    def draw(ax, measure):
        for name, rs in curves(rows, measure).items():
            w = [r.wall_s for r in rs]
            e = [r.error for r in rs]
            r0 = rs[0]
            if r0.code == "pyclaw":
                ax.plot(w, e, "k-", marker="D", lw=2.2, label="PyClaw (Roe, MC, transverse, 0.9)")
            else:
                ax.plot(w, e, styles.get(r0.scheme, "-"), marker=markers.get(r0.courant, "."),
                        color=colors.get((r0.riemann, r0.courant), "grey"), ms=4, lw=1.2,
                        alpha=0.9 if r0.threads == 1 else 0.5, label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("wall time (s, stepping loop)")
        ax.set_ylabel("L1 error (m)" if not measure.startswith("seaside") else "NRMSE")
        ax.set_title(measure)
        ax.grid(True, which="both", alpha=0.3)

    paths = []
    for measure in measures:
        fig, ax = plt.subplots(figsize=(7.5, 5.5))
        draw(ax, measure)
        ax.legend(fontsize=6, ncol=2)
        p = out / f"{measure}.png"
        fig.tight_layout()
        fig.savefig(p, dpi=120)
        plt.close(fig)
        paths.append(p)
    n = len(measures)
    cols = min(n, 2)
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(6.5 * cols,
                                                                    4.8 * ((n + cols - 1) // cols)),
                             squeeze=False)
    for ax, measure in zip(axes.flat, measures, strict=False):
        draw(ax, measure)
    for ax in list(axes.flat)[n:]:
        ax.axis("off")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=6, fontsize=7)
    fig.tight_layout(rect=(0, 0.09, 1, 1))
    p = out / "work_precision.png"
    fig.savefig(p, dpi=110)
    plt.close(fig)
    paths.append(p)
    return paths


def read_csv(path: Path) -> list[Row]:
    rows = []
    with path.open() as f:
        for d in csv.DictReader(f):
            rows.append(Row(d["problem"], d["measure"], d["code"], d["scheme"], d["riemann"],
                            float(d["courant"]), d.get("limiter", "minmod"),
                            int(d["threads"]), float(d["cell"]),
                            int(d["steps"]), float(d["wall_s"]), float(d["cpu_s"]),
                            float(d["error"]), float(d["mirror"] or "nan")))
    return rows


def write_csv(rows: list[Row], path: Path) -> None:
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow(asdict(r))


# ------------------------------------------------------------------ main
def all_combos(riemanns) -> list[tuple[str, str, float, str]]:
    return [(s, r, c, "minmod") for s in ("unsplit", "split", "ctu") for r in riemanns
            for c in COURANTS[s]]


def parse_combo(text: str) -> tuple[str, str, float, str]:
    """``scheme:riemann:courant[:limiter]`` (limiter minmod when left out)."""
    scheme, riemann, courant, *limiter = text.split(":")
    return scheme, riemann, float(courant), (limiter[0] if limiter else "minmod")


def sweep(problems, combos, threads_list, repeats: int, with_pyclaw: bool, quick: bool,
          log, only_cells=None) -> list[Row]:
    from numba import set_num_threads

    cells = QUICK_CELLS if quick else CELLS
    rows: list[Row] = []
    cases = []
    if "radial" in problems:
        cases.append(("radial", 0.0))
    if "stoker" in problems:
        cases += [("stoker", a) for a in (STOKER_ANGLES[:1] if quick else STOKER_ANGLES)]
    for problem, angle in cases:
        tag = problem + (f"{angle:g}" if problem == "stoker" else "")
        for cell in cells[problem]:
            if only_cells and not any(abs(cell - c) < 1e-9 for c in only_cells):
                continue
            for threads in threads_list:
                set_num_threads(threads)
                for scheme, riemann, courant, limiter in combos:
                    try:
                        m, steps, wall, cpu = run_flotsim(problem, cell, scheme, riemann,
                                                          courant, limiter, angle, repeats)
                    except Exception as exc:  # a blow-up is a result here
                        log(f"{tag} {scheme} {riemann} {courant:g} {cell:g} m failed: {exc}")
                        continue
                    new = measure_rows(problem, "flotsim", scheme, riemann, courant, limiter,
                                       threads,
                                       cell, steps, wall, cpu, m.depth, angle)
                    rows += new
                    log(f"{tag:9s} {scheme:7s} {riemann:4s} {courant:3g} {limiter[:3]} {threads}t "
                        f"{cell:5g} m "
                        f"{steps:5d} steps {wall:8.3f} s (cpu {cpu:8.3f}) "
                        + " ".join(f"{r.measure} {r.error:.5f}" for r in new))
            set_num_threads(1)
            if with_pyclaw:
                depth, steps, wall, cpu = run_pyclaw(problem, cell, angle, repeats)
                new = measure_rows(problem, "pyclaw", *PYCLAW, 1, cell, steps, wall, cpu,
                                   depth, angle)
                rows += new
                log(f"{tag:9s} PyClaw             {cell:5g} m {steps:5d} steps {wall:8.3f} s "
                    f"(cpu {cpu:8.3f}) " + " ".join(f"{r.measure} {r.error:.5f}" for r in new))
    return rows


def main(argv: list[str] | None = None) -> list[Row]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path,
                    default=Path(__file__).resolve().parent / "results" / "work_precision")
    ap.add_argument("--quick", action="store_true", help="smoke run of a few seconds")
    ap.add_argument("--problems", nargs="*", default=["radial", "stoker"],
                    choices=["radial", "stoker"], help="(none: --seaside only)")
    ap.add_argument("--pause-file", type=Path, default=None,
                    help="before each run, wait while this file exists (a shared machine's "
                         "quiet flag)")
    ap.add_argument("--seaside", action="store_true",
                    help="add the Seaside gauges against a 5 cm run (gis extra; ~30 min)")
    ap.add_argument("--no-pyclaw", action="store_true")
    ap.add_argument("--threads", type=int, nargs="+", default=[1],
                    help="numba threads of flotsim (default 1; PyClaw is serial)")
    ap.add_argument("--riemann", nargs="+", default=list(RIEMANNS))
    ap.add_argument("--combos", nargs="+", type=parse_combo, default=None,
                    help="scheme:riemann:courant[:limiter] (default: every scheme x --riemann x "
                         "Courant number)")
    ap.add_argument("--seaside-combos", nargs="+", type=parse_combo, default=None,
                    help="combinations for --seaside (default: those of --combos)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--append", action="store_true",
                    help="add the rows to the CSV in --out (replacing rows of the same run) "
                         "instead of replacing it")
    ap.add_argument("--cells", type=float, nargs="+", default=None,
                    help="only these cell sizes (m) of the radial and Stoker problems")
    ap.add_argument("--replot", action="store_true",
                    help="only redraw and report from the CSV in --out")
    a = ap.parse_args(argv)
    if a.seaside:
        require_extra(__file__, "gis", "rasterio", why="for --seaside")
    a.out.mkdir(parents=True, exist_ok=True)
    if a.pause_file:
        PAUSE[:] = [a.pause_file]
    path = a.out / "work_precision.csv"
    lines: list[str] = []

    def log(text: str = "") -> None:
        print(text, flush=True)
        lines.append(text)

    if a.replot:
        rows = read_csv(path)
    else:
        os.environ.setdefault("OMP_NUM_THREADS", "1")
        from flotsim.benchmark import machine_description

        combos = a.combos or (list(QUICK_COMBOS) if a.quick else all_combos(a.riemann))
        with_pyclaw = not a.no_pyclaw
        if with_pyclaw and missing("clawpack"):
            log('PyClaw skipped: clawpack is not installed (extra pyclaw: pip install '
                '"flotsim[pyclaw]", which needs gfortran)')
            with_pyclaw = False
        log(f"machine: {machine_description()}")
        log(f"flotsim threads {a.threads}, PyClaw serial; wall = min over up to "
            f"{a.repeats} runs of the stepping loop")
        new = sweep(a.problems, combos, a.threads, a.repeats, with_pyclaw, a.quick, log,
                    a.cells)
        if a.seaside:
            from numba import set_num_threads

            from flotsim.validation.core import default_data_dir
            from flotsim.validation.nthmp import SEASIDE

            set_num_threads(a.threads[0])
            folder = default_data_dir() / SEASIDE
            new += seaside_sweep(folder, a.seaside_combos or combos, a.threads[0], log)
        rows = read_csv(path) if a.append and path.is_file() else []
        keys = {r.key for r in new}
        rows = [r for r in rows if r.key not in keys] + new
        write_csv(rows, path)
        log(f"\nwrote {path}")
    report(rows, log)
    report(rows, log, "cpu_s")
    for p in plot(rows, a.out):
        log(f"wrote {p}")
    (a.out / ("report_replot.txt" if a.replot else "report.txt")).write_text(
        "\n".join(lines) + "\n")
    return rows


if __name__ == "__main__":
    sys.exit(main() and 0)
