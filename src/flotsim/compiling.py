"""A notice on stderr while the compiled kernels are being compiled.

The first run after an install (or after an edit of a kernel source, which selects a fresh
cache folder, see :mod:`flotsim._jit`) compiles the kernels it uses, which takes a minute or
two and would otherwise look like a hang; later runs load them from the on-disk cache in a
second.  :func:`compile_notice` listens to Numba's ``numba:compile`` events, which fire only
for real compilation (not for loading from the cache), so nothing is shown when the cache is
warm.  On a terminal a spinner line counts the functions compiled and the seconds elapsed,
and is cleared when compilation pauses (so the run's progress bar can take the line); when
stderr is not a terminal, one line is written at the first compilation.

**Compiling ahead, in parallel.**  Numba compiles on one core.  A model names the
independent groups of its kernels (:class:`CompilePart`: for the coupled model the flow's
step, and the debris' forces, contacts and sub-steps), and before the first step
:func:`compile_ahead` forks one process per group whose kernels are neither in memory nor in
the on-disk cache.  Each child runs one step of its group on its own copy of the model (the
parent's state is untouched), which compiles the group's kernels into the cache, and exits;
the parent then loads them from there.  On two cores the default case compiles in about half
the time.  A cold run so runs exactly the code a warm run loads (code compiled in the same
process can differ from code loaded from the cache in the last bits, see
:mod:`flotsim._jit`).  It is done only where it is safe: on Linux, from the main thread of a
process whose Numba thread pool has not started, with at least two cores free
(``FLOTSIM_COMPILE_JOBS`` caps the processes; ``1`` compiles in the process itself, as
before).  A child that fails costs nothing but time: whatever it did not compile, the parent
compiles when it needs it.  An interrupted parent stops and reaps its children; one that is
killed takes them with it (``PR_SET_PDEATHSIG``).

(This module defines no compiled function, so editing it does not invalidate the cache.)
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, TextIO

from numba.core import event

__all__ = ["CompilePart", "CompileWatch", "compile_ahead", "compile_notice",
           "is_compiled"]

#: the words of the notice
MESSAGE = "compiling the numerical kernels (first run only; later runs load them from the cache)"
#: seconds between two frames of the spinner
TICK = 0.2
#: the name of the notice's thread (the one thread :func:`compile_ahead` may fork beside)
NOTICE_THREAD = "flotsim-compile-notice"


class CompileWatch(event.Listener):
    """Counts Numba compilations: ``active`` in progress (nested ones included), ``done``
    finished, ``started`` the monotonic time of the first (None before any); ``ahead`` is the
    number of processes compiling for this one (:func:`compile_ahead`)."""

    def __init__(self) -> None:
        self.active = 0
        self.done = 0
        self.ahead = 0
        self.started: float | None = None
        self.first = threading.Event()
        self._lock = threading.Lock()

    def on_start(self, event: event.Event) -> None:
        with self._lock:
            self.active += 1
            if self.started is None:
                self.started = time.monotonic()
                self.first.set()

    def on_end(self, event: event.Event) -> None:
        with self._lock:
            self.active -= 1
            self.done += 1

    def begin_ahead(self, processes: int) -> None:
        """``processes`` child processes started compiling (0: they have finished)."""
        with self._lock:
            self.ahead = processes
            if processes and self.started is None:
                self.started = time.monotonic()
                self.first.set()

    @property
    def elapsed(self) -> float:
        """Seconds since the first compilation began (0 before it)."""
        return 0.0 if self.started is None else time.monotonic() - self.started

    @property
    def busy(self) -> bool:
        """Whether anything is being compiled, here or for this process."""
        return self.active > 0 or self.ahead > 0


#: the watch of the innermost :func:`compile_notice` block (None outside one)
_WATCH: CompileWatch | None = None


def _spin(watch: CompileWatch, stream: TextIO, stop: threading.Event) -> None:
    """Draw the spinner line while something compiles; clear it when compilation pauses."""
    frames = "|/-\\"
    shown = 0  # width of the line on screen
    i = 0
    while not stop.wait(TICK):
        if watch.busy:
            what = (f"{watch.ahead} processes" if watch.ahead else f"{watch.done} compiled")
            line = f"{frames[i % len(frames)]} {MESSAGE}: {what}, {watch.elapsed:.0f} s"
            stream.write("\r" + line.ljust(shown))
            stream.flush()
            shown = len(line)
            i += 1
        elif shown:
            stream.write("\r" + " " * shown + "\r")
            stream.flush()
            shown = 0
    if shown:
        stream.write("\r" + " " * shown + "\r")
        stream.flush()


def _one_line(watch: CompileWatch, stream: TextIO, stop: threading.Event) -> None:
    """Write one line at the first compilation (for a stderr that is not a terminal)."""
    while not watch.first.wait(TICK):
        if stop.is_set():
            return
    stream.write(f"flotsim: {MESSAGE} ...\n")
    stream.flush()


@contextmanager
def compile_notice(stream: TextIO | None = None, enabled: bool = True
                   ) -> Iterator[CompileWatch]:
    """Show on ``stream`` (stderr) that kernels are being compiled, while in this block.

    Parameters
    ----------
    stream : text stream, optional
        Where the notice goes (default ``sys.stderr``): a spinner line on a terminal, else
        one line at the first compilation.
    enabled : bool
        False: count only, show nothing.

    Yields
    ------
    CompileWatch
        The counts (``done``: functions compiled in the block; ``elapsed``: seconds since
        the first began).
    """
    stream = sys.stderr if stream is None else stream
    watch = CompileWatch()
    stop = threading.Event()
    thread = None
    if enabled:
        tty = hasattr(stream, "isatty") and stream.isatty()
        thread = threading.Thread(target=_spin if tty else _one_line,
                                  args=(watch, stream, stop), daemon=True,
                                  name=NOTICE_THREAD)
    global _WATCH
    outer = _WATCH
    with event.install_listener("numba:compile", watch):
        if thread is not None:
            thread.start()
        _WATCH = watch
        try:
            yield watch
        finally:
            _WATCH = outer
            stop.set()
            if thread is not None:
                thread.join()


# --------------------------------------------------------------------------- ahead
@dataclass(frozen=True)
class CompilePart:
    """An independent group of kernels that one process can compile on its own.

    Attributes
    ----------
    name : str
        What the group is, in words (``"flow"``, ``"debris"``).
    kernels : tuple of numba dispatchers
        The group's main kernels: the part is compiled ahead only when one of them is
        neither in this process's memory nor in the on-disk cache.
    run : callable
        Compiles the group by using it once, e.g. one step of a model; it runs in a forked
        child, on the child's copy of everything, so it may change state freely.
    """

    name: str
    kernels: tuple
    run: Callable[[], Any]


def is_compiled(dispatcher: Any) -> bool:
    """Whether a Numba dispatcher has a compiled version in this process, or one in the
    on-disk cache of the current kernel sources (loaded on its first call)."""
    if getattr(dispatcher, "overloads", None):
        return True
    try:
        return os.path.exists(dispatcher._cache._cache_file._index_path)
    except AttributeError:  # not cached (no cache file): it must be compiled
        return False


def _free_cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def _jobs(requested: int | None) -> int:
    """How many processes may compile at once (1: compile in this process)."""
    if requested is None:
        value = os.environ.get("FLOTSIM_COMPILE_JOBS", "").strip()
        try:
            requested = int(value) if value else _free_cores()
        except ValueError:
            requested = 1
    return max(1, min(requested, _free_cores()))


def _safe_to_fork() -> bool:
    """Forking is safe here: Linux, the main thread and no other thread but the compile
    notice's (a child has only the thread that forked, and a lock another thread held, say
    a Jupyter kernel's or a Dask worker's, would stay locked in it), no Numba thread pool
    started (its threads would not exist in the child), and not a daemon process."""
    import multiprocessing

    if not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return False
    if threading.current_thread() is not threading.main_thread():
        return False
    main = threading.main_thread()
    if any(t is not main and t.name != NOTICE_THREAD for t in threading.enumerate()):
        return False
    if multiprocessing.current_process().daemon:
        return False
    try:
        from numba.np.ufunc import parallel
    except ImportError:  # pragma: no cover - every supported Numba has it
        return False
    return not getattr(parallel, "_is_initialized", True)


#: the signals that stop a run (held off while a child is being forked and recorded)
_STOPS = {signal.SIGINT, signal.SIGTERM}


def _die_with(parent: int) -> None:
    """Have the kernel send this process SIGTERM when its parent dies, however it dies
    (Linux ``prctl(PR_SET_PDEATHSIG)``); exit at once if it is dead already."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - no prctl: the parent reaps us
        pass
    if os.getppid() != parent:
        os._exit(1)


