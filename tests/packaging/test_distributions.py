"""The wheel and the sdist hold what they must, and a bare ``pip install`` of the wheel runs the README and the demo.

Slow (a minute or two): builds with setuptools' own PEP 517 hooks, without build
isolation, so it needs no network beyond the package index pip already uses for
the wheel's dependencies.
"""

import fnmatch
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest

import glove_estimators

ROOT = Path(__file__).resolve().parents[2]
NAME = f"glove_estimators-{glove_estimators.__version__}"
# What a checkout may hold beside the sources, and no distribution may carry: names anywhere, paths from the top.
LOCAL_NAMES = (".git", ".venv", "build", "dist", "*.egg-info", ".hypothesis", ".pytest_cache", "__pycache__")
LOCAL_PATHS = ("demo-output", "docs/_build", "docs/auto_examples", "docs/gen_modules")
SHIPPED_TREES = ("tests", "docs", "examples", "benchmarks")

pytestmark = pytest.mark.slow


def _run(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, timeout=900, **kwargs)
    assert result.returncode == 0, f"{command} failed:\n{result.stdout[-3000:]}\n{result.stderr[-3000:]}"
    return result


def _clean_env():
    """The caller's environment, minus what would point a child interpreter at the checkout or at this venv."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}


def _is_local(relative: str) -> bool:
    parts = relative.split("/")
    return (any(fnmatch.fnmatch(part, name) for part in parts for name in LOCAL_NAMES)
            or any(relative == path or relative.startswith(path + "/") for path in LOCAL_PATHS))


def _source_files(tree: Path, top: str) -> set[str]:
    relative = (path.relative_to(tree).as_posix() for path in (tree / top).rglob("*") if path.is_file())
    return {name for name in relative if not _is_local(name)}


def _copy_sources(tree: Path, copy: Path) -> None:
    def ignore(folder, names):
        return [n for n in names if _is_local((Path(folder) / n).relative_to(tree).as_posix())]

    shutil.copytree(tree, copy, ignore=ignore)


@pytest.fixture(scope="module")
def dists(tmp_path_factory):
    """Wheel and sdist built from a copy of the checkout, with build junk planted in it."""
    tree = tmp_path_factory.mktemp("source") / "glove_estimators"
    _copy_sources(ROOT, tree)
    for junk in ("docs/_build/html/index.html", "docs/auto_examples/index.rst", "docs/gen_modules/x.rst",
                 "tests/__pycache__/stale.cpython-311.pyc", "demo-output/x.csv",
                 "glove_estimators/__pycache__/stale.cpython-311.pyc"):
        (tree / junk).parent.mkdir(parents=True, exist_ok=True)
        (tree / junk).write_text("junk")
    out = tmp_path_factory.mktemp("dist")
    for hook in ("build_sdist", "build_wheel"):  # one process per hook, as a build frontend calls them
        _run([sys.executable, "-c", f"import sys, setuptools.build_meta as b; b.{hook}(sys.argv[1])", str(out)],
             cwd=tree, env=_clean_env())
    (sdist,), (wheel,) = out.glob("*.tar.gz"), out.glob("*.whl")
    return {"tree": tree, "sdist": sdist, "wheel": wheel}


def test_the_wheel_ships_the_package_typed_and_licensed_without_tests(dists):
    with zipfile.ZipFile(dists["wheel"]) as wheel:
        names = wheel.namelist()
        metadata = wheel.read(f"{NAME}.dist-info/METADATA").decode()
        entry_points = wheel.read(f"{NAME}.dist-info/entry_points.txt").decode()
    assert "glove_estimators/py.typed" in names
    assert f"{NAME}.dist-info/licenses/LICENSE" in names
    assert "glove_estimators/io/protocols/_framing.py" in names
    assert not [n for n in names if n.startswith(("tests/", "docs/", "examples/", "benchmarks/"))]
    assert not [n for n in names if "__pycache__" in n or n.endswith(".pyc")]
    assert "License-Expression: BSD-3-Clause" in metadata
    assert "Classifier: License ::" not in metadata
    assert "Classifier: Typing :: Typed" in metadata
    assert re.search(r"^Requires-Dist: skops>=", metadata, re.M)  # deployment files need no extra
    for extra in ("plot", "fast", "dask", "parquet", "deploy"):
        assert f"Provides-Extra: {extra}" in metadata
    assert "glove-calibrate = glove_estimators.cli:main" in entry_points


def test_the_sdist_holds_tests_docs_examples_benchmarks_and_the_licence(dists):
    with tarfile.open(dists["sdist"]) as sdist:
        names = {n.removeprefix(f"{NAME}/") for n in sdist.getnames()}
        pkg_info = sdist.extractfile(f"{NAME}/PKG-INFO").read().decode()
    for top in SHIPPED_TREES:
        missing = _source_files(dists["tree"], top) - names
        assert not missing, f"the sdist lacks {sorted(missing)[:5]}"
    for required in ("LICENSE", "README.md", "pyproject.toml", "MANIFEST.in", "glove_estimators/py.typed",
                     "bin/test", "bin/demo", "bin/_venv.sh", ".ci/run", "conftest.py"):
        assert required in names
    # setuptools puts its own egg-info in every sdist; nothing else local may follow.
    assert [n for n in names if _is_local(n) and not n.startswith("glove_estimators.egg-info")] == []
    assert "License-Expression: BSD-3-Clause" in pkg_info


BARE_INSTALL_CHECKS = r"""
import importlib.util, json
import pandas as pd
import glove_estimators
from glove_estimators import MissingExtraError
errors = {}
def refused(extra, call):
    try:
        call()
    except MissingExtraError as error:
        errors[extra] = str(error)
