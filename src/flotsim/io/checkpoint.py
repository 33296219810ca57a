"""Checkpoints of a run: the whole dynamical state in one file, written atomically.

**Protocol.**  Every stateful object of a run contributes its state through two methods,
``checkpoint_state() -> dict`` and ``restore_state(dict) -> None``: the flow model, the
coupled model, the bodies (:class:`flotsim.dem.BodyState`), the output writers, the run loop
(:class:`flotsim.simulation.Simulation`, with its schedules, statistics, outputs and any
per-step observers).  :func:`state_of` / :func:`restore_of` call them; an object without
them is checkpointed attribute by attribute (:func:`attribute_state`), leaving out only the
attributes that :data:`STATIC_ATTRIBUTES` lists as configuration rebuilt from the case file.

**Generic, so nothing is forgotten.**  :func:`attribute_state` enumerates ``vars(obj)``
(and dataclass fields): every array, number, string, list, dict, tuple, dataclass, NumPy
random generator and nested stateful object is kept; an attribute of any other type raises
``TypeError`` naming it, so a newly added attribute is either checkpointed or declared
static, never silently dropped.  A restore into an object whose attributes differ from the
checkpoint's (another flotsim version) is refused; a dataclass value (e.g. the run's
statistics) may lack fields added since that have a default, which then take it.

**File** ``checkpoint.npz`` in the run folder (the latest checkpoint only): a NumPy ``.npz``
archive (no pickles) holding every array as ``a<k>.npy`` and the tree of everything else as
JSON in ``__meta__.npy`` (floats written with ``repr``, so they read back bit for bit;
NaN/inf as JSON ``NaN``/``Infinity``).  The root of the tree holds ``format``
(:data:`FORMAT`), ``version`` (:data:`VERSION`), the flotsim version, the case name and
the SHA-256 of the validated case, the simulated time and step, and ``state`` (the run
loop's state).  It is written to ``.checkpoint.npz.tmp``, fsynced, renamed over
``checkpoint.npz`` and the folder fsynced, so a kill at any moment leaves the previous
checkpoint intact.  flotsim uses no random numbers; a generator held by a stateful object
would be saved with its bit-generator state.
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import hashlib
import importlib
import io
import json
import math
import os
import signal
import socket
import threading
import time as _time
import zipfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from flotsim.errors import FlotsimError, UserError
from flotsim.io.outdir import LOCK_NAME

__all__ = [
    "CHECKPOINT_NAME",
    "FORMAT",
    "VERSION",
    "CheckpointError",
    "Checkpointer",
    "RunInterrupted",
    "RunLock",
    "attribute_state",
    "case_digest",
    "catch_signals",
    "read_checkpoint",
    "reopening",
    "restore_attributes",
    "restore_of",
    "state_of",
    "states_equal",
    "write_checkpoint",
]

CHECKPOINT_NAME = "checkpoint.npz"
FORMAT = "flotsim-checkpoint"
#: raised whenever the layout of the state changes incompatibly
VERSION = 1
#: test hook: seconds to pause half-way through writing the temporary checkpoint file
PAUSE_ENV = "FLOTSIM_TEST_CHECKPOINT_PAUSE"

#: attributes that are configuration rebuilt from the case file (or references to objects
#: checkpointed elsewhere), by class, for classes without their own checkpoint methods
STATIC_ATTRIBUTES: dict[str, tuple[str, ...]] = {
    "flotsim.coupling.model.CoupledModel": (
        "params", "dem_params", "walls", "structures", "_fa", "_entries",
        "_asleep", "_inv_water", "_sleep_speed"),
    "flotsim.outputs.ImpactOutput": ("_model",),
    "flotsim.outputs.GaugeOutput": ("dry_depth",),
}

_REOPEN: contextvars.ContextVar[bool] = contextvars.ContextVar("flotsim_reopen", default=False)


class CheckpointError(UserError):
    """A checkpoint that cannot be used (missing, unreadable, other case or version)."""


class RunInterrupted(FlotsimError):
    """A run stopped by SIGINT/SIGTERM after writing a checkpoint.

    Attributes
    ----------
    signum : int
        The signal received.
    exit_code : int
        128 + the signal number (130 for SIGINT, 143 for SIGTERM).
    """

    def __init__(self, message: str, signum: int):
        super().__init__(message)
        self.signum = int(signum)
        self.exit_code = 128 + self.signum


# ---------------------------------------------------------------------- encoding
def _qualname(obj: Any) -> str:
    cls = type(obj)
    return f"{cls.__module__}.{cls.__qualname__}"


def _is_plain_scalar(value: Any) -> bool:
    return value is None or isinstance(value, bool | int | float | str)


class _Encoder:
    """Turn a state tree into JSON-ready data plus a dict of arrays."""

    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}
        self._seen: dict[int, str] = {}

    def array(self, value: np.ndarray, path: str) -> dict:
        if value.dtype.hasobject:
            raise TypeError(f"{path}: cannot checkpoint an object array")
        key = f"a{len(self.arrays)}"
        self.arrays[key] = np.array(value, copy=True)
        return {"__array__": key}

    def encode(self, value: Any, path: str) -> Any:
        if _is_plain_scalar(value):
            return value
        if isinstance(value, np.ndarray):
            return self.array(value, path)
        if isinstance(value, np.generic):
            return {"__scalar__": self.array(np.asarray(value), path)["__array__"]}
        if isinstance(value, tuple):
            return {"__tuple__": [self.encode(v, f"{path}[{k}]") for k, v in enumerate(value)]}
        if isinstance(value, list):
            return [self.encode(v, f"{path}[{k}]") for k, v in enumerate(value)]
        if isinstance(value, Mapping):
            bad = [k for k in value if not isinstance(k, str)]
            if bad:
                raise TypeError(f"{path}: dictionary keys must be strings, got {bad[0]!r}")
            return {"__dict__": {k: self.encode(v, f"{path}.{k}") for k, v in value.items()}}
        if isinstance(value, np.random.Generator):
            return {"__rng__": value.bit_generator.state}
        if isinstance(value, np.random.RandomState):
            return {"__randomstate__": self.encode(value.get_state(legacy=False), path)}
        if hasattr(value, "checkpoint_state") or not dataclasses.is_dataclass(value):
            # a stateful object is restored in place, once: two references to it would
            # restore it twice (or the second from the first's state)
            if id(value) in self._seen:
                raise TypeError(f"{path}: the same object is also at {self._seen[id(value)]};"
                                " list one of them in STATIC_ATTRIBUTES")
            self._seen[id(value)] = path
            return {"__state__": self.encode(state_of(value, path), path)}
        # a dataclass is a value (e.g. an impact event in two lists): copied at each place
        fields = {f.name: self.encode(getattr(value, f.name), f"{path}.{f.name}")
                  for f in dataclasses.fields(value)}
        return {"__dataclass__": _qualname(value), "fields": fields}


@dataclasses.dataclass
class _ObjectState:
    """The decoded state of an object restored through :func:`restore_of`."""

    state: dict


def _decode(value: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    if _is_plain_scalar(value):
        return value
    if isinstance(value, list):
        return [_decode(v, arrays) for v in value]
    if "__array__" in value:
        return np.array(arrays[value["__array__"]], copy=True)
    if "__scalar__" in value:
        return arrays[value["__scalar__"]][()]
    if "__tuple__" in value:
        return tuple(_decode(v, arrays) for v in value["__tuple__"])
    if "__dict__" in value:
        return {k: _decode(v, arrays) for k, v in value["__dict__"].items()}
    if "__state__" in value:
        return _ObjectState(_decode(value["__state__"], arrays))
    if "__rng__" in value:
        state = value["__rng__"]
        bitgen = getattr(np.random, state["bit_generator"])()
        bitgen.state = state
        return np.random.Generator(bitgen)
    if "__randomstate__" in value:
        rs = np.random.RandomState()
        rs.set_state(_decode(value["__randomstate__"], arrays))
        return rs
    if "__dataclass__" in value:
        return _build_dataclass(value["__dataclass__"],
                                {k: _decode(v, arrays) for k, v in value["fields"].items()})
    raise CheckpointError(f"checkpoint holds an unknown entry {sorted(value)[:3]}")


def _build_dataclass(qualname: str, fields: dict) -> Any:
    module, _, name = qualname.rpartition(".")
    if not module.startswith("flotsim."):
        raise CheckpointError(f"checkpoint names a class outside flotsim ({qualname})")
    try:
        cls = getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError):
        raise CheckpointError(f"checkpoint names a class this flotsim lacks ({qualname})"
                              ) from None
    names = {f.name for f in dataclasses.fields(cls)}
    added = {f.name: f for f in dataclasses.fields(cls)
             if f.name not in fields and (f.default is not dataclasses.MISSING
                                          or f.default_factory is not dataclasses.MISSING)}
    if names != set(fields) | set(added):
        raise CheckpointError(f"checkpoint's {name} has fields {sorted(fields)}, this flotsim's "
                              f"has {sorted(names)}")
    obj = cls.__new__(cls)
    for key, val in fields.items():
        object.__setattr__(obj, key, val)
    for key, f in added.items():  # a field added since, with a default: that default
        value = f.default if f.default is not dataclasses.MISSING else f.default_factory()
        object.__setattr__(obj, key, value)
    return obj


# ---------------------------------------------------------------------- the protocol
def attribute_state(obj: Any, static: tuple[str, ...] = ()) -> dict:
    """Every attribute of ``obj`` except ``static`` ones, for a checkpoint.

    Parameters
    ----------
    obj : object
        An object with a ``__dict__`` and/or dataclass fields.
    static : tuple of str
        Attribute names that are configuration (rebuilt from the case), not state.

    Returns
    -------
    dict
        Attribute name -> value (arrays are copied when the checkpoint is encoded).

    Raises
    ------
    TypeError
        When encoding meets an attribute of a type that cannot be checkpointed.
    """
    names = list(vars(obj)) if hasattr(obj, "__dict__") else []
    if dataclasses.is_dataclass(obj):
        names += [f.name for f in dataclasses.fields(obj) if f.name not in names]
    return {n: getattr(obj, n) for n in names if n not in static}


def restore_attributes(obj: Any, state: Mapping[str, Any], static: tuple[str, ...] = ()
                       ) -> None:
    """Set the attributes of ``obj`` from a decoded :func:`attribute_state`.

    Arrays of unchanged shape and type are copied in place (views of them stay valid);
    nested stateful objects are restored through their own ``restore_state``.

    Raises
    ------
    CheckpointError
        When the checkpoint's attributes differ from the object's (another version).
    """
    have = set(attribute_state(obj, static))
    saved = set(state)
    if have != saved:
        raise CheckpointError(
            f"the checkpoint's {type(obj).__name__} differs from this flotsim's (missing "
            f"{sorted(have - saved)}, unknown {sorted(saved - have)}): written by another "
            "version")
    for name, value in state.items():
        object.__setattr__(obj, name, _assign(getattr(obj, name), value))


def _assign(current: Any, new: Any) -> Any:
    """The value to store: ``current`` updated in place where possible, else ``new``."""
    if isinstance(new, _ObjectState):
        restore_of(current, new.state)
        return current
    if (isinstance(current, np.ndarray) and isinstance(new, np.ndarray)
            and current.shape == new.shape and current.dtype == new.dtype
            and current.flags.writeable):
        current[...] = new
        return current
    if isinstance(current, list) and isinstance(new, list) and len(current) == len(new):
        return [_assign(c, n) for c, n in zip(current, new, strict=True)]
    if (dataclasses.is_dataclass(current) and type(current) is type(new)
            and not type(current).__dataclass_params__.frozen):
        for f in dataclasses.fields(current):
            setattr(current, f.name, _assign(getattr(current, f.name), getattr(new, f.name)))
        return current
    return new


def state_of(obj: Any, path: str = "state") -> dict:
    """The checkpoint state of ``obj``: its ``checkpoint_state()``, or its attributes."""
    method = getattr(obj, "checkpoint_state", None)
    if method is not None:
        return method()
    if not hasattr(obj, "__dict__"):
        raise TypeError(f"{path}: cannot checkpoint a {_qualname(obj)}")
    return attribute_state(obj, STATIC_ATTRIBUTES.get(_qualname(obj), ()))


def restore_of(obj: Any, state: dict) -> None:
    """Restore ``obj`` from a decoded :func:`state_of`."""
    method = getattr(obj, "restore_state", None)
    if method is not None:
        method(state)
    else:
        restore_attributes(obj, state, STATIC_ATTRIBUTES.get(_qualname(obj), ()))


def encode_tree(tree: Any) -> tuple[Any, dict[str, np.ndarray]]:
    """JSON-ready form of a state tree and the arrays it refers to (see the module doc)."""
    enc = _Encoder()
    return enc.encode(tree, "state"), enc.arrays


def decode_tree(meta: Any, arrays: Mapping[str, np.ndarray]) -> Any:
    """Inverse of :func:`encode_tree`; nested object states come back as ``_ObjectState``."""
    return _decode(meta, arrays)


def states_equal(a: Any, b: Any) -> bool:
    """Whether two state trees (or values) are equal bit for bit (NaN equal to NaN)."""
    if isinstance(a, _ObjectState) or isinstance(b, _ObjectState):
        return type(a) is type(b) and states_equal(a.state, b.state)
    if isinstance(a, np.ndarray | np.generic) or isinstance(b, np.ndarray | np.generic):
        a, b = np.asarray(a), np.asarray(b)
        return (a.dtype == b.dtype and a.shape == b.shape
                and a.tobytes() == b.tobytes())
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(states_equal(a[k], b[k]) for k in a)
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        return (type(a) is type(b) and len(a) == len(b)
                and all(states_equal(x, y) for x, y in zip(a, b, strict=True)))
    if dataclasses.is_dataclass(a) and not isinstance(a, type):
        return type(a) is type(b) and all(
            states_equal(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a))
    if isinstance(a, float) and isinstance(b, float):
        return np.float64(a).tobytes() == np.float64(b).tobytes()
    return type(a) is type(b) and a == b


# ---------------------------------------------------------------------- the file
def case_digest(case: Any) -> str:
    """SHA-256 of a case's validated contents (comments and layout of the file ignored)."""
    data = case.spec.model_dump(mode="json")
    text = json.dumps(data, sort_keys=True, allow_nan=True, default=str)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _fsync_dir(folder: Path) -> None:
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def write_checkpoint(path: str | Path, tree: Mapping[str, Any]) -> Path:
    """Write a checkpoint atomically: temporary file, fsync, rename, fsync of the folder.

    Parameters
    ----------
    path : path
        The checkpoint file (``DIR/checkpoint.npz``).
    tree : dict
        The root of the checkpoint (see the module docstring): plain JSON values and the
        state tree under ``"state"``.

    Raises
    ------
    OSError
        When the folder is not writable or the disk is full; the previous checkpoint stays.
    """
    path = Path(path)
    meta = dict(tree)  # plain JSON at the root; the state tree encoded
    meta["state"], arrays = encode_tree(tree["state"])
    text = json.dumps(meta, allow_nan=True, separators=(",", ":"))
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(text.encode("utf-8"), dtype=np.uint8), **arrays)
    data = buf.getbuffer()
    tmp = path.with_name(f".{path.name}.tmp")
    pause = float(os.environ.get(PAUSE_ENV, "0") or 0)
    try:
        with open(tmp, "wb") as f:
            half = len(data) // 2
            f.write(data[:half])
            if pause > 0:
                f.flush()
                _time.sleep(pause)
            f.write(data[half:])
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise
    _fsync_dir(path.parent)
    return path


