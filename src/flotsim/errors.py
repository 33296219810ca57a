"""Exceptions shared across flotsim.

User mistakes (bad case files, bad paths, bad calibration files) raise :class:`UserError`;
the command line turns them into one ``error:`` line and exit code 2.  A numerical blow-up
raises :class:`BlowUpError`, which the command line turns into exit code 3.
"""

from __future__ import annotations


class FlotsimError(Exception):
    """Base class of all flotsim errors."""


class UserError(FlotsimError, ValueError):
    """A mistake in the user's input: printed as ``error: <message>``, exit code 2.

    Parameters
    ----------
    message : str
        What is wrong, naming the key (``grid.cell_size``) or the file.
    key : str, optional
        Dotted path of the offending case-file key, when there is one.
    """

    def __init__(self, message: str, key: str | None = None):
        super().__init__(message)
        self.key = key


class CaseError(UserError):
    """A case file that cannot be used (syntax, unknown key, wrong type or value)."""


class BlowUpError(FlotsimError, RuntimeError):
    """The simulation became non-physical (NaN, negative depth, time-step collapse).

    Parameters
    ----------
    message : str
        Where and when it happened.
    time : float
        Simulated time (s) of the last valid state.
    where : tuple of float, optional
        ``(x, y)`` (m) of the cell where it started, when known.
    """

    def __init__(self, message: str, time: float = float("nan"),
                 where: tuple[float, float] | None = None):
        super().__init__(message)
        self.time = time
        self.where = where
