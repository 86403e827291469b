"""The thumb figures: contacts in the virtual hand per calibration, and the contact gap per finger as bars."""

import re

import numpy as np
import pandas as pd
import pytest
from matplotlib.image import imread

from glove_estimators import HandModel, comparison_pipelines
from glove_estimators.evaluation import RepetitionSplit, calibrated_frame, compare, contact_gaps
from glove_estimators.hand import FINGERS
from glove_estimators.plotting import plot_contact_gaps, plot_thumb_contacts, save_figure

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def session(simulated_session):
    # Physics v2 records no pinch steps: the refusal and "no frames" cases below need a session without them.
    X, y = simulated_session(seed=2, n_repetitions=2, physics="v2")
    pipelines = {name: pipe for name, pipe in comparison_pipelines().items() if name in ("linear", "regression")}
    train, test = next(RepetitionSplit(2).split(X, y))
    fitted = {name: pipe.fit(X.iloc[train], y.iloc[train]) for name, pipe in pipelines.items()}
    y_test = y.iloc[test]
    angles = {name: calibrated_frame(pipe, X.iloc[test]) for name, pipe in fitted.items()}
    truth = y_test[[c for c in y_test.columns if c.startswith("true_")]].rename(columns=lambda c: c[5:])
    _, gaps = compare(pipelines, X, y, cv=RepetitionSplit(2), return_contact_gaps=True)
    return y_test, {"true pose": truth, **angles}, gaps


def assert_real_png(fig, path, dpi=40):
    save_figure(fig, path, dpi=dpi)
    assert path.read_bytes()[:8] == PNG_MAGIC
    image = imread(path)
    width, height = fig.get_size_inches()
    assert image.shape[:2] == (round(height * dpi), round(width * dpi))
    pixels = image[..., :3].reshape(-1, 3)
    assert len(np.unique(pixels.round(2), axis=0)) > 20, "the image holds almost nothing"


def drawn_tips(ax):
    """Fingertips as drawn: the last point of each chain line (thumb first), after the palm outline."""
    chains = ax.get_lines()[1:6]
    return np.array([np.asarray(line.get_data_3d())[:, -1] for line in chains])


def caption_gap(ax):
    finger, gap = re.fullmatch(r"thumb-(\w+) gap ([\d.]+) mm", ax.texts[0].get_text()).groups()
    return finger, float(gap)


