#!/usr/bin/env bash
# Build the HTML docs with every warning an error; runs the gallery examples (about a minute).
# Usage: docs/build.sh [extra sphinx-build options]; the venv's sphinx-build when there is one.
set -euo pipefail
cd "$(dirname "$0")/.."
SPHINX_BUILD=sphinx-build
if [[ -x .venv/bin/sphinx-build ]]; then SPHINX_BUILD=.venv/bin/sphinx-build; fi
exec "$SPHINX_BUILD" -W --keep-going -b html "$@" docs docs/_build/html
