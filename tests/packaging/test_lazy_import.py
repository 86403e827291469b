"""The lazy top level: reading a recording does not load the estimators, scipy or the serial stack."""

import importlib
import json
import subprocess
import sys

import glove_estimators
from glove_estimators import simulate_session, write_recording

HEAVY = ("sklearn", "scipy", "serial")

READ_IN_A_FRESH_INTERPRETER = """
import json, sys
import glove_estimators
import glove_estimators.recordings
from glove_estimators import read_recording
recording = read_recording(sys.argv[1])
print(json.dumps({"shape": list(recording.X.shape), "labels": list(recording.y.columns),
                  "first": recording.X.iloc[0].tolist(), "loaded": sorted(sys.modules)}))
"""


def test_reading_a_recording_imports_neither_sklearn_nor_scipy_nor_serial(tmp_path):
    X, y = simulate_session(seed=0, n_repetitions=1)
    X, y = X.iloc[:120], y.iloc[:120]
    path = write_recording(tmp_path / "session.csv", X, y)
    result = subprocess.run([sys.executable, "-c", READ_IN_A_FRESH_INTERPRETER, str(path)],
                            capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert report["shape"] == list(X.shape)
    assert report["labels"] == list(y.columns)
    assert report["first"] == X.iloc[0].tolist()
    loaded = {name.split(".")[0] for name in report["loaded"]}
    assert not loaded & set(HEAVY), f"reading a recording imported {sorted(loaded & set(HEAVY))}"
    assert "pandas" in loaded  # the check above would pass vacuously if nothing had been read


def test_the_bare_import_loads_no_subpackage():
    code = "import sys, glove_estimators; print(sorted(m for m in sys.modules if m.startswith('glove_estimators')))"
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert result.stdout.strip() == "['glove_estimators', 'glove_estimators._lazy', 'glove_estimators._version']"


def test_the_emulator_and_the_protocols_load_without_the_estimators():
    # What a spawned emulated glove imports: without sklearn it starts in half the time.
    code = ("import sys; from glove_estimators.io import GloveEmulator, CyberGloveParser; "
            "print(sorted({m.split('.')[0] for m in sys.modules} & {'sklearn', 'scipy'}))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert result.stdout.strip() == "[]"


def test_every_public_name_resolves_and_dir_lists_it():
    assert len(glove_estimators.__all__) == len(set(glove_estimators.__all__))
    listed = dir(glove_estimators)
    for name in glove_estimators.__all__:
        assert name in listed
        home = importlib.import_module(f"glove_estimators.{glove_estimators._EXPORTS.get(name, '_version')}")
        assert getattr(glove_estimators, name) is getattr(home, name), name


def test_subpackages_are_attributes_and_unknown_names_are_refused():
    assert glove_estimators.protocol.__name__ == "glove_estimators.protocol"
    assert "plotting" in dir(glove_estimators)
    try:
        glove_estimators.no_such_name
    except AttributeError as error:
        assert "no_such_name" in str(error)
    else:  # pragma: no cover
        raise AssertionError("an unknown name must raise AttributeError")


def test_star_import_gives_the_same_objects():
    namespace = {}
    exec("from glove_estimators import *", namespace)
    assert set(glove_estimators.__all__) <= set(namespace)
    assert namespace["read_recording"] is glove_estimators.recordings.read_recording
    assert namespace["MissingExtraError"] is glove_estimators._extras.MissingExtraError
    assert isinstance(namespace["CYBERGLOVE_22"], glove_estimators.GloveLayout)
