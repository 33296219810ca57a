"""Scheduled outputs of a run: they read a model's state and hand it to the writers of
:mod:`flotsim.io` (file layouts are defined there and in the README)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from flotsim import __version__
from flotsim.case.build import GaugeSet
from flotsim.io.netcdf import FieldWriter
from flotsim.io.tables import CsvWriter

GAUGE_HEADER = ["time", "gauge", "depth", "level", "u", "v"]
STRUCTURE_HEADER = ["time", "structure", "fx", "fy"]


def flow_of(model: Any):
    """The shallow-water model inside ``model`` (itself when it is one)."""
    return getattr(model, "flow", model)


class GaugeOutput:
    """``gauges.csv``: depth, level and velocity at each gauge, long format."""

    def __init__(self, path: Path, gauges: GaugeSet, interval: float):
        self.interval = interval
        self.gauges = gauges
        self._writer = CsvWriter(path, GAUGE_HEADER)

    def write(self, model: Any) -> None:
        # sampled at the gauge cells only, not from whole-grid depth and velocity arrays
        at = flow_of(model).sample_cells(self.gauges.rows, self.gauges.cols)
        self._writer.write_columns({
            "time": model.time, "gauge": self.gauges.names, "depth": at["depth"],
            "level": at["level"], "u": at["u"], "v": at["v"],
        })

    def close(self) -> None:
        self._writer.close()


class StructureForceOutput:
    """``structure_forces.csv``: force of the water (and debris) on each structure (N)."""

    def __init__(self, path: Path, names: list[str], interval: float,
                 debris: bool = False):
        self.interval = interval
        self.names = names
        self.debris = debris
        header = STRUCTURE_HEADER + (["fx_fluid", "fy_fluid", "fx_debris", "fy_debris"]
                                     if debris else [])
        self._writer = CsvWriter(path, header)

    def write(self, model: Any) -> None:
        fluid = flow_of(model).structure_forces()
        cols = {"time": model.time, "structure": self.names}
        if self.debris:
            contact = model.structure_contact_forces()
            total = fluid + contact
            cols.update(fx=total[:, 0], fy=total[:, 1], fx_fluid=fluid[:, 0],
                        fy_fluid=fluid[:, 1], fx_debris=contact[:, 0], fy_debris=contact[:, 1])
        else:
            cols.update(fx=fluid[:, 0], fy=fluid[:, 1])
        self._writer.write_columns(cols)

    def close(self) -> None:
        self._writer.close()


class FieldOutput:
    """``fields.nc``: depth, level, u, v (and body states) at the output interval."""

    def __init__(self, path: Path, model: Any, interval: float, title: str,
                 structures: list[dict] | None = None, crs: str | None = None):
        self.interval = interval
        flow = flow_of(model)
        grid = flow.grid
        self._1d = grid.one_dimensional
        attrs = {"title": title, "source": f"flotsim {__version__}",
                 "cell_size": grid.dx}
        if structures:
            attrs["structures_json"] = json.dumps(structures)
        if self._1d:
            attrs["flume_width"] = grid.dy
        bodies = getattr(model, "body_names", None)
        static = model.body_static() if bodies else None
        mapping = None
        if crs:  # a CRS is only resolved with the GIS extra installed
            from flotsim.io.gis import grid_mapping_attrs

            mapping = grid_mapping_attrs(crs)
        self._writer = FieldWriter(path, grid.x, None if self._1d else grid.y,
                                   bed=self._squeeze(flow.bed), attrs=attrs,
                                   bodies=bodies or None, body_static=static,
                                   grid_mapping=mapping)

    def _squeeze(self, a: np.ndarray) -> np.ndarray:
        return a[0] if self._1d else a

    def write(self, model: Any) -> None:
        flow = flow_of(model)
        bodies = model.body_fields() if getattr(model, "body_names", None) else None
        self._writer.write(model.time, self._squeeze(flow.depth), self._squeeze(flow.level),
                           self._squeeze(flow.u), self._squeeze(flow.v), bodies=bodies)

    def close(self) -> None:
        self._writer.close()


class MaximaOutput:
    """``maxima.nc``: per-cell maxima and arrival times, tracked at every step.

    A per-step observer of :class:`~flotsim.simulation.Simulation` (``after_step(model)``
    after each step, ``close()`` at the end, also after a blow-up), around a
    :class:`~flotsim.swe.maxima.MaximaTracker`.  The file is written on close.
    """

    def __init__(self, path: Path, model: Any, arrival_depth: float, title: str,
                 structures: list[dict] | None = None, crs: str | None = None):
        from flotsim.swe.maxima import MaximaTracker

        self.path = Path(path)
        flow = flow_of(model)
        self.tracker = MaximaTracker(flow, arrival_depth)
        self._attrs = {"title": f"{title}: maxima", "cell_size": flow.grid.dx,
                       "arrival_depth": float(arrival_depth)}
        if structures:
            self._attrs["structures_json"] = json.dumps(structures)
        if flow.grid.one_dimensional:
            self._attrs["flume_width"] = flow.grid.dy
        self._grid_mapping = None
        if crs:  # a CRS is only resolved with the GIS extra installed
            from flotsim.io.gis import grid_mapping_attrs

            self._grid_mapping = grid_mapping_attrs(crs)
        self._closed = False

    def after_step(self, model: Any) -> None:
        """Raise the maxima with the state after a step."""
        self.tracker.update()

    def checkpoint_state(self) -> dict:
        """The tracker's state (arrays and scalars), see :meth:`restore_state`."""
        return self.tracker.checkpoint_state()

    def restore_state(self, state: dict) -> None:
        """Continue from a :meth:`checkpoint_state`."""
        self.tracker.restore_state(state)

    def close(self) -> None:
        """Write ``maxima.nc`` (once)."""
        if self._closed:
            return
        from flotsim.io.maxima import write_maxima

        flow = self.tracker.flow
        one_d = flow.grid.one_dimensional
        fields = self.tracker.fields()
        if one_d:
            fields = {k: v[0] for k, v in fields.items()}
        write_maxima(self.path, flow.grid.x, None if one_d else flow.grid.y,
                     flow.bed[0] if one_d else flow.bed, fields, self._attrs,
                     grid_mapping=self._grid_mapping)
        self._closed = True
