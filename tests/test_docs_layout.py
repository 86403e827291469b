"""The built docs fit a 1280 px screen, checked in a real headless Chromium, and no title shows raw LaTeX.

These read the HTML that ``docs/build.sh`` writes (``docs/_build/html``, or
``GLOVE_DOCS_HTML``). A plain ``bin/test`` has not built the docs and skips
them; ``.ci/run`` builds the docs, installs Debian's ``chromium`` and runs this
file with ``GLOVE_REQUIRE_DOCS_LAYOUT=1``, which turns every skip into a failure.

One Chromium loads a harness page beside the built pages; it opens each page
in turn in a frame 1280 px wide, measures it laid out, and writes what it
found into itself, which ``--dump-dom`` hands back.
"""

import html
import json
import os
import re
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
BUILT = Path(os.environ.get("GLOVE_DOCS_HTML", ROOT / "docs" / "_build" / "html"))
REQUIRED = os.environ.get("GLOVE_REQUIRE_DOCS_LAYOUT") == "1"
#: The screen width the pages must fit.
WIDTH_PX = 1280
#: The flags this machine's headless Chromium needs (no sandbox as root, no network, a fresh profile).
CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--allow-file-access-from-files", f"--window-size={WIDTH_PX + 40},1000", "--dump-dom"]
#: What raw LaTeX looks like in text: the inline and display math delimiters Sphinx writes, or a command.
RAW_LATEX = re.compile(r"\\\(|\\\)|\\\[|\\\]|\\(frac|left|right|cdot|mathrm)\b|\$[^$\s][^$]*(?<=\S)\$")

#: Loads each page in turn into a 1280 px frame and measures it laid out; a finding names the element.
HARNESS = r"""<!DOCTYPE html>
<html><body>
<iframe id="page" style="width: %(width)dpx; height: 900px; border: 0"></iframe>
<pre id="layout-report">pending</pre>
<script>
const pages = %(pages)s;
const results = {};
let current = 0;
function measure(win, doc) {
  const found = [];
  const body = doc.querySelector("div.body") || doc.body;
  const edge = body.getBoundingClientRect().right + 1;
  const name = (el) => el.tagName.toLowerCase() + (el.className ? "." + String(el.className).split(" ")[0] : "")
      + ": " + (el.textContent || "").trim().slice(0, 60).replace(/\s+/g, " ");
  if (doc.documentElement.scrollWidth > win.innerWidth + 1)
    found.push("page wider than the screen: " + doc.documentElement.scrollWidth + " px");
  for (const table of body.querySelectorAll("table")) {
    if (table.closest("div.highlight")) continue;
    if (table.getBoundingClientRect().right > edge || table.scrollWidth > table.clientWidth + 1)
      found.push("table runs past its column (right " + Math.round(table.getBoundingClientRect().right) + " px, "
          + "text edge " + Math.round(edge) + ", scroll " + table.scrollWidth + " of " + table.clientWidth + "): "
          + name(table));
  }
  for (const pre of body.querySelectorAll("pre")) {
    const style = win.getComputedStyle(pre);
    if (pre.getBoundingClientRect().right > edge) found.push("code block past the edge: " + name(pre));
    if (pre.scrollWidth > pre.clientWidth + 1 && style.overflowX !== "auto" && style.overflowX !== "scroll")
      found.push("code block clipped: " + name(pre));
  }
  for (const entry of body.querySelectorAll("table.autosummary td, dl.py > dt, dl.field-list > dt")) {
    if (entry.scrollWidth > entry.clientWidth + 1 && win.getComputedStyle(entry).overflowX === "hidden")
      found.push("API entry cut: " + name(entry));
    if (entry.getBoundingClientRect().right > edge) found.push("API entry past the edge: " + name(entry));
  }
  const logo = doc.querySelector("div.sphinxsidebar h1.logo a") || doc.querySelector("div.sphinxsidebar h1.logo");
  if (logo) {
    const range = doc.createRange();
    range.selectNodeContents(logo);
    const lines = new Set(Array.from(range.getClientRects()).map((r) => Math.round(r.top)));
    if (lines.size > 1) found.push("sidebar title wraps onto " + lines.size + " lines");
  }
  return found;
}
const frame = document.getElementById("page");
frame.onload = () => {
  results[pages[current]] = measure(frame.contentWindow, frame.contentDocument);
  current += 1;
  if (current < pages.length) frame.src = pages[current];
  else document.getElementById("layout-report").textContent = JSON.stringify(results);
};
frame.src = pages[0];
</script>
</body></html>
"""


