"""The real-data example: it draws the vendor logs' abduction against the flexion, or says why it cannot."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "plot_vendor_abduction_coupling.py"


def run(tmp_path, shared):
    env = {**os.environ, "GLOVE_SHARED_DIR": str(shared), "GLOVE_FIGURES_DIR": str(tmp_path)}
    return subprocess.run([sys.executable, str(EXAMPLE)], capture_output=True, text=True, env=env, timeout=300)


def test_without_the_shared_folder_it_says_why_and_draws_nothing(tmp_path):
    pytest.importorskip("matplotlib")
    result = run(tmp_path, tmp_path / "absent")
    assert result.returncode == 0, result.stderr
    assert "skipped: the vendor logs are not here" in result.stdout
    assert not list(tmp_path.glob("*.png"))


def test_on_the_vendor_logs_the_abduction_follows_the_flexion(tmp_path, shared_data):
    pytest.importorskip("matplotlib")
    result = run(tmp_path, shared_data.parent)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "vendor_abduction_coupling.png").stat().st_size > 10_000
    # Section 4's prediction: some vendor abduction moves strongly with its neighbours' flexion.
    correlations = [abs(float(line.split("r = ")[1].split(",")[0])) for line in result.stdout.splitlines()
                    if "r = " in line]
    assert len(correlations) == 6 and max(correlations) > 0.7
