"""The README's and the documentation's code blocks are run, so a renamed key, flag or
function breaks the tests instead of the reader.

- ``python`` blocks are executed in order, page by page, in a scratch folder (one namespace a
  page, as a reader pastes them); a block preceded by ``<!-- not run: why -->`` is skipped;
- ``toml`` blocks are validated: a whole case with the case loader, a fragment merged into a
  built-in case, an ``[ensemble]`` table with the ensemble schema, a video calibration by
  fitting it;
- ``bash`` blocks: every ``flotsim`` command line (also after ``mpiexec -n N`` or ``srun``)
  is parsed by flotsim's own argument parser, every ``pip install`` names extras that exist,
  and every ``python path/script.py`` names a script that exists.
"""

from __future__ import annotations

import re
import shlex
import tomllib
from pathlib import Path

import pytest

from flotsim.case.load import loads
from flotsim.cli import build_parser

ROOT = Path(__file__).resolve().parents[2]
BLOCK = re.compile(r"(?P<note><!-- not run:[^>]*-->\s*\n)?^```(?P<lang>\w*)\n(?P<body>.*?)^```",
                   re.M | re.S)


def pages() -> list[Path]:
    """README.md and the hand-written pages of docs/ (not the generated ones)."""
    docs = [p for p in sorted((ROOT / "docs").rglob("*.md"))
            if "generated" not in p.parts and "_build" not in p.parts]
    return [ROOT / "README.md", *docs]


def blocks(page: Path, lang: str) -> list[tuple[int, str, bool]]:
    """(line, text, runnable) of each fenced block of language ``lang``."""
    text = page.read_text(encoding="utf-8")
    out = []
    for m in BLOCK.finditer(text):
        if m.group("lang") == lang:
            line = text.count("\n", 0, m.start("body")) + 1
            out.append((line, m.group("body"), m.group("note") is None))
    return out


def _ids(lang: str) -> list:
    return [pytest.param(p, id=str(p.relative_to(ROOT))) for p in pages() if blocks(p, lang)]


# ---------------------------------------------------------------------------- python

@pytest.mark.parametrize("page", _ids("python"))
def test_python_blocks_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    ran = 0
    for line, code, runnable in blocks(page, "python"):
        if not runnable:
            continue
        try:
            exec(compile(code, f"{page.name}:{line}", "exec"), namespace)
        except Exception as exc:  # noqa: BLE001  (report which block failed)
            pytest.fail(f"{page.name}, block at line {line}: {type(exc).__name__}: {exc}")
        ran += 1
    assert ran or all(not r for _, _, r in blocks(page, "python"))


# ---------------------------------------------------------------------------- toml

def _merge(base: dict, fragment: dict) -> dict:
    """A fragment laid over a case: each table or array of tables it gives replaces the
    case's (as a reader pastes a ``[bed]`` table over a case's own)."""
    return {**base, **fragment}


def _base_case() -> dict:
    from flotsim.case.builtin import text as builtin_text

    return tomllib.loads(builtin_text("dam-break-2d"))


def check_toml(text: str, where: str) -> str:
    """Validate one TOML block; returns what it was checked as."""
    data = tomllib.loads(text)
    if "points" in data or "tape_marks" in data:
        pytest.importorskip("cv2")
        from flotsim.video.calibration import _calibration_from_dict

        _calibration_from_dict(data)
        return "calibration"
    if "cameras" in data:
        pytest.importorskip("cv2")
        from flotsim.video.cameras import _cameras_from_dict

        _cameras_from_dict(data, None)
        return "cameras"
    if "camera_matrix" in data:
        pytest.importorskip("cv2")
        from flotsim.video.lens import lens_from_dict

        lens_from_dict(data)
        return "lens"
    if "ensemble" in data:
        from flotsim.ensemble.spec import EnsembleSection

        EnsembleSection.model_validate(data.pop("ensemble"))
    if "time" in data and "grid" in data:
        loads(text if "ensemble" not in tomllib.loads(text) else _without_ensemble(text),
              source=where)
        return "case"
    from flotsim.case.schema import CaseSchema

    CaseSchema.model_validate(_merge(_base_case(), data))
    return "fragment"


