# Shared by bin/test, bin/demo and .ci/run: create .venv once, reinstall when pyproject.toml changes.
# Each set-up step prints one line; pip's own output goes to .venv/install.log, which a failure names.
VENV_LOG=.venv/install.log

ensure_venv() {
    local extras="$1" stamp=".venv/.installed-$1"
    # A .venv made before the .ready mark existed is kept if its pip works.
    if [ ! -f .venv/.ready ] && [ -x .venv/bin/python ] && .venv/bin/python -m pip --version >/dev/null 2>&1; then
        touch .venv/.ready
    fi
    if [ ! -f .venv/.ready ]; then
        if ! python3 -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
            echo "error: glove_estimators needs Python 3.11 or newer as python3; found: $(python3 --version 2>&1)" >&2
            return 1
        fi
        echo "creating the virtual environment .venv (the first run takes a few minutes) ..." >&2
        rm -rf .venv
        if ! python3 -m venv .venv; then
            echo "error: python3 -m venv failed (on Debian/Ubuntu: apt-get install python3-venv)" >&2
            return 1
        fi
        _venv_pip "updating pip" install --upgrade pip || return 1
        touch .venv/.ready
    fi
    if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
        _venv_pip "installing glove_estimators[$extras] into .venv" install -e ".[$extras]" || return 1
        touch "$stamp"
    fi
}

# _venv_pip WHAT PIP-ARGS...: one line on stderr, pip's output appended to the log.
_venv_pip() {
    local what="$1" start
    shift
    echo "$what ..." >&2
    start=1
    [ -f "$VENV_LOG" ] && start=$(($(wc -l < "$VENV_LOG") + 1))
    echo "=== $(date -u '+%Y-%m-%d %H:%M:%S UTC') pip $*" >> "$VENV_LOG"
    if ! .venv/bin/python -m pip --disable-pip-version-check "$@" >> "$VENV_LOG" 2>&1; then
        echo "error: $what failed; pip's output is in $VENV_LOG, ending:" >&2
        tail -n "+$start" "$VENV_LOG" | grep -v '^[[:space:]]*$' | tail -n 1 | sed 's/^/  /' >&2
        return 1
    fi
}
