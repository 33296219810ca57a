"""The case-file reference round trip: every built-in case validates against the schema the
reference is generated from (and ``flotsim cases show`` gives a file that loads back to the
same case), and every key of the reference appears in a built-in case, a test, an example
or a documented (and tested) code block: a key nobody uses is a key nobody tested.
"""

from __future__ import annotations

import ast
import tomllib
from pathlib import Path

import pytest

from flotsim.case import builtin
from flotsim.case.load import load_case, loads
from flotsim.case.reference import case_tables, keys_used, reference_markdown
from flotsim.ensemble.spec import EnsembleSection

ROOT = Path(__file__).resolve().parents[2]


def _add(used: set, data) -> None:
    if not isinstance(data, dict):
        return
    ensemble = data.get("ensemble")
    used.update(keys_used({k: v for k, v in data.items() if k != "ensemble"}))
    if isinstance(ensemble, dict):
        used.update(keys_used(ensemble, EnsembleSection))


def _fstring_text(node: ast.JoinedStr) -> str:
    """An f-string's text with each placeholder replaced by what fits where it stands: a
    number after ``=``, ``[`` or inside an array, a key-value pair inside an inline table,
    nothing on a line of its own."""
    parts: list[str] = []
    for v in node.values:
        if isinstance(v, ast.Constant):
            parts.append(str(v.value))
            continue
        line = "".join(parts).rsplit("\n", 1)[-1]
        tail = line.rstrip(" ")
        in_array = line.count("[") > line.count("]")
        if tail.endswith(("=", "[")) or (tail.endswith(",") and in_array):
            parts.append("1.0")
        elif tail.endswith('"'):
            parts.append("s")
        elif tail.endswith(("{", ",")):
            parts.append("placeholder_ = 1.0")
        else:
            parts.append("")
    return "".join(parts)


def _python_texts(path: Path):
    """Multi-line string literals of a Python file (f-strings with placeholders filled)."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = node.value
        elif isinstance(node, ast.JoinedStr):
            text = _fstring_text(node)
        else:
            continue
        if "\n" in text and "=" in text:
            yield text


def _inline_conditions(path: Path):
    """One-line side conditions of a Python file (``'{ type = "level", ... }'`` strings)."""
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Constant) and isinstance(node.value, str):
            text = node.value.strip()
            if text.startswith("{") and "type =" in text:
                try:
                    yield tomllib.loads(f"side = {text}")["side"]
                except tomllib.TOMLDecodeError:
                    pass


def _sources(pattern: str):
    """The project's own files matching ``pattern``: not the run folders the gallery and the
    examples write (a run's ``case.toml`` spells out every default)."""
    for path in ROOT.glob(pattern):
        if not {"gallery-runs", "flotsim-out", "_build"} & set(path.relative_to(ROOT).parts):
            yield path


def keys_in_use() -> set:
    """(schema model, key) of every key given anywhere the project runs or tests cases."""
    used: set = set()
    for name in builtin.names():
        _add(used, tomllib.loads(builtin.text(name)))
    for pattern in ("tests/**/*.toml", "examples/**/*.toml"):
        for path in _sources(pattern):
            _add(used, tomllib.loads(path.read_text(encoding="utf-8")))
    for pattern in ("tests/**/*.py", "examples/**/*.py"):
        for path in _sources(pattern):
            for text in _python_texts(path):
                try:
                    _add(used, tomllib.loads(text))
                except tomllib.TOMLDecodeError:
                    pass
            for condition in _inline_conditions(path):
                _add(used, {"boundaries": {"west": condition}})
    from tests.docs.test_docs_code import blocks, pages

    for page in pages():
        for _, text, _ in blocks(page, "toml"):
            _add(used, tomllib.loads(text))
    return used


def test_every_key_of_the_reference_is_used_somewhere():
    tables = case_tables(extra=[("[ensemble]", EnsembleSection)])
    used = keys_in_use()
    unused = sorted({f"{r.owner.__name__}.{r.key}" for t in tables for r in t.rows
                     if (r.owner, r.key) not in used})
    assert not unused, "keys no case, test or example uses: " + "; ".join(unused)


def test_a_key_added_to_the_schema_appears_in_the_reference():
    text = reference_markdown()
    for table in case_tables():
        for row in table.rows:
            assert f"| `{row.key}` |" in text
    assert "| `cell_size` | float | required | m | > 0.0 |" in text


def test_every_key_has_a_description():
    missing = [f"{t.title}: {r.key}" for t in case_tables(extra=[("[ensemble]",
                                                                   EnsembleSection)])
               for r in t.rows if not r.doc]
    assert not missing, missing


@pytest.mark.parametrize("name", builtin.names())
def test_builtin_case_validates_and_round_trips_through_cases_show(name, capsys):
    from flotsim.cli import main

    case = load_case(name)
    assert main(["cases", "show", name]) == 0
    shown = capsys.readouterr().out
    assert loads(shown, base_dir=builtin.folder()).spec == case.spec


def test_every_summary_key_a_run_writes_is_in_the_output_reference(tmp_path):
    """``summary.json`` of a flow run and of a coupled run with structures: every key is
    declared (and so documented) in ``flotsim.io.layouts.SUMMARY_KEYS``."""
    import json

    from flotsim import run
    from flotsim.io.layouts import SUMMARY_KEYS

    declared = {c.name for c in SUMMARY_KEYS}
    for name in ("dam-break-1d", "xiong2018-case1-D2-2d"):
        case = load_case(name).replace(time={"end": 0.05, "output_interval": 0.05})
        run(case, out=tmp_path / name, overwrite=True, plots=False)
        keys = set(json.loads((tmp_path / name / "summary.json").read_text()))
        assert keys <= declared, f"{name}: undeclared summary keys {sorted(keys - declared)}"
    from flotsim.coupling.drift import run_drift

    case = load_case("xiong2018-case1-D2-2d").replace(time={"end": 0.05,
                                                           "output_interval": 0.05})
    drift = run_drift(tmp_path / "xiong2018-case1-D2-2d" / "fields.nc", case,
                      tmp_path / "drift", plots=False)
    assert set(drift) <= declared, f"drift: undeclared {sorted(set(drift) - declared)}"
