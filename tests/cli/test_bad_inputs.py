"""Every kind of bad input to glove-calibrate: one line on stderr, exit 2 for a usage error, 1 for a failure.

The cases run ``main(argv)`` in this process on real files written by the
library; a few run the ``glove-calibrate`` console script as a user would.
Messages of the modules below the CLI (the recording reader, ``load``) may
change wording, so for those only the form and the exit status are checked.
"""

import json
import os
import shutil
import socket
import subprocess
import sys
from pathlib import Path

import pytest
import skops.io
import sklearn
from sklearn.preprocessing import StandardScaler

import glove_estimators
import glove_estimators.cli as cli
from glove_estimators import comparison_pipelines, save
from glove_estimators._persistence import FILE_FORMAT, FORMAT_VERSION
from glove_estimators.cli import main
from glove_estimators.recordings import write_recording

USAGE, FAILURE = 2, 1
COMMANDS = {"demo", "record", "fit", "apply", "stream", "rezero", "inspect", "convert"}


@pytest.fixture(scope="module")
def files(simulated_session, tmp_path_factory):
    """Good and bad files, by name: the good ones written by the library, the bad ones made from them."""
    folder = tmp_path_factory.mktemp("inputs")
    X, y = simulated_session(seed=3, n_repetitions=2)
    session = write_recording(folder / "session.csv", X, y)
    train = ~y["motion"].str.startswith("wedge")
    paths = {
        "folder": folder,
        "session": session,
        "linear": save(comparison_pipelines()["linear"].fit(X[train], y[train]), folder / "linear.skops"),
        "foreign": folder / "foreign.skops",
        "missing": folder / "no-such-file.csv",
        "missing_folder": folder / "no-such-folder" / "out.csv",
        "a_file": session,
    }
    skops.io.dump({"something": "else"}, folder / "not_a_calibration.skops")
    versions = {"library_version": glove_estimators.__version__, "sklearn_version": sklearn.__version__}
    # A calibration file's payload around a foreign estimator, written as save would write it were it to accept one.
    skops.io.dump({"format": FILE_FORMAT, "format_version": FORMAT_VERSION, "metadata": json.dumps(versions),
                   "estimator": StandardScaler().fit(X)}, paths["foreign"])
    paths["not_a_calibration"] = folder / "not_a_calibration.skops"

    def make(name, data):
        path = folder / name
        path.write_bytes(data)
        paths[Path(name).stem] = path
        return path

    csv_text = session.read_bytes()
    make("garbage.bin", bytes(range(256)) * 64)
    make("non_utf8.csv", b"time_s,index_mpj,middle_mpj\n0.0,\xff\xfe,12\n")
    make("empty.csv", b"")
    make("other_columns.csv", b"time,a,b\n0.0,1,2\n")
    make("text_in_counts.csv", b"time_s,index_mpj,middle_mpj\n0.0,10,twelve\n")
    # A recording cut short mid-line, with its sidecar intact.
    make("truncated.csv", csv_text[: len(csv_text) // 3])
    shutil.copy(session.with_suffix(".json"), folder / "truncated.json")
    # A recording whose sidecar was cut short.
    make("damaged_sidecar.csv", csv_text)
    make("damaged_sidecar.json", session.with_suffix(".json").read_bytes()[:200])
    return paths


# (case id, argv with {name} standing for a file of the fixture, exit status, words the message must hold or None)
CASES = [
    # --- usage errors: out-of-range or inconsistent arguments, refused by argparse or before any work
    ("fit-cv-0", "fit {session} --cv 0", USAGE, "--cv"),
    ("fit-cv-1", "fit {session} --cv 1", USAGE, "at least 2 folds"),
    ("fit-cv-text", "fit {session} --cv five", USAGE, "--cv"),
    ("fit-jobs-0", "fit {session} --jobs 0", USAGE, "--jobs"),
    ("fit-jobs-minus-2", "fit {session} --jobs -2", USAGE, "-1 for all cores"),
    ("fit-grid-1", "fit {session} --grid-lut 1,8", USAGE, "--grid-lut"),
    ("fit-grid-linear", "fit {session} --grid-lut 8,16 --method linear", USAGE, "--method isosurface"),
    ("fit-unknown-method", "fit {session} --method cubic", USAGE, "--method"),
    ("fit-no-recording", "fit", USAGE, "recording"),
    ("apply-chunk-0", "apply {linear} {session} --chunk 0", USAGE, "--chunk"),
    ("apply-chunk-negative", "apply {linear} {session} --chunk -5", USAGE, "--chunk"),
    ("stream-frames-negative", "stream {linear} --emulate --frames -1", USAGE, "--frames"),
    ("stream-rate-0", "stream {linear} --emulate --rate 0", USAGE, "--rate"),
    ("stream-rate-inf", "stream {linear} --emulate --rate inf", USAGE, "--rate"),
    ("stream-time-scale-0", "stream {linear} --emulate --time-scale 0", USAGE, "--time-scale"),
    ("stream-time-scale-nan", "stream {linear} --emulate --time-scale nan", USAGE, "--time-scale"),
    ("stream-udp-no-port", "stream {linear} --emulate --udp nowhere", USAGE, "HOST:PORT"),
    ("stream-udp-port-0", "stream {linear} --emulate --udp 127.0.0.1:0", USAGE, "HOST:PORT"),
    ("stream-udp-port-too-big", "stream {linear} --emulate --udp 127.0.0.1:70000", USAGE, "65535"),
    ("stream-udp-no-host", "stream {linear} --emulate --udp :9000", USAGE, "HOST:PORT"),
    ("stream-udp-and-output", "stream {linear} --emulate --udp 127.0.0.1:9000 -o {missing}", USAGE, "not allowed"),
    ("stream-no-glove", "stream {linear}", USAGE, "--port --emulate"),
    ("stream-port-and-emulate", "stream {linear} --port /dev/null --emulate", USAGE, "not allowed"),
    ("record-repetitions-0", "record --emulate --repetitions 0", USAGE, "--repetitions"),
    ("record-seed-negative", "record --emulate --seed -1", USAGE, "--seed"),
    ("record-hold-0", "record --emulate --hold-seconds 0", USAGE, "--hold-seconds"),
    ("record-motion-negative", "record --emulate --motion-seconds -4", USAGE, "--motion-seconds"),
    ("record-hold-under-a-frame", "record --emulate --hold-seconds 0.001 -o {missing}", USAGE, "less than one frame"),
    ("record-wedge-0", "record --emulate --wedge-deg 0", USAGE, "--wedge-deg"),
    ("record-not-a-csv-name", "record --emulate -o {folder}/session.txt", USAGE, ".csv"),
    ("demo-repetitions-1", "demo --repetitions 1", USAGE, "--repetitions"),
    ("demo-repetitions-0", "demo --repetitions 0", USAGE, "--repetitions"),
    ("no-such-command", "calibrate-everything", USAGE, "invalid choice"),
    ("no-such-option", "inspect {linear} --verbose", USAGE, "--verbose"),
    # --- failures: inputs that are missing, unreadable, malformed or of the wrong kind
    ("fit-missing-recording", "fit {missing} -o {folder}/c.skops", FAILURE, "no-such-file.csv"),
    ("fit-folder-as-recording", "fit {folder} -o {folder}/c.skops", FAILURE, None),
    ("fit-garbage", "fit {garbage} -o {folder}/c.skops", FAILURE, None),
    ("fit-truncated", "fit {truncated} -o {folder}/c.skops", FAILURE, "truncated.csv"),
    ("fit-damaged-sidecar", "fit {damaged_sidecar} -o {folder}/c.skops", FAILURE, "damaged_sidecar"),
    ("apply-garbage", "apply {linear} {garbage} -o {folder}/a.csv", FAILURE, "garbage.bin"),
    ("apply-non-utf8", "apply {linear} {non_utf8} -o {folder}/a.csv", FAILURE, "non_utf8.csv"),
    ("apply-empty", "apply {linear} {empty} -o {folder}/a.csv", FAILURE, "empty.csv"),
    ("apply-other-columns", "apply {linear} {other_columns} -o {folder}/a.csv", FAILURE, "not glove sensor names"),
    ("apply-text-in-counts", "apply {linear} {text_in_counts} -o {folder}/a.csv", FAILURE, "'twelve'"),
    ("apply-truncated", "apply {linear} {truncated} -o {folder}/a.csv", FAILURE, "truncated.csv"),
    ("apply-folder-as-recording", "apply {linear} {folder} -o {folder}/a.csv", FAILURE, "is a folder"),
    ("apply-missing-recording", "apply {linear} {missing} -o {folder}/a.csv", FAILURE, "no such file"),
    ("rezero-garbage-flat", "rezero {linear} {garbage} -o {folder}/r.skops", FAILURE, "garbage.bin"),
    # --- failures: calibration files that are not calibrations
    ("apply-missing-calibration", "apply {folder}/none.skops {session} -o {folder}/a.csv", FAILURE, "none.skops"),
    ("apply-garbage-calibration", "apply {garbage} {session} -o {folder}/a.csv", FAILURE, "garbage.bin"),
    ("apply-recording-as-calibration", "apply {session} {session} -o {folder}/a.csv", FAILURE, "session.csv"),
    ("apply-skops-not-calibration", "apply {not_a_calibration} {session} -o {folder}/a.csv", FAILURE, None),
    ("apply-foreign-estimator", "apply {foreign} {session} -o {folder}/a.csv", FAILURE, "foreign.skops"),
    ("rezero-foreign-estimator", "rezero {foreign} {session} -o {folder}/r.skops", FAILURE, "foreign.skops"),
    ("stream-foreign-estimator", "stream {foreign} --emulate --frames 1", FAILURE, "foreign.skops"),
    ("inspect-foreign-estimator", "inspect {foreign}", FAILURE, "foreign.skops"),
    ("stream-garbage-calibration", "stream {garbage} --emulate --frames 1", FAILURE, "garbage.bin"),
    # --- failures: outputs that cannot be written, found before any long work
    ("fit-output-folder-missing", "fit {session} -o {missing_folder}", FAILURE, "does not exist"),
    ("fit-output-is-a-folder", "fit {session} -o {folder}", FAILURE, "is a folder"),
    ("apply-output-folder-missing", "apply {linear} {session} -o {missing_folder}", FAILURE, "does not exist"),
    ("rezero-output-folder-missing", "rezero {linear} {session} -o {missing_folder}", FAILURE, "does not exist"),
    ("record-output-folder-missing", "record --emulate -o {missing_folder}", FAILURE, "does not exist"),
    ("stream-output-folder-missing", "stream {linear} --emulate -o {missing_folder}", FAILURE, "does not exist"),
    ("demo-output-is-a-file", "demo -o {a_file}", FAILURE, "not a folder"),
]


def run(argv, capsys):
    status = main(argv)
    out, err = capsys.readouterr()
    return status, out, err


def assert_one_error_line(err, command):
    prefix = f"glove-calibrate {command}: error: " if command else "glove-calibrate: error: "
    assert "Traceback" not in err
    assert err.endswith("\n") and err.count("\n") == 1, err  # one line, and nothing printed before it
    assert err.startswith(prefix), err


@pytest.mark.parametrize("argv, status, words", [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_a_bad_input_gets_one_line_and_its_exit_status(argv, status, words, files, capsys):
    tokens = [token.format(**files) for token in argv.split()]
    got, out, err = run(tokens, capsys)
    command = tokens[0] if tokens[0] in COMMANDS else None
    assert got == status, err
    assert_one_error_line(err, command)
    if words is not None:
        assert words in err
    assert out == ""  # nothing was done: no progress, no result
    assert not (files["folder"] / "a.csv").exists() and not (files["folder"] / "c.skops").exists()


def test_the_command_name_in_the_message_is_the_one_run(files, capsys):
    status, _, err = run(["apply", str(files["linear"]), str(files["garbage"]), "-o", str(files["folder"] / "x.csv")],
                         capsys)
    assert status == FAILURE and err.startswith("glove-calibrate apply: error: ")


def _read_only_folder(tmp_path):
    """A folder this process cannot write in, or None (root writes everywhere a mode bit forbids)."""
    folder = tmp_path / "read-only"
    folder.mkdir()
    folder.chmod(0o555)
    try:
        (folder / "probe").touch()
    except PermissionError:
        return folder
    (folder / "probe").unlink()
    return None


@pytest.mark.parametrize("where", ["chmod", "sysfs"])
def test_a_read_only_output_folder_is_refused_before_the_work(where, files, tmp_path, capsys):
    if where == "chmod":
        folder = _read_only_folder(tmp_path)
        if folder is None:
            pytest.skip("running as root: a folder's mode bits do not stop root from writing")
    else:
        folder = Path("/sys")
        if not sys.platform.startswith("linux") or not folder.is_dir():
            pytest.skip("/sys, a folder where no one creates files, is Linux only")
    for argv in (["fit", str(files["session"]), "-o", str(folder / "c.skops")],
                 ["apply", str(files["linear"]), str(files["session"]), "-o", str(folder / "a.csv")],
                 ["record", "--emulate", "-o", str(folder / "s.csv")],
                 ["demo", "-o", str(folder / "demo")]):
        status, out, err = run(argv, capsys)
        assert status == FAILURE, (argv, err)
        assert_one_error_line(err, argv[0])
        assert str(folder) in err and out == ""
    if where == "chmod":
        folder.chmod(0o755)
        assert list(folder.iterdir()) == []  # the writability probe left nothing behind


def test_an_unresolvable_udp_host_fails_before_the_glove_opens(files, capsys):
    status, out, err = run(["stream", str(files["linear"]), "--emulate", "--frames", "5",
                            "--udp", "no-such-host.invalid:9000"], capsys)
    assert status == FAILURE
    assert_one_error_line(err, "stream")  # alone: the emulated glove was never started
    assert "cannot resolve 'no-such-host.invalid'" in err


def test_udp_to_a_port_where_nothing_listens_keeps_streaming(files, capsys):
    closed = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    closed.bind(("127.0.0.1", 0))
    port = closed.getsockname()[1]
    closed.close()  # a real port on this machine where nothing listens: the kernel refuses the datagrams
    status, out, err = run(["stream", str(files["linear"]), "--emulate", "--frames", "40", "--time-scale", "5",
                            "--udp", f"127.0.0.1:{port}"], capsys)
    assert status == 0, err
    assert "Traceback" not in err and "error" not in err
    assert f"nothing listens on 127.0.0.1:{port} yet" in err
    assert "stopped after 40 frames" in err


def test_an_unexpected_exception_is_one_line_with_a_hint_and_debug_shows_it(files, monkeypatch, capsys):
    def broken(args):
        raise RuntimeError("the disk caught fire\nwhile reading")

    monkeypatch.setattr(cli, "command_inspect", broken)
    status, _, err = run(["inspect", str(files["linear"])], capsys)
    assert status == FAILURE
    assert_one_error_line(err, "inspect")
    assert "the disk caught fire; while reading" in err and "unexpected RuntimeError" in err and "--debug" in err
    for argv in (["--debug", "inspect", str(files["linear"])], ["inspect", "--debug", str(files["linear"])]):
        with pytest.raises(RuntimeError, match="disk caught fire"):
            main(argv)


def test_a_warning_is_one_line_too(files, monkeypatch, capsys):
    import warnings

    def warns(args):
        warnings.warn("this calibration was written\nby another version", UserWarning)
        return 0

    monkeypatch.setattr(cli, "command_inspect", warns)
    status, _, err = run(["inspect", str(files["linear"])], capsys)
    assert status == 0
    assert err == "glove-calibrate inspect: warning: this calibration was written; by another version\n"


# --- as a user runs it: the console script of the venv -------------------------------------------------------


@pytest.fixture(scope="module")
def console_script():
    script = Path(sys.executable).with_name("glove-calibrate" + (".exe" if os.name == "nt" else ""))
    if not script.exists():
        pytest.skip(f"no glove-calibrate console script beside {sys.executable}")
    return script


@pytest.mark.parametrize("argv, status", [
    ("fit {session} --cv 0", USAGE),
    ("apply {linear} {session} --chunk -1", USAGE),
    ("inspect {garbage}", FAILURE),
    ("apply {foreign} {session} -o {folder}/a.csv", FAILURE),
    ("fit {session} -o {missing_folder}", FAILURE),
], ids=["cv-0", "chunk-negative", "inspect-garbage", "foreign-estimator", "output-folder-missing"])
def test_the_console_script_answers_in_one_line(argv, status, console_script, files):
    tokens = [token.format(**files) for token in argv.split()]
    result = subprocess.run([str(console_script), *tokens], capture_output=True, text=True, timeout=300)
    assert result.returncode == status, result.stderr
    assert_one_error_line(result.stderr, tokens[0])
    assert result.stdout == ""


def test_the_console_script_with_debug_shows_the_traceback(console_script, files):
    result = subprocess.run([str(console_script), "--debug", "inspect", str(files["garbage"])],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == FAILURE
    assert result.stderr.startswith("Traceback") and "CommandError" in result.stderr


def test_a_reader_that_stops_reading_ends_the_stream_quietly(console_script, files):
    """``glove-calibrate stream ... | head -3``: the closed pipe ends the command, with no error."""
    process = subprocess.Popen([str(console_script), "stream", str(files["linear"]), "--emulate",
                                "--time-scale", "5"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    lines = [process.stdout.readline() for _ in range(3)]
    process.stdout.close()
    try:
        _, err = process.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        process.kill()
        raise
    assert lines[0].startswith(b"host_time,") and all(line.endswith(b"\n") for line in lines)
    assert process.returncode == 0, err
    assert b"Traceback" not in err and b"error" not in err
