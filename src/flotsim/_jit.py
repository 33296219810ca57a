"""How flotsim compiles its kernels: options, serial twins, LLVM settings and the Numba cache.

Imported first by :mod:`flotsim` (before any module that defines a compiled function), so the
settings below hold for every kernel.

**Compile options.**  ``FAST`` is the fast-math set: reassociation, contraction, reciprocals
and fast functions, but not no-NaN / no-Inf, so the blow-up checks (``x == x``,
``isfinite``) keep working.  ``EXACT`` keeps IEEE arithmetic (only the sign of zero is free).
``HOT`` is ``FAST`` with NumPy's error model: a division by zero gives inf instead of
raising, and without it no loop with a division can be vectorised (Python's error model
inserts a zero check into every division).  ``ROW`` is ``EXACT`` with NumPy's error model,
for the shallow-water row kernels (predictor, faces, cell update, the step's drivers, the
time step):
under fast-math a cell computed in a vectorised loop's body can differ in its last bit from
the same cell computed in the loop's scalar remainder, or in a copy of the function inlined
elsewhere, so a cell's result would depend on where its row's loop starts and ends and on
how the kernel was linked (compiled in the process or loaded from the cache).  With ``ROW``
it does not: a window of the grid (a rank's block under MPI) steps its cells to the serial
run's bits with a halo as wide as the stencil, and a run is the same whether its kernels
were compiled or loaded (``docs/design/mpi-overlap-study.md``, "Stop 40").  Without
reassociation a floating-point sum cannot run through a vectorised loop: the row kernels
sum after their loops, in eight partial sums (:func:`flotsim.swe.kernels.update._row_sum`).
``INLINE`` is for small
helpers that Numba itself inlines into their caller (they take the caller's flags);
``POINT`` for pointwise physics compiled on its own and inlined by LLVM, which is cheaper to
compile than Numba's inlining while constant arguments (a limiter code, a solver code) still
fold.  ``MAX`` adds no-NaN / no-Inf to ``EXACT`` for maxima of speeds, where a NaN is caught
by the finiteness count instead.

**Vectorisation.**  The shallow-water row passes are loops along a row over separate 1-D row
buffers, indexed from 0 (no negative-index wraparound code).  LLVM vectorises them only after
checking at run time that the buffers do not overlap, and they need more checks than its
default limit; :func:`_enable_alias_checks` raises that limit for the process
(``-runtime-memory-check-threshold``).  This only lets more loops vectorise; results do not
change.

**Serial twins.**  Grids or body counts below a size run a kernel compiled without
``parallel``: starting the thread pool would cost more than the work.  :func:`serial_twin` makes
that copy from the parallel kernel's Python function (``prange`` runs as ``range``), under its
own name so the two have separate cache entries.

**Cache keyed by source.**  Numba's on-disk cache is invalidated by edits of the file that
defines a cached function, not of the files of the functions it calls (Numba's
documentation, "Cache invalidation"): after
an edit of a kernel inlined from another file, a stale compiled caller would run.  The cache
directory is therefore named by a hash of every kernel source file of the package
(:func:`kernel_digest`); any edit of any kernel selects a fresh cache, so kernels can live in
small files by concern.  For an installed release the hash never changes.  The root is
``$NUMBA_CACHE_DIR`` or ``~/.cache/flotsim``; folders of other hashes unused for 14 days are
removed.

**Rules for kernels that take bundles** (flat ``typing.NamedTuple``\\ s of arrays and numbers):
a ``parallel=True`` function touches no array through a tuple — writes through a tuple inside
``prange`` are silently lost (numba/numba#5872) — its ``prange`` body hands the bundles intact
to a serial ``@njit`` function that does the work; bundles are never nested; per-body floats
are rows of one 2-D array; no jitclass (it cannot be cached).
"""

from __future__ import annotations

import hashlib
import os
import shutil
import time
import types
from pathlib import Path

import numba
from llvmlite import binding as llvm
from numba import njit

__all__ = ["EXACT", "FAST", "HOT", "INLINE", "MAX", "POINT", "ROW", "cache_dir",
           "kernel_digest", "serial_twin"]

FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}
EXACT = {"nsz"}
HOT = {"cache": True, "fastmath": FAST, "error_model": "numpy"}
ROW = {"cache": True, "fastmath": EXACT, "error_model": "numpy"}
INLINE = {"cache": True, "inline": "always", "error_model": "numpy"}
POINT = {"cache": True, "fastmath": EXACT, "error_model": "numpy"}
MAX = {"cache": True, "fastmath": EXACT | {"nnan", "ninf"}, "error_model": "numpy"}

_PACKAGE = Path(__file__).resolve().parent
_STALE_SECONDS = 14 * 24 * 3600


def kernel_digest(package: Path = _PACKAGE) -> str:
    """Hash (12 hex digits) of every source file of ``package`` that defines a compiled
    function, with its relative path."""
    h = hashlib.sha1()
    for path in sorted(package.rglob("*.py")):
        data = path.read_bytes()
        if b"njit" in data or b"@jit" in data:
            h.update(path.relative_to(package).as_posix().encode())
            h.update(data)
    return h.hexdigest()[:12]


def cache_dir() -> Path:
    """The Numba cache folder of this build of the kernels."""
    root = os.environ.get("NUMBA_CACHE_DIR") or str(Path.home() / ".cache" / "flotsim")
    return Path(root) / f"kernels-{kernel_digest()}"


def _prune(current: Path) -> None:
    """Remove cache folders of other kernel sources unused for two weeks."""
    now = time.time()
    for old in current.parent.glob("kernels-*"):
        try:
            if old != current and now - old.stat().st_mtime > _STALE_SECONDS:
                shutil.rmtree(old, ignore_errors=True)
        except OSError:
            pass


def _configure_cache() -> None:
    path = cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:  # read-only home: keep Numba's default (next to the sources)
        return
    numba.config.CACHE_DIR = str(path)
    _prune(path)


def _enable_alias_checks() -> None:
    # LLVM must be initialised first, or the options do not reach the vectoriser
    from numba.core.codegen import initialize_llvm

    initialize_llvm()
    llvm.set_option("", "-runtime-memory-check-threshold=2000")
    llvm.set_option("", "-vectorize-memory-check-threshold=2000")


def serial_twin(dispatcher, name: str):
    """The kernel of ``dispatcher`` compiled without ``parallel``, under the name ``name``.

    A renamed copy of the Python function, so the two compiled versions have separate cache
    entries; fast-math flags, error model and ``nogil`` are kept.
    """
    f = dispatcher.py_func
    twin = types.FunctionType(f.__code__.replace(co_name=name, co_qualname=name), f.__globals__,
                              name, f.__defaults__, f.__closure__)
    twin.__doc__ = f.__doc__
    opts = dispatcher.targetoptions
    return njit(cache=True, fastmath=opts.get("fastmath", False),
                error_model=opts.get("error_model", "python"),
                nogil=opts.get("nogil", False))(twin)


_configure_cache()
_enable_alias_checks()
