"""A field-scale stress case: a dam-break flood down a winding valley full of parked cars.

Generated, so it needs no data: a 600 m x 400 m valley (longer with ``length``) at +250 m
with a 1 % slope, a V-shaped cross-section and a 1 m deep meandering channel; a reservoir
over its first 150 m, walls on three sides and an open outlet on the east; cars (boxes)
parked on dry ground across the valley, where the flood front picks them up.  Bodies are one
to three cells long, they ground and refloat at the wetting front and sit in water shallower
than their draft — the normal case at real sites, and the one that made the two-way coupling
of earlier versions blow up.

>>> from flotsim.scenarios.valley import ValleyFlood
>>> model = ValleyFlood(cars=10, cell_size=4.0).build()   # doctest: +SKIP
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from flotsim.coupling.model import CoupledModel, CouplingParams
from flotsim.dem import BodyState, DemParams
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

__all__ = ["ValleyFlood", "valley_bed"]


def valley_bed(x: NDArray[np.float64], y: NDArray[np.float64], *, base: float = 250.0,
               length: float = 600.0, slope: float = 0.01, side_slope: float = 0.04,
               centre: float = 200.0, channel_depth: float = 1.0,
               channel_width: float = 12.0) -> NDArray[np.float64]:
    """Bed elevation (m) of the valley at points ``(x, y)`` (m), any matching shapes.

    ``z = base + slope (length - x) + side_slope |y - y_c(x)|`` minus a channel of depth
    ``channel_depth`` and width ``channel_width`` (cosine section) along the meandering
    centre line ``y_c(x) = centre + 40 sin(2 pi x / 300)``.
    """
    yc = centre + 40.0 * np.sin(2.0 * math.pi * x / 300.0)
    d = np.abs(y - centre)
    z = base + slope * (length - x) + side_slope * d
    off = np.abs(y - yc) / (0.5 * channel_width)
    return z - channel_depth * np.where(off < 1.0, 0.5 * (1.0 + np.cos(math.pi * off)), 0.0)


@dataclass(frozen=True)
class ValleyFlood:
    """The valley flood with parked cars (all lengths in m, densities in kg/m^3).

    Parameters
    ----------
    cars : int
        Number of cars, parked on a lattice of ``columns`` (default ``ceil(sqrt(cars))``)
        columns across the valley in ``x_range`` x ``y_range``.
    cell_size : float
        Grid cell (m).
    densities : tuple of float
        Car densities, assigned in turn (cars and containers: 150-700 kg/m^3).
    seed : int
        Seed of the position jitter and the headings.
    two_way : bool
        Give the counter-force back to the flow.
    reservoir_level : float
        Level (m) of the reservoir over ``x < 150 m``.
    x_range, y_range : tuple of float
        Parking area (m).
    size : tuple of float
        Box length, width, height (m).
    heading_spread : float
        Headings are uniform in +- this many degrees around 0 (+x, down the valley).
    manning : float
        Manning n of the bed (s/m^(1/3)).
    columns : int, optional
        Lattice columns (across the valley).
    contact_stiffness : float, optional
        The cars' effective contact stiffness (N/m), e.g.
        ``flotsim.dem.DEBRIS_STIFFNESS["car"]``; None (the default, with which the README's
        field-scale figures were measured): the automatic stiffness.
    length : float
        Length of the valley (m, default 600): the grid runs over ``0 <= x <= length``, the
        bed keeps its 1 % slope beyond 600 m (below +250 m there) and the reservoir stays as
        it is, so a longer valley holds a larger parking area (10,000 cars at 30 m^2 each
        need about 1.2 km of it).
    """

    cars: int = 100
    cell_size: float = 2.0
    densities: tuple[float, ...] = (300.0,)
    seed: int = 2026
    two_way: bool = True
    reservoir_level: float = 260.5
    x_range: tuple[float, float] = (250.0, 315.0)
    y_range: tuple[float, float] = (170.0, 210.0)
    size: tuple[float, float, float] = (4.5, 1.8, 1.5)
    heading_spread: float = 180.0
    manning: float = 0.03
    columns: int | None = None
    contact_stiffness: float | None = None
    length: float = 600.0

    def flow(self) -> ShallowWaterModel:
        """The flow model with the reservoir at rest and a dry valley below it."""
        grid = Grid(0.0, self.length, 0.0, 400.0, self.cell_size)
        xc, yc = np.meshgrid(grid.x, grid.y)
        bed = valley_bed(xc, yc)
        flow = ShallowWaterModel(grid, bed, SWEParameters(manning=self.manning),
                                 {"east": Boundary("open")})
        level = np.where(xc < 150.0, self.reservoir_level, bed - 1.0)
        flow.set_state(level)
        return flow

    def bodies(self) -> BodyState:
        """The parked cars: one per cell of a lattice over the parking area, each at a random
        point and heading (within ``heading_spread``) that keeps it inside its lattice cell
        with 0.3 m to spare, so no two cars overlap.

        Raises
        ------
        ValueError
            If the lattice cells are too small for a car.
        """
        rng = np.random.default_rng(self.seed)
        n = int(self.cars)
        cols = self.columns or max(1, int(math.ceil(math.sqrt(n))))
        rows = max(1, int(math.ceil(n / cols)))
        (xa, xb), (ya, yb) = self.x_range, self.y_range
        sx = (xb - xa) / rows
        sy = (yb - ya) / cols
        length, width, height = self.size
        out = []
        for k in range(n):
            r, c = divmod(k, cols)
            heading, ex, ey = self._heading(rng, sx, sy)
            x = xa + (r + 0.5) * sx + rng.uniform(-0.5, 0.5) * (sx - 0.3 - ex)
            y = ya + (c + 0.5) * sy + rng.uniform(-0.5, 0.5) * (sy - 0.3 - ey)
            out.append({"name": f"car{k:03d}", "shape": "box", "length": length,
                        "width": width, "height": height,
                        "density": self.densities[k % len(self.densities)],
                        "x": x, "y": y, "heading": heading,
                        "contact_stiffness": self.contact_stiffness})
        return BodyState.from_bodies(out)

    def _heading(self, rng: np.random.Generator, sx: float, sy: float
                 ) -> tuple[float, float, float]:
        """A random heading (rad) whose footprint fits a ``sx`` x ``sy`` lattice cell, and the
        footprint's x and y extents (m); aligned with x or y when no random one fits."""
        length, width, _ = self.size

        def extents(a: float) -> tuple[float, float]:
            c, s = abs(math.cos(a)), abs(math.sin(a))
            return length * c + width * s, length * s + width * c

        for _ in range(50):
            a = math.radians(rng.uniform(-self.heading_spread, self.heading_spread))
            ex, ey = extents(a)
            if ex <= sx - 0.3 and ey <= sy - 0.3:
                return a, ex, ey
        for a in (0.0, 0.5 * math.pi):
            ex, ey = extents(a)
            if ex <= sx - 0.3 and ey <= sy - 0.3:
                return a, ex, ey
        raise ValueError(f"a {length} x {width} m car does not fit a {sx:.3g} x {sy:.3g} m "
                         "parking space: enlarge x_range / y_range or park fewer cars")

    def write_case(self, folder: str | Path, end: float = 60.0,
                   output_interval: float = 10.0) -> Path:
        """Write the valley flood as a case file ``folder/valley.toml`` (with its bed as an
        ESRI ASCII raster ``folder/valley_bed.asc`` at the cell centres, the cars as
        ``[[debris]]``), for the command line and runs over MPI; returns its path."""
        folder = Path(folder)
        folder.mkdir(parents=True, exist_ok=True)
        grid = Grid(0.0, self.length, 0.0, 400.0, self.cell_size)
        xc, yc = np.meshgrid(grid.x, grid.y)
        bed = valley_bed(xc, yc)
        header = (f"ncols {grid.nx}\nnrows {grid.ny}\nxllcorner 0.0\nyllcorner 0.0\n"
                  f"cellsize {self.cell_size}\n")
        np.savetxt(folder / "valley_bed.asc", bed[::-1], fmt="%.17g", header=header,
                   comments="")
        b = self.bodies()
        lines = [f'name = "valley-flood"\n\n[time]\nend = {end}\n'
                 f"output_interval = {output_interval}\ngauge_interval = 1.0\n\n[grid]\n"
                 f"x = [0.0, {self.length}]\ny = [0.0, 400.0]\n"
                 f"cell_size = {self.cell_size}\n\n"
                 f'[bed]\nfile = "valley_bed.asc"\nresampling = "nearest"\n\n'
                 f"[physics]\nmanning = {self.manning}\n\n"
                 f"[[initial]]\nx = [0.0, 150.0]\nlevel = {self.reservoir_level}\n\n"
                 f'[boundaries]\neast = "open"\n\n'
                 f"[debris_model]\ntwo_way = {str(self.two_way).lower()}\n"]
        length, width, height = self.size
        for k in range(b.n):
            stiff = (f"contact_stiffness = {self.contact_stiffness}\n"
                     if self.contact_stiffness is not None else "")
            lines.append(f'[[debris]]\nname = "{b.names[k]}"\nshape = "box"\n'
                         f"length = {length}\nwidth = {width}\nheight = {height}\n"
                         f"density = {self.densities[k % len(self.densities)]}\n"
                         f"x = {float(b.x[k])!r}\ny = {float(b.y[k])!r}\n"
                         f"heading = {math.degrees(float(b.heading[k]))!r}\n{stiff}")
        path = folder / "valley.toml"
        path.write_text("\n".join(lines), encoding="utf-8")
        return path

    def build(self) -> CoupledModel:
        """The coupled model, ready to run (``flotsim.simulation.Simulation``)."""
        flow = self.flow()
        return CoupledModel(flow, self.bodies(), DemParams(),
                            CouplingParams(two_way=self.two_way))
