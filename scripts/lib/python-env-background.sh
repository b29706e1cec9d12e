# shellcheck shell=bash
# Creates the Python venv (scripts/python-env.sh) in the background. On a fresh machine pip
# spends minutes waiting on downloads while cargo keeps both cores busy, so running the two
# side by side costs the slower of them rather than both.
#   python_env_start            # early
#   python_env_wait; "$PYTHON_ENV" -m pytest ...   # where the venv is needed

python_env_start() {
    _python_env_out="$(mktemp -d)"
    scripts/python-env.sh >"$_python_env_out/python" 2>"$_python_env_out/log" &
    _python_env_pid=$!
    # A failing build must not leave pip running behind it.
    trap 'kill "$_python_env_pid" 2>/dev/null || true' EXIT
}

# Sets PYTHON_ENV to the venv's python; on failure prints pip's log and returns 1.
python_env_wait() {
    local status=0
    wait "$_python_env_pid" || status=$?
    cat "$_python_env_out/log" >&2
    if [ $status -ne 0 ]; then
        echo "python-env: failed ($status)" >&2
        return 1
    fi
    PYTHON_ENV="$(cat "$_python_env_out/python")"
    rm -rf "$_python_env_out"
}
