"""``python -m glove_estimators.cli``, the same as ``glove-calibrate``."""

import sys

from . import main

sys.exit(main())
