"""The README's generated blocks: text between ``<!-- begin: NAME -->`` and ``<!-- end: NAME -->``
that a project command (or a measuring test) produces.

A test computes the block's text from the command's own output and calls :func:`check_block`;
with ``RN_GYM_WRITE_README=1`` in the environment it rewrites the block instead of failing, so
``RN_GYM_WRITE_README=1 pytest`` refreshes the README from fresh outputs.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _pattern(name: str) -> re.Pattern[str]:
    return re.compile(rf"(<!-- begin: {re.escape(name)} -->\n)(.*?)(\n<!-- end: {re.escape(name)} -->)", re.S)


def readme_block(name: str) -> str:
    """The README's block ``name``."""
    match = _pattern(name).search(README.read_text())
    assert match, f"the README has no block {name!r}"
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


def check_block(name: str, generated: str, rel: float = 0.0) -> None:
    """Assert the README's block ``name`` is ``generated``, its numbers within ``rel`` where a
    figure varies from run to run (or write it, see the module doc)."""
    generated = generated.strip("\n")
    if os.environ.get("RN_GYM_WRITE_README") == "1":
        text = README.read_text()
        assert _pattern(name).search(text), f"the README has no block {name!r}"
        README.write_text(_pattern(name).sub(lambda m: m.group(1) + generated + m.group(3), text))
        return
    assert _same(readme_block(name), generated, rel), f"README block {name!r} is stale; it should read:\n{generated}"


def block_names() -> list[str]:
    """Every block the README has."""
    return re.findall(r"<!-- begin: ([\w-]+) -->", README.read_text())