def _child(part: CompilePart, parent: int) -> None:
    """The forked child: run ``part`` silently and exit without running any of the
    parent's clean-up (``os._exit``); it dies with the parent (``kill -9`` included)."""
    code = 1
    try:
        signal.signal(signal.SIGINT, signal.SIG_DFL)
        signal.signal(signal.SIGTERM, signal.SIG_DFL)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, _STOPS)  # blocked by the parent at fork
        _die_with(parent)
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        sys.stdout = sys.stderr = open(os.devnull, "w")  # noqa: SIM115 - until os._exit
        warnings.simplefilter("ignore")
        part.run()
        code = 0
    except BaseException:  # noqa: BLE001 - the parent compiles whatever was missed
        code = 1
    finally:
        os._exit(code)


def _reap(children: dict[int, CompilePart], poll: float = 0.05) -> list[tuple[int, int]]:
    """Wait until at least one of ``children`` (process ids) has exited; their
    ``(pid, status)``.  Polls each by its id, so no other child of this process is reaped."""
    while True:
        done = []
        for pid in children:
            got, status = os.waitpid(pid, os.WNOHANG)
            if got == pid:
                done.append((pid, status))
        if done:
            return done
        time.sleep(poll)


#: seconds a child has to exit after SIGTERM before it is sent SIGKILL
STOP_WAIT = 5.0


