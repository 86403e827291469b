"""Test-wide settings: hypothesis profiles and the shared real-data location."""

import os
from pathlib import Path

import matplotlib
import pytest
from hypothesis import HealthCheck, settings

matplotlib.use("Agg")

# deadline=None: a shared 2-core runner must not turn slowness into failures.
settings.register_profile("dev", deadline=None, max_examples=100)
settings.register_profile("ci", deadline=None, max_examples=200, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile("ci" if os.environ.get("CI") else "dev")

#: The workplace's shared folder, beside the checkout. Absent on a user's fresh clone.
SHARED = Path(os.environ.get("GLOVE_SHARED_DIR", Path(__file__).resolve().parents[2] / "shared"))


@pytest.fixture
def shared_data():
    """Folder of the real recordings in ``../shared/data``.

    Skips when it is absent, unless GLOVE_REQUIRE_SHARED_DATA=1 (set by
    .ci/run), which turns the skip into a failure.
    """
    folder = SHARED / "data"
    if not folder.is_dir():
        if os.environ.get("GLOVE_REQUIRE_SHARED_DATA") == "1":
            pytest.fail(f"GLOVE_REQUIRE_SHARED_DATA=1 but {folder} does not exist")
        pytest.skip(f"real recordings not available ({folder} missing; they live beside the checkout in shared/)")
    return folder
