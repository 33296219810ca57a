"""The optional packages a benchmark needs (shared by the scripts of this folder).

A benchmark that needs one of flotsim's extras (``pyproject.toml``:
``[project.optional-dependencies]``) calls :func:`require_extra` before it imports or runs
anything that uses it: on a plain ``pip install -e .`` it then says, in one line on stderr,
which extra to install, and exits with code 2 (no traceback), e.g.::

    bench_nthmp.py needs the gis extra: pip install "flotsim[gis]"
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

#: exit code of a benchmark whose extra is missing (that of a bad command line)
EXIT_MISSING = 2


def missing(*modules: str) -> list[str]:
    """The ``modules`` (top-level names, e.g. ``"rasterio"``) that cannot be imported."""
    out = []
    for name in modules:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):  # a module set to None in sys.modules, say
            found = False
        if not found:
            out.append(name)
    return out


def require_extra(script: str, extra: str, *modules: str, why: str = "") -> None:
    """Exit with :data:`EXIT_MISSING` and one line on stderr unless every one of ``modules``
    (those of flotsim's optional extra ``extra``) can be imported.

    Parameters
    ----------
    script : str
        The benchmark's file (``__file__``); its name starts the line.
    extra : str
        The extra of ``pyproject.toml`` that holds the modules: ``gis``, ``ensemble``,
        ``video``, ``pyclaw`` or ``test``.
    *modules : str
        Top-level module names to look for (``find_spec``; nothing is imported).
    why : str
        What needs them, added to the line (e.g. ``"for --case seaside"``).
    """
    if not missing(*modules):
        return
    what = f" {why}" if why else ""
    print(f'{Path(script).name} needs the {extra} extra{what}: pip install "flotsim[{extra}]"',
          file=sys.stderr)
    raise SystemExit(EXIT_MISSING)
