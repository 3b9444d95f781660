"""Output files written whole or not at all: a reader, or a command run again after a crash or a
Ctrl-C, finds the old file or none, never part of one."""

from __future__ import annotations

import contextlib
import csv
import io
import json
import os
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any


@contextlib.contextmanager
def whole_file(path: Path) -> Iterator[Path]:
    """A path beside ``path`` (of the same type, for writers that go by it) to write its content
    to: it becomes ``path`` by a rename when the block ends, and is removed if the block raises
    (a Ctrl-C included). ``path``'s folder is made if missing."""
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f"{path.stem}.partial{path.suffix}")
    try:
        yield partial
        os.replace(partial, path)
    finally:
        partial.unlink(missing_ok=True)


def write_text_whole(path: Path, text: str) -> None:
    """``path.write_text(text)``, whole or not at all."""
    with whole_file(path) as partial:
        partial.write_text(text)


def write_csv_whole(path: Path, rows: Sequence[Sequence[Any]]) -> None:
    """``rows``, the header first, as a CSV file, whole or not at all."""
    text = io.StringIO(newline="")
    csv.writer(text).writerows(rows)
    write_text_whole(path, text.getvalue())


def write_json_whole(path: Path, data: Any) -> None:
    """``data`` as indented JSON, whole or not at all."""
    write_text_whole(path, json.dumps(data, indent=2))


def write_report(stem: Path, rows: Any, table: str) -> tuple[Path, Path]:
    """A study's ``rows`` as ``<stem>.json`` and their markdown ``table`` as ``<stem>.md``, each
    whole or not at all; returns the two paths."""
    json_path, table_path = stem.with_name(f"{stem.name}.json"), stem.with_name(f"{stem.name}.md")
    write_json_whole(json_path, rows)
    write_text_whole(table_path, table + "\n")
    return json_path, table_path
