"""Figures and animations of a finished (or interrupted) run, made from its output files only.

Every function takes the run's output directory and reads what it needs from there, never
from model objects, so it works on old runs, on runs that stopped early and on copies:

=============================  =====================  ====================================
function                       reads                  writes (in ``run_dir``)
=============================  =====================  ====================================
:func:`plot_gauges`            ``gauges.csv``         ``gauges.png``
:func:`plot_snapshots`         ``fields.nc``          ``depth_snapshots.png``
:func:`plot_debris`            ``debris.csv``         ``debris.png``
                               (+ ``gauges.csv``)
:func:`plot_structure_forces`  ``structure_forces.    ``structure_forces.png``
                               csv``
:func:`plot_maxima`            ``maxima.nc``          ``max_depth.png``, ``arrival_time.png``
                                                      (2D runs)
:func:`animate`                ``fields.nc``          ``depth.mp4`` (ffmpeg) or ``depth.gif``
=============================  =====================  ====================================

:func:`plot_run` makes each figure whose input exists.  Figures are drawn with the Agg
renderer on :class:`matplotlib.figure.Figure` objects (no pyplot, no display, no global
state).  Missing or malformed inputs raise :class:`~flotsim.errors.UserError` naming the file.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import xarray as xr
from matplotlib import animation
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Ellipse, Patch, Polygon, Rectangle

from flotsim.errors import UserError

__all__ = [
    "animate",
    "plot_debris",
    "plot_gauges",
    "plot_maxima",
    "plot_run",
    "plot_snapshots",
    "plot_structure_forces",
]

#: depth (m) below which a cell is drawn as dry.
DRY_DEPTH = 1e-5
#: number of snapshot times :func:`plot_snapshots` picks when none are given.
N_SNAPSHOTS = 6
_DPI = 120
_BED_COLOUR = "#d8c8a8"
_DRY_COLOUR = "#efe8d8"
_STRUCTURE_COLOUR = "0.35"
_BODY_COLOUR = "#c0392b"
_GROUNDED_COLOUR = "#6e2c00"
_MAX_LEGEND = 12


# ---------------------------------------------------------------------------- reading inputs
def _run_dir(run_dir: str | Path) -> Path:
    path = Path(run_dir)
    if not path.is_dir():
        raise UserError(f"run directory {path} not found")
    return path


def _read_csv(path: Path, required: Sequence[str], text_columns: Sequence[str]) -> pd.DataFrame:
    """Read a flotsim CSV table, checking that it exists, parses and has ``required``."""
    if not path.is_file():
        raise UserError(f"{path} not found")
    try:
        table = pd.read_csv(path, dtype={c: str for c in text_columns})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read {path}: {exc}") from None
    missing = [c for c in required if c not in table.columns]
    if missing:
        raise UserError(f"{path}: missing column(s) {', '.join(missing)}")
    if table.empty:
        raise UserError(f"{path} has a header but no data rows")
    for column in required:
        if column not in text_columns and not pd.api.types.is_numeric_dtype(table[column]):
            raise UserError(f"{path}: column {column!r} holds non-numeric values")
    return table


@contextmanager
def _open_fields(run_dir: Path) -> Iterator[xr.Dataset]:
    """Open ``fields.nc`` lazily, checking its variables; close it afterwards."""
    path = run_dir / "fields.nc"
    if not path.is_file():
        raise UserError(f"{path} not found")
    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as exc:
        hint = ""
        if "HDF error" in str(exc):
            hint = " (if a run is still writing it, set HDF5_USE_FILE_LOCKING=FALSE to read it)"
        raise UserError(f"cannot read {path}: {exc}{hint}") from None
    try:
        missing = [v for v in ("depth", "level", "bed") if v not in ds.variables]
        if missing:
            raise UserError(f"{path}: missing variable(s) {', '.join(missing)}")
        if ds.sizes.get("time", 0) == 0:
            raise UserError(f"{path} holds no time records")
        yield ds
    finally:
        ds.close()


def _is_2d(ds: xr.Dataset) -> bool:
    return "y" in ds["depth"].dims


def _structures(ds: xr.Dataset, run_dir: Path) -> list[dict]:
    """Structure outlines from the ``structures_json`` global attribute (may be absent)."""
    text = ds.attrs.get("structures_json")
    if not text:
        return []
    try:
        items = json.loads(text)
        return [
            {"name": str(s.get("name", "")), "polygon": np.asarray(s["polygon"], float)}
            for s in items
        ]
    except (ValueError, TypeError, KeyError, AttributeError) as exc:
        raise UserError(
            f"{run_dir / 'fields.nc'}: attribute structures_json is not a JSON list of "
            f"{{name, polygon}} objects ({exc})"
        ) from None


def _time_indices(times: np.ndarray, wanted: Sequence[float] | None, path: Path) -> np.ndarray:
    """Record indices nearest to the ``wanted`` times (s), or evenly spaced ones."""
    n = times.size
    if wanted is None:
        return np.unique(np.linspace(0, n - 1, min(n, N_SNAPSHOTS)).round().astype(int))
    wanted = np.atleast_1d(np.asarray(wanted, dtype=float))
    slack = 0.5 * float(np.max(np.diff(times))) if n > 1 else 0.0
    slack += 1e-9 * (1.0 + abs(float(times[-1])))
    outside = (wanted < times[0] - slack) | (wanted > times[-1] + slack)
    if outside.any():
        raise UserError(
            f"{path}: requested time {wanted[outside][0]:g} s is outside the recorded "
            f"range {times[0]:g} to {times[-1]:g} s"
        )
    return np.unique(np.abs(times[None, :] - wanted[:, None]).argmin(axis=1))


# ---------------------------------------------------------------------------- drawing helpers
def _new_figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    return fig


def _save(fig: Figure, path: Path) -> Path:
    fig.savefig(path, dpi=_DPI)
    return path


def _legend(ax, n: int, title: str) -> None:
    if 0 < n <= _MAX_LEGEND:
        ax.legend(title=title, fontsize="small", title_fontsize="small")


def _depth_cmap():
    return matplotlib.colormaps["Blues"].with_extremes(bad=_DRY_COLOUR)


def _finite_max(arrays: Iterable[np.ndarray]) -> float:
    """Largest finite value of ``arrays`` (at least :data:`DRY_DEPTH`, for a colour scale)."""
    finite = [float(np.max(a[np.isfinite(a)])) for a in arrays if np.isfinite(a).any()]
    return max([DRY_DEPTH, *finite])


def _wet(depth: np.ndarray) -> np.ma.MaskedArray:
    """Depth (m) masked where the cell is dry or has no value."""
    return np.ma.masked_where(~(depth > DRY_DEPTH), depth)


def _panel_size(ds: xr.Dataset) -> tuple[float, float]:
    """Plan-view width/height ratio of the domain (>= tiny)."""
    x, y = ds["x"].values, ds["y"].values
    dx = (x[-1] - x[0]) + (x[1] - x[0] if x.size > 1 else 1.0)
    dy = (y[-1] - y[0]) + (y[1] - y[0] if y.size > 1 else dx)
    return float(dx), float(dy)


def _draw_structures(ax, structures: list[dict]) -> None:
    for item in structures:
        poly = item["polygon"]
        ax.add_patch(Polygon(poly, closed=True, facecolor=_STRUCTURE_COLOUR, edgecolor="k", lw=0.8))
        if item["name"] and len(structures) <= _MAX_LEGEND:
            cx, cy = poly.mean(axis=0)
            ax.annotate(item["name"], (cx, cy), ha="center", va="center", fontsize=7, color="w")


def _body_state(ds: xr.Dataset, index: int) -> dict[str, np.ndarray] | None:
    """Body positions and footprints at record ``index``, or None if the file has none."""
    if "body_x" not in ds.variables:
        return None
    n = ds.sizes["body"]

    def get(name: str, default: float | str) -> np.ndarray:
        if name not in ds.variables:
            return np.full(n, default, dtype=object if isinstance(default, str) else float)
        var = ds[name]
        return (var.isel(time=index) if "time" in var.dims else var).values

    return {
        "x": get("body_x", np.nan).astype(float),
        "y": get("body_y", 0.0).astype(float),
        "heading": get("body_heading", 0.0).astype(float),
        "grounded": get("body_grounded", 0.0).astype(float),
        "draft": get("body_draft", 0.0).astype(float),
        "shape": get("body_shape", "").astype(str),
        "length": get("body_length", np.nan).astype(float),
        "width": get("body_width", np.nan).astype(float),
    }


def _body_patches(state: dict[str, np.ndarray]) -> tuple[list[Patch], list[str]]:
    """Plan-view footprints (m, to scale) and face colours of the bodies with a size."""
    patches, colours = [], []
    for k in range(state["x"].size):  # one patch per body
        x, y, length, width = (state[key][k] for key in ("x", "y", "length", "width"))
        if not (np.isfinite(x) and np.isfinite(y) and length > 0 and width > 0):
            continue
        angle = math.degrees(state["heading"][k]) if np.isfinite(state["heading"][k]) else 0.0
        shape = state["shape"][k]
        round_ = shape == "disc" or (shape == "cylinder" and math.isclose(length, width))
        if round_:
            patch = Ellipse((x, y), length, width, angle=angle)
        else:
            corner = (x - 0.5 * length, y - 0.5 * width)
            patch = Rectangle(corner, length, width, angle=angle, rotation_point="center")
        patches.append(patch)
        colours.append(_GROUNDED_COLOUR if state["grounded"][k] > 0.5 else _BODY_COLOUR)
    return patches, colours


def _draw_bodies_2d(ax, state: dict[str, np.ndarray] | None) -> list:
    """Draw bodies on a plan view; return the artists (to remove them in animations)."""
    if state is None:
        return []
    patches, colours = _body_patches(state)
    artists = []
    if patches:
        coll = PatchCollection(patches, facecolors=colours, edgecolors="k", linewidths=0.5)
        coll.set_zorder(3)
        artists.append(ax.add_collection(coll))
    unsized = ~(state["length"] > 0) | ~(state["width"] > 0)
    if unsized.any():
        (dots,) = ax.plot(state["x"][unsized], state["y"][unsized], "o", ms=3, c=_BODY_COLOUR)
        artists.append(dots)
    return artists


def _draw_bodies_1d(ax, ds_x: np.ndarray, level: np.ndarray, state, colour) -> list:
    """Bodies on a profile: a thick segment of the body length at the local water level."""
    if state is None:
        return []
    xb = state["x"]
    ok = np.isfinite(xb)
    if not ok.any():
        return []
    eta = np.interp(xb[ok], ds_x, level)
    half = 0.5 * np.where(state["length"][ok] > 0, state["length"][ok], 0.0)
    segs_x = np.stack([xb[ok] - half, xb[ok] + half, np.full(half.size, np.nan)], axis=1)
    segs_y = np.stack([eta, eta, np.full(half.size, np.nan)], axis=1)
    (line,) = ax.plot(segs_x.ravel(), segs_y.ravel(), "-", lw=5, c=colour, solid_capstyle="butt")
    (dots,) = ax.plot(xb[ok], eta, "s", ms=4, mfc=colour, mec="k", mew=0.5)
    return [line, dots]


def _profile_limits(ds: xr.Dataset) -> tuple[float, float]:
    """Vertical range (m) covering the bed and every water level of a 1D run."""
    bed = ds["bed"].values
    top = float(np.nanmax(ds["level"].values))
    low = float(np.nanmin(bed))
    top = max(top, float(np.nanmax(bed)))
    pad = 0.05 * max(top - low, 1e-3)
    return low - pad, top + pad


# ---------------------------------------------------------------------------- public figures
def plot_gauges(run_dir: str | Path, out: str | Path | None = None) -> Path:
    """Water depth against time at every gauge, from ``gauges.csv``.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory holding ``gauges.csv`` (long format
        ``time,gauge,depth,level,u,v``).
    out : str or pathlib.Path, optional
        Figure file; default ``run_dir/gauges.png``.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    run_dir = _run_dir(run_dir)
    table = _read_csv(run_dir / "gauges.csv", ["time", "gauge", "depth"], ["gauge"])
    fig = _new_figure(8.0, 4.5)
    ax = fig.add_subplot()
    groups = table.groupby("gauge", sort=False)
    for name, rows in groups:
        ax.plot(rows["time"], rows["depth"], lw=1.2, label=name)
    ax.set(xlabel="time (s)", ylabel="water depth h (m)", title="Water depth at the gauges")
    ax.grid(alpha=0.3)
    _legend(ax, groups.ngroups, "gauge")
    return _save(fig, Path(out) if out else run_dir / "gauges.png")


