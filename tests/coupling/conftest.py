"""Run the coupling tests single-threaded.

Their flows and body sets are tiny, so numba's parallel regions cost more in thread start-up
than they save, and on a machine shared with other busy processes a two-thread region can
wait tens of milliseconds for its second thread.  Results do not depend on the thread count.
"""

from __future__ import annotations

import numba
import pytest


@pytest.fixture(autouse=True)
def _one_numba_thread():
    before = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        yield
    finally:
        numba.set_num_threads(before)
