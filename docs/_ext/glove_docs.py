"""Sphinx helpers of the glove_estimators docs.

- :func:`figure_scraper`: sphinx-gallery scraper for the pyplot-free figures
  that :mod:`glove_estimators.plotting` returns;
- ``include-if-exists``: a ``literalinclude`` that leaves a note when the
  file (written by another tool, such as the benchmarks) is not there yet;
- re-exported constants keep the ``#:`` comment of the module defining them;
- the few labels of sklearn's own docs that the docstrings our estimators
  inherit from sklearn point to are turned into plain text, by name;
- a warning when a public subpackage is missing from the API page;
- ``protocol-table``: the user guide's table of the calibration protocol,
  generated from :data:`glove_estimators.protocol.PROTOCOL`.
"""

from __future__ import annotations

import importlib
import pkgutil
import re
import sys
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive
from sphinx.directives.code import LiteralInclude
from sphinx.pycode import ModuleAnalyzer
from sphinx.util import logging

logger = logging.getLogger(__name__)

#: Labels of sklearn's own documentation that the docstrings our estimators inherit
#: (set_output, get_metadata_routing, ...) point to, which cannot resolve here, and
#: the words that stand in for a reference that has no title of its own.
SKLEARN_LABELS = {
    "sphx_glr_auto_examples_miscellaneous_plot_set_output.py": "sklearn's set_output example",
    "df_output_transform": "sklearn's user guide",
    "metadata_routing": "sklearn's user guide",
}

_scraped: dict[str, list] = {}


def figure_scraper(block, block_vars, gallery_conf):
    """Save every new :class:`matplotlib.figure.Figure` an example's code block bound to a global name.

    sphinx-gallery's own scraper sees only pyplot's figures; ours are made
    without pyplot (thread-safe), so they are found among the example's
    globals instead, in the order they were first bound.
    """
    from matplotlib.figure import Figure
    from sphinx_gallery.scrapers import figure_rst

    seen = _scraped.setdefault(block_vars["src_file"], [])
    new = [value for value in block_vars["example_globals"].values()
           if isinstance(value, Figure) and not any(value is old for old in seen)]
    rst = []
    for fig, path in zip(new, block_vars["image_path_iterator"]):
        fig.savefig(path, dpi=100)
        seen.append(fig)
        rst.append(figure_rst([path], gallery_conf["src_dir"], _alt_text(fig)))
    return "".join(rst)


def _alt_text(fig):
    """The figure's title, else its panels' titles, as the image's alternative text."""
    title = fig._suptitle.get_text() if fig._suptitle is not None else ""
    return title or ", ".join(t for t in (ax.get_title() for ax in fig.axes) if t)


class IncludeIfExists(LiteralInclude):
    """``literalinclude`` of a file that may not exist yet; then a short note stands in its place."""

    def run(self):
        _, path = self.env.relfn2path(self.arguments[0])
        if not Path(path).is_file():
            note = nodes.paragraph(text=f"{self.arguments[0]} has not been written yet in this checkout.")
            return [nodes.note("", note)]
        return super().run()


def _defining_comment(obj, name):
    """The ``#:`` comment above ``name = ...`` in the glove_estimators module that defines ``obj``."""
    for module_name, module in list(sys.modules.items()):
        if not module_name.startswith("glove_estimators") or getattr(module, name, None) is not obj:
            continue
        try:
            comments = ModuleAnalyzer.for_module(module_name).find_attr_docs()
        except Exception:  # a compiled or source-less module has no comments to offer
            continue
        if ("", name) in comments:
            return list(comments[("", name)])
    return None


def _document_constants(app, what, name, obj, options, lines):
    """A module constant shows the ``#:`` comment where it is defined, not its type's docstring (``dict``'s).

    autodoc looks for the comment in the package that re-exports the
    constant, where there is none.
    """
    if what != "data" or not name.startswith("glove_estimators."):
        return
    lines[:] = _defining_comment(obj, name.rsplit(".", 1)[1]) or []


_SKLEARN_REF = re.compile(r":ref:`(?:([^`<]*?)\s*<({0})>|({0}))`".format("|".join(map(re.escape, SKLEARN_LABELS))))


