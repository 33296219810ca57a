"""Compiling ahead in forked processes (:func:`flotsim.compiling.compile_ahead`).

Each check runs a small script in a fresh interpreter with a private Numba cache, so what is
compiled (and cached) is known exactly: two toy kernels in a module written for the test.
"""

from __future__ import annotations

import io
import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from flotsim.compiling import MESSAGE, compile_notice

pytestmark = pytest.mark.skipif(
    not sys.platform.startswith("linux") or len(os.sched_getaffinity(0)) < 2,
    reason="compiling ahead forks on Linux with at least two cores")

TOY = '''
from numba import njit

@njit(cache=True)
def first(x):
    return 2.0 * x + 1.0

@njit(cache=True)
def second(x):
    return x * x - 3.0
'''


def _script(tmp_path: Path, body: str) -> subprocess.CompletedProcess:
    (tmp_path / "toy_kernels.py").write_text(TOY)
    head = textwrap.dedent(f'''
        import json, os, sys, time
        sys.path.insert(0, {str(tmp_path)!r})
        from numba.core import event
        from flotsim.compiling import CompilePart, compile_ahead, is_compiled
        import toy_kernels as tk

        class Count(event.Listener):
            n = 0
            def on_start(self, ev):
                Count.n += 1
            def on_end(self, ev):
                pass

        parts = [CompilePart("first", (tk.first,), lambda: tk.first(1.0)),
                 CompilePart("second", (tk.second,), lambda: tk.second(2.0))]
    ''')
    path = tmp_path / "script.py"
    path.write_text(head + textwrap.dedent(body))
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "cache"), FLOTSIM_COMPILE_JOBS="")
    return subprocess.run([sys.executable, str(path)], capture_output=True, text=True,
                          env=env, timeout=240)


def test_the_children_compile_into_the_cache_and_the_parent_loads(tmp_path):
    done = _script(tmp_path, '''
        import io
        from flotsim.compiling import compile_notice
        before = [is_compiled(tk.first), is_compiled(tk.second)]
        notice = io.StringIO()
        with compile_notice(notice):  # its thread is the one other thread allowed
            report = compile_ahead(parts, jobs=2)
        cached = [is_compiled(tk.first), is_compiled(tk.second)]
        with event.install_listener("numba:compile", Count()):
            values = [tk.first(1.5), tk.second(3.0)]
        again = compile_ahead(parts, jobs=2)
        print(json.dumps({"before": before, "report": report, "cached": cached,
                          "in_process": Count.n, "values": values, "again": again,
                          "notice": notice.getvalue()}))
    ''')
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.splitlines()[-1])
    assert out["before"] == [False, False]
    assert out["report"]["processes"] == 2 and out["report"]["failed"] == []
    assert sorted(out["report"]["part_seconds"]) == ["first", "second"]
    assert out["cached"] == [True, True]
    assert out["in_process"] == 0  # both loaded from the cache the children filled
    assert out["values"] == [4.0, 6.0]
    assert out["again"]["processes"] == 0 and out["again"]["parts"] == []
    assert out["notice"].startswith("flotsim: compiling")  # said while the children compile


def test_one_job_or_one_part_compiles_nothing_ahead_unless_asked(tmp_path):
    done = _script(tmp_path, '''
        one_job = compile_ahead(parts, jobs=1)
        one_part = compile_ahead(parts[:1], jobs=2)
        before = is_compiled(tk.first)
        asked = compile_ahead(parts[:1], jobs=2, minimum=1)  # as an ensemble does
        print(json.dumps([one_job["processes"], one_part["processes"], before,
                          asked["processes"], is_compiled(tk.first)]))
    ''')
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout.splitlines()[-1]) == [0, 0, False, 1, True]


def test_a_failing_child_is_reported_and_the_parent_state_is_untouched(tmp_path):
    done = _script(tmp_path, '''
        import threading
        import numpy as np
        state = np.zeros(4)

        def spoil():  # runs in the child: its writes must not reach the parent
            state[:] = 7.0
            raise RuntimeError("a part that fails")

        def fine():
            state[0] = 1.0

        report = compile_ahead([CompilePart("bad", (object(),), spoil),
                                CompilePart("good", (object(),), fine)], jobs=2)
        got = {}
        t = threading.Thread(target=lambda: got.update(compile_ahead(parts, jobs=2)))
        t.start()
        t.join()
        stop = threading.Event()
        other = threading.Thread(target=stop.wait)  # e.g. a Jupyter kernel's own threads
        other.start()
        beside = compile_ahead(parts, jobs=2)
        stop.set()
        other.join()
        print(json.dumps({"report": report, "state": state.tolist(),
                          "thread": got["processes"], "beside": beside["processes"],
                          "compiled": is_compiled(tk.first)}))
    ''')
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.splitlines()[-1])
    assert out["report"]["processes"] == 2
    assert out["report"]["failed"] == ["bad"]
    assert out["state"] == [0.0] * 4
    assert out["thread"] == 0  # never from another thread,
    assert out["beside"] == 0  # nor beside another thread
    assert not out["compiled"]


