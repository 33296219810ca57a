"""Case files: schema, loading, checks, built-in cases and building models from them."""

from flotsim.case.load import Case, from_dict, load_case, loads

__all__ = ["Case", "from_dict", "load_case", "loads"]
