"""No file that ships or documents the package names the internal design brief.

The brief is not in the wheel, the sdist or the docs, so a pointer to it sends
a user nowhere; the contracts it held are on the docs pages "Recordings and
labels" and "Serial protocols".
"""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# Spelled in two parts so that this file does not name it either.
BRIEF = re.compile(re.escape("DESIGN" + ".md").encode(), re.IGNORECASE)
#: What is checked: the package, its docs, examples, tests and the files beside them.
CHECKED = ("glove_estimators", "docs", "examples", "tests", "benchmarks", "bin", "README.md", "BENCHMARKS.md",
           "pyproject.toml")
# Generated or installed trees, not sources.
SKIPPED_DIRS = {"__pycache__", "_build", "auto_examples", "gen_modules", ".pytest_cache"}


def _files():
    for name in CHECKED:
        path = ROOT / name
        if path.is_file():
            yield path
        elif path.is_dir():
            for found in sorted(path.rglob("*")):
                parts = set(found.relative_to(ROOT).parts)
                if found.is_file() and not parts & SKIPPED_DIRS:
                    yield found


def test_the_checked_files_are_there():
    found = {path.relative_to(ROOT).parts[0] for path in _files()}
    assert {"glove_estimators", "docs", "examples", "tests", "README.md"} <= found


def mention_lines(data: bytes) -> list[int]:
    """The 1-based lines of ``data`` that name the brief."""
    return [data.count(b"\n", 0, match.start()) + 1 for match in BRIEF.finditer(data)]


def test_no_file_names_the_internal_brief():
    hits = [f"{path.relative_to(ROOT)}:{line}" for path in _files() for line in mention_lines(path.read_bytes())]
    assert not hits, ("these lines name the internal design brief, which users do not have; point to the docs "
                      "page ('Recordings and labels', 'Serial protocols') or to the function that documents the "
                      "rule instead: " + ", ".join(hits))


def test_a_mention_is_found_in_any_case():
    planted = b'"""Docstring."""\n\n# see ' + ("design" + ".MD").encode() + b" section 3\n"
    assert mention_lines(planted) == [3]
    assert mention_lines(planted.replace(b".MD", b"_notes")) == []
