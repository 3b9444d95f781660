"""The README and the docs pages: the README's limits and first screen, every Python snippet runs,
every image and local link is there, and the pages the code generates have what they need.

The docs build itself (``.ci/docs``, warnings as errors) checks the pages' links again, with
their headings and labels; these tests need no docs extra.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import rn_gym
from rn_gym.cli import DEPRECATED_COMMANDS, build_parser
from tests.readme_blocks import DOCS, README, ROOT, pages

README_MAX_LINES = 250
QUICK_START_BY_LINE = 40  # the README's first Python snippet starts on its first screen

_FENCE = re.compile(r"^```python\n(.*?)^```$", re.S | re.M)
_IMAGE = re.compile(r"!\[[^\]]*\]\(([^)\s]+)\)")
_LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)")


def python_snippets() -> list[tuple[str, int, str]]:
    """Each Python block of the README and the pages: (file, line, code)."""
    snippets = []
    for path in pages():
        text = path.read_text()
        for match in _FENCE.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            snippets.append((path.relative_to(ROOT).as_posix(), line, match.group(1)))
    return snippets


def test_the_readme_stays_short() -> None:
    assert len(README.read_text().splitlines()) <= README_MAX_LINES


def test_the_readme_quick_start_is_on_its_first_screen() -> None:
    first = next(line for path, line, _ in python_snippets() if path == "README.md")
    assert first <= QUICK_START_BY_LINE


@pytest.mark.parametrize(("path", "line", "code"), python_snippets(), ids=lambda v: str(v)[:30])
def test_every_python_snippet_runs(path: str, line: int, code: str) -> None:
    exec(compile(code, f"{path}:{line}", "exec"), {"__name__": "__snippet__"})


def targets(pattern: re.Pattern[str]) -> list[tuple[Path, str]]:
    """Each local target of ``pattern`` in the README and the pages: (the file, the target)."""
    found = []
    for path in pages():
        text = re.sub(r"^```.*?^```$", "", path.read_text(), flags=re.S | re.M)  # code is not a link
        text = re.sub(r"`[^`\n]*`", "", text)
        found += [(path, t) for t in pattern.findall(text) if not re.match(r"[a-z]+:", t) and not t.startswith("#")]
    return found


def test_every_image_is_there() -> None:
    missing = [f"{p.relative_to(ROOT)}: {t}" for p, t in targets(_IMAGE) if not (p.parent / t).is_file()]
    assert not missing, missing


def test_every_local_link_is_there() -> None:
    missing = [f"{p.relative_to(ROOT)}: {t}" for p, t in targets(_LINK) if not (p.parent / t.split("#")[0]).exists()]
    assert not missing, missing


def test_the_readme_has_one_line_per_command() -> None:
    parser = build_parser()
    commands = next(a for a in parser._actions if a.dest == "command").choices
    shown = re.findall(r"^\| `rn-gym ([\w-]+)` \|", README.read_text(), flags=re.M)
    assert shown == [name for name in commands if name not in DEPRECATED_COMMANDS]  # old names listed nowhere


@pytest.mark.parametrize("env_id", rn_gym.ENV_IDS)
def test_every_env_has_its_docstring_page(env_id: str) -> None:
    page = DOCS / "envs" / f"{env_id.split('/')[1].split('-')[0].lower()}.md"
    assert f"```{{env-docstring}} {env_id}\n```" in page.read_text()
