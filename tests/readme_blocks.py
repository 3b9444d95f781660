"""The generated blocks of the docs pages (``docs/site/*.md``) and the README: text between
``<!-- begin: NAME -->`` and ``<!-- end: NAME -->`` that a project command (or a measuring test)
produces.

A test computes the block's text from the command's own output and calls :func:`check_block`
with the page that shows it; with ``RN_GYM_WRITE_README=1`` in the environment it rewrites the
block instead of failing, so ``RN_GYM_WRITE_README=1 pytest`` refreshes every page from fresh
outputs.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = ROOT / "docs" / "site"


def pages() -> list[Path]:
    """The README and every page of the docs site."""
    return [README, *sorted(DOCS.rglob("*.md"))]


def _pattern(name: str) -> re.Pattern[str]:
    return re.compile(rf"(<!-- begin: {re.escape(name)} -->\n)(.*?)(\n<!-- end: {re.escape(name)} -->)", re.S)


def _page(page: str) -> Path:
    path = ROOT / page
    assert path in pages(), f"{page} is neither the README nor a page of docs/site"
    return path


def page_block(name: str, page: str) -> str:
    """The block ``name`` of ``page`` (a path from the repository root, ``docs/site/robot.md``)."""
    match = _pattern(name).search(_page(page).read_text())
    assert match, f"{page} has no block {name!r}"
    return match.group(2)


_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?")


def _same(shown: str, generated: str, rel: float) -> bool:
    """Whether the texts agree: word for word, numbers within ``rel`` of each other."""
    if rel == 0.0:
        return shown == generated
    shown_numbers, generated_numbers = _NUMBER.findall(shown), _NUMBER.findall(generated)
    if _NUMBER.sub("#", shown) != _NUMBER.sub("#", generated) or len(shown_numbers) != len(generated_numbers):
        return False
    return all(
        abs(float(a) - float(b)) <= rel * max(abs(float(a)), abs(float(b)))
        for a, b in zip(shown_numbers, generated_numbers, strict=True)
    )


def check_block(name: str, generated: str, *, page: str, rel: float = 0.0) -> None:
    """Assert the block ``name`` of ``page`` (a path from the repository root) is ``generated``,
    its numbers within ``rel`` where a figure varies from run to run (or write it, see the module
    doc)."""
    generated = generated.strip("\n")
    if os.environ.get("RN_GYM_WRITE_README") == "1":
        path = _page(page)
        text = path.read_text()
        assert _pattern(name).search(text), f"{page} has no block {name!r}"
        path.write_text(_pattern(name).sub(lambda m: m.group(1) + generated + m.group(3), text))
        return
    assert _same(page_block(name, page), generated, rel), (
        f"{page}: block {name!r} is stale; it should read:\n{generated}"
    )


def block_names() -> dict[str, list[str]]:
    """Every block name, with the pages (paths from the repository root) that have it."""
    found: dict[str, list[str]] = {}
    for path in pages():
        for name in re.findall(r"^<!-- begin: ([\w-]+) -->$", path.read_text(), flags=re.M):
            found.setdefault(name, []).append(path.relative_to(ROOT).as_posix())
    return found
