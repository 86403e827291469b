"""Export then import in every format, and what each program itself reads from an exported file.

Each program's reading rule is restated here from its public source, as a
small reader of our own (the facts, not their code):

- Shadow's node (sr_teleop_devices, ``xml_calibration_parser.cpp``) tabulates
  each joint's line at raw values k/1000, k = 0..999, and publishes the entry
  at ``floor(raw * 1000 + 0.5)``; raw values below 0 read entry 0. Equal raw
  points give 0 (its ``linear_interpolate``).
- KIT's server (asr_cyberglove_lib, ``gloveServer_impl.cc``) reads line j as
  ``rad1:raw1 rad2:raw2`` for the wire sensor ``KIT_LINE_SENSORS[j]`` and
  publishes the line through them; it exits when ``|raw2 - raw1| < 2``.
- GraspIt! (``gloveInterface.cpp``) reads ``D S`` with S = 24, then D rows of
  S slopes and D intercepts, and computes ``dof = intercept + sum slope * raw``
  (in radians; its published loader's misplaced ``setSlope`` is not followed).
"""

import math
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from glove_estimators import (
    CYBERGLOVE_22, CalibrationWarning, LinearMapCalibrator, comparison_pipelines, export_calibration,
    import_calibration,
)
from glove_estimators.interop import KIT_LINE_SENSORS, SHADOW_JOINT_NAMES

ALL_COUNTS = pd.DataFrame(np.repeat(np.arange(1.0, 255.0)[:, None], 22, axis=1), columns=CYBERGLOVE_22.names)


def shadow_node_reading(joint_points, raw):
    """What Shadow's node publishes for ``raw`` from a joint's two (raw, angle) points."""
    (x0, y0), (x1, y1) = joint_points
    index = 0 if raw < 0 else (1000 if raw > 1 else math.floor(raw * 1000 + 0.5))
    if x1 == x0:
        return 0.0
    return y0 + (index / 1000 - x0) * (y1 - y0) / (x1 - x0)


def kit_server_reading(text):
    """KIT's server's angle (degrees) per sensor, as a function of the count, or SystemExit as KIT does."""
    readers = {}
    for j, line in enumerate(text.strip().split("\n")):
        (rad1, raw1), (rad2, raw2) = (map(float, field.split(":")) for field in line.split())
        if abs(raw2 - raw1) < 2:
            raise SystemExit(f"KIT exits on line {j + 1}")
        readers[CYBERGLOVE_22.names[KIT_LINE_SENSORS[j]]] = (
            lambda v, r1=raw1, a1=rad1, r2=raw2, a2=rad2: math.degrees((a2 - a1) * (v - r1) / (r2 - r1) + a1))
    return readers


def graspit_reading(text, counts):
    tokens = text.split()
    n_dofs, n_values = int(tokens[0]), int(tokens[1])
    assert n_values == 24
    numbers = np.array(tokens[2:], dtype=float)
    assert len(numbers) == n_dofs * n_values + n_dofs
    slopes = numbers[:n_dofs * n_values].reshape(n_dofs, n_values)
    values = np.concatenate([counts, np.zeros((len(counts), 2))], axis=1)
    return np.degrees(values @ slopes.T + numbers[n_dofs * n_values:])


@pytest.fixture(scope="module")
def fitted_linear(simulated_session):
    X, y = simulated_session(seed=3, n_repetitions=1)
    return comparison_pipelines()["linear"].fit(X, y), X


