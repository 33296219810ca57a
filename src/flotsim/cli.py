"""The ``flotsim`` command line.

Verbs: ``run``, ``cases``, ``validate``, ``bench``, ``plot``, ``animate``, ``track``,
``compare``.  Every verb is a small function that parses its arguments and calls the Python
API; user mistakes (:class:`flotsim.errors.UserError`) become one ``error:`` line on stderr
and exit code 2, numerical blow-ups exit code 3, a run stopped by SIGINT/SIGTERM (after
writing a checkpoint) exit code 130/143 with one line saying how to resume.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

from flotsim.errors import BlowUpError, FlotsimError, UserError

#: functions ``(subparsers) -> None`` that add verbs; each verb sets ``func(args) -> int``.
_REGISTRARS: list[Callable[[argparse._SubParsersAction], None]] = []


def registrar(fn: Callable[[argparse._SubParsersAction], None]):
    """Register a function that adds sub-commands to the parser."""
    _REGISTRARS.append(fn)
    return fn


class _Parser(argparse.ArgumentParser):
    """Argument parser whose usage errors follow the ``error:`` / exit 2 convention."""

    def error(self, message: str):  # noqa: D401 - argparse API
        self.print_usage(sys.stderr)
        sys.stderr.write(f"error: {message}\n")
        raise SystemExit(2)


class _Discard:
    """A stream that drops what is written (stderr of the ranks other than 0)."""

    def write(self, text: str) -> int:
        return len(text)

    def flush(self) -> None:
        pass


def build_parser() -> argparse.ArgumentParser:
    """Build the full ``flotsim`` argument parser."""
    parser = _Parser(prog="flotsim", description="flotsim: floating debris in violent shallow "
                     "flows (shallow-water model coupled with rigid floating bodies)")
    from flotsim import __version__

    parser.add_argument("--version", action="version", version=f"flotsim {__version__}")
    sub = parser.add_subparsers(dest="verb", parser_class=_Parser)
    _load_registrars()
    for reg in _REGISTRARS:
        reg(sub)
    return parser


def _load_registrars() -> None:
    """Import the modules whose verbs self-register (idempotent)."""
    import flotsim.commands  # noqa: F401
    import flotsim.video.cli  # noqa: F401


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the console script; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "func", None) is None:
        if args.verb is None:
            # plain `flotsim`: show help
            parser.print_help()
            return 0
        parser.print_help()
        return 2
    from flotsim.parallel.comm import rank_prints

    if not rank_prints():  # under mpiexec only rank 0 reports errors
        sys.stderr = _Discard()
    try:
        return int(args.func(args) or 0)
    except UserError as exc:
        sys.stderr.write(f"error: {exc}\n")
        return 2
    except BlowUpError as exc:
        sys.stderr.write(f"error: simulation blew up: {exc}\n")
        return 3
    except KeyboardInterrupt:
        sys.stderr.write("error: interrupted\n")
        return 130
    except MemoryError:
        sys.stderr.write("error: out of memory (a coarser grid.cell_size, a smaller domain "
                         "or fewer bodies may fit)\n")
        return 2
    except FlotsimError as exc:
        code = getattr(exc, "exit_code", None)
        if code is None:  # not an interruption: a bug, show it
            raise
        sys.stderr.write(f"{exc}\n")  # interrupted, with how to resume
        return int(code)
    except BrokenPipeError:  # output piped into `head` & co: stop quietly
        import os

        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