from glove_estimators.maths import set_lookup_backend
from glove_estimators.plotting import plot_hand_postures
from glove_estimators.scale_out import calibrate_dask_dataframe
refused("plot", lambda: plot_hand_postures({"flat": pd.DataFrame({"index_mpj": [0.0]})}))
refused("fast", lambda: set_lookup_backend("numba"))
refused("dask", lambda: calibrate_dask_dataframe(None, None))
refused("parquet", lambda: glove_estimators.read_recording("archive.parquet"))
print(json.dumps({"file": glove_estimators.__file__, "errors": errors,
                  "extras_present": [m for m in ("matplotlib", "numba", "dask", "pyarrow")
                                     if importlib.util.find_spec(m)]}))
"""


def test_a_bare_install_of_the_wheel_runs_the_readme_and_the_demo(dists, tmp_path):
    env = _clean_env()
    venv = tmp_path / "venv"
    _run([sys.executable, "-m", "venv", str(venv)], env=env)
    python, scripts = venv / "bin" / "python", venv / "bin"
    _run([str(python), "-m", "pip", "install", "--disable-pip-version-check", str(dists["wheel"])], env=env)
    work = tmp_path / "elsewhere"  # not the source tree: only the installed package can be imported
    work.mkdir()

    report = json.loads(_run([str(python), "-c", BARE_INSTALL_CHECKS], cwd=work, env=env).stdout)
    assert Path(report["file"]).is_relative_to(venv)
    assert report["extras_present"] == []  # else the checks below would prove nothing
    for extra in ("plot", "fast", "dask", "parquet"):
        message = report["errors"].get(extra, "")
        assert f"pip install 'glove_estimators[{extra}]'" in message and "\n" not in message

    example = re.search(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), re.S).group(1)
    _run([str(python), "-c", example], cwd=work, env=env)
    assert (work / "calibration.skops").stat().st_size > 1000

    demo = _run([str(scripts / "glove-calibrate"), "demo", "--repetitions", "2", "-o", str(work / "demo")],
                cwd=work, env=env)
    assert (work / "demo" / "calibration.skops").is_file()
    assert "Traceback" not in demo.stderr
    skipped = [line for line in demo.stderr.splitlines() if "figures skipped" in line]
    assert len(skipped) == 1 and "pip install 'glove_estimators[plot]'" in skipped[0]

    inspect = _run([str(scripts / "glove-calibrate"), "inspect", str(work / "demo" / "calibration.skops")],
                   cwd=work, env=env)
    assert "isosurface" in inspect.stdout.lower()
