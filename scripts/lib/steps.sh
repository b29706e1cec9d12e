# shellcheck shell=bash
# `step NAME` prints a heading and how long the previous step took, in wall time and in CPU
# time of the processes it waited for (on 2 cores a step that keeps both busy shows CPU ≈ 2 ×
# wall); `steps_done` closes the list with the total (`steps_done "all passed"`), so a slow
# first run shows where its time went.
_steps_start=$SECONDS
_step_start=$SECONDS
_step_name=""

_step_elapsed() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

# Sets _cpu to the CPU seconds (user + system) of every child waited for so far, from bash's
# `times`, run in this shell: a subshell ($(...)) has no children of its own to count.
_steps_times="$(mktemp)"
_children_cpu() {
    times >"$_steps_times"
    _cpu="$(awk 'function sec(t,  m) { m = t; sub(/m.*/, "", m); sub(/^[0-9]+m/, "", t)
        sub(/s$/, "", t); return m * 60 + t }
        NR == 2 { printf "%d", sec($1) + sec($2) }' "$_steps_times")"
}
_children_cpu
_step_cpu_start=$_cpu

step() {
    _children_cpu
    [ -n "$_step_name" ] && printf '    (%s: %s, cpu %s)\n' "$_step_name" \
        "$(_step_elapsed $((SECONDS - _step_start)))" "$(_step_elapsed $((_cpu - _step_cpu_start)))"
    _step_name="$*"
    _step_start=$SECONDS
    _step_cpu_start=$_cpu
    printf '\n==> %s\n' "$*"
}

steps_done() { # steps_done [WHAT]
    step "${1:-done} in $(_step_elapsed $((SECONDS - _steps_start)))"
    rm -f "$_steps_times"
}
