"""Property-based fuzzing of the case loader: every mutation of a valid built-in case ends
in a valid model or in one ``error:`` line (exit code 2), never in a traceback.

A few hundred examples here (500, about 10 s); ``benchmarks/fuzz_case.py`` runs more.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from hypothesis import HealthCheck, given, settings

from tests.cli.case_mutations import mutated_cases, outcome

FOLDER = Path(tempfile.mkdtemp(prefix="flotsim-fuzz-"))
EXAMPLES = int(os.environ.get("FLOTSIM_FUZZ_EXAMPLES", "500"))


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(mutated_cases(FOLDER))
def test_mutated_case_builds_or_is_refused_in_one_line(tree):
    assert outcome(tree, FOLDER) in ("built", "valid", "refused")


def test_the_issue_cases_are_refused_naming_the_key(capsys):
    """The cases a first quick fuzz found (issue 13), through the command line."""
    import math

    from flotsim.cli import main
    from tests.cli.case_mutations import base_case

    def run(tree) -> str:
        import tomli_w

        path = FOLDER / "issue.toml"
        path.write_text(tomli_w.dumps(tree))
        rc = main(["run", str(path), "--out", str(FOLDER / "never"), "--quiet"])
        err = capsys.readouterr().err
        assert rc == 2 and err.startswith("error:") and err.count("\n") == 1, err
        assert not (FOLDER / "never").exists()
        return err

    t = base_case("dam-break-2d")
    t["time"]["end"] = math.inf
    assert "time.end" in run(t) and "finite" in run(t)
    t = base_case("dam-break-2d")
    t["grid"]["y"] = [0.0, math.inf]
    assert "grid.y" in run(t)
    t = base_case("dam-break-2d")
    t["boundaries"]["east"] = {"type": "level", "level": [[0.0, 0.1], [math.nan, 0.2]]}
    assert "boundaries.east.level[1][0]" in run(t)
    t["boundaries"]["east"] = {"type": "level", "level": [[1.0, 0.1], [0.5, 0.2]]}
    err = run(t)
    assert "boundaries.east.level" in err and "times must increase" in err
    assert "'wall' or 'open'" not in err
    t = base_case("dam-break-2d")
    t["structures"][0]["polygon"][1][0] = math.nan
    assert "structures[0].polygon[1][0]" in run(t)
    t = base_case("dam-break-2d")
    t["grid"].update(x=[0.0, 1e6], y=[0.0, 1e6], cell_size=0.01)
    err = run(t)
    assert "grid.cell_size" in err and "10^16 cells" in err and "memory" in err
