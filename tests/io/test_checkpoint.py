"""Checkpoints in process: every attribute of every stateful object comes back bit for bit,
a forgotten (uncheckpointable) attribute is caught, writers are cut back, the lock works."""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from flotsim.api import build_model
from flotsim.case.load import loads
from flotsim.errors import UserError
from flotsim.io import checkpoint as ck
from flotsim.io.netcdf import FieldWriter, truncate_records
from flotsim.io.tables import CsvWriter

CASE = """name = "ckpt-unit"
[time]
end = 1.0
[grid]
x = [0.0, 3.0]
y = [0.0, 1.0]
cell_size = 0.05
[physics]
manning = 0.02
[bed]
elevation = -30.0
[[initial]]
x = [0.0, 1.2]
level = -29.7
[[initial]]
x = [1.2, 3.0]
level = -29.95
u = 0.2
[boundaries]
east = "open"
[[structures]]
name = "pier"
polygon = [[2.2, 0.4], [2.4, 0.4], [2.4, 0.6], [2.2, 0.6]]
"""

DEBRIS = """
[[debris]]
name = "a"
shape = "disc"
radius = 0.06
thickness = 0.03
density = 500.0
x = 1.5
y = 0.5
[[debris]]
name = "b"
shape = "cylinder"
length = 0.2
radius = 0.03
density = 600.0
x = 1.5
y = 0.2
heading = 30.0
"""


def _advance(model, steps: int) -> None:
    for _ in range(steps):
        model.time_step(0.9 * model.max_time_step(0.45))


def _roundtrip(obj, tmp_path):
    """Write ``obj``'s state into a checkpoint file and read it back (decoded)."""
    path = ck.write_checkpoint(tmp_path / "checkpoint.npz", {
        "format": ck.FORMAT, "version": ck.VERSION, "state": ck.state_of(obj)})
    return ck.read_checkpoint(path)["state"]


def _assert_same(a, b, skip=(), path="model"):
    """Every attribute of ``a`` equals ``b``'s bit for bit, found by enumerating ``vars``
    independently of the checkpoint code (so an attribute it forgot fails here)."""
    names = list(vars(a)) if hasattr(a, "__dict__") else [f.name for f in
                                                          dataclasses.fields(a)]
    assert names, path
    for name in names:
        if name in skip:
            continue
        va, vb = getattr(a, name), getattr(b, name)
        where = f"{path}.{name}"
        if hasattr(va, "checkpoint_state") or (dataclasses.is_dataclass(va)
                                               and not isinstance(va, type)):
            inner = ("scratch",) if name == "bodies" else ()
            if name == "flow":
                inner = va.CHECKPOINT_STATIC
            _assert_same(va, vb, inner, where)
        elif isinstance(va, np.ndarray):
            assert va.dtype == vb.dtype and va.shape == vb.shape, where
            assert va.tobytes() == vb.tobytes(), where
        else:
            assert ck.states_equal(va, vb), where


def test_flow_model_every_attribute_restored_and_continues_bitwise(tmp_path):
    case = loads(CASE)
    model = build_model(case)
    _advance(model, 25)
    state = _roundtrip(model, tmp_path)
    fresh = build_model(case)
    ck.restore_of(fresh, state)
    _assert_same(model, fresh, model.CHECKPOINT_STATIC)
    _advance(model, 10)
    _advance(fresh, 10)
    _assert_same(model, fresh, model.CHECKPOINT_STATIC)
    assert model.time > 0 and model.boundary_outflow != 0.0  # the open side's ledger moved


def test_coupled_model_every_attribute_restored_and_continues_bitwise(tmp_path):
    case = loads(CASE + DEBRIS)
    model = build_model(case)
    _advance(model, 40)
    assert model.dem_substeps > 0
    state = _roundtrip(model, tmp_path)
    fresh = build_model(case)
    ck.restore_of(fresh, state)
    skip = ck.STATIC_ATTRIBUTES["flotsim.coupling.model.CoupledModel"]
    _assert_same(model, fresh, skip)
    _advance(model, 15)
    _advance(fresh, 15)
    _assert_same(model, fresh, skip + ("phase_seconds",))
    # the restored arrays are the very arrays the coupling kernels see (views kept)
    assert np.shares_memory(fresh._fa.eta, fresh.flow._eta)


