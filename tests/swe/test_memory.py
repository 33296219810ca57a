"""Memory of the flow model: the bytes a cell of the arrays it holds, without the features a
case does not use (debris sources, maxima, Manning n per cell), and what each one adds."""

from __future__ import annotations

import numpy as np
import pytest

from flotsim.benchmark import array_bytes, dam_break_model
from flotsim.grid import Grid
from flotsim.swe.maxima import TRACKED, MaximaTracker
from flotsim.swe.model import NO_MAXIMA, ShallowWaterModel, SWEParameters
from flotsim.swe.structures import Structure

#: bytes a cell of the bare model's arrays: level, discharges, bed, the zeros standing in
#: for unused features, wall forces (8 each), kinds and labels (5) make 61 B (61.3 B at
#: 10^6 cells with the ghost cells and per-row arrays); the predicted rows at the block
#: edges come on top (``_ws.edges``: 14 rows at each side of each block, 4 blocks a thread;
#: 2 B a cell at 10^6 cells on 2 threads)
BARE_BYTES_PER_CELL = 62.0


def _total(model, leave_out: tuple[str, ...] = ()) -> int:
    return sum(v for k, v in array_bytes(model).items() if k not in leave_out)


def _model(n: int = 300, **parameters) -> ShallowWaterModel:
    grid = Grid(0.0, 100.0, 0.0, 100.0, 100.0 / n)
    model = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)), SWEParameters(**parameters))
    model.set_state(np.broadcast_to(np.where(grid.x < 50.0, 1.0, 0.0), (grid.ny, grid.nx)))
    return model


def test_bare_model_bytes_per_cell_at_most_the_threshold():
    model = dam_break_model(1000)
    held = array_bytes(model)
    rows = held["_ws.edges"] / (2 * (model.step_work.n_blocks + 1) * 14 * 8)
    assert rows == model.grid.nx + 2  # the block edges hold rows, not cells
    assert _total(model, ("_ws.edges",)) / model.grid.cells <= BARE_BYTES_PER_CELL
    # a uniform n, friction on or off, holds no n per cell
    assert _total(_model(manning=0.03)) == _total(_model())


def test_each_feature_adds_only_its_own_arrays():
    bare = _model()
    base = _total(bare)
    padded = bare._eta.nbytes  # one float64 array of the padded grid
    cells = bare.grid.cells * 8  # one float64 array of the grid

    sources = _model()
    assert sources.source_x.shape == (sources.grid.ny, sources.grid.nx)  # allocates both
    assert _total(sources) == base + 2 * padded
    assert np.shares_memory(sources.padded.source_x, sources.source_x)

    n = np.full((bare.grid.ny, bare.grid.nx), 0.02)
    n[:, :10] = 0.05
    per_cell = _model(manning=n)
    # the padded copy the kernels read, and the (ny, nx) array the parameters hold
    assert _total(per_cell) == base + padded + n.nbytes

    tracked = _model()
    MaximaTracker(tracked)  # its arrays replace the model's 1 x 1 stand-in
    stand_in = NO_MAXIMA.max_h.nbytes
    assert _total(tracked) == base + len(TRACKED) * cells - stand_in

    both = _model(manning=n)
    MaximaTracker(both)
    both.source_y  # noqa: B018  (allocates the source)
    assert _total(both) == (base + padded + n.nbytes + len(TRACKED) * cells - stand_in
                            + 2 * padded)


def test_structures_add_no_array_a_cell():
    grid = Grid(0.0, 100.0, 0.0, 100.0, 100.0 / 300)
    block = Structure("block", np.array([[60.0, 40.0], [70.0, 40.0], [70.0, 60.0],
                                         [60.0, 60.0]]))
    with_block = ShallowWaterModel(grid, np.zeros((grid.ny, grid.nx)), structures=[block])
    # the indices of the block's wall faces only
    assert _total(with_block) - _total(_model()) < 0.1 * grid.cells


@pytest.mark.parametrize("manning", [0.0, 0.03])
def test_allocated_source_of_zeros_steps_bitwise_as_the_stand_in(manning):
    """The stand-in zeros and the model's own zero source arrays give the same bits."""
    runs = []
    for allocate in (False, True):
        model = _model(200, manning=manning)
        if allocate:
            model.source_x[...] = 0.0
        for _ in range(15):
            model.time_step(model.max_time_step(0.5))
        runs.append((model.level, *model.discharge))
    for a, b in zip(*runs, strict=True):
        assert a.tobytes() == b.tobytes()
    assert np.max(np.abs(runs[0][1])) > 0.1  # the dam broke


def _roundtrip(model, tmp_path):
    """``model``'s checkpoint state, written to a file and read back."""
    from flotsim.io import checkpoint as ck

    path = ck.write_checkpoint(tmp_path / "checkpoint.npz", {
        "format": ck.FORMAT, "version": ck.VERSION, "state": ck.state_of(model)})
    return ck.read_checkpoint(path)["state"]


def test_checkpoint_keeps_an_allocated_source_and_leaves_the_stand_in(tmp_path):
    from flotsim.io import checkpoint as ck

    plain = _model()
    saved = plain.checkpoint_state()
    assert saved["_source_x"] is None and saved["_manning"] is None
    assert "_zeros" not in saved  # rebuilt, not saved
    state = _roundtrip(plain, tmp_path)

    coupled = _model()
    handle = coupled.padded.source_x  # e.g. a coupled model's handle on the source
    handle[5, 5] = 1.0
    ck.restore_of(coupled, state)
    assert coupled._source_x is handle and not handle.any()  # kept, set to zero
    assert coupled._state.source_x is handle

    fresh = _model()
    ck.restore_of(fresh, state)
    assert fresh._source_x is None and fresh._state.source_x is fresh._zeros

    coupled.source_y[3, 3] = 2.0
    ck.restore_of(fresh, _roundtrip(coupled, tmp_path))
    assert fresh.source_y[3, 3] == 2.0 and fresh._state.source_y is fresh._source_y
    assert not np.shares_memory(fresh._source_y, coupled._source_y)
