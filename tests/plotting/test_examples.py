"""Every gallery example runs as a script and writes its figures to $GLOVE_FIGURES_DIR.

These run in CI with the rest of the suite (about a minute in all); deselect
them with ``-m "not examples"``.
"""

from pathlib import Path

import pytest
from matplotlib.image import imread

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"

#: The figures each example must write; an example not listed must write at least one.
EXPECTED_FIGURES = {
    "plot_compare_methods.py": {"compare_methods_zero.png", "compare_methods_wedge.png"},
    "plot_isosurface.py": {"isosurface_middle_index.png", "isosurface_pinky_ring.png"},
    "plot_regression_fit.py": {"regression_fit_middle_index_abduction.png", "regression_fit_index_mpj.png"},
    "plot_visual_fidelity.py": {"visual_fidelity_hands.png"},
    "plot_grid_search.py": {"grid_search_lut_resolution.png"},
    "plot_thumb_contacts.py": {"thumb_contact_gaps.png", "thumb_contacts.png"},
}


def test_every_listed_example_is_there():
    assert set(EXPECTED_FIGURES) <= {p.name for p in EXAMPLES.glob("plot_*.py")}


@pytest.mark.examples
@pytest.mark.parametrize("script", sorted(EXAMPLES.glob("plot_*.py")), ids=lambda p: p.stem)
def test_example_writes_its_figures(script, tmp_path, monkeypatch):
    figures = tmp_path / "figures"
    monkeypatch.setenv("GLOVE_FIGURES_DIR", str(figures))
    monkeypatch.chdir(tmp_path)  # anything written relative to the working folder stays in tmp_path
    # As the gallery runs it: no __file__, so an example cannot lean on where its source lies.
    exec(compile(script.read_text(encoding="utf-8"), str(script), "exec"), {"__name__": "__main__"})
    written = {p.name for p in figures.glob("*.png")}
    assert written >= EXPECTED_FIGURES.get(script.name, set()) and written, f"{script.name} wrote {sorted(written)}"
    for name in written:
        path = figures / name
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert imread(path).std() > 0.01, f"{name} is blank"
