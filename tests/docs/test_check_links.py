"""The documentation's internal link check finds a missing page and a missing anchor."""

from __future__ import annotations

import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location("check_links", ROOT / "docs" / "check_links.py")
check_links = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(check_links)


def test_broken_pages_and_anchors_are_found_and_good_links_pass(tmp_path):
    (tmp_path / "guide").mkdir()
    (tmp_path / "index.html").write_text(
        '<a href="guide/a.html#speed">ok</a> <a href="guide/a.html#nowhere">bad anchor</a>'
        '<a href="missing.html">bad page</a> <a href="https://example.org/x">external</a>'
        '<img src="guide/pic.png"> <a href="#top">self</a><p id="top"></p>')
    (tmp_path / "guide" / "a.html").write_text('<h2 id="speed">Speed</h2>')
    (tmp_path / "guide" / "pic.png").write_bytes(b"png")
    bad = check_links.broken_links(tmp_path)
    assert bad == ["index.html: guide/a.html#nowhere (no such anchor)",
                   "index.html: missing.html"]
