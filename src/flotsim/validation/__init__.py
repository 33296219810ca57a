"""Validation of flotsim against exact solutions, conservation laws and measured data.

:mod:`flotsim.validation.analytic` and :mod:`flotsim.validation.measured` register named
cases (:func:`~flotsim.validation.core.validation_case`); :func:`run_suite` runs them for
``flotsim validate``, and the test suite runs the same functions with the same thresholds.
"""

from flotsim.validation.core import CASES, Context, Metric, validation_case
from flotsim.validation.suite import Report, run_suite

__all__ = ["CASES", "Context", "Metric", "Report", "run_suite", "validation_case"]
