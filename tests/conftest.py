"""Shared test set-up: one numba thread per pytest-xdist worker (the workers already use the
cores), and the measured-data folder for the data validation cases."""

from __future__ import annotations

import os

import pytest

if os.environ.get("PYTEST_XDIST_WORKER"):
    import numba

    numba.set_num_threads(1)


@pytest.fixture(scope="session")
def data_dir():
    """The measured data folder (``$FLOTSIM_DATA`` or ``../shared/data``), or None."""
    from flotsim.validation.core import default_data_dir

    return default_data_dir()
