"""Live calibration: the single-frame fast path, streaming through a pipeline, recording a session."""

import numpy as np
import pandas as pd
import pytest
from sklearn.base import BaseEstimator, OneToOneFeatureMixin, TransformerMixin
from sklearn.pipeline import make_pipeline
from sklearn.preprocessing import FunctionTransformer, StandardScaler
from sklearn.utils.validation import validate_data

from glove_estimators import CYBERGLOVE_18, check_labels
from glove_estimators.io import (
    CyberGloveSource, LiveCalibrator, MotionStep, frame_numbers, numbered_frames, record_session,
    stream_calibrated,
)


class Affine(OneToOneFeatureMixin, TransformerMixin, BaseEstimator):
    """A test step with the private array path; its ``transform`` is not used on the fast path."""

    def fit(self, X, y=None):
        X = validate_data(self, X)
        self.slope_ = np.linspace(0.5, 2.0, X.shape[1])
        self.transform_calls_ = 0
        return self

    def transform(self, X):
        self.transform_calls_ += 1
        return self._transform_array(validate_data(self, X, reset=False))

    def _transform_array(self, X):
        return X * self.slope_ - 3.0


@pytest.fixture
def counts():
    rng = np.random.default_rng(7)
    return pd.DataFrame(rng.integers(1, 255, (200, 18)).astype(float), columns=CYBERGLOVE_18.names)


def pipelines():
    return {
        "scaler": make_pipeline(StandardScaler()),
        "scaler-pandas": make_pipeline(StandardScaler(), FunctionTransformer(np.tanh)).set_output(transform="pandas"),
        "function-then-scaler": make_pipeline(FunctionTransformer(np.sqrt), StandardScaler()),
        "passthrough": make_pipeline("passthrough", StandardScaler()),
        "fast-step": make_pipeline(Affine(), StandardScaler()).set_output(transform="pandas"),
        "bare-estimator": StandardScaler(),
    }


@pytest.mark.parametrize("name", list(pipelines()))
def test_fast_path_is_numerically_identical_to_transform(counts, name):
    pipeline = pipelines()[name].fit(counts)
    live = LiveCalibrator(pipeline)
    expected = np.asarray(pipeline.transform(counts))
    np.testing.assert_array_equal(live.transform_frames(counts.to_numpy()), expected)
    for row in (0, 17, 199):
        one_row = np.asarray(pipeline.transform(counts.iloc[row:row + 1]))[0]
        frame = live.transform_frame(counts.iloc[row].to_numpy())
        assert frame.shape == (18,) and np.array_equal(frame, one_row)  # bit for bit


def test_fast_path_uses_the_private_array_method(counts):
    pipeline = make_pipeline(Affine()).fit(counts)
    LiveCalibrator(pipeline).transform_frame(counts.iloc[0].to_numpy())
    assert pipeline[0].transform_calls_ == 0


def test_fast_path_takes_integer_counts(counts):
    pipeline = make_pipeline(StandardScaler()).fit(counts)
    raw = counts.iloc[3].to_numpy().astype(np.uint8)
    np.testing.assert_array_equal(LiveCalibrator(pipeline).transform_frame(raw),
                                  pipeline.transform(counts.iloc[3:4])[0])


def test_fast_path_refuses_the_wrong_width_and_unfitted_pipelines(counts):
    live = LiveCalibrator(make_pipeline(StandardScaler()).fit(counts))
    with pytest.raises(ValueError, match="expected frames of 18 counts"):
        live.transform_frame(np.ones(22))
    assert list(live.feature_names_out_) == list(CYBERGLOVE_18.names)
    with pytest.raises(Exception, match="not fitted"):
        LiveCalibrator(make_pipeline(StandardScaler()))


@pytest.mark.parametrize("output", ["default", "pandas"])
def test_stream_calibrated_yields_dataframes(emulator, output):
    glove = emulator("cyberglove_18", frames=numbered_frames(10_000, "cyberglove_18"))
    with CyberGloveSource(glove.url) as source:
        pipeline = make_pipeline(FunctionTransformer(lambda X: X / 2, feature_names_out="one-to-one"))
        pipeline.fit(source.read(2)).set_output(transform=output)
        chunks = [chunk for chunk, _ in zip(stream_calibrated(source, pipeline, chunk_size=25), range(4))]
        asap = next(stream_calibrated(source, pipeline))
    for chunk in chunks + [asap]:
        assert isinstance(chunk, pd.DataFrame) and chunk.index.name == "host_time"
        assert list(chunk.columns) == list(CYBERGLOVE_18.names)
    raw = pd.concat(chunks).to_numpy() * 2
    assert (np.diff(frame_numbers(raw, "cyberglove_18")) == 1).all()


