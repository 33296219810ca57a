"""Comparison of a measured trajectory with a simulated one.

The simulation's run directory holds ``debris.csv`` in long format (header
``time,body,x,y,heading,u,v,omega,draft,grounded``, one row per body per output time).  The
simulated ``x(t), y(t)`` of one body are interpolated linearly to the measured times where the
two overlap; errors are measured minus simulated.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.video.tracking import interpolated_rows, read_trajectory

#: columns ``debris.csv`` must have.
DEBRIS_COLUMNS = ("time", "body", "x", "y")


@dataclass
class Comparison:
    """Measured against simulated positions of one body at the measured times.

    Attributes
    ----------
    body : str
        Simulated body name.
    time : ndarray, shape (n,)
        Measured times in simulation time (s): file time minus ``time_offset``.
    measured : ndarray, shape (n, 2)
        Measured ``(x, y)`` (m).
    simulated : ndarray, shape (n, 2)
        Simulated ``(x, y)`` interpolated to ``time`` (m).
    time_offset : float
        Video time (s) of simulation time 0, subtracted from the measured times.
    plot : Path or None
        The figure written, if any.
    """

    body: str
    time: np.ndarray
    measured: np.ndarray
    simulated: np.ndarray
    time_offset: float = 0.0
    plot: Path | None = None

    @property
    def error(self) -> np.ndarray:
        """ndarray, shape (n, 2): measured minus simulated (m)."""
        return self.measured - self.simulated

    @property
    def rms(self) -> tuple[float, float, float]:
        """RMS errors (m) in x, in y and of the distance."""
        e = self.error
        rx, ry = np.sqrt(np.mean(e**2, axis=0))
        return float(rx), float(ry), float(np.sqrt(rx**2 + ry**2))

    @property
    def final(self) -> tuple[float, float, float]:
        """Error (m) at the last common time: x, y and distance."""
        ex, ey = self.error[-1]
        return float(ex), float(ey), float(np.hypot(ex, ey))

    @property
    def max_distance(self) -> float:
        """Largest distance (m) between measured and simulated positions."""
        return float(np.hypot(*self.error.T).max())

    def table(self) -> str:
        """A small text table of the errors."""
        rx, ry, rd = self.rms
        fx, fy, fd = self.final
        lines = [
            f"body {self.body}: {len(self.time)} measured points, t = {self.time[0]:.3f} to "
            f"{self.time[-1]:.3f} s (time offset {self.time_offset:g} s)",
            f"{'':<20}{'x (m)':>10}{'y (m)':>10}{'distance (m)':>14}",
            f"{'RMS error':<20}{rx:>10.4f}{ry:>10.4f}{rd:>14.4f}",
            f"{'final error':<20}{fx:>+10.4f}{fy:>+10.4f}{fd:>14.4f}",
            f"{'max distance error':<20}{'':>10}{'':>10}{self.max_distance:>14.4f}",
        ]
        return "\n".join(lines)


def read_debris(run_dir: str | Path) -> pd.DataFrame:
    """Read ``RUN_DIR/debris.csv``.

    Parameters
    ----------
    run_dir : str or Path
        Simulation output directory.

    Returns
    -------
    DataFrame
        Its rows, with ``body`` as strings.
    """
    run_dir = Path(run_dir)
    if not run_dir.is_dir():
        raise UserError(f"run directory not found: {run_dir}")
    path = run_dir / "debris.csv"
    if not path.is_file():
        raise UserError(f"no debris.csv in run directory {run_dir}")
    try:
        df = pd.read_csv(path, dtype={"body": str})
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        raise UserError(f"cannot read {path}: {exc}") from exc
    missing = [c for c in DEBRIS_COLUMNS if c not in df.columns]
    if missing:
        raise UserError(f"{path} lacks the column(s) {', '.join(missing)}")
    for col in ("time", "x", "y"):
        df[col] = pd.to_numeric(df[col], errors="coerce")
    return df


def _body_rows(debris: pd.DataFrame, body: str | None, where: Path) -> tuple[str, pd.DataFrame]:
    """The rows of one body, sorted by time; the body may be omitted when there is one."""
    names = list(dict.fromkeys(debris["body"].dropna()))
    if body is None:
        if len(names) != 1:
            raise UserError(
                f"{where} has {len(names)} bodies; choose one with --body "
                f"(available: {', '.join(names) or 'none'})"
            )
        body = names[0]
    if body not in names:
        raise UserError(
            f"unknown body '{body}' in {where} (available: {', '.join(names) or 'none'})"
        )
    rows = debris[debris["body"] == body].dropna(subset=["time", "x", "y"])
    rows = rows.sort_values("time").drop_duplicates("time", keep="last")
    return body, rows


def tracked_rows(measured: pd.DataFrame, tracked: str | None,
                 body: str | None = None) -> pd.DataFrame:
    """The rows of one tracked body of a trajectory table.

    Parameters
    ----------
    measured : DataFrame
        A trajectory (:func:`~flotsim.video.tracking.read_trajectory`); a table without a
        ``body`` column is one body.
    tracked : str or None
        The tracked body; None: the only one, or the one named ``body``.
    body : str, optional
        The simulated body it is compared with.

    Returns
    -------
    DataFrame
    """
    if "body" not in measured:
        return measured
    names = list(dict.fromkeys(measured["body"]))
    if tracked is None:
        if len(names) == 1:
            return measured
        if body in names:
            tracked = body
        else:
            raise UserError(
                f"the trajectory holds {len(names)} bodies ({', '.join(names)}); choose one "
                "with --tracked, or compare them all with --all"
            )
    if tracked not in names:
        raise UserError(f"unknown tracked body '{tracked}' (the trajectory holds: "
                        f"{', '.join(names) or 'none'})")
    return measured[measured["body"] == tracked].reset_index(drop=True)


def compare_trajectory(
    trajectory: str | Path | pd.DataFrame,
    run_dir: str | Path,
    body: str | None = None,
    *,
    tracked: str | None = None,
    time_offset: float = 0.0,
    out_dir: str | Path | None = None,
    include_interpolated: bool = False,
    plot: bool = True,
) -> Comparison:
    """Compare a measured trajectory with a simulated body.

    Parameters
    ----------
    trajectory : path or DataFrame
        Measured trajectory (``TRAJ.csv`` of ``flotsim track``).
    run_dir : str or Path
        Simulation output directory holding ``debris.csv``.
    body : str, optional
        Simulated body; may be omitted when ``debris.csv`` has only one.
    tracked : str, optional
        Tracked body of the trajectory; may be omitted when it holds one, or one named like
        ``body``.
    time_offset : float, default 0
        Video time (s) of simulation time 0 (the gate opening): measured times are shifted
        by subtracting it.
    out_dir : str or Path, optional
        Where ``compare_<body>.png`` goes (default ``run_dir``).
    include_interpolated : bool, default False
        Also compare the interpolated (gap-filled) measured frames.
    plot : bool, default True
        Write the figure.

    Returns
    -------
    Comparison
    """
    run_dir = Path(run_dir)
    measured = trajectory if isinstance(trajectory, pd.DataFrame) else read_trajectory(trajectory)
    body, sim = _body_rows(read_debris(run_dir), body, run_dir / "debris.csv")
    measured = tracked_rows(measured, tracked, body)
    use = measured["detected"] == 1
    if include_interpolated:
        use |= interpolated_rows(measured)
    meas = measured[use].dropna(subset=["time", "x", "y"])
    if meas.empty:
        raise UserError("the measured trajectory has no detected positions to compare")
    if sim.empty:
        raise UserError(f"body '{body}' has no positions in {run_dir / 'debris.csv'}")
    t = meas["time"].to_numpy(float) - time_offset
    t_sim = sim["time"].to_numpy(float)
    inside = (t >= t_sim[0]) & (t <= t_sim[-1])
    if not inside.any():
        raise UserError(
            f"measured and simulated times do not overlap: measured {t.min():.3f} to "
            f"{t.max():.3f} s (after --time-offset {time_offset:g} s), simulated "
            f"{t_sim[0]:.3f} to {t_sim[-1]:.3f} s"
        )
    t = t[inside]
    xy = meas[["x", "y"]].to_numpy(float)[inside]
    sim_xy = np.column_stack([np.interp(t, t_sim, sim[c].to_numpy(float)) for c in ("x", "y")])
    result = Comparison(body, t, xy, sim_xy, time_offset)
    if plot:
        target = Path(out_dir) if out_dir is not None else run_dir
        result.plot = plot_comparison(result, sim, target / f"compare_{_safe(body)}.png")
    return result


def _safe(name: str) -> str:
    """A body name usable in a file name."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", name) or "body"


def plot_comparison(result: Comparison, sim: pd.DataFrame, path: str | Path) -> Path:
    """Plot measured (markers) against simulated (line) x(t) and y(t).

    Parameters
    ----------
    result : Comparison
    sim : DataFrame
        The body's simulated rows (``time``, ``x``, ``y``).
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
    """
    from matplotlib.figure import Figure

    path = Path(path)
    fig = Figure(figsize=(7.0, 5.5), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    t0, t1 = result.time[0], result.time[-1]
    pad = 0.05 * max(t1 - t0, 1e-9)
    window = sim[(sim["time"] >= t0 - pad) & (sim["time"] <= t1 + pad)]
    rms = result.rms
    for k, (ax, col) in enumerate(zip(axes, ("x", "y"), strict=True)):
        ax.plot(window["time"], window[col], "-", color="C0", label=f"simulated ({result.body})")
        ax.plot(result.time, result.measured[:, k], "o", ms=3, color="C3", label="measured")
        ax.set_ylabel(f"{col} (m)")
        ax.set_title(f"{col}(t): RMS error {rms[k]:.4f} m", fontsize=9)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[1].set_xlabel("time since gate opening (s)" if result.time_offset else "time (s)")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc}") from exc
    return path
