# Shared by bin/test and bin/demo: create .venv once, reinstall when pyproject.toml changes.
ensure_venv() {
    local extras="$1" stamp=".venv/.installed-$1"
    if [ ! -x .venv/bin/python ]; then
        echo "creating virtual environment in .venv ..." >&2
        python3 -m venv .venv
        .venv/bin/python -m pip install -q --upgrade pip >&2
    fi
    if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
        echo "installing glove_estimators[$extras] into .venv ..." >&2
        .venv/bin/python -m pip install -q -e ".[$extras]" >&2
        touch "$stamp"
    fi
}