def _without_ensemble(text: str) -> str:
    import tomli_w

    data = tomllib.loads(text)
    data.pop("ensemble")
    return tomli_w.dumps(data)


@pytest.mark.parametrize("page", _ids("toml"))
def test_toml_blocks_validate(page):
    for line, text, _ in blocks(page, "toml"):
        try:
            check_toml(text, f"{page.name}:{line}")
        except Exception as exc:  # noqa: BLE001
            if isinstance(exc, pytest.skip.Exception):
                raise
            pytest.fail(f"{page.name}, block at line {line}: {type(exc).__name__}: {exc}")


# ---------------------------------------------------------------------------- bash

def command_lines(text: str) -> list[list[str]]:
    """The commands of a shell block: continuations joined, comments and prompts dropped,
    ``&&`` chains split."""
    text = text.replace("\\\n", " ")
    out = []
    for raw in text.splitlines():
        if raw.lstrip().startswith("#"):
            continue
        for part in raw.split("&&"):
            try:
                words = shlex.split(part, comments=True)
            except ValueError:
                continue
            if words and words[0] == "$":
                words = words[1:]
            for k, w in enumerate(words):  # a redirection or a pipe ends the command
                if w in (">", ">>", "<", "|", "2>", "&>"):
                    words = words[:k]
                    break
            if words:
                out.append(words)
    return out


def _flotsim_args(words: list[str]) -> list[str] | None:
    """The arguments of a flotsim invocation (also under mpiexec/srun), else None."""
    if words[:1] in (["mpiexec"], ["mpirun"]):
        words = words[3:] if words[1:2] == ["-n"] else words[1:]
    if words[:1] == ["srun"]:
        words = words[1:]
    if words[:1] == ["flotsim"]:
        return words[1:]
    if words[:3] == ["python", "-m", "flotsim"]:
        return words[3:]
    return None


def _extras() -> set[str]:
    with open(ROOT / "pyproject.toml", "rb") as fh:
        return set(tomllib.load(fh)["project"]["optional-dependencies"])


def check_command(words: list[str]) -> None:
    args = _flotsim_args(words)
    if args is not None:
        try:
            build_parser().parse_args(args)
        except SystemExit as exc:
            raise AssertionError(f"flotsim rejects {' '.join(words)!r}") from exc
        return
    if words[:2] == ["pip", "install"]:
        for w in words[2:]:
            m = re.search(r"\[([a-z,]+)\]", w)
            if m:
                missing = set(m.group(1).split(",")) - _extras()
                assert not missing, f"{' '.join(words)!r}: no extra {sorted(missing)}"
        return
    if words[:1] == ["python"] and len(words) > 1 and words[1].endswith(".py"):
        assert (ROOT / words[1]).is_file(), f"no script {words[1]}"


@pytest.mark.parametrize("page", _ids("bash"))
def test_bash_blocks_parse(page, capsys):
    for line, text, _ in blocks(page, "bash"):
        for words in command_lines(text):
            try:
                check_command(words)
            except AssertionError as exc:
                pytest.fail(f"{page.name}, block at line {line}: {exc}")


def test_a_renamed_flag_is_caught():
    """The check fails for a flag flotsim does not have, and for a misspelt case key."""
    with pytest.raises(AssertionError):
        check_command(["flotsim", "run", "case.toml", "--output", "x"])
    with pytest.raises(Exception, match="unknown key"):
        check_toml("[time]\nend = 1.0\n[grid]\nx = [0.0, 1.0]\ncell_sise = 0.1\n", "t")
    with pytest.raises(Exception, match="extra"):
        check_toml("[physics]\nmanningg = 0.01\n", "t")
