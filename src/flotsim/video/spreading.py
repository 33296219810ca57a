"""Every tracked body against the simulation: ``flotsim compare TRAJ.csv RUN_DIR --all``.

Each tracked body is matched to a simulated one: by name where the names agree, the others
by nearest start (the simulated positions at the tracked bodies' first detection, assigned
by :func:`scipy.optimize.linear_sum_assignment` on the distances).  Each pair is compared as
by :func:`~flotsim.video.compare.compare_trajectory` (RMS and final-position errors), and the
set by the statistics of debris-spreading experiments (Goseberg et al. 2016, Stolle et al.
2017): each body's longitudinal displacement ``Δx`` and spreading angle
``atan2(Δy, Δx)`` from its first to its last compared position (the same times in the video
and the simulation), summarised by their median and quartiles.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from flotsim.errors import UserError
from flotsim.video.compare import Comparison, compare_trajectory, read_debris
from flotsim.video.trajectory import read_trajectory, split_bodies


@dataclass
class Match:
    """One tracked body and the simulated body it is compared with.

    Attributes
    ----------
    tracked, body : str
        Names in the trajectory and in ``debris.csv``.
    how : str
        ``name`` or ``nearest start``.
    comparison : Comparison
    """

    tracked: str
    body: str
    how: str
    comparison: Comparison

    @property
    def displacement(self) -> tuple[np.ndarray, np.ndarray]:
        """Measured and simulated ``(Δx, Δy)`` (m) from the first to the last compared time."""
        c = self.comparison
        return c.measured[-1] - c.measured[0], c.simulated[-1] - c.simulated[0]


@dataclass
class SetComparison:
    """The comparison of every tracked body (:func:`compare_all`).

    Attributes
    ----------
    matches : list of Match
    unmatched : list of str
        Tracked bodies left without a simulated body (more tracked than simulated).
    plot : Path or None
        The figure written, if any.
    """

    matches: list[Match]
    unmatched: list[str] = field(default_factory=list)
    plot: Path | None = None

    def statistics(self) -> dict[str, dict[str, tuple[float, float, float]]]:
        """``{'dx' | 'angle': {'measured' | 'simulated': (q25, median, q75)}}``: the
        longitudinal displacement (m) and the spreading angle (degrees) of the set."""
        meas = np.array([m.displacement[0] for m in self.matches])
        sim = np.array([m.displacement[1] for m in self.matches])
        out = {}
        for key, values in (("dx", lambda d: d[:, 0]),
                            ("angle", lambda d: np.degrees(np.arctan2(d[:, 1], d[:, 0])))):
            out[key] = {
                label: tuple(float(v) for v in np.percentile(values(d), [25, 50, 75]))
                for label, d in (("measured", meas), ("simulated", sim))
            }
        return out

    def table(self) -> str:
        """The per-body errors and the set's statistics as text."""
        lines = [f"{'tracked':<12}{'simulated':<14}{'matched by':<15}{'points':>7}"
                 f"{'RMS (m)':>10}{'final (m)':>11}{'dx meas':>9}{'dx sim':>9}"]
        for m in self.matches:
            (dm, ds), c = m.displacement, m.comparison
            lines.append(f"{m.tracked:<12}{m.body:<14}{m.how:<15}{len(c.time):>7}"
                         f"{c.rms[2]:>10.4f}{c.final[2]:>11.4f}{dm[0]:>9.3f}{ds[0]:>9.3f}")
        for name in self.unmatched:
            lines.append(f"{name:<12}{'-':<14}{'no body left':<15}")
        stats = self.statistics()
        lines.append(f"set of {len(self.matches)} bodies: quartiles (25 %, median, 75 %)")
        for key, label, unit in (("dx", "longitudinal displacement", "m"),
                                 ("angle", "spreading angle", "deg")):
            for who in ("measured", "simulated"):
                q = stats[key][who]
                lines.append(f"  {label + ' (' + unit + ')':<32}{who:<10}"
                             f"{q[0]:>9.3f}{q[1]:>9.3f}{q[2]:>9.3f}")
        return "\n".join(lines)