def test_thumb_contacts_draw_one_hand_per_finger_and_calibration_with_the_drawn_gap(session, tmp_path):
    y, angles, _ = session
    fig = plot_thumb_contacts(angles, y)
    assert_real_png(fig, tmp_path / "thumb_contacts.png")
    assert len(fig.axes) == len(FINGERS) * len(angles)
    assert [ax.get_title() for ax in fig.axes[:len(angles)]] == list(angles)
    for k, ax in enumerate(fig.axes):
        finger, gap = caption_gap(ax)
        assert finger == FINGERS[k // len(angles)]
        tips = drawn_tips(ax)
        assert gap == pytest.approx(np.linalg.norm(tips[0] - tips[1 + FINGERS.index(finger)]), abs=0.051)
    # The true pose closes contacts better than the two-point thumb leaves them (the simulator's truths touch).
    true_gaps = [caption_gap(ax)[1] for ax in fig.axes[0::len(angles)]]
    linear_gaps = [caption_gap(ax)[1] for ax in fig.axes[1::len(angles)]]
    assert np.mean(true_gaps) < np.mean(linear_gaps)


def test_the_drawn_frame_is_the_middle_contact_frame_of_the_finger(session):
    y, angles, _ = session
    linear = {"linear": angles["linear"]}
    fig = plot_thumb_contacts(linear, y, fingers=("ring",))
    rows = np.flatnonzero((y["motion"] == "contact").to_numpy() & (y["finger"] == "ring").to_numpy())
    middle = contact_gaps(angles["linear"].iloc[[rows[len(rows) // 2]]], y.iloc[[rows[len(rows) // 2]]])
    expected = middle.set_index(["finger", "motion"]).loc[("ring", "contact"), "mean_gap_mm"]
    assert caption_gap(fig.axes[0]) == ("ring", pytest.approx(expected, abs=0.051))


def test_each_calibration_can_have_its_own_hand_and_a_left_hand_is_mirrored(session):
    y, angles, _ = session
    same = {"default": angles["linear"], "big": angles["linear"]}
    fig = plot_thumb_contacts(same, y, hand={"default": HandModel(), "big": HandModel().scaled(1.5)},
                              fingers=("index",))
    assert caption_gap(fig.axes[1])[1] == pytest.approx(1.5 * caption_gap(fig.axes[0])[1], abs=0.2)
    left = y.copy()
    left.attrs["handedness"] = "left"
    # Fingers up, the palm's y axis (towards a right hand's thumb) is the plot's x axis.
    right_x = drawn_tips(plot_thumb_contacts({"a": angles["linear"]}, y, fingers=("index",)).axes[0])[0, 0]
    left_x = drawn_tips(plot_thumb_contacts({"a": angles["linear"]}, left, fingers=("index",)).axes[0])[0, 0]
    assert right_x > 0 and left_x == pytest.approx(-right_x)


def test_pinch_frames_can_be_drawn():
    angles = pd.DataFrame({"thumb_rotation": [40.0, 50.0], "index_mpj": [30.0, 40.0]})
    y = pd.DataFrame({"motion": ["contact", "pinch"], "pair": "", "finger": "index", "repetition": 0})
    contact = plot_thumb_contacts({"a": angles}, y, fingers="index")
    pinch = plot_thumb_contacts({"a": angles}, y, motion="pinch", fingers="index")
    assert caption_gap(contact.axes[0]) != caption_gap(pinch.axes[0])
    assert pinch.axes[0].texts[1].get_text() == "pinch: index"


def test_contact_gap_bars_are_the_pooled_mean_per_finger_and_calibration(session, tmp_path):
    _, _, gaps = session
    fig = plot_contact_gaps(gaps)
    assert_real_png(fig, tmp_path / "contact_gaps.png")
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.get_xticklabels()] == list(FINGERS)
    containers = ax.containers
    assert [c.get_label() for c in containers] == ["linear", "regression"]
    for container, method in zip(containers, ["linear", "regression"], strict=True):
        for bar, finger in zip(container, FINGERS, strict=True):
            rows = gaps[(gaps["method"] == method) & (gaps["finger"] == finger) & (gaps["n"] > 0)]
            by_hand = (rows["mean_gap_mm"] * rows["n"]).sum() / rows["n"].sum()
            assert bar.get_height() == pytest.approx(by_hand)
    recorded = [m for m in ("contact", "pinch") if (gaps.loc[gaps["motion"] == m, "n"] > 0).any()]
    assert ax.get_title() == f"Virtual contact gap on the {' and '.join(recorded)} frames"  # only motions recorded


def test_a_finger_without_frames_is_marked_and_a_dict_of_tables_is_accepted(tmp_path):
    two_point = pd.DataFrame({"finger": list(FINGERS), "motion": "pinch", "mean_gap_mm": [30.0, 40.0, np.nan, 80.0],
                              "n": [5, 5, 0, 5]})
    thumb = two_point.assign(mean_gap_mm=[2.0, 3.0, np.nan, 4.0])
    fig = plot_contact_gaps({"two-point": two_point, "thumb": thumb})
    assert_real_png(fig, tmp_path / "gaps.png")
    texts = [t.get_text() for t in fig.axes[0].texts]
    assert texts == ["30.0", "40.0", "no frames", "80.0", "2.0", "3.0", "no frames", "4.0"]
    assert fig.axes[0].get_title() == "Virtual contact gap on the pinch frames"
    single = plot_contact_gaps(two_point)
    assert [c.get_label() for c in single.axes[0].containers] == ["calibration"]


@pytest.mark.parametrize("call, message", [
    (lambda s: plot_thumb_contacts({}, s[0]), "is empty"),
    (lambda s: plot_thumb_contacts({"a": s[1]["linear"].iloc[:5]}, s[0]), "rows but y has"),
    (lambda s: plot_thumb_contacts({"a": s[1]["linear"]}, s[0], motion="pinch"), "no 'pinch' frame of the index"),
    (lambda s: plot_thumb_contacts({"a": s[1]["linear"]}, s[0], fingers=("thumb",)), "unknown finger 'thumb'"),
    (lambda s: plot_thumb_contacts({"a": s[1]["linear"]}, s[0], hand={"b": HandModel()}), "no HandModel for 'a'"),
    (lambda s: plot_contact_gaps(s[2].drop(columns="n")), "lacks the column\\(s\\) n"),
    (lambda s: plot_contact_gaps(s[2], motion="pinch").axes[0].get_title(), None),
    (lambda s: plot_contact_gaps({}), "dict of gap tables is empty"),
    (lambda s: plot_contact_gaps(s[2].iloc[:0]), "no rows"),
    (lambda s: plot_contact_gaps(s[2], motion="wave"), "no 'wave' rows"),
])
def test_refusals_name_what_is_wrong(session, call, message):
    if message is None:  # pinch rows exist with n = 0: drawn as "no frames", not refused
        assert call(session) == "Virtual contact gap on the pinch frames"
        return
    with pytest.raises(ValueError, match=message):
        call(session)
