"""The MPI communicator of a run, and whether there is one.

A run is parallel when the process was started by ``mpiexec`` (or ``srun``) with more than
one rank.  That is read from the launcher's environment first, so that a serial run never
imports mpi4py (nor initialises an MPI library); :func:`world` then gives mpi4py's
``COMM_WORLD``.
"""

from __future__ import annotations

import os
from typing import Any

from flotsim.errors import UserError

__all__ = ["launched_ranks", "rank_prints", "world"]

#: environment variables in which MPI launchers give the number of ranks (MPICH/Hydra and
#: Intel MPI, Open MPI, PMIx, Slurm)
_SIZE_VARIABLES = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE", "MPI_LOCALNRANKS",
                   "SLURM_NTASKS")


def launched_ranks() -> int:
    """The number of ranks the launcher started (1 outside ``mpiexec``); read from the
    environment, without importing mpi4py."""
    for name in _SIZE_VARIABLES[:3]:
        value = os.environ.get(name)
        if value and value.isdigit():
            return int(value)
    return 1


def world() -> Any:
    """mpi4py's ``COMM_WORLD``.

    Raises
    ------
    flotsim.errors.UserError
        If mpi4py is not installed (``pip install "flotsim[mpi]"``).
    """
    try:
        from mpi4py import MPI
    except ImportError:
        raise UserError('this run was started by mpiexec with several ranks, but mpi4py is '
                        'not installed: pip install "flotsim[mpi]"') from None
    return MPI.COMM_WORLD


def rank_prints() -> bool:
    """Whether this process prints: not a rank other than 0 of a run under ``mpiexec``
    (read from the launcher's environment)."""
    for name in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK"):
        value = os.environ.get(name)
        if value is not None and value.isdigit():
            return int(value) == 0
    return True
