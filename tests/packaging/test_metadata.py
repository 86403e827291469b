"""The project metadata and the README's Install section tell the same story."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
README = (ROOT / "README.md").read_text()
# Extras for developers, and the empty alias kept for old install lines.
NOT_FOR_USERS = {"test", "docs", "deploy"}


def _install_section() -> str:
    return re.search(r"^## Install\n(.*?)^## ", README, re.S | re.M).group(1)


def test_the_install_section_names_every_user_extra_and_what_it_brings():
    section = _install_section()
    assert "pip install glove_estimators\n" in section
    extras = PROJECT["optional-dependencies"]
    for extra in set(extras) - NOT_FOR_USERS:
        row = re.search(rf"^\| `{extra}` +\|(.*)$", section, re.M)
        assert row, f"the README's Install table lacks the {extra!r} extra"
        for requirement in extras[extra]:
            assert re.match(r"[A-Za-z0-9_-]+", requirement).group(0) in row.group(1)


def test_deployment_needs_no_extra_and_old_install_lines_still_work():
    assert any(r.startswith("skops") for r in PROJECT["dependencies"])
    assert PROJECT["optional-dependencies"]["deploy"] == []


def test_the_licence_is_one_spdx_expression_with_its_file():
    assert PROJECT["license"] == "BSD-3-Clause"
    assert PROJECT["license-files"] == ["LICENSE"]
    assert (ROOT / "LICENSE").read_text().startswith("BSD 3-Clause License")
    assert not [c for c in PROJECT["classifiers"] if c.startswith("License ::")]
    assert (ROOT / "glove_estimators" / "py.typed").is_file()
