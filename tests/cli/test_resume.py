"""Checkpoint and restart end to end: runs killed (SIGKILL, also during a checkpoint write),
interrupted (SIGINT, SIGTERM) and resumed end bitwise identical to an uninterrupted run;
refused resumes, a second run into a locked folder and a full disk exit 2 with one line.

Every process these tests start is a ``python -m flotsim`` child (the ``flotsim_cli`` fixture
of ``tests/conftest.py``), killed by its own pid.
"""

from __future__ import annotations

import json
import os
import random
import resource
import signal
import subprocess
import time
from pathlib import Path

import netCDF4
import numpy as np
import pandas as pd
import pytest
import xarray as xr

from flotsim.io.checkpoint import CHECKPOINT_NAME, PAUSE_ENV, read_checkpoint

#: four bodies of a disc, a box and a log (also the coupled case of test_coupling_series)
FOUR_BODIES = """[[debris]]
name = "A"
shape = "disc"
radius = 0.06
thickness = 0.03
density = 500.0
x = 2.0
y = 0.5
[[debris]]
name = "B"
shape = "box"
length = 0.2
width = 0.1
height = 0.05
density = 600.0
x = 2.0
y = 0.2
[[debris]]
name = "C"
shape = "cylinder"
length = 0.2
radius = 0.03
density = 600.0
x = 2.3
y = 0.8
heading = 45.0
[[debris]]
name = "D"
shape = "disc"
radius = 0.05
thickness = 0.03
density = 500.0
x = 2.2
y = 0.5
"""

#: a 2D dam break on a river at +250 m: four bodies hitting each other, a column and walls
COUPLED = """name = "resume-coupled"
[time]
end = 2.0
output_interval = 0.25
gauge_interval = 0.02
[grid]
x = [0.0, 4.0]
y = [0.0, 1.0]
cell_size = 0.05
[physics]
manning = 0.01
[bed]
elevation = 250.0
[[initial]]
x = [0.0, 1.5]
level = 250.3
[[initial]]
x = [1.5, 4.0]
level = 250.05
[boundaries]
east = "wall"
[[gauges]]
name = "G1"
x = 2.5
y = 0.5
[[structures]]
name = "column"
polygon = [[3.0, 0.4], [3.2, 0.4], [3.2, 0.6], [3.0, 0.6]]
[output]
plots = false
checkpoint_interval = 0.1
""" + FOUR_BODIES

#: flow only: a harbour at -30 m, 40 000 cells (the parallel row-block step), open east side
FLOW = """name = "resume-flow"
[time]
end = 1.5
output_interval = 0.25
gauge_interval = 0.01
[grid]
x = [0.0, 8.0]
y = [0.0, 2.0]
cell_size = 0.02
[bed]
elevation = -30.0
[[initial]]
x = [0.0, 3.0]
level = -29.6
[[initial]]
x = [3.0, 8.0]
level = -29.9
[boundaries]
east = "open"
[[gauges]]
name = "G1"
x = 4.0
y = 1.0
[[gauges]]
name = "G2"
x = 6.0
y = 0.5
[[structures]]
name = "pier"
polygon = [[5.0, 0.8], [5.3, 0.8], [5.3, 1.2], [5.0, 1.2]]
[output]
plots = false
"""

CSVS = ("gauges.csv", "debris.csv", "impacts.csv", "structure_forces.csv")
#: summary figures that measure the machine, not the run
WALL_CLOCK = {"wall_seconds", "cell_updates_per_second", "debris_phase_seconds",
              "interruption", "numba_threads"}


