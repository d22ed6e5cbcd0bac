"""The project's documentation as the tests read it: README.md, then the site's pages in the order of
the site's navigation (``mkdocs.yml``), so that a command a page shows may read a file one shown
before it wrote."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs"
MKDOCS = ROOT / "mkdocs.yml"


def site_pages() -> list[Path]:
    """The pages ``mkdocs.yml``'s ``nav`` lists, in its order (read without a YAML parser: one
    ``- Title: page.md`` per line)."""
    text = MKDOCS.read_text()
    nav = text[text.index("\nnav:"):]
    nav = nav[: re.search(r"\n\S", nav[1:]).start() + 1]
    return [DOCS / name for name in re.findall(r":\s*(\S+\.md)\s*$", nav, re.M)]


def documents() -> list[Path]:
    """README.md and every page of the site."""
    return [README, *site_pages()]


def where(path: Path) -> str:
    return str(path.relative_to(ROOT))


def documentation_text() -> str:
    return "\n".join(path.read_text() for path in documents())
