"""flotsim: floating debris in violent shallow flows."""

__version__ = "0.1.0"

# isort: off
import flotsim._jit  # noqa: F401  (compile settings and the kernel cache, before any kernel)
from flotsim.api import RunResult, build_model, run
from flotsim.case import Case, load_case
from flotsim.errors import BlowUpError, CaseError, UserError
# isort: on

__all__ = [
    "BlowUpError",
    "Case",
    "CaseError",
    "RunResult",
    "UserError",
    "__version__",
    "build_model",
    "load_case",
    "run",
]
