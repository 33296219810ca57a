"""The incoming-wave side ``{ type = "wave" }``: outgoing waves leave, incoming ones enter,
still water stays still, and the mass balance closes."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.grid import Grid
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel
from flotsim.validation.core import run_to

G = 9.81


def _flume(bed: float, west: Boundary, length: float = 20_000.0, dx: float = 50.0):
    grid = Grid(0.0, length, 0.0, 1.0, dx, one_dimensional=True)
    return ShallowWaterModel(grid, np.full((1, grid.nx), bed), boundaries={"west": west})


def _leaving_wave(flow: ShallowWaterModel, still: float, depth: float, amplitude: float,
                  centre: float, width: float) -> None:
    """A simple wave (Riemann invariant u + 2c constant) moving in -x."""
    x = flow.grid.x
    eta = amplitude * np.exp(-(((x - centre) / width) ** 2))
    u = -2.0 * (np.sqrt(G * (depth + eta)) - np.sqrt(G * depth))
    flow.set_state(still + eta, u)


def _reflection(kind: str, bed: float = -30.0) -> tuple[float, ShallowWaterModel, float]:
    depth = -bed
    a = 0.1
    flow = _flume(bed, Boundary(kind, np.zeros(1), np.array([0.0])))
    _leaving_wave(flow, 0.0, depth, a, 6_000.0, 1_000.0)
    v0 = flow.volume
    # c = 17 m/s: the hump leaves the west side after about 600 s; a reflection would then
    # be back near x = 6 km at t = 700 s
    run_to(flow, 700.0, 0.8)
    return float(np.max(np.abs(flow.level))) / a, flow, v0


def test_a_long_wave_leaves_through_a_wave_side_reflecting_under_2_percent():
    reflected, flow, v0 = _reflection("wave")
    assert reflected < 0.02
    # mass balance: what left through the side is counted in boundary_outflow
    assert abs(flow.volume + flow.boundary_outflow - v0) <= 1e-10 * v0
    assert flow.boundary_outflow > 0.0


def test_the_same_wave_reflects_from_a_level_side():
    """The test above can fail: a level side holds the level and reflects the wave."""
    reflected, _, _ = _reflection("level")
    assert reflected > 0.5


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_a_wave_side_sends_in_the_prescribed_incoming_wave(bed):
    """Sinusoidal incoming level at the west side of a flume with an absorbing east side:
    the level in the flume is the prescribed signal delayed by x / c (linear, small
    amplitude), within 3 % of the amplitude."""
    depth = 10.0
    still = bed + depth
    a = 0.01
    period = 60.0
    t = np.linspace(0.0, 600.0, 6001)
    signal = a * np.sin(2 * np.pi * t / period) * np.clip(t / period, 0.0, 1.0)
    grid = Grid(0.0, 4_000.0, 0.0, 1.0, 5.0, one_dimensional=True)
    flow = ShallowWaterModel(grid, np.full((1, grid.nx), bed), boundaries={
        "west": Boundary("wave", t, still + signal, still),
        "east": Boundary("wave", np.zeros(1), np.array([still]))})
    flow.set_state(still)
    c = np.sqrt(G * depth)
    end = 300.0
    run_to(flow, end, 0.8)
    x = grid.x
    expected = np.interp(end - x / c, t, signal, left=0.0)
    error = np.max(np.abs((flow.level[0] - still) - expected))
    assert error < 0.03 * a


@pytest.mark.parametrize("bed", [250.0, -30.0])
def test_a_wave_side_in_2d_passes_an_oblique_outgoing_wave_mass_balance(bed):
    """2D: a circular hump spreads and leaves through wave sides on all four sides; the
    mass balance closes and little comes back."""
    depth = 2.0
    still = bed + depth
    grid = Grid(0.0, 200.0, 0.0, 200.0, 2.0)
    side = Boundary("wave", np.zeros(1), np.array([still]))
    flow = ShallowWaterModel(grid, np.full((grid.ny, grid.nx), bed),
                             boundaries={s: side for s in ("west", "east", "south", "north")})
    xx, yy = grid.centres()
    a = 0.05
    flow.set_state(still + a * np.exp(-((xx - 100.0) ** 2 + (yy - 100.0) ** 2) / 100.0))
    v0 = flow.volume
    run_to(flow, 40.0, 0.5)  # c = 4.4 m/s: the ring has left (100 m in 23 s)
    assert abs(flow.volume + flow.boundary_outflow - v0) <= 1e-10 * v0
    # what remains: 0.5 % of the hump's height (level sides in its place: 9 %)
    assert np.max(np.abs(flow.level - still)) < 0.02 * a
