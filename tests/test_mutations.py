"""The mutation run's breaks still name what they break: each applies in a fresh interpreter."""

from __future__ import annotations

import subprocess
import sys

from tests.mutations import MUTATIONS, ROOT, run_suite


def test_every_break_applies_to_the_code_as_it_stands() -> None:
    """A break whose target moved would make pytest fail to start, which the run must not count as caught."""
    script = "import tests.mutations as m\nfor name, apply in m.MUTATIONS.items():\n    apply()\n    print(name)\n"
    result = subprocess.run([sys.executable, "-c", script], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == list(MUTATIONS)


def test_a_suite_that_cannot_start_is_an_error_not_a_catch() -> None:
    outcome, _, detail = run_suite("null_space_moves_nothing", ["--no-such-pytest-option"])
    assert outcome == "ERROR"
    assert detail.startswith("pytest exit 4")  # pytest's own usage error
