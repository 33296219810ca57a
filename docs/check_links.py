"""Check the internal links of the built documentation: every ``href`` and ``src`` to a
local page, image or download exists, and every ``#anchor`` is an ``id`` of its page.

Usage: ``python docs/check_links.py [docs/_build/html]``.  Prints each broken link and
exits with 1 when there is one.  External links (``http:``, ``https:``, ``mailto:``) are
not fetched: the build machines have no internet.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.links: list[str] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for name, value in attrs:
            if value is None:
                continue
            if name in ("id", "name"):
                self.ids.add(value)
            elif name in ("href", "src") and tag in ("a", "img", "link", "script"):
                self.links.append(value)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    return page


def broken_links(root: Path) -> list[str]:
    """``"page: link"`` for every internal link of the HTML under ``root`` that leads
    nowhere."""
    pages = {p.resolve(): _parse(p) for p in root.rglob("*.html")
             if "_static" not in p.relative_to(root).parts}
    broken = []
    for path, page in pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme or link.startswith("//"):
                continue
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            if not target.exists():
                broken.append(f"{path.relative_to(root.resolve())}: {link}")
                continue
            if parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{path.relative_to(root.resolve())}: {link} (no such anchor)")
    return broken


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    root = Path(args[0] if args else Path(__file__).parent / "_build" / "html")
    if not root.is_dir():
        print(f"error: {root} is not a built documentation folder", file=sys.stderr)
        return 2
    bad = broken_links(root)
    for line in bad:
        print(line)
    n_pages = sum(1 for p in root.rglob("*.html") if "_static" not in p.relative_to(root).parts)
    print(f"{n_pages} pages, {len(bad)} broken internal links")
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
