"""S_w beside S0 in the isosurface figure, and the gain over the flex plane."""

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from glove_estimators import IsosurfaceAbductionCalibrator
from glove_estimators.plotting import plot_gain, plot_isosurface


@pytest.fixture(scope="module")
def fitted(simulated_session):
    X, y = simulated_session(seed=0, n_repetitions=1)
    return X, y, IsosurfaceAbductionCalibrator(lut_resolution=16, gain="wedge").fit(X, y)


def test_the_isosurface_figure_draws_the_wedge_surface_beside_s0(fitted):
    X, y, calib = fitted
    fig = plot_isosurface(calib, "ring_middle_abduction", X, y)
    labels = fig.axes[3].get_legend_handles_labels()[1]
    assert labels == ["S0", "S_w (25 deg wedge)"]
    assert "at posture A" in fig._suptitle.get_text()


def test_the_gain_figure_shows_the_gain_over_the_flex_plane(fitted):
    _, _, calib = fitted
    fig = plot_gain(calib, "ring_middle_abduction", resolution=12)
    image = fig.axes[0].collections[0].get_array().reshape(12, 12)
    k = calib.sensors_.index("ring_middle_abduction")
    lo_left, hi_left, lo_right, hi_right = calib.domains_[k]
    assert image[0, 0] == pytest.approx(calib.gain_at(k, lo_left, lo_right))
    assert np.ptp(image) > 0  # the two-surface gain varies over the plane
    with pytest.raises(ValueError, match="no isosurface for 'index_mpj'"):
        plot_gain(calib, "index_mpj")
