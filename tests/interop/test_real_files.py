"""The four real calibration files of other programs, read through the shared-data fixture (never copied here).

Each test states the file's own numbers, read from the file by the test itself,
and checks that the imported estimator transforms them as the program's format says.
"""

import ast
import hashlib
import math
import warnings
import xml.etree.ElementTree as ET

import numpy as np
import pandas as pd
import pytest

from glove_estimators import (
    CYBERGLOVE_22, CalibrationWarning, LinearAbductionCalibrator, LinearFlexCalibrator, LinearMapCalibrator,
    import_calibration, load, save,
)
from glove_estimators.interop import KIT_LINE_SENSORS, SHADOW_JOINT_NAMES

SENSOR_OF_JOINT = {joint: sensor for sensor, joint in SHADOW_JOINT_NAMES.items()}


@pytest.fixture
def files(shared_data):
    return shared_data / "calibration-files"


def counts_frame(rows):
    """One row of counts per entry of ``rows``, every sensor at that count unless a dict says otherwise."""
    frame = pd.DataFrame(np.full((len(rows), 22), 128.0), columns=CYBERGLOVE_22.names)
    for k, row in enumerate(rows):
        for sensor, count in row.items():
            frame.loc[k, sensor] = count
    return frame


def imported(path, **kwargs):
    """import_calibration without its warning of the sensors a file leaves uncalibrated (tested on its own)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        return import_calibration(path, **kwargs)


def test_shadow_index_mpj_reads_0_and_90_degrees_at_counts_110_and_167(files):
    calib = import_calibration(files / "shadow_cyberglove.cal")
    angles = calib.transform(counts_frame([{"index_mpj": 110.0}, {"index_mpj": 167.0}]))
    assert angles["index_mpj"].tolist() == pytest.approx([0.0, 90.0], abs=1e-9)
    assert calib.metadata_["joints"]["index_mpj"]["file_points"] == [[0.429133862257, 0.0], [0.653543293476, 90.0]]


def test_every_shadow_xml_joint_gives_its_two_points_back(files):
    path = files / "shadow_cyberglove.cal"
    calib = import_calibration(path)
    root = ET.parse(path).getroot()
    assert len(root) == 22
    for joint in root:
        sensor = SENSOR_OF_JOINT[joint.get("name")]
        for point in joint:
            count = 1 + float(point.get("raw_value")) * 254  # Shadow's raw value is (count - 1) / 254
            if abs(count - round(count)) < 1e-5:  # a whole count written as float32; G_PalmArch's 91.58 is not
                count = float(round(count))
            got = calib.transform(counts_frame([{sensor: count}]))[sensor].iloc[0]
            assert got == pytest.approx(float(point.get("calibrated_value")), abs=1e-9), sensor
    assert isinstance(calib[0], LinearFlexCalibrator) and isinstance(calib[1], LinearAbductionCalibrator)
    assert calib[1].sensors_ == ["middle_index_abduction", "ring_middle_abduction", "pinky_ring_abduction"]


def test_every_shadow_yaml_joint_gives_its_two_points_back_and_its_markers_are_nan(files):
    path = files / "shadow_right_cyberglove.yaml"
    with pytest.warns(CalibrationWarning) as caught:
        calib = import_calibration(path)
    message = str(caught[0].message)
    for sensor in ("index_dij", "pinky_dij", "palm_arch"):  # (-0.001, 0)/(0, 90) and (0.999, 0)/(1, 90)
        assert sensor in message
    rows = ast.literal_eval(path.read_text())["cyberglove_calibration"]
    assert len(rows) == 22
    for name, points in rows:
        sensor = SENSOR_OF_JOINT[name]
        if sensor in ("index_dij", "pinky_dij", "palm_arch"):
            assert np.isnan(calib.transform(counts_frame([{sensor: 100.0}]))[sensor].iloc[0])
            assert calib.metadata_["joints"][sensor]["calibrated"] is False
            continue
        for raw, angle in points:
            count = 1 + raw * 254
            assert abs(count - round(count)) < 1e-3  # six decimals of whole counts
            got = calib.transform(counts_frame([{sensor: float(round(count))}]))[sensor].iloc[0]
            assert got == pytest.approx(angle, abs=1e-9), sensor


def test_every_kit_line_gives_its_two_points_back_in_degrees_on_kits_wire_sensor(files):
    path = files / "kit_GloveCalibrationRight.cal"
    with pytest.warns(CalibrationWarning, match="palm_arch"):
        calib = import_calibration(path)
    lines = path.read_text().split("\n")[:22]
    for j, line in enumerate(lines):
        sensor = CYBERGLOVE_22.names[KIT_LINE_SENSORS[j]]
        (a1, r1), (a2, r2) = (map(float, field.split(":")) for field in line.split())
        got = calib.transform(counts_frame([{sensor: r1}, {sensor: r2}]))[sensor].to_numpy()
        if a1 == a2:  # line 12: 0 rad at both 60 and 144 counts, so no calibration
            assert j == 11 and sensor == "palm_arch" and np.isnan(got).all()
        else:
            assert got == pytest.approx([math.degrees(a1), math.degrees(a2)], abs=1e-9), sensor
    # KIT's flexions are negative radians: the sign against the library's is -1; its root joints read 0 at the flat count.
    joints = calib.metadata_["joints"]
    assert joints["index_mpj"]["program_joint"] == "index-root" and joints["index_mpj"]["sign"] == -1
    assert joints["index_mpj"]["zero_count"] == pytest.approx(117.0)
    assert joints["index_mpj"]["line"] == 7


def test_graspit_matrix_gives_dof_equals_slopes_times_counts_plus_intercept(files):
    path = files / "graspit_calibration_best_aa.txt"
    with pytest.warns(CalibrationWarning, match="d4"):
        calib = import_calibration(path)
    tokens = path.read_text().split()
    n_dofs, n_values = int(tokens[0]), int(tokens[1])
    numbers = np.array(tokens[2:], dtype=float)
    slopes = numbers[:n_dofs * n_values].reshape(n_dofs, n_values)  # radians per count, row = DOF
    intercepts = numbers[n_dofs * n_values:]
    counts = np.arange(20.0, 20.0 + 22 * 9, 9.0)  # a known count on every sensor
    values = np.concatenate([counts, [0.0, 0.0]])
    expected = np.degrees(slopes @ values + intercepts)
    got = calib.transform(pd.DataFrame([counts], columns=CYBERGLOVE_22.names))
    assert isinstance(calib, LinearMapCalibrator)
    assert list(got.columns) == [f"d{k}" for k in range(20)]
    assert np.isnan(got["d4"].iloc[0])  # no sensor moves the middle finger's abduction
    mask = np.arange(20) != 4
    assert got.to_numpy()[0, mask] == pytest.approx(expected[mask], abs=1e-9)
    # DOF 12 (the little finger's abduction) and DOFs 16, 17 (the thumb's CMC) mix two sensors.
    joints = calib.metadata_["joints"]
    assert joints["d12"]["sensors"] == ["ring_middle_abduction", "pinky_ring_abduction"]
    assert joints["d16"]["sensors"] == ["thumb_rotation", "thumb_abduction"]
    assert joints["d17"]["sensors"] == ["thumb_rotation", "thumb_abduction"]


@pytest.mark.parametrize("name, fmt", [("shadow_cyberglove.cal", "shadow-xml"),
                                       ("shadow_right_cyberglove.yaml", "shadow-yaml"),
                                       ("kit_GloveCalibrationRight.cal", "kit"),
                                       ("graspit_calibration_best_aa.txt", "graspit")])
def test_auto_finds_each_format_and_the_metadata_names_the_file(files, name, fmt):
    path = files / name
    calib = imported(path)
    assert calib.metadata_["format"] == fmt
    assert calib.metadata_["file"] == str(path)
    assert calib.metadata_["sha256"] == hashlib.sha256(path.read_bytes().decode("utf-8-sig").encode()).hexdigest()
    assert calib.metadata_["layout"] == "cyberglove_22"
    assert imported(path, format=fmt).metadata_["joints"] == calib.metadata_["joints"]


def test_shadow_signs_and_zeros_are_the_programs_own(files):
    joints = imported(files / "shadow_cyberglove.cal").metadata_["joints"]
    assert joints["thumb_mpj"]["range_degrees"] == [-30.0, 30.0]  # Shadow's thumb MPJ is centred
    assert joints["thumb_mpj"]["zero_count"] == pytest.approx(134.0)
    # Shadow's abduction reads 50 at the low raw value and 0 at the high one; abduction counts fall with the
    # spread, so its angle grows with the spread as the library's does.
    assert joints["middle_index_abduction"]["range_degrees"] == [0.0, 50.0]
    assert joints["middle_index_abduction"]["sign"] == 1
    assert joints["wrist_yaw"]["range_degrees"] == [-30.0, 10.0]


@pytest.mark.parametrize("name", ["shadow_cyberglove.cal", "kit_GloveCalibrationRight.cal",
                                  "graspit_calibration_best_aa.txt"])
def test_an_imported_calibration_saves_and_loads_with_its_metadata(files, tmp_path, name):
    calib = imported(files / name)
    counts = counts_frame([{}, {"index_mpj": 60.0, "thumb_rotation": 200.0}])
    loaded = load(save(calib, tmp_path / "imported.skops"))
    assert loaded.metadata_ == calib.metadata_
    np.testing.assert_array_equal(loaded.transform(counts).to_numpy(), calib.transform(counts).to_numpy())


def test_imported_steps_hold_the_attributes_a_fit_sets(simulated_session, files):
    from glove_estimators import simulate_session

    X, y = simulated_session(seed=0, n_repetitions=1)
    calib = imported(files / "kit_GloveCalibrationRight.cal")
    for step, cls in zip(calib, (LinearFlexCalibrator, LinearAbductionCalibrator), strict=True):
        fitted = cls().fit(X, y)
        assert {k for k in vars(step) if k.endswith("_")} == {k for k in vars(fitted) if k.endswith("_")}


def test_the_twelve_bit_shadow_reading_scales_by_4094(files):
    calib = imported(files / "shadow_cyberglove.cal", layout="cyberglove3_22")
    # G_IndexMPJ's raw 0.429133862257 is count 1 + 0.4291... * 4094 on a CyberGlove III.
    count = 1 + 0.429133862257 * 4094
    frame = pd.DataFrame(np.full((1, 22), 2000.0), columns=CYBERGLOVE_22.names)
    frame["index_mpj"] = count
    assert calib.transform(frame)["index_mpj"].iloc[0] == pytest.approx(0.0, abs=1e-6)
    assert calib.metadata_["layout"] == "cyberglove3_22"


@pytest.mark.parametrize("edit, words", [
    (lambda step: step.slope_.__setitem__(list(step.sensors_).index("palm_arch"), 1.0), "slope_ is 1 for 'palm_arch'"),
    (lambda step: step.intercept_.__setitem__(0, np.nan), "intercept_ is nan for 'thumb_rotation'"),
    (lambda step: step.points_["palm_arch"].__setitem__("source", "file"), r"intercept_ holds nan at index \(16,\)"),
])
def test_load_refuses_an_uncalibrated_line_edited_into_another(files, tmp_path, edit, words):
    # KIT's line 12 leaves palm_arch uncalibrated: slope 0, intercept NaN, points_ saying so; nothing else may.
    import copy

    from glove_estimators import CalibrationFileError

    calib = copy.deepcopy(imported(files / "kit_GloveCalibrationRight.cal"))
    assert load(save(calib, tmp_path / "as_imported.skops")) is not None
    edit(calib[0])
    with pytest.raises(CalibrationFileError, match=words):
        save(calib, tmp_path / "edited.skops")
