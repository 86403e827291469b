"""Damaged and foreign files, and calibrations a format cannot hold: one clear line each."""

import warnings
import zipfile

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from glove_estimators.interop import SHADOW_JOINT_NAMES
from glove_estimators import (
    CalibrationFileError, CalibrationWarning, LinearFlexCalibrator, LinearMapCalibrator, comparison_pipelines,
    export_calibration, import_calibration, make_calibration_pipeline,
)

REAL = ["shadow_cyberglove.cal", "shadow_right_cyberglove.yaml", "kit_GloveCalibrationRight.cal",
        "graspit_calibration_best_aa.txt"]
KIT_LINE = "0.000000:117.000000 -1.500000:185.000000"


def write(tmp_path, text, name="file.cal"):
    path = tmp_path / name
    (path.write_bytes if isinstance(text, bytes) else path.write_text)(text)
    return path


def refused(path, **kwargs):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        with pytest.raises(CalibrationFileError) as caught:
            import_calibration(path, **kwargs)
    message = str(caught.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


@pytest.mark.parametrize("text", ["time,index_mpj\n0.0,120\n", '{"layout": "cyberglove_22"}', "", "hello\n",
                                  "1 2 3\n4 5 6\n"])
def test_a_foreign_file_gets_one_error_naming_every_format_tried(tmp_path, text):
    message = refused(write(tmp_path, text))
    for fmt in ("shadow-xml", "shadow-yaml", "kit", "graspit"):
        assert fmt in message
    assert "glove_estimators.load" in message


def test_a_skops_file_is_sent_to_load(tmp_path):
    path = tmp_path / "user.skops"
    with zipfile.ZipFile(path, "w") as archive:
        archive.writestr("schema.json", "{}")
    assert "glove_estimators.load" in refused(path)


def test_a_binary_file_names_its_line(tmp_path):
    assert ", line 2: not a text file" in refused(write(tmp_path, b"0:1 0:2\n\xff\xfe\n"))


def test_missing_file_and_directory(tmp_path):
    assert "no such calibration file" in refused(tmp_path / "absent.cal")
    assert "is a directory" in refused(tmp_path)


@pytest.mark.parametrize("text, line, words", [
    ("\n".join([KIT_LINE] * 4 + ["0.0:117 -1.5"] + [KIT_LINE] * 17), 5, "is not two points"),
    ("\n".join([KIT_LINE] * 21), 22, "21 calibration lines; KIT's server reads 22"),
    ("\n".join([KIT_LINE] * 23), 23, "a line past KIT's 22"),
    ("20 24\n" + "0 " * 24 * 20 + "\n" + "0 " * 19, 3, "499 numbers after the header"),
    ("20 24\n" + "0 " * 24 + "\n0 x 0\n", 3, "'x' is not a number"),
    ("20 22\n", 1, "GraspIt! reads 24"),
    ("2 24\n" + "0 " * 22 + "0.5 0\n" + "0 " * 24 + "\n0 0\n", 2, "reads sensor value 22"),
    ('<?xml version="1.0" ?>\n<Cyberglove_calibration>\n<Joint name="G_IndexMPJ">\n<calib raw_value="0.2"/>',
     4, "without its calibrated_value"),
    ('<Cyberglove_calibration>\n<Joint name="G_IndexMPJ">\n<calib raw_value="0.2" calibrated_value="0"/>\n'
     '<calib raw_value="0.4" calibrated_value="90"/>\n</Joint>\n<Joint name="G_Nope">', 6, "unknown joint 'G_Nope'"),
    ('<Cyberglove_calibration>\n<Joint name="G_IndexMPJ">\n<calib raw_value="0.2" calibrated_value="0"/>\n'
     '</Joint>\n</Cyberglove_calibration>', 2, "has 1 points"),
    ('<Cyberglove_calibration>\n<Joint name="G_IndexMPJ">\n<calib raw_value="abc" calibrated_value="0"/>', 3,
     "raw_value 'abc' is not a number"),
    ('<Cyberglove_calibration>\n<Joint name="G_IndexMPJ">\n<calib raw_value="0.1" calibrated_value="0"/',
     3, "not well-formed XML"),
    ("{'cyberglove_calibration': [\n['G_IndexMPJ', [[0.1,0.0],[0.4,90.0]]],\n['G_RingMPJ', [[0.1,0.0]]],\n]}",
     3, "has 1 points"),
    ("{'cyberglove_calibration': [\n['G_IndexMPJ', [[0.1,0.0],[0.4,90.0]]],\n['G_IndexMPJ', [[0.1,0.0],[0.4,9]]],\n]}",
     3, "appears twice (first at line 2)"),
    ("{'cyberglove_calibration': [\n['G_IndexMPJ', [[0.1,0.0],[0.4,90.0]]],\n['G_RingMPJ', [[0.1,0.0],[0.4 90.0]]],\n]}",
     3, "not a Python literal"),
    ("{'cyberglove_calibration': [\n['G_IndexMPJ', [[0.1,0.0],[0.4,90.0]]],\n['G_RingMPJ' [[0.1,0.0]]],\n]}",
     3, "a row that is not [name, [[raw, angle], [raw, angle]]]"),
])
def test_a_damaged_file_names_its_line(tmp_path, text, line, words):
    message = refused(write(tmp_path, text))
    assert f", line {line}: " in message and words in message, message


def test_a_format_named_that_the_file_is_not_says_so_with_the_line(tmp_path):
    message = refused(write(tmp_path, "\n".join([KIT_LINE] * 22)), format="graspit")
    assert ", line 1: the first line is not the header" in message and "(read as graspit)" in message


@pytest.mark.parametrize("layout, words", [("5dt_16", "calibrates the 22-sensor CyberGlove"),
                                           ("cyberglove_18", "calibrates the 22-sensor CyberGlove")])
def test_a_glove_the_formats_do_not_calibrate_is_refused(tmp_path, layout, words):
    with pytest.raises(ValueError, match=words):
        import_calibration(write(tmp_path, "\n".join([KIT_LINE] * 22)), layout=layout)


def test_kit_and_graspit_read_eight_bit_counts_only(tmp_path):
    with pytest.raises(ValueError, match="8-bit counts"):
        import_calibration(write(tmp_path, "\n".join([KIT_LINE] * 22)), layout="cyberglove3_22")


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(name=st.sampled_from(REAL), data=st.data())
def test_any_damage_to_a_real_file_is_read_or_refused_with_a_line(shared_data, tmp_path, name, data):
    text = (shared_data / "calibration-files" / name).read_text()
    start = data.draw(st.integers(0, len(text) - 1), label="start")
    length = data.draw(st.integers(1, 20), label="length")
    insert = data.draw(st.text(alphabet="<>/=\"'[]{},:.-0123456789 \nabc", max_size=8), label="insert")
    path = write(tmp_path, text[:start] + insert + text[start + length:])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        try:
            calib = import_calibration(path)
        except CalibrationFileError as error:
            assert "\n" not in str(error) and (", line " in str(error) or "tried" in str(error)), str(error)
            return
    assert calib.metadata_["format"] in ("shadow-xml", "shadow-yaml", "kit", "graspit")


@settings(max_examples=60, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(text=st.text(max_size=200))
def test_any_text_is_read_or_refused_with_a_calibration_file_error(tmp_path, text):
    path = write(tmp_path, text)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", CalibrationWarning)
        try:
            import_calibration(path)
        except CalibrationFileError as error:
            assert "\n" not in str(error)


# -- calibrations a format cannot hold -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def session(simulated_session):
    return simulated_session(seed=5, n_repetitions=1)


@pytest.fixture(scope="module")
def pipelines(session):
    X, y = session
    return {name: pipe.fit(X, y) for name, pipe in comparison_pipelines(lut_resolution=16).items()}


@pytest.mark.parametrize("fmt", ["shadow-xml", "shadow-yaml", "kit"])
def test_the_isosurface_is_refused_saying_why_and_what_to_write(tmp_path, pipelines, fmt):
    with pytest.raises(ValueError, match=r"zero-abduction surface S0.*comparison_pipelines\(\)\['linear'\]"):
        export_calibration(pipelines["isosurface"], tmp_path / "iso.cal", format=fmt)
    assert not (tmp_path / "iso.cal").exists()


def test_a_two_point_calibration_is_no_graspit_map(tmp_path, pipelines):
    with pytest.raises(ValueError, match="DOFs of GraspIt!'s human hand.*write it as 'shadow-xml'"):
        export_calibration(pipelines["linear"], tmp_path / "g.txt", format="graspit")


def test_the_regression_baseline_exports_at_its_static_limits(tmp_path, pipelines, session):
    X, _ = session
    again = import_calibration(export_calibration(pipelines["regression"], tmp_path / "r.cal", format="kit"))
    np.testing.assert_allclose(again.transform(X).to_numpy(), pipelines["regression"].transform(X).to_numpy(),
                               rtol=0, atol=1e-9)


def test_a_calibration_of_some_sensors_only_is_refused(tmp_path, session):
    X, y = session
    flex_only = make_calibration_pipeline(LinearFlexCalibrator()).fit(X, y)
    with pytest.raises(ValueError, match="would reach .* as raw counts.*LinearAbductionCalibrator"):
        export_calibration(flex_only, tmp_path / "f.cal", format="shadow-xml")


def test_a_cross_coupled_map_is_refused_in_a_two_point_file(tmp_path, session):
    X, y = session
    full = LinearMapCalibrator(alpha=1e-3).fit(X, y)
    with pytest.raises(ValueError, match="cross-coupled map is no set of two-point lines"):
        export_calibration(full, tmp_path / "m.cal", format="kit")
    with pytest.raises(ValueError, match="rows are the robot's DOFs d0, d1"):
        export_calibration(full, tmp_path / "m.txt", format="graspit")


def test_kit_refuses_a_line_whose_points_lie_under_two_counts_apart(tmp_path):
    # Every joint 100 counts wide but index_mpj, whose points are counts 54 and 55: calibrated for Shadow.
    rows = [f"['{joint}', [[{(60 - 1) / 254!r},0.0],[{(160 - 1) / 254!r},90.0]]]," for sensor, joint in
            SHADOW_JOINT_NAMES.items() if sensor != "index_mpj"]
    rows.append(f"['G_IndexMPJ', [[{(54 - 1) / 254!r},0.0],[{(55 - 1) / 254!r},90.0]]],")
    path = write(tmp_path, "{'cyberglove_calibration': [\n" + "\n".join(rows) + "\n]}", "steep.yaml")
    calib = import_calibration(path)
    assert calib[0].points_["index_mpj"]["readings"] == [54.0, 55.0]
    with pytest.raises(ValueError, match=r"less than 2 counts apart.*index_mpj \(54 and 55\).*'shadow-xml'"):
        export_calibration(calib, tmp_path / "steep.cal", format="kit")
    assert not (tmp_path / "steep.cal").exists()


def test_an_unknown_format_is_refused(tmp_path, pipelines):
    with pytest.raises(ValueError, match="format must be one of shadow-xml, shadow-yaml, kit, graspit"):
        export_calibration(pipelines["linear"], tmp_path / "x", format="vhand")
    with pytest.raises(ValueError, match="format must be 'auto' or one of"):
        import_calibration(tmp_path / "x", format="vhand")