def test_records_shared_between_lists_and_open_events_roundtrip(tmp_path):
    """An impact event both pending for impacts.csv and in the last step's report (as after
    a step that ended a contact) is a value: kept at both places."""
    from flotsim.dem import ImpactEvent

    case = loads(CASE + DEBRIS)
    model = build_model(case)
    _advance(model, 5)
    event = ImpactEvent(body=1, body_name="b", target="pier", t_start=0.1, t_end=0.2,
                        peak_force=3.5, impulse=0.01, stiffness=2.4e6)
    model.pending_impacts = [event]
    model.last_report.impacts.append(event)
    model.bodies.event_count[0] = 1  # an open wall contact event
    model.bodies.event_target[0, 0] = 2
    model.bodies.event_peak[0, 0] = 12.5
    state = _roundtrip(model, tmp_path)
    fresh = build_model(case)
    ck.restore_of(fresh, state)
    assert fresh.pending_impacts == [event] and fresh.last_report.impacts[-1] == event
    assert fresh.bodies.event_peak[0, 0] == 12.5 and fresh.bodies.event_target[0, 0] == 2
    # a stateful object reachable twice would be restored twice: refused
    model.extra_flow = model.flow
    with pytest.raises(TypeError, match="same object"):
        ck.encode_tree(ck.state_of(model))


def test_a_new_attribute_is_checkpointed_or_refused(tmp_path):
    case = loads(CASE)
    model = build_model(case)
    model._added_array = np.arange(5.0)  # a new array: kept without any registration
    state = _roundtrip(model, tmp_path)
    other = build_model(case)
    other._added_array = np.zeros(5)
    ck.restore_of(other, state)
    assert np.array_equal(other._added_array, np.arange(5.0))
    # a checkpoint of another layout (this flotsim lacks the attribute) is refused
    with pytest.raises(ck.CheckpointError, match="_added_array"):
        ck.restore_of(build_model(case), state)
    # an attribute of a type the encoder does not know is an error, never dropped
    model._handle = object()
    with pytest.raises(TypeError, match="_handle"):
        ck.encode_tree(ck.state_of(model))


def test_random_generator_state_roundtrip(tmp_path):
    rng = np.random.default_rng(7)
    rng.random(3)
    meta, arrays = ck.encode_tree({"rng": rng})
    back = ck.decode_tree(json.loads(json.dumps(meta)), arrays)["rng"]
    assert np.array_equal(back.random(4), rng.random(4))


def test_checkpoint_version_and_case_are_checked(tmp_path):
    case = loads(CASE)
    other = loads(CASE.replace("end = 1.0", "end = 2.0"))
    root = {"format": ck.FORMAT, "version": ck.VERSION, "case_sha256": ck.case_digest(case),
            "state": {"x": np.ones(3)}}
    path = ck.write_checkpoint(tmp_path / "checkpoint.npz", root)
    assert ck.read_checkpoint(path, case)["state"]["x"].tolist() == [1.0, 1.0, 1.0]
    with pytest.raises(ck.CheckpointError, match="another case"):
        ck.read_checkpoint(path, other)
    ck.write_checkpoint(path, {**root, "version": ck.VERSION + 1})
    with pytest.raises(ck.CheckpointError, match="version"):
        ck.read_checkpoint(path, case)
    path.write_bytes(b"PK\x03\x04 not a zip")
    with pytest.raises(ck.CheckpointError, match="cannot read"):
        ck.read_checkpoint(path, case)
    with pytest.raises(ck.CheckpointError, match="nothing to resume"):
        ck.read_checkpoint(tmp_path / "none.npz", case)


def test_failed_write_keeps_the_previous_checkpoint(tmp_path):
    path = ck.write_checkpoint(tmp_path / "checkpoint.npz",
                               {"format": ck.FORMAT, "version": ck.VERSION, "state": {"k": 1}})
    with pytest.raises(TypeError):
        ck.write_checkpoint(path, {"format": ck.FORMAT, "version": ck.VERSION,
                                   "state": {"k": object()}})
    assert ck.read_checkpoint(path)["state"] == {"k": 1}
    assert not (tmp_path / ".checkpoint.npz.tmp").exists()


def test_csv_writer_cut_back_to_checkpoint(tmp_path):
    path = tmp_path / "g.csv"
    w = CsvWriter(path, ["time", "value"])
    w.write_columns({"time": 0.0, "value": np.array([1.0, 2.0])})
    state = w.checkpoint_state()
    w.write_columns({"time": 1.0, "value": np.array([3.0, 4.0])})
    w.close()
    with ck.reopening():
        r = CsvWriter(path, ["time", "value"])
    r.restore_state(state)
    r.write_columns({"time": 1.0, "value": np.array([5.0, 6.0])})
    r.close()
    df = pd.read_csv(path)
    assert df["value"].tolist() == [1.0, 2.0, 5.0, 6.0] and r.n_rows == 4
    with ck.reopening(), pytest.raises(ck.CheckpointError, match="missing"):
        CsvWriter(tmp_path / "absent.csv", ["time"])