def read_checkpoint(path: str | Path, case: Any = None) -> dict:
    """Read and check a checkpoint; returns its decoded root.

    Parameters
    ----------
    path : path
        The checkpoint file.
    case : Case, optional
        When given, the checkpoint must have been written for this case.

    Raises
    ------
    CheckpointError
        Missing or unreadable file, another format version, or another case.
    """
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"no checkpoint {path}: nothing to resume (run without --resume)")
    try:
        with np.load(path, allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
        meta = json.loads(arrays.pop("__meta__").tobytes().decode("utf-8"))
    except (OSError, ValueError, KeyError, zipfile.BadZipFile, EOFError) as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc}") from None
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise CheckpointError(f"{path} is not a flotsim checkpoint")
    if meta.get("version") != VERSION:
        raise CheckpointError(
            f"{path} is a version {meta.get('version')} checkpoint (written by flotsim "
            f"{meta.get('flotsim_version')}); this flotsim reads version {VERSION} only: "
            "start the run anew with --overwrite")
    if case is not None and meta.get("case_sha256") != case_digest(case):
        raise CheckpointError(
            f"{path} was written for another case ({meta.get('case_name')!r}, or the case "
            "file changed since): resume with the same case file, or start anew with "
            "--overwrite")
    return {k: (decode_tree(v, arrays) if k == "state" else v) for k, v in meta.items()}