def _unlink_sklearn_labels(app, what, name, obj, options, lines):
    """Turn ``:ref:`` roles to sklearn's own labels into their plain text, and leave every other role alone."""
    for k, line in enumerate(lines):
        lines[k] = _SKLEARN_REF.sub(lambda m: m.group(1) or SKLEARN_LABELS[m.group(3)], line)


def listed_packages(api_page):
    """The packages the API page's autosummary lists, in its order."""
    text = Path(api_page).read_text(encoding="utf-8")
    return re.findall(r"^\s+(glove_estimators(?:\.\w+)*)\s*$", text, flags=re.M)


def api_ownership(packages):
    """Which package's page documents each public object, so that none is described twice.

    The top level documents its whole ``__all__``. An object a subpackage
    shares with another is documented by the deepest one (``io.protocols``
    rather than ``io``, which re-exports it); the other pages link to it.

    Returns
    -------
    owned : dict
        ``{package: [names it documents]}``.
    elsewhere : dict
        ``{package: [(name, full name where it is documented)]}``.
    """
    modules = {name: importlib.import_module(name) for name in packages}
    home = {}
    order = sorted(packages, key=lambda p: (p != "glove_estimators", -p.count(".")))
    for package in order:
        for name in getattr(modules[package], "__all__", []):
            if name == "__version__":
                continue
            home.setdefault(id(getattr(modules[package], name)), f"{package}.{name}")
    owned, elsewhere = {}, {}
    for package in packages:
        module = modules[package]
        names = [n for n in getattr(module, "__all__", []) if n != "__version__"]
        owned[package] = [n for n in names if home[id(getattr(module, n))] == f"{package}.{n}"]
        elsewhere[package] = [(n, home[id(getattr(module, n))]) for n in names if n not in owned[package]]
    return owned, elsewhere


def _check_api_page_lists_every_subpackage(app):
    import glove_estimators

    listed = set(listed_packages(Path(app.srcdir, "api.rst")))
    for info in pkgutil.walk_packages(glove_estimators.__path__, "glove_estimators."):
        parts = info.name.split(".")
        if not info.ispkg or any(p.startswith("_") for p in parts):
            continue
        importlib.import_module(info.name)
        if info.name not in listed:
            logger.warning(f"api.rst does not list the public package {info.name}; add it to the autosummary there",
                           type="glove_docs", subtype="api")


class CliHelp(Directive):
    """``.. cli-help::`` renders ``glove-calibrate --help`` and every command's help, so the page cannot go stale."""

    def run(self):
        import argparse

        from glove_estimators.cli import build_parser

        parser = build_parser()
        sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
        nodes_out = [nodes.literal_block(text=parser.format_help())]
        for name, command in sub.choices.items():
            section = nodes.section(ids=[f"cli-{name}"])
            section += nodes.title(text=f"glove-calibrate {name}")
            section += nodes.literal_block(text=command.format_help())
            nodes_out.append(section)
        return nodes_out


class ProtocolTable(Directive):
    """``.. protocol-table::`` renders :func:`glove_estimators.protocol.describe_protocol` as a list-table."""

    def run(self):
        from docutils.statemachine import StringList

        from glove_estimators.protocol import describe_protocol

        header = ("``motion``", "what the user is told", "which joints move", "nominal angles (degrees)",
                  "what it is for")
        lines = [".. list-table::", "   :header-rows: 1", "   :widths: 14 30 20 16 20", ""]
        for row in (header, *describe_protocol()):
            lines += [f"   * - {row[0]}"] + [f"     - {cell}" for cell in row[1:]]
        container = nodes.container()
        self.state.nested_parse(StringList(lines, source="protocol-table"), self.content_offset, container)
        return container.children


def setup(app):
    app.add_directive("cli-help", CliHelp)
    app.add_directive("protocol-table", ProtocolTable)
    app.add_directive("include-if-exists", IncludeIfExists)
    app.connect("autodoc-process-docstring", _document_constants)
    app.connect("autodoc-process-docstring", _unlink_sklearn_labels)
    app.connect("builder-inited", _check_api_page_lists_every_subpackage)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
