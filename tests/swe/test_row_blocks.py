"""The parallel step over row blocks gives the serial step's answer.

The step splits the rows into blocks; the rows on both sides of every block boundary are
predicted from the old state first (``edges``).  A wrong edge row, or a special face (wall,
open side, structure) missed at a block boundary, would change the answer with the number of
blocks.  This runs the same wet/dry flow around a structure with an open side, friction and
eddy viscosity in one block (serial kernel) and in seven blocks (parallel kernel).
"""

from __future__ import annotations

import numpy as np

from flotsim.grid import Grid
from flotsim.swe import step as S
from flotsim.swe.boundaries import Boundary
from flotsim.swe.model import ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure


def _model() -> ShallowWaterModel:
    grid = Grid(0.0, 12.0, 0.0, 9.0, 0.1)
    xx, yy = grid.centres()
    bed = 0.02 * xx + 0.05 * np.sin(yy)
    pier = Structure("pier", np.array([[6.0, 3.0], [7.0, 3.0], [7.0, 4.5], [6.0, 4.5]]))
    model = ShallowWaterModel(
        grid, bed,
        SWEParameters(limiter="vanleer", riemann="hllc", manning=0.02, eddy_viscosity=0.01),
        boundaries={"east": Boundary("open")}, structures=[pier])
    model.set_state(np.where(xx < 4.0, 0.6, 0.0), u=0.1)
    return model


def _run(model: ShallowWaterModel, kernel, n_blocks: int, steps: int) -> float:
    """Step ``model`` with ``kernel`` over ``n_blocks`` row blocks (the model's own CFL);
    returns the volume (m^3) that left through the open side."""
    p = model.parameters
    g = model.grid
    ws = model._ws
    edges = np.zeros((2 * (n_blocks + 1), ws.edges.shape[1], ws.edges.shape[2]))
    stats = np.zeros((n_blocks, 6))
    out = 0.0
    for _ in range(steps):
        dt = model.max_time_step(0.45)
        kernel(model._eta, model._qx, model._qy, model._z, model._kind, model._source_x,
               model._source_y, dt, g.dx, g.dy, p.gravity, p.dry_depth, model._limiter,
               model._manning, model._n_uniform, model._riemann, p.eddy_viscosity, True,
               ws.wall_x, ws.wall_y, n_blocks, edges, ws.row_lo, ws.row_hi, ws.row_special,
               stats)
        assert stats[:, 4].sum() == 0
        model._speed_ratio = float(stats[:, 0].max())
        out += float(stats[:, 2].sum()) * dt
    return out


def test_seven_parallel_blocks_equal_one_serial_block():
    serial = _model()
    blocks = _model()
    out_serial = _run(serial, S.step_serial, 1, 400)
    out_blocks = _run(blocks, S.step, 7, 400)
    # the bore has passed the pier and reached the open side
    assert out_serial > 0.1 and abs(out_blocks - out_serial) <= 1e-12 * out_serial
    assert np.max(np.abs(serial._ws.wall_x[:, 60:71])) > 0.01
    for a, b in ((serial._eta, blocks._eta), (serial._qx, blocks._qx),
                 (serial._qy, blocks._qy), (serial._ws.wall_x, blocks._ws.wall_x),
                 (serial._ws.wall_y, blocks._ws.wall_y)):
        assert np.max(np.abs(a - b)) <= 1e-12
