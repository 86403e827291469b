"""glove-calibrate demo, run for real over the pseudo-terminal: our protocol beside the paper's, its tables, its
files, its figures (each from the fits behind the tables) and a short log."""

import contextlib
import io
import re
from unittest import mock

import numpy as np
import pandas as pd
import pytest

from glove_estimators import load, plotting
from glove_estimators.cli import main
from glove_estimators.cli._demo import LEARNED_WEDGE_DEG, WEDGE_ANGLES, run_demo, summary_table
from glove_estimators.evaluation import pooled_mean_gap


@pytest.fixture(scope="module")
def demo_run(tmp_path_factory):
    """The demo run once through the CLI, in this process: its exit status, output, files and the figures drawn."""
    out = tmp_path_factory.mktemp("demo")
    drawn, save = {}, plotting.save_figure

    def keep(fig, path, dpi=100):
        drawn[path.name] = fig
        return save(fig, path, dpi)

    stdout, stderr = io.StringIO(), io.StringIO()
    with mock.patch.object(plotting, "save_figure", keep), contextlib.redirect_stdout(stdout), \
            contextlib.redirect_stderr(stderr):
        status = main(["demo", "-o", str(out), "--repetitions", "2", "--seed", "1"])
    return {"out": out, "status": status, "stdout": stdout.getvalue(), "stderr": stderr.getvalue(), "figures": drawn}


@pytest.fixture(scope="module")
def summary(demo_run):
    return summary_table(pd.read_csv(demo_run["out"] / "comparison.csv"), LEARNED_WEDGE_DEG)


def test_demo_prints_the_tables_and_writes_its_files(demo_run):
    out, text = demo_run["out"], demo_run["stdout"]
    assert demo_run["status"] == 0, demo_run["stderr"]
    assert "Cross-coupling" in text and "paper_tv_%" in text
    for name in ("calibration.skops", "session.csv", "session.json", "comparison.csv", "contact_gaps.csv",
                 "figures/thumb_contacts.png", "figures/contact_gaps.png"):
        assert (out / name).is_file(), name
        assert str(out / name) in text or name.startswith("session.json")
    table = pd.read_csv(out / "comparison.csv")
    assert set(table["method"]) == {"linear", "regression", "regression_motion", "paper_isosurface", "isosurface",
                                    "thumb"}
    zero = table[table["motion"].str.startswith("zero")].groupby("method")["rmse"].mean()
    assert zero["isosurface"] < zero["regression"] < zero["linear"]
    # The contact gaps before (the two-point thumb) and after the thumb calibration, printed and saved.
    assert "Contact gap on held-out repetitions" in text
    gaps = pd.read_csv(out / "contact_gaps.csv")
    per_method = gaps.groupby("method")[["mean_gap_mm", "n"]].apply(pooled_mean_gap)
    assert per_method["thumb"] < per_method["isosurface"] / 2
    _, info = load(out / "calibration.skops", return_metadata=True)
    assert info["method"] == "thumb" and info["protocol"] == "ours" and info["learned_wedge_deg"] == LEARNED_WEDGE_DEG


def test_the_table_shows_our_protocol_at_every_wedge_angle_beside_the_paper_and_fair_baselines(demo_run, summary):
    text = demo_run["stdout"]
    for kind in ("zero", "wedge 12.5 (unlearned)", "wedge 25 (learned)", "wedge 30 (unlearned)"):
        assert kind in text
    assert sorted(WEDGE_ANGLES) == [12.5, 25.0, 30.0]
    assert "at its fairest" in text and "paper_isosurface" in text and "regression weighting" in text
    wedges = summary[summary.index.get_level_values("kind").str.startswith("wedge")]
    # Ours (two-surface gain) beats the paper's single gain on every wedge row, learned or not.
    assert (wedges[("rmse", "isosurface")] < wedges[("rmse", "paper_isosurface")]).all()
    # The regression row keeps the better of its two weightings.
    table = pd.read_csv(demo_run["out"] / "comparison.csv")
    both = summary_table(table[table["method"] != "regression_motion"], LEARNED_WEDGE_DEG)
    assert (summary[("rmse", "regression")] <= both[("rmse", "regression")]).all()
    assert set(summary[("regression weighting", "")]) <= {"sample", "motion"}


def _legend_rmse(fig):
    """``{method: [rmse, ...]}`` from a traces figure's legend: one number, or one per wedge angle."""
    found = {}
    for text in fig.legends[0].get_texts():
        match = re.fullmatch(r"(.+) \(RMSE ([\d. /]+) deg(?: at .*)?\)", text.get_text())
        if match:
            found[match.group(1)] = [float(v) for v in match.group(2).split(" / ")]
    return found