def test_field_writer_cut_back_to_checkpoint(tmp_path):
    path = tmp_path / "fields.nc"
    x = np.linspace(0.5, 9.5, 10)
    bed = np.zeros(10)
    w = FieldWriter(path, x, bed=bed, attrs={"title": "t"}, bodies=["b"])
    for k in range(5):
        h = np.full(10, float(k))
        w.write(0.5 * k, h, h, h, h, bodies={"x": np.array([float(k)])})
        if k == 2:
            state = w.checkpoint_state()
    w.close()
    with ck.reopening():
        r = FieldWriter(path, x, bed=bed, bodies=["b"])
    r.restore_state(state)
    assert r.n_records == 3
    h = np.full(10, 7.0)
    r.write(1.5, h, h, h, h, bodies={"x": np.array([7.0])})
    r.close()
    with xr.open_dataset(path) as ds:
        assert ds["time"].values.tolist() == [0.0, 0.5, 1.0, 1.5]
        assert ds["depth"].values[:, 0].tolist() == [0.0, 1.0, 2.0, 7.0]
        assert ds["body_x"].values[:, 0].tolist() == [0.0, 1.0, 2.0, 7.0]
        assert ds.attrs["title"] == "t"
        assert ds["depth"].encoding.get("zlib")
    truncate_records(path, 0)
    with xr.open_dataset(path) as ds:
        assert ds.sizes["time"] == 0 and np.array_equal(ds["bed"].values, bed)


def test_run_lock_refuses_a_live_run_and_takes_over_a_dead_ones(tmp_path):
    sleeper = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)"])
    try:
        lock = ck.RunLock(tmp_path)
        lock.path.write_text(f"{sleeper.pid} {os.uname().nodename}\n")
        with pytest.raises(UserError, match=f"pid {sleeper.pid}"):
            lock.acquire()
    finally:
        sleeper.kill()
        sleeper.wait()
    with ck.RunLock(tmp_path) as held:  # the dead process's lock is not stuck
        assert held.path.read_text().split()[0] == str(os.getpid())
    assert not held.path.exists()


class _MaximaObserver:
    """A per-step observer with its own checkpoint methods (like the maxima observer)."""

    def __init__(self, shape):
        self.max_depth = np.zeros(shape)
        self.calls = 0

    def checkpoint_state(self) -> dict:
        return {"max_depth": self.max_depth.copy(), "calls": self.calls}

    def restore_state(self, state: dict) -> None:
        self.max_depth[...] = state["max_depth"]
        self.calls = state["calls"]


def test_run_loop_state_includes_any_observer_attribute(tmp_path):
    """The run loop checkpoints every attribute, so an observer list added to it later is
    kept through the observers' own methods, with the schedules and the statistics."""
    from flotsim.simulation import Simulation

    case = loads(CASE)

    def loop():
        model = build_model(case)
        sim = Simulation(model, 1.0, 0.45, [], cells=model.grid.cells, progress=False)
        sim.observers = [_MaximaObserver(model.depth.shape)]
        return sim

    sim = loop()
    _advance(sim.model, 5)
    sim.observers[0].max_depth[:] = sim.model.depth
    sim.observers[0].calls = 5
    sim.stats.steps = 5
    state = _roundtrip(sim, tmp_path)
    fresh = loop()
    ck.restore_of(fresh, state)
    assert fresh.observers[0].calls == 5 and fresh.stats.steps == 5
    assert np.array_equal(fresh.observers[0].max_depth, sim.model.depth)
    assert np.array_equal(fresh.model.depth, sim.model.depth)


def test_run_loop_checkpoint_of_before_the_stable_step_range_restores(tmp_path):
    """A checkpoint written before summary.json kept the stable steps apart from the steps
    taken (issue 28) has no ``min_step_taken`` in its run statistics: it restores, its
    ``min_time_step`` (then the smallest step taken) becomes ``min_step_taken``; a field
    this flotsim does not know is still refused."""
    from flotsim.simulation import Simulation

    case = loads(CASE)

    def loop():
        model = build_model(case)
        return Simulation(model, 1.0, 0.45, [], cells=model.grid.cells, progress=False)

    sim = loop()
    _advance(sim.model, 3)
    for stable, taken in ((3e-3, 3e-3), (2e-3, 1e-5), (4e-3, 4e-3)):
        sim.stats.count_step(stable, taken)
    assert (sim.stats.min_time_step, sim.stats.min_step_taken) == (2e-3, 1e-5)
    meta, arrays = ck.encode_tree(ck.state_of(sim))
    meta = json.loads(json.dumps(meta))
    fields = meta["__dict__"]["stats"]["fields"]
    del fields["min_step_taken"]
    fields["min_time_step"] = 1e-5  # what the run loop then counted under this name
    fresh = loop()
    ck.restore_of(fresh, ck.decode_tree(meta, arrays))
    assert fresh.stats.steps == 3 and fresh.stats.min_step_taken == 1e-5
    assert np.array_equal(fresh.model.depth, sim.model.depth)
    fields["unknown_figure"] = 1.0
    with pytest.raises(ck.CheckpointError, match="unknown_figure"):
        ck.restore_of(loop(), ck.decode_tree(meta, arrays))