@contextlib.contextmanager
def reopening() -> Iterator[None]:
    """Within this block the output writers reopen their existing files instead of creating
    them (a resume); each is then truncated by its ``restore_state``."""
    token = _REOPEN.set(True)
    try:
        yield
    finally:
        _REOPEN.reset(token)


def is_reopening() -> bool:
    """Whether writers created now should reopen existing files (see :func:`reopening`)."""
    return _REOPEN.get()


def missing_output(path: Path) -> CheckpointError:
    """The error for an output file a resume needs but cannot find."""
    return CheckpointError(f"cannot resume: {path} is missing or unreadable; start the run "
                           "anew with --overwrite")


# ---------------------------------------------------------------------- the lock
def _pid_alive(pid: int) -> bool:
    if pid <= 0:
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


class RunLock:
    """``DIR/.flotsim.lock``: refuses a second run into the same output folder.

    The file holds the owner's pid and host.  A lock whose process is gone (killed, machine
    rebooted) is stale and taken over; a live one makes :meth:`acquire` raise.

    Parameters
    ----------
    folder : path
        The output folder.
    """

    def __init__(self, folder: str | Path):
        self.path = Path(folder) / LOCK_NAME
        self._held = False

    def owner(self) -> int | None:
        """Pid of a live process holding the lock (on this host), or None."""
        try:
            text = self.path.read_text(encoding="utf-8").split()
        except OSError:
            return None
        try:
            pid, host = int(text[0]), text[1] if len(text) > 1 else ""
        except (ValueError, IndexError):
            return None
        if host and host != socket.gethostname():
            return pid  # another machine's run: cannot check it, so respect it
        return pid if pid != os.getpid() and _pid_alive(pid) else None

    def check(self) -> None:
        """Raise :class:`UserError` if a live run holds the folder."""
        pid = self.owner()
        if pid is not None:
            raise UserError(f"another flotsim run (pid {pid}) is writing into "
                            f"{self.path.parent}; wait for it or choose another --out")

    def acquire(self) -> None:
        """Take the lock (taking over a stale one)."""
        for _ in range(3):
            try:
                fd = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                self.check()
                with contextlib.suppress(FileNotFoundError):
                    self.path.unlink()  # stale: its process is gone
                continue
            except OSError as exc:
                raise UserError(f"cannot write into output directory {self.path.parent}: "
                                f"{exc.strerror}") from None
            with os.fdopen(fd, "w", encoding="utf-8") as f:
                f.write(f"{os.getpid()} {socket.gethostname()}\n")
            self._held = True
            return
        self.check()
        raise UserError(f"cannot take the lock {self.path}")

    def release(self) -> None:
        """Remove the lock if this process holds it."""
        if self._held:
            with contextlib.suppress(OSError):
                self.path.unlink()
            self._held = False

    def __enter__(self) -> RunLock:
        self.acquire()
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()