def test_the_trace_legends_are_the_table_numbers(demo_run, summary):
    rows = summary.xs("ring_pinky", level="pair")
    zero = _legend_rmse(demo_run["figures"]["traces_zero_ring_pinky.png"])
    wedge = _legend_rmse(demo_run["figures"]["traces_wedge_ring_pinky.png"])
    kinds = [k for k in rows.index if k.startswith("wedge")]
    assert len(kinds) == 3
    for label, numbers in zero.items():
        method = label.split(" ")[0]
        assert numbers == [rows.loc["zero", ("rmse", method)]], label
        assert wedge[label if label in wedge else next(k for k in wedge if k.startswith(method))] == \
            [rows.loc[k, ("rmse", method)] for k in kinds], label
    assert set(l.split(" ")[0] for l in zero) == {"linear", "regression", "paper_isosurface", "isosurface"}


def test_the_figures_say_what_they_show(demo_run):
    figures = demo_run["figures"]
    wedge = figures["traces_wedge_ring_pinky.png"]
    assert len(wedge.axes) == 9
    titles = [ax.get_title() for ax in wedge.axes]
    for angle in ("12.5", "25", "30"):
        assert sum(title.endswith(f"at {angle} deg") for title in titles) == 3
    assert all(ax.get_xlabel() == "glove time (s)" for ax in wedge.axes)
    assert "pinky_ring_abduction" in wedge._suptitle.get_text()
    assert wedge.axes[0].get_ylabel() == "pinky_ring_abduction (deg)"
    iso = figures["isosurface_ring_middle.png"].axes[0]
    assert iso.get_xlabel() == "s_left: middle_mpj (counts)" and iso.get_zlabel().endswith("(counts)")
    assert "S_w" in figures["isosurface_ring_middle.png"].axes[3].get_title()
    for ax in figures["thumb_contacts.png"].axes:
        assert "50 mm" in [t.get_text() for t in ax.texts]
    assert figures["regression_middle_index.png"].axes[0].get_xlabel() == "middle_index_abduction reading (counts)"


def test_the_log_is_a_few_lines_per_stage_and_warns_of_nothing(demo_run):
    lines = demo_run["stderr"].splitlines()
    for stage in ("recording the protocol", "cross-validating", "drawing the figures"):
        shown = [line for line in lines if line.startswith(stage)]
        assert 2 <= len(shown) <= 5, shown
    assert any("left)" in line for line in lines)  # the time left, once the pace is known
    assert len(lines) < 30, lines
    assert not [line for line in lines if "warning" in line], lines


def test_the_paper_protocol_alone(simulated_session, tmp_path, capsys):
    sessions = {}

    def simulated(layout, seed, n_repetitions, wedge_angles):
        X, y = simulated_session(layout, seed=seed, n_repetitions=n_repetitions, wedge_angles=wedge_angles)
        sessions["angles"] = wedge_angles
        return X, y.drop(columns=[c for c in y.columns if c.startswith("true_")])

    run_demo(tmp_path, seed=2, n_repetitions=2, protocol="paper", record=simulated)
    assert sessions["angles"] == (25.0,)
    text = capsys.readouterr().out
    assert "the paper's protocol" in text and "wedge 25 (unlearned)" in text and "(learned)" not in text
    table = pd.read_csv(tmp_path / "comparison.csv")
    assert set(table["method"]) == {"linear", "regression", "isosurface", "thumb"}
    assert np.isclose(table.loc[table["motion"].str.startswith("wedge"), "angle"], 25.0).all()
    _, info = load(tmp_path / "calibration.skops", return_metadata=True)
    assert info["protocol"] == "paper" and "learned_wedge_deg" not in info


def _table(rows):
    columns = ["method", "pair", "motion", "angle", "rmse", "max_error", "std", "n"]
    return pd.DataFrame([dict(zip(columns, row)) for row in rows])


def test_the_summary_keeps_the_better_regression_weighting_row_by_row_and_names_the_wedges():
    rows = []
    for method, zero, wedge in (("linear", 9.0, 4.0), ("regression", 8.0, 5.0), ("regression_motion", 6.0, 7.0),
                                ("paper_isosurface", 0.5, 3.0), ("isosurface", 0.6, 0.7), ("thumb", 0.6, 0.7)):
        for motion in ("zero_left", "zero_both"):
            rows.append((method, "ring_pinky", motion, 0.0, zero, 2 * zero, zero, 100))
        for angle in (12.5, 25.0):
            rows.append((method, "ring_pinky", "wedge_both", angle, wedge, 2 * wedge, wedge, 50))
    summary = summary_table(_table(rows), learned_wedge_deg=25.0)
    assert list(summary.index.get_level_values("kind")) == ["zero", "wedge 12.5 (unlearned)", "wedge 25 (learned)"]
    assert list(summary["rmse"].columns) == ["linear", "regression", "paper_isosurface", "isosurface"]
    assert summary[("rmse", "regression")].tolist() == [6.0, 5.0, 5.0]
    assert summary[("max_error", "regression")].tolist() == [12.0, 10.0, 10.0]  # the kept weighting's own
    assert summary[("regression weighting", "")].tolist() == ["motion", "sample", "sample"]
    paper = summary_table(_table([r for r in rows if r[0] in ("linear", "isosurface")]))
    assert list(paper.index.get_level_values("kind")) == ["zero", "wedge 12.5 (unlearned)", "wedge 25 (unlearned)"]
    assert ("regression weighting", "") not in paper.columns