def _pages():
    if not BUILT.is_dir():
        return []
    skip = {"genindex.html", "search.html", "py-modindex.html"}
    return sorted(p.relative_to(BUILT).as_posix() for p in BUILT.rglob("*.html")
                  if p.name not in skip and not p.relative_to(BUILT).parts[0].startswith("_"))


PAGES = _pages()


def _need(condition, why):
    if not condition:
        if REQUIRED:
            pytest.fail(f"GLOVE_REQUIRE_DOCS_LAYOUT=1 but {why}")
        pytest.skip(why)


def _chromium():
    found = shutil.which("chromium") or shutil.which("chromium-browser")
    _need(found, "no chromium on the path (apt-get install chromium)")
    return found


@pytest.fixture(scope="module")
def measured():
    """{page: [findings]} for every built page, measured in one Chromium at 1280 px."""
    _need(PAGES, f"the docs are not built ({BUILT}; run docs/build.sh)")
    chromium = _chromium()
    with tempfile.TemporaryDirectory() as scratch:
        harness = BUILT / f".layout-check-{os.getpid()}.html"  # beside the pages, so their links resolve
        harness.write_text(HARNESS % {"width": WIDTH_PX, "pages": json.dumps(PAGES)}, encoding="utf-8")
        try:
            # The virtual-time budget lets the frame walk through every page before the DOM is dumped.
            done = subprocess.run([chromium, *CHROMIUM_FLAGS, f"--user-data-dir={Path(scratch) / 'profile'}",
                                   "--virtual-time-budget=600000", harness.as_uri()],
                                  capture_output=True, text=True, timeout=1200)
        finally:
            harness.unlink()
    report = re.search(r'<pre id="layout-report">(.*?)</pre>', done.stdout, flags=re.S)
    assert report and report.group(1) != "pending", \
        f"Chromium measured no page (status {done.returncode}): {done.stderr[-1500:]}"
    return json.loads(html.unescape(report.group(1)))


def test_the_check_covers_the_pages_a_reader_reads():
    _need(PAGES, f"the docs are not built ({BUILT}; run docs/build.sh)")
    for page in ("index.html", "user_guide.html", "method.html", "cli.html"):
        assert page in PAGES
    assert any(page.startswith("generated/") for page in PAGES) or any("api" in page for page in PAGES)


@pytest.mark.slow  # 35 to 48 s: Chromium walks every built page (the module's other checks stay quick)
def test_every_page_fits_a_1280_px_screen(measured):
    problems = {page: found for page, found in measured.items() if found}
    assert not problems, json.dumps(problems, indent=1)


def test_no_title_or_contents_entry_shows_raw_latex():
    """Read from the HTML itself: a browser shows a title, a heading or a contents entry as it is written."""
    _need(PAGES, f"the docs are not built ({BUILT}; run docs/build.sh)")
    raw = []
    for page in PAGES:
        text = (BUILT / page).read_text(encoding="utf-8")
        titles = re.findall(r"<title>(.*?)</title>", text, flags=re.S)
        titles += re.findall(r"<h[1-6][^>]*>(.*?)</h[1-6]>", text, flags=re.S)
        titles += re.findall(r'<li class="toctree-l\d[^"]*"><a [^>]*>(.*?)</a>', text, flags=re.S)
        for title in titles:
            words = html.unescape(re.sub(r"<[^>]+>", "", title))
            if RAW_LATEX.search(words):
                raw.append(f"{page}: {words.strip()}")
    assert not raw, "\n".join(raw)


def test_the_latex_check_catches_what_the_issue_saw():
    assert RAW_LATEX.search(r"Fitting \(S_0\) in four steps")
    assert not RAW_LATEX.search("Fitting S₀ in four steps") and not RAW_LATEX.search("costs $5 and 10 $")


def test_the_index_page_names_every_glove():
    _need(PAGES, f"the docs are not built ({BUILT}; run docs/build.sh)")
    from glove_estimators.hand import LAYOUTS

    text = " ".join(re.sub(r"<[^>]+>", " ", (BUILT / "index.html").read_text(encoding="utf-8")).split())
    for model in {layout.model.split(",")[0] for layout in LAYOUTS.values()}:  # "CyberGlove III", ...
        assert model in text, model