def test_record_session_labels_each_motion(emulator):
    glove = emulator("cyberglove_18", rate_hz=400)
    steps = [MotionStep("flat", 30, angles={"index_mpj": 0.0, "middle_mpj": 0.0}),
             MotionStep("fist", 20, angles={"index_mpj": 90.0}),
             MotionStep("zero_both", 25, pair="index_middle", repetition=2,
                        angles={"middle_index_abduction": 0.0}),
             MotionStep("hold_still", 10, finger="ring")]
    level = {step.motion: 40 + 30 * i for i, step in enumerate(steps)}
    announced = []

    def on_step(step):  # the user is told the motion; here the glove starts performing it
        announced.append(step.motion)
        glove.set_frames(np.full((5, 18), level[step.motion]))

    with CyberGloveSource(glove.url) as source:
        X, y = record_session(source, steps, on_step)
    assert announced == ["flat", "fist", "zero_both", "hold_still"]
    assert check_labels(y, len(X)) is y and y.index.equals(X.index)
    assert list(X.columns) == list(CYBERGLOVE_18.names) and len(X) == 85
    assert y["motion"].value_counts().to_dict() == {"flat": 30, "zero_both": 25, "fist": 20, "hold_still": 10}
    for motion, value in level.items():  # no frame of another motion leaked in
        assert (X[y["motion"] == motion] == value).all().all()
    zero = y[y["motion"] == "zero_both"]
    assert set(zero["pair"]) == {"index_middle"} and set(zero["repetition"]) == {2}
    assert (zero["middle_index_abduction"] == 0).all() and zero["index_mpj"].isna().all()
    assert (y.loc[y["motion"] == "fist", "index_mpj"] == 90).all()
    assert set(y.loc[y["motion"] == "hold_still", "finger"]) == {"ring"}
    assert list(y.columns[:4]) == ["motion", "pair", "finger", "repetition"]
    assert set(CYBERGLOVE_18.names) <= set(y.columns)


def test_record_session_refuses_a_bad_plan_before_recording(emulator):
    glove = emulator("cyberglove_18")
    with CyberGloveSource(glove.url) as source:
        called = []
        with pytest.raises(ValueError, match="index_dij"):
            record_session(source, [MotionStep("flat", 5), MotionStep("fist", 5, angles={"index_dij": 90})],
                           called.append)
        assert not called
        with pytest.raises(ValueError, match="at least one"):
            record_session(source, [])
    with pytest.raises(ValueError, match="unknown motion"):
        MotionStep("wave", 5)
    with pytest.raises(ValueError, match="needs pair"):
        MotionStep("zero_left", 5)
    with pytest.raises(ValueError, match="needs finger"):
        MotionStep("contact", 5)
    with pytest.raises(ValueError, match="n_frames"):
        MotionStep("flat", 0)


def _runs(y):
    """(start, stop) of each run of identical labels."""
    keys = y[["motion", "pair", "finger", "repetition"]].astype(str).agg("|".join, axis=1).to_numpy()
    edges = np.flatnonzero(keys[1:] != keys[:-1]) + 1
    return list(zip(np.r_[0, edges], np.r_[edges, len(keys)]))


def test_a_simulated_session_recorded_over_the_serial_line_fits(emulator):
    simulation = pytest.importorskip("glove_estimators.simulation")
    from glove_estimators.calibrators import comparison_pipelines

    X_sim, y_sim = simulation.simulate_session("cyberglove_22", seed=1, n_repetitions=1)
    sensors = list(X_sim.columns)
    steps, frames_of = [], {}
    for start, stop in _runs(y_sim):
        first = y_sim.iloc[start]
        angles = {s: float(first[s]) for s in sensors if pd.notna(first[s])}
        step = MotionStep(first["motion"], n_frames=max((stop - start) // 2, 5), pair=first["pair"] or "",
                          finger=first["finger"] or "", repetition=int(first["repetition"]), angles=angles)
        steps.append(step)
        frames_of[id(step)] = X_sim.iloc[start:stop]
    # Well below the wire limit, so that no sample of the last motion is still queued at a switch.
    glove = emulator("cyberglove_22", frames=X_sim, rate_hz=200)
    with CyberGloveSource(glove.url) as source:
        X, y = record_session(source, steps, lambda step: glove.set_frames(frames_of[id(step)]))
    assert len(X) == sum(step.n_frames for step in steps)
    position = 0
    for step in steps:  # every frame recorded during a step is one the simulator made for that motion
        recorded = X.iloc[position:position + step.n_frames].to_numpy()
        played = np.rint(frames_of[id(step)].to_numpy())
        assert (recorded[:, None, :] == played[None, :, :]).all(axis=2).any(axis=1).all()
        position += step.n_frames
    # The recording is ready for fit; the live path gives the fitted pipelines' numbers, bit for bit.
    for name in ("linear", "isosurface"):
        pipeline = comparison_pipelines()[name].fit(X, y)
        angles = pipeline.transform(X)
        assert list(angles.columns) == sensors and np.isfinite(angles.to_numpy()).all()
        live = LiveCalibrator(pipeline)
        np.testing.assert_array_equal(live.transform_frames(X.to_numpy()[:200]), angles.to_numpy()[:200])
        for row in range(0, 200, 23):
            assert np.array_equal(live.transform_frame(X.to_numpy()[row]),
                                  pipeline.transform(X.iloc[row:row + 1]).to_numpy()[0])
