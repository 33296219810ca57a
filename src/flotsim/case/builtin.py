"""Registry of the built-in cases (TOML files in ``builtin/`` and generated families)."""

from __future__ import annotations

from functools import cache
from pathlib import Path

DEFAULT_CASE = "xiong2018-case1-D2"


def folder() -> Path:
    """Folder holding the built-in case files (relative file names resolve here)."""
    return Path(__file__).with_name("builtin")


@cache
def _generated() -> dict[str, str]:
    from flotsim.case.families import generated_cases

    return generated_cases()


def names() -> list[str]:
    """Names of all built-in cases, sorted."""
    files = [p.stem for p in folder().glob("*.toml")]
    return sorted(set(files) | set(_generated()))


def text(name: str) -> str:
    """TOML text of a built-in case."""
    path = folder() / f"{name}.toml"
    if path.is_file():
        return path.read_text(encoding="utf-8")
    return _generated()[name]


def summary(name: str) -> str:
    """First comment line or the ``description`` of a built-in case, for listings."""
    import tomllib

    data = tomllib.loads(text(name))
    return str(data.get("description") or data.get("name", name))