def _stop(children: Iterable[int], wait: float = STOP_WAIT) -> None:
    """Stop and reap ``children`` (process ids): SIGTERM, then SIGKILL to any still running
    after ``wait`` seconds, so that an interrupted parent can never hang on a child."""
    left = set(children)
    for pid in left:
        try:
            os.kill(pid, signal.SIGTERM)
        except ProcessLookupError:
            pass
    deadline = time.monotonic() + wait
    while left:
        for pid in list(left):
            try:
                got, _ = os.waitpid(pid, os.WNOHANG)
            except ChildProcessError:  # reaped already
                got = pid
            if got == pid:
                left.discard(pid)
        if not left:
            return
        if time.monotonic() > deadline:
            break
        time.sleep(0.02)
    for pid in left:
        try:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
        except (ProcessLookupError, ChildProcessError):
            pass


def compile_ahead(parts: Sequence[CompilePart], jobs: int | None = None,
                  minimum: int = 2) -> dict:
    """Compile the groups of kernels ``parts`` concurrently, one forked process each, into
    the on-disk cache (see the module docstring).

    Parameters
    ----------
    parts : sequence of CompilePart
        Independent groups; those already compiled (in memory or in the cache) are skipped.
    jobs : int, optional
        Most processes at once (default ``$FLOTSIM_COMPILE_JOBS`` or the free cores; 1
        compiles nothing ahead).
    minimum : int
        Fewest groups left to compile that are worth the processes: 2 for a run (one group
        compiles as fast in the run's own process); 1 where every process that follows
        must load the same code, as an ensemble's workers.

    Returns
    -------
    dict
        ``processes`` (0 when nothing was compiled ahead: fewer than ``minimum`` groups to
        compile, one job, or forking not safe here), ``parts`` (their names), ``failed``
        (names of the parts whose process failed), ``seconds`` (wall clock) and
        ``part_seconds`` (wall clock of each part's process).
    """
    todo = [p for p in parts if not all(is_compiled(k) for k in p.kernels)]
    allowed = _jobs(jobs)
    n_jobs = min(allowed, len(todo))
    report: dict = {"processes": 0, "parts": [p.name for p in todo], "failed": [],
                    "seconds": 0.0, "part_seconds": {}}
    if allowed < 2 or len(todo) < max(1, minimum) or not _safe_to_fork():
        return report
    start = time.perf_counter()
    watch = _WATCH
    running: dict[int, CompilePart] = {}
    began: dict[int, float] = {}
    queue = list(todo)
    sys.stdout.flush()
    sys.stderr.flush()
    try:
        while queue or running:
            while queue and len(running) < n_jobs:
                part = queue.pop(0)
                parent = os.getpid()
                # Ctrl-C between the fork and the bookkeeping would lose a child: held off
                mask = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
                try:
                    pid = os.fork()
                    if pid == 0:  # pragma: no cover - the child (exits in _child)
                        _child(part, parent)
                    running[pid] = part
                    began[pid] = time.perf_counter()
                finally:
                    signal.pthread_sigmask(signal.SIG_SETMASK, mask)
                report["processes"] += 1
                if watch is not None:
                    watch.begin_ahead(len(running))
            for pid, status in _reap(running):  # our children only, by their id
                name = running.pop(pid).name
                report["part_seconds"][name] = time.perf_counter() - began[pid]
                if os.waitstatus_to_exitcode(status) != 0:
                    report["failed"].append(name)
            if watch is not None:
                watch.begin_ahead(len(running) + len(queue))
    finally:
        _stop(running)  # interrupted (Ctrl-C): stop and reap the children
        if watch is not None:
            watch.begin_ahead(0)
    report["seconds"] = time.perf_counter() - start
    return report