# ---------------------------------------------------------------------- the run hook
class Checkpointer:
    """Decides when to write checkpoints during a run and writes them.

    Called by the run loop after every step (:meth:`after_step`); writes a checkpoint when
    ``interval`` simulated seconds or ``every`` wall-clock seconds have passed since the last
    one, and on a stop request (SIGINT/SIGTERM, see :func:`catch_signals`), after which it
    raises :class:`RunInterrupted`.  Checkpoints never change the time steps.

    Parameters
    ----------
    folder : path
        The output folder (the checkpoint is ``folder / checkpoint.npz``).
    case : Case
        The case (its name and digest go into the checkpoint).
    interval : float, optional
        Simulated seconds between checkpoints (``[output] checkpoint_interval``).
    every : float, optional
        Wall-clock seconds between checkpoints (``--checkpoint-every``).
    run_state : dict, optional
        Run-level figures to keep (e.g. the initial volume of the mass balance).
    resume_hint : str, optional
        The command that resumes the run, for the interruption message.
    """

    def __init__(self, folder: str | Path, case: Any, interval: float | None = None,
                 every: float | None = None, run_state: dict | None = None,
                 resume_hint: str | None = None):
        self.path = Path(folder) / CHECKPOINT_NAME
        self.case = case
        self.interval = interval
        self.every = every
        self.run_state = dict(run_state or {})
        self.resume_hint = resume_hint or f"flotsim run CASE --out {folder} --resume"
        self.case_sha256 = case_digest(case)  # once: a long hydrograph takes a while
        self.stop_signal: int | None = None
        self.written = 0
        self._next_k = 1
        self._last_wall = _time.monotonic()

    def request_stop(self, signum: int) -> None:
        """Ask the run to stop after the current step (from a signal handler)."""
        self.stop_signal = int(signum)

    def start(self, time: float) -> None:
        """Align the simulated-time schedule with a run starting (or resuming) at ``time``."""
        if self.interval:
            self._next_k = math.floor(time / self.interval * (1 + 1e-12)) + 1
        self._last_wall = _time.monotonic()

    def due(self, time: float) -> bool:
        """Whether a checkpoint is due at simulated ``time`` (s)."""
        if self.interval and time >= self._next_k * self.interval * (1 - 1e-12):
            return True
        return bool(self.every) and _time.monotonic() - self._last_wall >= self.every

    def after_step(self, sim: Any) -> None:
        """Write a checkpoint if one is due; on a stop request write one and stop."""
        t = sim.model.time
        if self.stop_signal is not None:
            self.write(sim)
            name = signal.Signals(self.stop_signal).name
            raise RunInterrupted(
                f"interrupted by {name} at t = {t:.6g} s, checkpoint written; resume with: "
                f"{self.resume_hint}", self.stop_signal)
        if self.due(t):
            self.write(sim)

    def write(self, sim: Any) -> Path:
        """Write the checkpoint of the run loop ``sim`` now."""
        from flotsim import __version__

        t = sim.model.time
        tree = {
            "format": FORMAT,
            "version": VERSION,
            "flotsim_version": __version__,
            "case_name": self.case.spec.name,
            "case_sha256": self.case_sha256,
            "time": float(t),
            "steps": int(sim.stats.steps),
            "random_state": "none (flotsim draws no random numbers)",
            "run": self.run_state,
            "state": state_of(sim),
        }
        write_checkpoint(self.path, tree)
        self.written += 1
        if self.interval:
            self._next_k = math.floor(t / self.interval * (1 + 1e-12)) + 1
        self._last_wall = _time.monotonic()
        return self.path


@contextlib.contextmanager
def stop_signals(handler: Any) -> Iterator[None]:
    """Call ``handler(signum, frame)`` on SIGINT and SIGTERM during the block (main thread
    only: signals cannot be caught elsewhere; a no-op in other threads)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def catch_signals(checkpointer: Checkpointer) -> Iterator[None]:
    """Turn SIGINT and SIGTERM into a stop request of ``checkpointer`` for this block.

    A second signal while the first is pending stops at once (``KeyboardInterrupt``).  Only
    in the main thread (signals cannot be caught elsewhere); a no-op in other threads.
    """

    def handler(signum, frame):  # noqa: ARG001 - signal API
        if checkpointer.stop_signal is not None:
            raise KeyboardInterrupt
        checkpointer.request_stop(signum)

    with stop_signals(handler):
        yield
