"""MkDocs hook: the results page shows the README's table of expected results, so each figure is written once.

``results.md`` holds the marker ``<!-- readme-results -->``; the README's section "What to expect" replaces it, with
its links to ``docs/<page>.md`` made relative to the site.
"""

from __future__ import annotations

import re
from pathlib import Path

MARKER = "<!-- readme-results -->"
README = Path(__file__).resolve().parents[2] / "README.md"
SECTION = "## What to expect"


def results_section() -> str:
    text = README.read_text()
    start = text.index(SECTION) + len(SECTION)
    end = text.find("\n## ", start)
    return re.sub(r"\]\(docs/", "](", text[start:end if end >= 0 else None]).strip() + "\n"


def on_page_markdown(markdown: str, page, config, files) -> str:
    return markdown.replace(MARKER, results_section()) if MARKER in markdown else markdown
