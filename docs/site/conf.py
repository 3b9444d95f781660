"""Sphinx configuration of rn-gym's docs site: furo, pages in MyST Markdown, built by ``.ci/docs``.

The env pages and the CLI reference are generated at build time (``_ext/rn_gym_docs.py``) from
the env classes' docstrings and the command's parsers, so they cannot drift from the code.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent / "_ext"))

from rn_gym import __version__

project = "rn-gym"
author = "the rn-gym authors"
copyright = author
release = version = __version__

extensions = ["myst_parser", "rn_gym_docs"]
source_suffix = {".md": "markdown"}
exclude_patterns = ["_build"]
root_doc = "index"

html_theme = "furo"
html_title = f"rn-gym {__version__}"
html_static_path: list[str] = []
smartquotes = False  # --flags and 'quotes' stay as typed

# Headings become link targets (`page.md#a-heading`), checked at build like every internal link.
myst_heading_anchors = 3
