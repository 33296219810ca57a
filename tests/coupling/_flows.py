"""Small flows and bodies shared by the coupling tests."""

from __future__ import annotations

import numpy as np

from flotsim.coupling import CoupledModel, CouplingParams
from flotsim.dem import BodyState, DemParams
from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters

RHO = 1000.0
G = 9.81


def uniform_channel(depth: float, speed: float, length: float = 6.0, cell: float = 0.02,
                    width: float = 1.0) -> ShallowWaterModel:
    """A 1D frictionless channel with open ends holding a uniform stream (stays uniform)."""
    grid = Grid(0.0, length, 0.0, width, cell, one_dimensional=True)
    flow = ShallowWaterModel(grid, np.zeros((1, grid.nx)), SWEParameters(),
                             {"west": Boundary("open"), "east": Boundary("open")})
    flow.set_state(depth, speed)
    return flow


def coupled(flow: ShallowWaterModel, bodies: list[dict], **params) -> CoupledModel:
    """A coupled model of ``flow`` and bodies given as dicts (heading in radians)."""
    dem_keys = {"bed_friction", "kinetic_bed_friction", "restitution", "friction"}
    dem = DemParams(**{k: params.pop(k) for k in list(params) if k in dem_keys})
    state = BodyState.from_bodies(bodies, water_density=RHO)
    return CoupledModel(flow, state, dem, CouplingParams(**params))


def run(model: CoupledModel, end: float, cfl: float = 0.8, record=None) -> None:
    """Step ``model`` to ``end`` seconds (calling ``record(model)`` after every step)."""
    while model.time < end - 1e-12:
        dt = min(model.max_time_step(cfl), end - model.time)
        model.time_step(dt)
        if record is not None:
            record(model)