def _wait_for(cond, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while not cond():
        if time.monotonic() - t0 > timeout:
            raise AssertionError("timed out waiting")
        time.sleep(0.02)


def _kill(proc: subprocess.Popen, sig: int = signal.SIGKILL) -> subprocess.Popen:
    if proc.poll() is None:
        os.kill(proc.pid, sig)
    proc.out, proc.err = proc.communicate(timeout=120)
    return proc


def _status(out: Path) -> str | None:
    try:
        return json.loads((out / "summary.json").read_text())["status"]
    except (OSError, ValueError, KeyError):
        return None


def _assert_same_outputs(ref: Path, out: Path) -> None:
    """The outputs of ``out`` equal those of ``ref``: CSV files byte for byte, every
    variable and attribute of fields.nc bit for bit (``history`` holds the creation date),
    summary.json except its wall-clock figures."""
    for name in CSVS:
        if (ref / name).exists():
            assert (ref / name).read_bytes() == (out / name).read_bytes(), name
    with netCDF4.Dataset(ref / "fields.nc") as a, netCDF4.Dataset(out / "fields.nc") as b:
        assert set(a.variables) == set(b.variables)
        attrs = set(a.ncattrs()) - {"history"}
        assert attrs == set(b.ncattrs()) - {"history"}
        for k in attrs:
            assert np.array_equal(a.getncattr(k), b.getncattr(k)), k
        a.set_auto_mask(False)
        b.set_auto_mask(False)
        for name, var in a.variables.items():
            va, vb = var[...], b.variables[name][...]
            assert va.shape == vb.shape, name
            if va.dtype.kind == "f":
                assert va.tobytes() == vb.tobytes(), name
            else:
                assert np.array_equal(va, vb), name
    sa = json.loads((ref / "summary.json").read_text())
    sb = json.loads((out / "summary.json").read_text())
    assert {k: v for k, v in sa.items() if k not in WALL_CLOCK} == {
        k: v for k, v in sb.items() if k not in WALL_CLOCK}
    assert sb["status"] == "completed"


@pytest.fixture(scope="module")
def cases(tmp_path_factory, flotsim_cli):
    """The two case files and their uninterrupted reference runs.

    Each case is first run briefly, so that its kernels are compiled and cached before the
    reference runs: code compiled in the running process can differ from the same code
    loaded from Numba's cache in the last bits (seen on 40,000 cells), and every resumed
    run loads it from the cache."""
    root = tmp_path_factory.mktemp("resume")
    out = {}
    for name, text in (("coupled", COUPLED), ("flow", FLOW)):
        warm = root / f"warm-{name}.toml"
        warm.write_text(text.replace("end = ", "end = 0.05 # ", 1)
                        .replace("output_interval = 0.25", "output_interval = 0.05"))
        assert flotsim_cli.run_case(warm, root / f"warm-{name}").returncode == 0
        path = root / f"{name}.toml"
        path.write_text(text)
        ref = root / f"ref-{name}"
        proc = flotsim_cli.run_case(path, ref)
        assert proc.returncode == 0, proc.stderr
        out[name] = (path, ref)
    return out


def _sessions_killed_at_random(flotsim_cli, case: Path, out: Path, rng: random.Random,
                               max_sleep: float) -> int:
    """Start, kill, resume ... the run of ``case`` into ``out``: each session is killed
    ``uniform(0, max_sleep)`` seconds after it wrote a new checkpoint, at most 5 times.

    Returns the number of sessions killed before the run completed."""
    ckpt = out / CHECKPOINT_NAME
    kills = 0

    def progressed(proc, before):
        return (ckpt.exists() and ckpt.stat().st_mtime_ns != before) or proc.poll() is not None

    while kills < 5:
        before = ckpt.stat().st_mtime_ns if ckpt.exists() else None
        resume = ("--resume",) if before is not None else ()
        # also mid-interval
        proc = flotsim_cli.start_case(case, out, "--checkpoint-every", "0.3", *resume)
        try:
            _wait_for(lambda p=proc, b=before: progressed(p, b))
            time.sleep(rng.uniform(0.0, max_sleep))
        finally:
            if proc.poll() is None:
                kills += 1
            _kill(proc)
        if proc.returncode == 0 or _status(out) == "completed":  # done (killed on its way out)
            break
        assert proc.returncode == -signal.SIGKILL, proc.err
        assert (out / ".flotsim.lock").exists()  # left behind by the killed run, not stuck
    return kills


def test_sigkill_at_random_moments_then_resume_is_bitwise(cases, tmp_path, flotsim_cli):
    """Each session is killed at a random moment after it wrote a new checkpoint (so every
    session makes progress): mid-step, mid-output, mid-checkpoint, as chance has it.

    The delays are drawn below 12 % of the reference run's wall time (what 0.24 s of its
    2 s simulated took), so that a session advances by less than a fifth of the run (a new
    checkpoint comes every 0.1 s simulated) and, on a fast machine as on a slow one, the run
    is killed several times; should the machine's speed change under load meanwhile, fresh
    tries get shorter delays."""
    case, ref = cases["coupled"]
    summary = json.loads((ref / "summary.json").read_text())
    max_sleep = 0.12 * summary["wall_seconds"]
    rng = random.Random(13)
    for attempt in range(3):
        out = tmp_path / f"run{attempt}"
        kills = _sessions_killed_at_random(flotsim_cli, case, out, rng,
                                           max_sleep=max_sleep / 2**attempt)
        if kills >= 3:
            break
    assert kills >= 3, "the kills came too late: the run finished first"
    if _status(out) != "completed":
        done = flotsim_cli.run_case(case, out, "--resume")
        assert done.returncode == 0, done.stderr
    _assert_same_outputs(ref, out)
    assert not (out / ".flotsim.lock").exists()


def test_kill_during_a_checkpoint_write_keeps_the_previous_one(cases, tmp_path, flotsim_cli):
    case, ref = cases["coupled"]
    out = tmp_path / "run"
    tmp = out / f".{CHECKPOINT_NAME}.tmp"
    proc = flotsim_cli.start_case(case, out, env=flotsim_cli.env(**{PAUSE_ENV: "1.5"}))
    try:
        _wait_for(lambda: (out / CHECKPOINT_NAME).exists() or proc.poll() is not None)
        _wait_for(lambda: tmp.exists() or proc.poll() is not None)  # the second write
        time.sleep(0.3)  # half of it is on disk, the process sleeps in the hook
    finally:
        _kill(proc)
    assert proc.returncode == -signal.SIGKILL
    assert tmp.exists() and tmp.stat().st_size > 0  # the torn temporary file
    saved = read_checkpoint(out / CHECKPOINT_NAME)  # the previous one is intact
    assert saved["time"] == pytest.approx(0.1, abs=0.02)
    done = flotsim_cli.run_case(case, out, "--resume")
    assert done.returncode == 0, done.stderr
    _assert_same_outputs(ref, out)


@pytest.mark.parametrize("sig, code", [(signal.SIGTERM, 143), (signal.SIGINT, 130)])
def test_interrupt_writes_checkpoint_and_resumes_bitwise_flow_only(cases, tmp_path, sig, code,
                                                                   flotsim_cli):
    case, ref = cases["flow"]
    out = tmp_path / "run"
    proc = flotsim_cli.start_case(case, out, "--checkpoint-every", "0.5")
    try:
        _wait_for(lambda: (out / CHECKPOINT_NAME).exists() or proc.poll() is not None)
    finally:
        _kill(proc, sig)
    assert proc.returncode == code, proc.err
    lines = proc.err.strip().splitlines()
    assert len(lines) == 1 and "--resume" in lines[0] and f"--out {out}" in lines[0]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    saved = read_checkpoint(out / CHECKPOINT_NAME)
    assert saved["time"] == summary["simulated_time"] < 1.5
    gauges = pd.read_csv(out / "gauges.csv")  # closed and readable
    with xr.open_dataset(out / "fields.nc") as ds:
        assert ds.sizes["time"] >= 1 and np.isfinite(ds["depth"].values).all()
    assert gauges["time"].max() <= saved["time"] + 1e-9
    assert not (out / ".flotsim.lock").exists()
    done = flotsim_cli.run_case(case, out, "--resume")
    assert done.returncode == 0, done.stderr
    _assert_same_outputs(ref, out)


def test_resume_refusals_one_error_line(cases, tmp_path, flotsim_cli):
    case, ref = cases["flow"]
    out = tmp_path / "run"
    # checkpoints that take 4 s each keep the first run alive while the others try
    proc = flotsim_cli.start_case(case, out, "--checkpoint-every", "0.2",
                                  env=flotsim_cli.env(**{PAUSE_ENV: "4"}))
    try:
        _wait_for(lambda: (out / CHECKPOINT_NAME).exists() or proc.poll() is not None)
        # the folder is locked by a live run
        second = flotsim_cli.run_case(case, out, "--resume")
        assert second.returncode == 2
        assert second.stderr.startswith("error: another flotsim run") and \
            second.stderr.count("\n") == 1
        third = flotsim_cli.run_case(case, out, "--overwrite")
        assert third.returncode == 2 and "another flotsim run" in third.stderr
    finally:
        _kill(proc)
    other = tmp_path / "other.toml"
    other.write_text(FLOW.replace("end = 1.5", "end = 1.25"))
    checks = [
        (flotsim_cli.run_case(other, out, "--resume"), "another case"),
        (flotsim_cli.run_case(case, out), "unfinished run"),
        (flotsim_cli.run_case(case, tmp_path / "nothing", "--resume"), "not found"),
        (flotsim_cli.run_case(case, ref, "--resume"), "complete"),
        (flotsim_cli.run_case(case, out, "--resume", "--overwrite"), "exclude"),
        (flotsim_cli.run_case(case, out, "--checkpoint-every", "-1"), "checkpoint-every"),
    ]
    for proc_, words in checks:
        assert proc_.returncode == 2, (words, proc_.stderr)
        assert proc_.stderr.startswith("error:") and proc_.stderr.count("\n") == 1, proc_.stderr
        assert words in proc_.stderr
    # another checkpoint format version
    import numpy as np_

    with np_.load(out / CHECKPOINT_NAME) as npz:
        arrays = {k: npz[k] for k in npz.files}
    meta = json.loads(arrays["__meta__"].tobytes())
    meta["version"] = 999
    arrays["__meta__"] = np_.frombuffer(json.dumps(meta).encode(), dtype=np_.uint8)
    np_.savez(out / CHECKPOINT_NAME, **arrays)
    bad = flotsim_cli.run_case(case, out, "--resume")
    assert bad.returncode == 2 and "version 999" in bad.stderr and bad.stderr.count("\n") == 1


def test_full_disk_exits_2_and_outputs_stay_readable(cases, tmp_path, flotsim_cli):
    case, _ = cases["flow"]
    out = tmp_path / "run"
    # bytes per file: fields.nc (340 kB empty, ~17 kB per record, each needing room for
    # 1.3 MB uncompressed) outgrows it after a few records (EFBIG, like a full disk)
    limit = 1_730_000

    def cap():
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    proc = subprocess.run(flotsim_cli.cmd("run", case, "--out", out, "--quiet"),
                          capture_output=True, text=True, env=flotsim_cli.env(), timeout=600,
                          preexec_fn=cap)
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.startswith("error: cannot write outputs") and \
        proc.stderr.count("\n") == 1, proc.stderr
    gauges = pd.read_csv(out / "gauges.csv")
    assert len(gauges) > 0 and gauges["depth"].notna().all()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "failed"
    with xr.open_dataset(out / "fields.nc") as ds:  # stopped before a record that would
        assert 1 <= ds.sizes["time"] < 7  # not fit: the file stays readable
        assert np.isfinite(ds["depth"].values).all()
