"""The outputs of structures with openings: ``culverts.csv`` and ``jams.csv``
(:data:`flotsim.io.layouts.CULVERT_COLUMNS`, :data:`~flotsim.io.layouts.JAM_COLUMNS`).

Both are time series (:class:`flotsim.simulation.SeriesOutput`) that shorten no step:
``culverts.csv`` at the gauge interval, its numbers interpolated linearly in time between the
states around each time and its control the nearer state's; ``jams.csv`` at the
``fields.nc`` interval, every column that of the nearer state (counts are not interpolated).
The jam geometry is :mod:`flotsim.coupling.jams`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from flotsim.io.layouts import CULVERT_COLUMNS, JAM_COLUMNS, header
from flotsim.io.tables import CsvWriter
from flotsim.simulation import linear_in_time

if TYPE_CHECKING:
    from flotsim.case.load import Case
    from flotsim.model import Model

__all__ = ["CulvertOutput", "JamOutput", "opening_outputs"]


def opening_outputs(case: Case, model: Model, out: Path) -> list:
    """``culverts.csv`` for a case with culverts, ``jams.csv`` for one with bodies and
    structures (racks included) or culverts.  Over MPI rank 0 writes ``jams.csv`` from its
    own bodies (the same on every rank, with the DEM's structures and contacts) and the
    gathered flow, with the decks and culverts of its mirror (their state the same on every
    rank, :mod:`flotsim.parallel.structures`)."""
    spec = case.spec
    outputs: list = []
    culverts = getattr(model.flow, "culverts", None)
    if culverts is not None:
        outputs.append(CulvertOutput(out / "culverts.csv", spec.time.gauge_interval))
    serial = getattr(model, "structures", None) is not None
    if model.body_names and serial and (spec.structures or spec.bridges
                                        or culverts is not None):
        from flotsim.outputs import field_interval

        interval = field_interval(spec)
        outputs.append(JamOutput(out / "jams.csv", case, model, interval))
    return outputs


class CulvertOutput:
    """``culverts.csv``: discharge, heads, control and blocked fraction of each culvert."""

    LINEAR = ("discharge", "headwater", "tailwater", "blocked_fraction")

    def __init__(self, path: Path, interval: float):
        self.interval = interval
        self._writer = CsvWriter(path, header(CULVERT_COLUMNS))

    def sample(self, model: Model) -> dict[str, np.ndarray]:
        """The culverts' state of the last step (:meth:`flotsim.swe.culverts.Culverts.rows`)."""
        return model.flow.culverts.rows() | {"names": model.flow.culverts.names}

    def record(self, time: float, before: dict | None, after: dict, weight: float) -> None:
        """Append the rows of output time ``time`` (s), ``weight`` of the way from ``before``
        to ``after``."""
        at = dict(after)
        if before is not None:
            for k in self.LINEAR:
                at[k] = linear_in_time(before[k], after[k], weight)
            if weight < 0.5:
                at["control"] = before["control"]
        self._writer.write_columns({"time": time, "culvert": at["names"],
                                    **{k: at[k] for k in (*self.LINEAR[:3], "control",
                                                          "blocked_fraction")}})

    def write(self, model: Model) -> None:
        self.record(model.time, None, self.sample(model), 1.0)

    def close(self) -> None:
        self._writer.close()


class JamOutput:
    """``jams.csv``: per structure (each rack as one), culvert and output time, the bodies
    held, their plan and frontal areas, the blocked fraction of the opening, and the force of
    the bodies on it."""

    def __init__(self, path: Path, case: Case, model: Any, interval: float):
        from flotsim.case.racks import bar_centres, rack_groups, rack_name
        from flotsim.coupling.jams import gap_intervals

        self.interval = interval
        spec = case.spec
        groups = rack_groups(spec)
        in_rack = {i for bars in groups.values() for i in bars}
        self.names: list[str] = []
        self.kinds: list[str] = []
        # the DEM's structures: the case's, then the bridge decks (coupling.bridges)
        group_of = np.full(len(spec.structures) + len(spec.bridges), -1, dtype=np.int64)
        for i, s in enumerate(spec.structures):
            if i not in in_rack:
                group_of[i] = len(self.names)
                self.names.append(s.name)
                self.kinds.append("structure")
        #: per rack: (group, gaps (m along the line), line start, line direction)
        self.racks = []
        for k, rack in enumerate(spec.racks):
            name = rack_name(rack, k)
            group_of[groups[name]] = len(self.names)
            (x0, y0), (x1, y1) = rack.points
            start = np.array([x0, y0])
            along = np.array([x1 - x0, y1 - y0]) / np.hypot(x1 - x0, y1 - y0)
            gaps = gap_intervals(bar_centres(rack), rack.bar_width, start, along)
            self.racks.append((len(self.names), gaps, start, along))
            self.names.append(name)
            self.kinds.append("rack")
        #: per bridge: (row, its piers' rows)
        self.bridges = []
        rows = {name: r for r, name in enumerate(self.names)}
        for k, bridge in enumerate(spec.bridges):
            piers = [rows[f"{bridge.name}-pier{n}"] for n in range(1, len(bridge.piers) + 1)
                     if f"{bridge.name}-pier{n}" in rows]
            group_of[len(spec.structures) + k] = len(self.names)
            self.bridges.append((len(self.names), piers))
            self.names.append(bridge.name)
            self.kinds.append("bridge")
        self.n_structure_groups = len(self.names)
        self.group_of = group_of
        culverts = model.flow.culverts
        self.culverts = [] if culverts is None else list(range(len(culverts)))
        for name in ([] if culverts is None else culverts.names):
            self.names.append(name)
            self.kinds.append("culvert")
        self._writer = CsvWriter(path, header(JAM_COLUMNS))

    def sample(self, model: Any) -> dict[str, np.ndarray]:
        """The columns of the current state (each shape (n_rows,))."""
        from flotsim.coupling.jams import held_bodies, inlet_bodies, rack_blockage

        b = model.bodies
        n_rows = len(self.names)
        held = np.zeros((n_rows, b.n), dtype=bool)
        held[:self.n_structure_groups] = held_bodies(
            b, model.structures.edge_structure, self.group_of, self.n_structure_groups)
        blocked = np.full(n_rows, np.nan)
        for row, gaps, start, along in self.racks:
            blocked[row] = rack_blockage(b, held[row], gaps, start, along)
        for k, (row, piers) in enumerate(self.bridges):
            from flotsim.coupling.bridges import blocked_fraction

            # a bridge's row is the whole bridge: its deck and its piers
            if piers:
                held[row] |= held[piers].any(axis=0)
            blocked[row] = blocked_fraction(model.flow, b, held[row], k)
        culverts = model.flow.culverts
        cell = float(min(model.grid.dx, model.grid.dy))
        for k in self.culverts:
            row = self.n_structure_groups + k
            held[row] = inlet_bodies(b, culverts.items[k], cell)[0]
            blocked[row] = culverts.blocked[k]
        plan, frontal = _areas(model)
        force = np.zeros((n_rows, 2))
        contact = model.structure_contact_forces()
        if contact.shape[0]:
            mine = self.group_of >= 0
            np.add.at(force, self.group_of[mine], contact[mine])
        for row, piers in self.bridges:
            force[row] += force[piers].sum(axis=0) if piers else 0.0
        return {"bodies": held.sum(axis=1), "plan_area": held @ plan,
                "frontal_area": held @ frontal, "blocked_fraction": blocked,
                "fx": force[:, 0], "fy": force[:, 1]}

    def record(self, time: float, before: dict | None, after: dict, weight: float) -> None:
        """Append the rows of output time ``time`` (s): the nearer state's."""
        at = after if before is None or weight >= 0.5 else before
        self._writer.write_columns({"time": time, "structure": self.names,
                                    "kind": self.kinds, **at})

    def write(self, model: Any) -> None:
        self.record(model.time, None, self.sample(model), 1.0)

    def close(self) -> None:
        self._writer.close()


def _areas(model: Any) -> tuple[np.ndarray, np.ndarray]:
    """Plan area (m^2) and frontal area (m^2: width across the local flow times draft) of
    every body, shape (n,) each (0 for bodies gone)."""
    from flotsim.dem import footprint_area, projected_width

    b = model.bodies
    flow = model.flow
    g = flow.grid
    cols = np.clip(np.floor((b.x - g.x0) / g.dx), 0, g.nx - 1).astype(np.int64)
    rows = np.clip(np.floor((b.y - g.y0) / g.dy), 0, g.ny - 1).astype(np.int64)
    at = flow.sample_cells(rows, cols)
    still = np.hypot(at["u"], at["v"]) == 0.0
    direction = np.where(still, b.heading + 0.5 * np.pi, np.arctan2(at["v"], at["u"]))
    draft = model.diagnostics().immersion
    frontal = projected_width(b.shape, b.dims, b.heading, direction) * draft
    plan = footprint_area(b.shape, b.dims)
    return np.where(b.active, plan, 0.0), np.where(b.active, frontal, 0.0)
