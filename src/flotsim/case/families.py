"""Generated families of built-in cases (the Xiong et al. 2018 flume tests)."""

from __future__ import annotations


def generated_cases() -> dict[str, str]:
    """Name -> TOML text of every generated built-in case."""
    return {}
