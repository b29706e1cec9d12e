# shellcheck shell=bash
# `step NAME` prints a heading and how long the previous step took; `steps_done` closes the
# list with the total (`steps_done "all passed"`), so a slow first run shows where its time went.
_steps_start=$SECONDS
_step_start=$SECONDS
_step_name=""

_step_elapsed() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

step() {
    [ -n "$_step_name" ] && printf '    (%s: %s)\n' "$_step_name" "$(_step_elapsed $((SECONDS - _step_start)))"
    _step_name="$*"
    _step_start=$SECONDS
    printf '\n==> %s\n' "$*"
}

steps_done() { # steps_done [WHAT]
    step "${1:-done} in $(_step_elapsed $((SECONDS - _steps_start)))"
}