def quietly(function, *args, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        return function(*args, **kwargs)


@pytest.mark.parametrize("fmt", ["shadow-xml", "shadow-yaml", "kit"])
def test_a_fitted_two_point_pipeline_comes_back_from_every_two_point_format(tmp_path, fitted_linear, fmt):
    calib, X = fitted_linear
    path = export_calibration(calib, tmp_path / "user.cal", format=fmt)
    again = import_calibration(path)
    assert again.metadata_["format"] == fmt
    np.testing.assert_allclose(again.transform(ALL_COUNTS).to_numpy(), calib.transform(ALL_COUNTS).to_numpy(),
                               rtol=0, atol=1e-9)


@pytest.mark.parametrize("source", ["shadow_cyberglove.cal", "shadow_right_cyberglove.yaml",
                                    "kit_GloveCalibrationRight.cal"])
@pytest.mark.parametrize("fmt", ["shadow-xml", "shadow-yaml", "kit"])
def test_a_real_file_converts_to_every_two_point_format_and_back(shared_data, tmp_path, source, fmt):
    calib = quietly(import_calibration, shared_data / "calibration-files" / source)
    path = quietly(export_calibration, calib, tmp_path / "converted", format=fmt)
    again = quietly(import_calibration, path)
    np.testing.assert_allclose(again.transform(ALL_COUNTS).to_numpy(), calib.transform(ALL_COUNTS).to_numpy(),
                               rtol=0, atol=1e-9)
    # The points themselves come back: an imported file exported in its own format gives its own numbers.
    for sensor, entry in calib.metadata_["joints"].items():
        if entry["calibrated"]:
            assert again[0 if sensor in again[0].sensors_ else 1].points_[sensor]["readings"] == pytest.approx(
                calib[0 if sensor in calib[0].sensors_ else 1].points_[sensor]["readings"], abs=1e-9)


def test_a_real_graspit_matrix_comes_back_exactly(shared_data, tmp_path):
    calib = quietly(import_calibration, shared_data / "calibration-files" / "graspit_calibration_best_aa.txt")
    again = quietly(import_calibration, export_calibration(calib, tmp_path / "graspit.txt", format="graspit"))
    np.testing.assert_allclose(again.coef_, calib.coef_, rtol=1e-15, atol=0)
    np.testing.assert_array_equal(np.isnan(again.intercept_), np.isnan(calib.intercept_))
    np.testing.assert_allclose(again.intercept_, calib.intercept_, rtol=1e-15, atol=0)


def test_graspit_reads_an_exported_map_as_its_formula(shared_data, tmp_path):
    calib = quietly(import_calibration, shared_data / "calibration-files" / "graspit_calibration_best_aa.txt")
    text = export_calibration(calib, tmp_path / "graspit.txt", format="graspit").read_text()
    counts = np.random.default_rng(0).integers(1, 255, (50, 22)).astype(float)
    ours = calib.transform(pd.DataFrame(counts, columns=CYBERGLOVE_22.names)).to_numpy()
    theirs = graspit_reading(text, counts)
    controlled = ~np.isnan(ours[0])
    np.testing.assert_allclose(theirs[:, controlled], ours[:, controlled], rtol=0, atol=1e-9)
    assert (theirs[:, ~controlled] == 0).all()  # an uncalibrated DOF is written as GraspIt!'s uncontrolled one


def test_shadows_node_reads_an_exported_line_to_within_its_look_up_step(tmp_path, fitted_linear):
    calib, _ = fitted_linear
    root = ET.parse(export_calibration(calib, tmp_path / "user.cal", format="shadow-xml")).getroot()
    ours = calib.transform(ALL_COUNTS)
    largest_miss = 0.0
    for joint in root:
        sensor = {v: k for k, v in SHADOW_JOINT_NAMES.items()}[joint.get("name")]
        points = [(float(c.get("raw_value")), float(c.get("calibrated_value"))) for c in joint]
        degrees_per_raw = abs((points[1][1] - points[0][1]) / (points[1][0] - points[0][0]))
        for count, angle in zip(ALL_COUNTS[sensor], ours[sensor], strict=True):
            theirs = shadow_node_reading(points, (count - 1) / 254)
            # The node's table rounds the raw value to 1/1000: at most half a step of the line away.
            assert abs(theirs - angle) <= degrees_per_raw * 0.0005 + 1e-9
            largest_miss = max(largest_miss, abs(theirs - angle))
    assert largest_miss > 0.01  # and so it is not exactly the two-point line


def test_kits_server_reads_an_exported_line_exactly(tmp_path, fitted_linear):
    calib, _ = fitted_linear
    readers = kit_server_reading(export_calibration(calib, tmp_path / "user.cal", format="kit").read_text())
    ours = calib.transform(ALL_COUNTS)
    for sensor, read in readers.items():
        np.testing.assert_allclose([read(c) for c in ALL_COUNTS[sensor]], ours[sensor], rtol=0, atol=1e-9)


def test_a_shadow_yaml_export_reads_the_same_as_a_literal_and_as_yaml(tmp_path, fitted_linear):
    import ast

    yaml = pytest.importorskip("yaml")
    calib, _ = fitted_linear
    text = export_calibration(calib, tmp_path / "user.yaml", format="shadow-yaml").read_text()
    assert ast.literal_eval(text) == yaml.safe_load(text)  # ROS loads it as YAML; the library as a literal


def test_uncalibrated_sensors_are_written_with_each_programs_marker_and_come_back_uncalibrated(shared_data, tmp_path):
    calib = quietly(import_calibration, shared_data / "calibration-files" / "shadow_right_cyberglove.yaml")
    for fmt in ("shadow-xml", "kit"):
        with pytest.warns(CalibrationWarning, match="index_dij, pinky_dij, palm_arch"):
            path = export_calibration(calib, tmp_path / f"out.{fmt}", format=fmt)
        with pytest.warns(CalibrationWarning, match="index_dij"):
            again = import_calibration(path)
        assert [s for s, e in again.metadata_["joints"].items() if not e["calibrated"]] == [
            "index_dij", "pinky_dij", "palm_arch"]
    # The program reads the marker as 0: KIT a line of two zero angles, Shadow equal raw points.
    readers = kit_server_reading((tmp_path / "out.kit").read_text())
    assert readers["palm_arch"](100.0) == 0.0


def test_a_diagonal_linear_map_exports_as_two_point_lines(tmp_path, fitted_linear):
    calib, X = fitted_linear
    lines = {}
    for step in calib:
        lines.update({s: (a, b) for s, a, b in zip(step.sensors_, step.slope_, step.intercept_, strict=True)})
    diagonal = LinearMapCalibrator().set_output(transform="pandas").fit(X.iloc[:50], np.zeros((50, 22)))
    diagonal.coef_ = np.diag([lines[s][0] for s in diagonal.sensors_])
    diagonal.intercept_ = np.array([lines[s][1] for s in diagonal.sensors_])
    diagonal.output_names_ = list(diagonal.sensors_)
    again = import_calibration(export_calibration(diagonal, tmp_path / "diag.cal", format="kit"))
    np.testing.assert_allclose(again.transform(ALL_COUNTS).to_numpy(), calib.transform(ALL_COUNTS).to_numpy(),
                               rtol=0, atol=1e-9)
