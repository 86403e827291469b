"""The reference pages of the docs keep up with the code they describe."""

import re
import sys
from pathlib import Path

import pytest

from glove_estimators.protocol import MOTIONS

DOCS = Path(__file__).resolve().parents[1] / "docs"


def test_every_motion_has_a_row_on_the_recordings_page():
    page = (DOCS / "recordings.rst").read_text(encoding="utf-8")
    table = page[page.index("Motions\n~~~~~~~"):page.index("Metadata in ``DataFrame.attrs``\n---")]
    # A row starts "   * - ``name``" and may list several names, comma-separated.
    documented = set(re.findall(r"``(\w+)``", "\n".join(re.findall(r"^   \* - (.*)$", table, flags=re.M))))
    assert documented - {"motion"} == set(MOTIONS), "document each motion in docs/recordings.rst, and only those"


def test_every_glove_table_the_pages_use_renders():
    pytest.importorskip("sphinx")
    sys.path.insert(0, str(DOCS / "_ext"))
    try:
        import glove_docs
    finally:
        sys.path.remove(str(DOCS / "_ext"))
    used = {name for page in DOCS.glob("*.rst")
            for name in re.findall(r"^\.\. glove-table:: (\S+)$", page.read_text(encoding="utf-8"), flags=re.M)}
    assert used and used <= set(glove_docs.GLOVE_TABLES)
    for name in used:
        header, rows = glove_docs.GLOVE_TABLES[name]()
        assert rows and all(len(row) == len(header) for row in rows), name
