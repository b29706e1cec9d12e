#!/usr/bin/env bash
# One tuning iteration (15 evaluations) of WmrController.fmu against WmrPyPlant.fmu: the Python
# driver, wmr-tuner with libpython preloaded, and wmr-tuner with keep_thread_state.so too, each
# on 1 and 2 threads; prints CPU (user + system) and wall seconds per evaluation and the mmap
# calls of one `simulate --plant` run. Needs `cargo xtask bundle`, the release tuner and
# scripts/python-env.sh's venv; builds the plant with build.sh. Wall times depend on the load
# of the machine, CPU times and the syscall counts much less.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
here="$repo_root/examples/pythonfmu_plant"
cd "$repo_root"
plant="$("$here/build.sh")"
py="$(scripts/python-env.sh)"
tuner="$repo_root/target/release/wmr-tuner"
libpython="$(python3 -c 'import sysconfig as s; print(s.get_config_var("LIBDIR") + "/" + s.get_config_var("LDLIBRARY"))')"
shim="$repo_root/target/keep_thread_state.so"
cc -shared -fPIC -O2 -o "$shim" "$here/keep_thread_state.c" -ldl
config="$here/plant.toml"
evaluations=15 # one iteration: the start, the 2·5 gradient runs and the line search's 4

per_evaluation() { # label, then the command
    local label="$1" times
    shift
    times="$(mktemp)"
    # Exit code 3 (no gains keeping the limits after one iteration) is expected here.
    /usr/bin/time -f '%U %S %e' -o "$times" "$@" >/dev/null 2>&1 || true
    read -r user sys wall < <(tail -n 1 "$times") # after any "exited with status" line
    rm -f "$times"
    printf '%-34s CPU %.3f s (user %.3f, system %.3f), wall %.3f s per evaluation\n' "$label" \
        "$(echo "($user + $sys) / $evaluations" | bc -l)" "$(echo "$user / $evaluations" | bc -l)" \
        "$(echo "$sys / $evaluations" | bc -l)" "$(echo "$wall / $evaluations" | bc -l)"
}

optimize=(optimize --config "$config" --plant "$plant" --max-iterations 1 --quiet)
for threads in 1 2; do
    per_evaluation "python driver, $threads worker(s)" \
        "$py" -m wmr_fmu optimize --scenario circle --plant "$plant" --plant-map "$config" \
        --max-iterations 1 --quiet --workers "$threads"
    per_evaluation "wmr-tuner, $threads thread(s)" \
        env LD_PRELOAD="$libpython" "$tuner" "${optimize[@]}" --threads "$threads"
    per_evaluation "wmr-tuner + shim, $threads thread(s)" \
        env LD_PRELOAD="$shim $libpython" "$tuner" "${optimize[@]}" --threads "$threads"
done

simulate=(simulate --config "$config" --plant "$plant")
for preload in "$libpython" "$shim $libpython"; do
    calls="$(strace -f -c -e trace=mmap,munmap env LD_PRELOAD="$preload" "$tuner" "${simulate[@]}" \
        2>&1 >/dev/null | awk '$NF == "mmap" { print $4 }')"
    echo "one simulate --plant run, LD_PRELOAD=\"$preload\": $calls mmap calls"
done