@pytest.mark.parametrize("how", ["SIGINT", "SIGKILL"])
def test_an_interrupted_or_killed_parent_leaves_no_child(tmp_path, how):
    script = tmp_path / "sleepy.py"
    script.write_text(textwrap.dedent(f'''
        import os, signal, sys, time
        # Ctrl-C as at a terminal, whatever this process inherited from the test worker
        signal.signal(signal.SIGINT, signal.default_int_handler)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {{signal.SIGINT, signal.SIGTERM}})
        from flotsim.compiling import CompilePart, compile_ahead

        def sleepy(tag):
            def run():
                # written whole, then renamed: the test never reads a half-written file
                path = os.path.join({str(tmp_path)!r}, f"{{tag}}")
                open(path + ".tmp", "w").write(str(os.getpid()))
                os.replace(path + ".tmp", path + ".pid")
                time.sleep(120)
            return run

        try:
            compile_ahead([CompilePart("a", (object(),), sleepy("a")),
                           CompilePart("b", (object(),), sleepy("b"))], jobs=2)
        except KeyboardInterrupt:
            print("interrupted", flush=True)
    '''))
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        children = [int(p.read_text()) for p in tmp_path.glob("*.pid")]
        assert len(children) == 2
        proc.send_signal(getattr(signal, how))  # to the parent only
        try:
            out, _ = proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:  # say what the parent was doing (signal masks)
            status = Path(f"/proc/{proc.pid}/status").read_text()
            raise AssertionError("the parent did not exit:\n" + status) from None
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    if how == "SIGINT":
        assert "interrupted" in out
    deadline = time.monotonic() + 20  # a killed parent's children get SIGTERM from the kernel
    alive = children
    while alive and time.monotonic() < deadline:
        alive = [pid for pid in children if _alive(pid)]
        time.sleep(0.05)
    assert not alive, (out, alive)  # stopped (and reaped by the parent when it could)


def _alive(pid: int) -> bool:
    """Running (a zombie has exited: it waits only for init, which may be slow, to reap it)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] != "Z"


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_the_spinner_shows_the_processes_compiling_ahead():
    stream = _Terminal()
    with compile_notice(stream) as watch:
        watch.begin_ahead(2)
        time.sleep(0.5)
        watch.begin_ahead(0)
        time.sleep(0.4)
    text = stream.getvalue()
    assert f"{MESSAGE}: 2 processes" in text
    assert text.rstrip("\r").split("\r")[-1].strip() == ""


def test_the_models_parts_name_the_kernels_a_step_calls_and_compile_them():
    """Each model's parts run as a child would run them (here in this process, on models
    thrown away afterwards), and their sentinel kernels are those a real step compiles, so
    ``compile_ahead`` judges a warm cache right."""
    from tests.coupling._flows import coupled, uniform_channel

    log = {"name": "L", "shape": "cylinder", "length": 0.3, "radius": 0.03,
           "density": 600.0, "x": 1.0, "y": 0.5}
    spare = coupled(uniform_channel(0.2, 0.3), [dict(log)])
    parts = spare.compile_parts()
    assert [p.name for p in parts] == ["flow", "debris"]
    for part in parts:
        part.run()  # one step each, flow held still for the debris: no exception
    model = coupled(uniform_channel(0.2, 0.3), [dict(log)])
    model.time_step(model.max_time_step(0.8))  # a real step
    for part in model.compile_parts():
        assert all(len(k.overloads) > 0 for k in part.kernels), part.name
    assert spare.flow.time_step is not model.flow.time_step  # the stub stayed on the spare


def test_a_child_that_ignores_sigterm_is_killed_and_reaped():
    """The clean-up of an interrupted compile_ahead cannot hang on a child: one that
    ignores SIGTERM gets SIGKILL after the wait, and is reaped (no zombie left)."""
    from flotsim.compiling import _stop

    code = ("import signal, sys, time; signal.signal(signal.SIGTERM, signal.SIG_IGN); "
            "print('ready', flush=True); time.sleep(60)")
    child = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "ready"
        t0 = time.monotonic()
        _stop([child.pid], wait=0.5)
        took = time.monotonic() - t0
        assert 0.4 < took < 10.0
        assert not Path(f"/proc/{child.pid}").exists()  # gone, reaped by _stop
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