def plot_snapshots(
    run_dir: str | Path,
    times: Sequence[float] | None = None,
    out: str | Path | None = None,
) -> Path:
    """Depth at several times, from ``fields.nc``.

    A 1D run gives one panel of water-level profiles over the bed; a 2D run a grid of plan
    views of the depth (shared colour scale, equal aspect) with the structures of the
    ``structures_json`` attribute and the bodies drawn to scale.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory holding ``fields.nc``.
    times : sequence of float, optional
        Times (s); the nearest records are shown.  Default: up to six evenly spaced records
        from the first to the last.
    out : str or pathlib.Path, optional
        Figure file; default ``run_dir/depth_snapshots.png``.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    run_dir = _run_dir(run_dir)
    out = Path(out) if out else run_dir / "depth_snapshots.png"
    with _open_fields(run_dir) as ds:
        index = _time_indices(ds["time"].values, times, run_dir / "fields.nc")
        fig = _snapshots_2d(ds, index, run_dir) if _is_2d(ds) else _snapshots_1d(ds, index)
    return _save(fig, out)


def _snapshots_1d(ds: xr.Dataset, index: np.ndarray) -> Figure:
    x, bed = ds["x"].values, ds["bed"].values
    low, top = _profile_limits(ds)
    fig = _new_figure(9.0, 4.5)
    ax = fig.add_subplot()
    ax.fill_between(x, low, bed, color=_BED_COLOUR, label="bed", zorder=1)
    ax.plot(x, bed, c="k", lw=0.8, zorder=2)
    colours = matplotlib.colormaps["viridis"](np.linspace(0.0, 0.9, index.size))
    for colour, i in zip(colours, index, strict=True):
        frame = ds.isel(time=int(i))
        level = np.where(frame["depth"].values > DRY_DEPTH, frame["level"].values, np.nan)
        t = float(frame["time"])
        ax.plot(x, level, c=colour, lw=1.3, label=f"t = {t:.2f} s", zorder=3)
        _draw_bodies_1d(ax, x, level, _body_state(ds, int(i)), colour)
    ax.set_ylim(low, top)
    ax.set_xlim(x[0], x[-1])
    ax.set(xlabel="x (m)", ylabel="elevation (m)", title="Water level profiles")
    ax.grid(alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    return fig


def _snapshots_2d(ds: xr.Dataset, index: np.ndarray, run_dir: Path) -> Figure:
    x, y = ds["x"].values, ds["y"].values
    structures = _structures(ds, run_dir)
    width, height = _panel_size(ds)
    ncols = 1 if height / width < 0.5 else min(index.size, 3)
    nrows = math.ceil(index.size / ncols)
    panel_w = 10.0 / ncols
    panel_h = float(np.clip(panel_w * height / width, 1.2, 6.0)) + 0.5
    fig = _new_figure(10.0 + 1.2, panel_h * nrows)
    depths = [ds["depth"].isel(time=int(i)).values for i in index]
    vmax = _finite_max(depths)
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=True, sharey=True).ravel()
    mesh, cmap = None, _depth_cmap()
    for ax, i, depth in zip(axes, index, depths, strict=False):
        mesh = ax.pcolormesh(x, y, _wet(depth), shading="nearest", cmap=cmap, vmin=0.0, vmax=vmax)
        _draw_structures(ax, structures)
        _draw_bodies_2d(ax, _body_state(ds, int(i)))
        ax.set_aspect("equal")
        ax.set_title(f"t = {float(ds['time'][int(i)]):.2f} s", fontsize="medium")
    for ax in axes[index.size :]:
        ax.set_visible(False)
    for ax in axes[(nrows - 1) * ncols :]:
        ax.set_xlabel("x (m)")
    for ax in axes[::ncols]:
        ax.set_ylabel("y (m)")
    fig.colorbar(mesh, ax=axes[: index.size].tolist(), label="water depth h (m)", shrink=0.9)
    fig.suptitle("Water depth")
    return fig


def plot_debris(
    run_dir: str | Path, gauge: str | None = None, out: str | Path | None = None
) -> Path:
    """Depth at a gauge (top) and debris x position (bottom) against time.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory holding ``debris.csv`` (``time,body,x,y,heading,...``) and,
        for the top panel, ``gauges.csv``.
    gauge : str, optional
        Gauge of the top panel; default the first gauge in ``gauges.csv``.  Without
        ``gauges.csv`` (and no ``gauge`` asked for) only the debris panel is drawn.
    out : str or pathlib.Path, optional
        Figure file; default ``run_dir/debris.png``.

    Returns
    -------
    pathlib.Path
        The PNG written.

    Raises
    ------
    UserError
        If ``gauge`` is not in ``gauges.csv`` or an input is missing or malformed.
    """
    run_dir = _run_dir(run_dir)
    debris = _read_csv(run_dir / "debris.csv", ["time", "body", "x"], ["body"])
    gauges_path = run_dir / "gauges.csv"
    with_gauge = gauge is not None or gauges_path.is_file()
    fig = _new_figure(8.0, 6.5 if with_gauge else 4.0)
    axes = fig.subplots(2 if with_gauge else 1, 1, sharex=True, squeeze=False).ravel()
    if with_gauge:
        _gauge_panel(axes[0], gauges_path, gauge)
    ax = axes[-1]
    bodies = debris.groupby("body", sort=False)
    for name, rows in bodies:
        ax.plot(rows["time"], rows["x"], lw=1.2 if bodies.ngroups <= 20 else 0.6, label=name)
    ax.set(xlabel="time (s)", ylabel="debris x position (m)", title="Debris position")
    ax.grid(alpha=0.3)
    _legend(ax, bodies.ngroups, "body")
    return _save(fig, Path(out) if out else run_dir / "debris.png")


def _gauge_panel(ax, path: Path, gauge: str | None) -> None:
    table = _read_csv(path, ["time", "gauge", "depth"], ["gauge"])
    names = list(dict.fromkeys(table["gauge"]))
    gauge = names[0] if gauge is None else str(gauge)
    if gauge not in names:
        raise UserError(f"{path}: no gauge {gauge!r}; gauges are {', '.join(names)}")
    rows = table[table["gauge"] == gauge]
    ax.plot(rows["time"], rows["depth"], c="tab:blue", lw=1.2)
    ax.set(ylabel="water depth h (m)", title=f"Water depth at gauge {gauge}")
    ax.grid(alpha=0.3)


def plot_structure_forces(run_dir: str | Path, out: str | Path | None = None) -> Path:
    """Hydrodynamic and impact forces on the structures against time.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory holding ``structure_forces.csv`` (``time,structure,fx,fy``;
        other columns are ignored).
    out : str or pathlib.Path, optional
        Figure file; default ``run_dir/structure_forces.png``.

    Returns
    -------
    pathlib.Path
        The PNG written.
    """
    run_dir = _run_dir(run_dir)
    required = ["time", "structure", "fx", "fy"]
    table = _read_csv(run_dir / "structure_forces.csv", required, ["structure"])
    fig = _new_figure(8.0, 6.0)
    axes = fig.subplots(2, 1, sharex=True)
    groups = table.groupby("structure", sort=False)
    for name, rows in groups:
        for ax, column in zip(axes, ("fx", "fy"), strict=True):
            ax.plot(rows["time"], rows[column], lw=1.2, label=name)
    axes[0].set(ylabel="force x component F_x (N)", title="Forces on the structures")
    axes[1].set(xlabel="time (s)", ylabel="force y component F_y (N)")
    for ax in axes:
        ax.grid(alpha=0.3)
        ax.axhline(0.0, c="k", lw=0.5)
    _legend(axes[0], groups.ngroups, "structure")
    return _save(fig, Path(out) if out else run_dir / "structure_forces.png")


def plot_run(run_dir: str | Path) -> list[Path]:
    """Make every figure whose input file exists in ``run_dir``.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory.

    Returns
    -------
    list of pathlib.Path
        The PNGs written, in the order gauges, snapshots, debris, structure forces.

    Raises
    ------
    UserError
        If the directory holds none of ``gauges.csv``, ``fields.nc``, ``debris.csv``,
        ``structure_forces.csv``.
    """
    run_dir = _run_dir(run_dir)
    makers = (
        ("gauges.csv", plot_gauges),
        ("fields.nc", plot_snapshots),
        ("debris.csv", plot_debris),
        ("structure_forces.csv", plot_structure_forces),
    )
    written = [make(run_dir) for name, make in makers if (run_dir / name).is_file()]
    if (run_dir / "maxima.nc").is_file():
        written.extend(plot_maxima(run_dir))
    if not written:
        raise UserError(
            f"{run_dir} holds no flotsim outputs to plot "
            "(gauges.csv, fields.nc, debris.csv, structure_forces.csv)"
        )
    return written


def plot_maxima(run_dir: str | Path) -> list[Path]:
    """Maps of the maximum depth and of the arrival time, with the structures (2D runs).

    Reads ``maxima.nc``; writes ``max_depth.png`` and ``arrival_time.png`` (nothing for a 1D
    run, whose maxima are profiles along the flume).

    Returns
    -------
    list of pathlib.Path
        The PNGs written.
    """
    run_dir = _run_dir(run_dir)
    path = run_dir / "maxima.nc"
    try:
        ds = xr.open_dataset(path)
    except (OSError, ValueError) as exc:
        raise UserError(f"cannot read {path}: {exc}") from None
    with ds:
        missing = [v for v in ("max_depth", "arrival_time") if v not in ds.variables]
        if missing:
            raise UserError(f"{path}: missing variable(s) {', '.join(missing)}")
        if "y" not in ds["max_depth"].dims:
            return []
        structures = _structures(ds, run_dir)
        depth = ds["max_depth"].values
        arrival = ds["arrival_time"].values
        threshold = float(ds.attrs.get("arrival_depth", 0.01))
        written = []
        for name, values, label, cmap, title in (
            ("max_depth.png", _wet(depth), "maximum depth (m)", _depth_cmap(),
             "Maximum water depth"),
            ("arrival_time.png", np.ma.masked_invalid(arrival), "arrival time (s)",
             matplotlib.colormaps["viridis_r"].with_extremes(bad=_DRY_COLOUR),
             f"Arrival time (depth > {threshold:g} m)"),
        ):
            written.append(_save(_map_figure(ds, values, label, cmap, title, structures),
                                 run_dir / name))
        return written


def _map_figure(ds: xr.Dataset, values: np.ndarray, label: str, cmap, title: str,
                structures: list[dict]) -> Figure:
    """One plan-view map of a per-cell variable with the structures."""
    width, height = _panel_size(ds)
    fig = _new_figure(9.0, float(np.clip(8.0 * height / width, 1.5, 8.0)) + 1.0)
    ax = fig.subplots()
    mesh = ax.pcolormesh(ds["x"].values, ds["y"].values, values, shading="nearest", cmap=cmap)
    _draw_structures(ax, structures)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title)
    fig.colorbar(mesh, ax=ax, label=label, shrink=0.9)
    return fig


# ---------------------------------------------------------------------------- animation
def animate(
    run_dir: str | Path,
    out: str | Path | None = None,
    fps: float = 10.0,
    max_frames: int = 150,
) -> Path:
    """Animate the depth (2D plan view or 1D profile) with the bodies, from ``fields.nc``.

    Parameters
    ----------
    run_dir : str or pathlib.Path
        Run output directory holding ``fields.nc``.
    out : str or pathlib.Path, optional
        Animation file, ``.mp4`` (needs ffmpeg) or ``.gif``; default ``run_dir/depth.mp4``
        when ffmpeg is available, else ``run_dir/depth.gif``.
    fps : float, default 10
        Frames per second.
    max_frames : int, default 150
        Most frames drawn; records are subsampled evenly (first and last kept).

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    UserError
        If ``fields.nc`` is missing or malformed, ``out`` has another extension, or
        ``.mp4`` is asked for without ffmpeg.
    """
    run_dir = _run_dir(run_dir)
    if not (fps > 0 and max_frames >= 1):
        raise UserError(f"animate needs fps > 0 and max_frames >= 1 (got {fps}, {max_frames})")
    out, writer = _animation_writer(run_dir, out, fps)
    with _open_fields(run_dir) as ds:
        n = ds.sizes["time"]
        frames = np.unique(np.linspace(0, n - 1, min(n, int(max_frames))).round().astype(int))
        fig, update = _animation_2d(ds, frames, run_dir) if _is_2d(ds) else _animation_1d(ds)
        anim = animation.FuncAnimation(fig, update, frames=frames.tolist(), blit=False)
        try:
            anim.save(out, writer=writer, dpi=100)
        except (OSError, RuntimeError) as exc:
            raise UserError(f"cannot write animation {out}: {exc}") from None
    return out


def _animation_writer(
    run_dir: Path, out: str | Path | None, fps: float
) -> tuple[Path, animation.AbstractMovieWriter]:
    """The output path and the movie writer for its extension."""
    has_ffmpeg = animation.writers.is_available("ffmpeg")
    if out is None:
        out = run_dir / ("depth.mp4" if has_ffmpeg else "depth.gif")
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix == ".gif":
        return out, animation.PillowWriter(fps=fps)
    if suffix == ".mp4":
        if not has_ffmpeg:
            raise UserError(f"cannot write {out}: ffmpeg is not installed; ask for a .gif")
        return out, animation.FFMpegWriter(fps=fps)
    raise UserError(f"cannot write animation {out}: use a .mp4 or .gif file name")


def _animation_1d(ds: xr.Dataset):
    x, bed = ds["x"].values, ds["bed"].values
    low, top = _profile_limits(ds)
    fig = _new_figure(8.0, 4.0)
    ax = fig.add_subplot()
    ax.fill_between(x, low, bed, color=_BED_COLOUR, zorder=1)
    ax.plot(x, bed, c="k", lw=0.8, zorder=2)
    (line,) = ax.plot(x, np.full_like(x, np.nan), c="tab:blue", lw=1.5, zorder=3)
    ax.set(xlim=(x[0], x[-1]), ylim=(low, top), xlabel="x (m)", ylabel="elevation (m)")
    ax.grid(alpha=0.3)
    moving: list = []

    def update(i: int) -> list:
        frame = ds.isel(time=i)
        level = np.where(frame["depth"].values > DRY_DEPTH, frame["level"].values, np.nan)
        line.set_ydata(level)
        for artist in moving:
            artist.remove()
        moving[:] = [ax.fill_between(x, bed, level, color="tab:blue", alpha=0.3, zorder=2)]
        moving.extend(_draw_bodies_1d(ax, x, level, _body_state(ds, i), _BODY_COLOUR))
        ax.set_title(f"Water level, t = {float(frame['time']):.2f} s")
        return [line, *moving]

    return fig, update


def _animation_2d(ds: xr.Dataset, frames: np.ndarray, run_dir: Path):
    x, y = ds["x"].values, ds["y"].values
    width, height = _panel_size(ds)
    fig_w = 8.0
    fig = _new_figure(fig_w, float(np.clip(fig_w * height / width, 2.0, 8.0)) + 1.0)
    ax = fig.add_subplot()
    vmax = _finite_max(ds["depth"].isel(time=int(i)).values for i in frames)
    first = _wet(ds["depth"].isel(time=int(frames[0])).values)
    mesh = ax.pcolormesh(x, y, first, shading="nearest", cmap=_depth_cmap(), vmin=0.0, vmax=vmax)
    _draw_structures(ax, _structures(ds, run_dir))
    ax.set(aspect="equal", xlabel="x (m)", ylabel="y (m)")
    fig.colorbar(mesh, ax=ax, label="water depth h (m)", shrink=0.9)
    moving: list = []

    def update(i: int) -> list:
        mesh.set_array(_wet(ds["depth"].isel(time=i).values))
        for artist in moving:
            artist.remove()
        moving[:] = _draw_bodies_2d(ax, _body_state(ds, i))
        ax.set_title(f"Water depth, t = {float(ds['time'][i]):.2f} s")
        return [mesh, *moving]

    return fig, update