def _start_distance(measured: dict[str, pd.DataFrame], sim: pd.DataFrame,
                    tracked: list[str], bodies: list[str], time_offset: float) -> np.ndarray:
    """Distance (m) from each tracked body's first detection to each simulated body then."""
    cost = np.zeros((len(tracked), len(bodies)))
    for i, name in enumerate(tracked):
        rows = measured[name]
        rows = rows[rows["detected"] == 1].dropna(subset=["x", "y"])
        if rows.empty:
            cost[i] = np.inf
            continue
        t0 = float(rows["time"].iloc[0]) - time_offset
        xy = rows[["x", "y"]].to_numpy(float)[0]
        for j, body in enumerate(bodies):
            b = sim[sim["body"] == body].dropna(subset=["time", "x", "y"]).sort_values("time")
            if b.empty:
                cost[i, j] = np.inf
                continue
            t = b["time"].to_numpy(float)
            pos = [np.interp(t0, t, b[c].to_numpy(float)) for c in ("x", "y")]
            cost[i, j] = float(np.hypot(*(xy - pos)))
    return cost


def compare_all(
    trajectory: str | Path | pd.DataFrame,
    run_dir: str | Path,
    *,
    time_offset: float = 0.0,
    out_dir: str | Path | None = None,
    include_interpolated: bool = False,
    plot: bool = True,
) -> SetComparison:
    """Compare every tracked body with its simulated body.

    Parameters
    ----------
    trajectory : path or DataFrame
        Measured trajectory of several bodies (``flotsim track``).
    run_dir : str or Path
        Simulation output holding ``debris.csv``.
    time_offset : float, default 0
        Video time (s) of simulation time 0.
    out_dir : str or Path, optional
        Where ``compare_all.png`` goes (default ``run_dir``).
    include_interpolated : bool, default False
        Also compare the gap-filled measured frames.
    plot : bool, default True
        Write the figure of all paths.

    Returns
    -------
    SetComparison
    """
    from scipy.optimize import linear_sum_assignment

    run_dir = Path(run_dir)
    table = trajectory if isinstance(trajectory, pd.DataFrame) else read_trajectory(trajectory)
    measured = split_bodies(table)
    sim = read_debris(run_dir)
    bodies = list(dict.fromkeys(sim["body"].dropna()))
    if not bodies:
        raise UserError(f"{run_dir / 'debris.csv'} has no bodies")
    pairs = {name: (name, "name") for name in measured if name in bodies}
    rest_t = [n for n in measured if n not in pairs]
    rest_b = [b for b in bodies if b not in {p for p, _ in pairs.values()}]
    if rest_t and rest_b:
        cost = _start_distance(measured, sim, rest_t, rest_b, time_offset)
        finite = np.where(np.isfinite(cost), cost, 1e9)
        rows, cols = linear_sum_assignment(finite)
        for r, c in zip(rows, cols, strict=True):
            if np.isfinite(cost[r, c]):
                pairs[rest_t[r]] = (rest_b[c], "nearest start")
    unmatched = [n for n in measured if n not in pairs]
    matches = []
    for name in measured:
        if name not in pairs:
            continue
        body, how = pairs[name]
        comparison = compare_trajectory(measured[name], run_dir, body, time_offset=time_offset,
                                        include_interpolated=include_interpolated, plot=False)
        matches.append(Match(name, body, how, comparison))
    if not matches:
        raise UserError("no tracked body could be matched to a simulated one")
    result = SetComparison(matches, unmatched)
    if plot:
        target = Path(out_dir) if out_dir is not None else run_dir
        result.plot = plot_all(result, sim, target / "compare_all.png")
    return result


def plot_all(result: SetComparison, sim: pd.DataFrame, path: str | Path) -> Path:
    """Plot every matched pair on the floor: simulated paths (lines), measured (dots).

    Parameters
    ----------
    result : SetComparison
    sim : DataFrame
        ``debris.csv``'s rows.
    path : str or Path
        PNG to write.

    Returns
    -------
    Path
    """
    from matplotlib.figure import Figure

    path = Path(path)
    fig = Figure(figsize=(8.0, 4.5), layout="constrained")
    ax = fig.subplots()
    for k, m in enumerate(result.matches):
        colour = f"C{k % 10}"
        c = m.comparison
        ax.plot(c.simulated[:, 0], c.simulated[:, 1], "-", color=colour, lw=1.5)
        ax.plot(c.measured[:, 0], c.measured[:, 1], ".", color=colour, ms=2.5)
        ax.annotate(f"{m.tracked} / {m.body}", c.measured[0], fontsize=7, color=colour)
    stats = result.statistics()["angle"]
    ax.set(xlabel="x along the flume (m)", ylabel="y across (m)", aspect="equal",
           title=f"{len(result.matches)} bodies: spreading angle median "
                 f"{stats['measured'][1]:.1f}° measured, {stats['simulated'][1]:.1f}° "
                 "simulated (lines: simulated, dots: measured)")
    ax.title.set_fontsize(9)
    ax.grid(alpha=0.3)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
    except OSError as exc:
        raise UserError(f"cannot write {path}: {exc}") from exc
    return path
