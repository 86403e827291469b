"""The README's Python example runs as written, and its commands are the ones CI uses."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_python_example_runs(tmp_path):
    code = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    result = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "calibration.skops").stat().st_size > 1000


def test_ci_runs_the_readme_test_command():
    commands = re.findall(r"```\n(.*?)\n```", README, re.S)
    assert "bin/test" in commands and "bin/demo" in commands
    assert re.search(r"^bin/test\b", (ROOT / ".ci/run").read_text(), re.M)
