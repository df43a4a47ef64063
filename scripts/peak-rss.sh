#!/usr/bin/env bash
# Measures the peak resident memory of the release binary's `plan` and `analyze` on generated
# blow-up tasks, and fails when one exceeds the 2 GiB bound plus slack (not a timed test: it checks
# memory, whatever the time).
#   scripts/peak-rss.sh [BINARY]     (default target/release/pddl-forge; build it first)
# Tasks: `six` (one action, 6 parameters over 40 objects, none bound by a precondition: 4.1e9
# instances, refused at its first binding, before any is stored), `five` (5 parameters over 25
# objects: 9.8e6 instances, about 3.2 GB, refused too) and `four` (5 over 20: 3.2e6 instances, about
# 1 GB, so it is grounded and the bound on the resident memory is what holds it).
set -euo pipefail
here="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$here/target/release/pddl-forge}"
[ -x "$bin" ] || { echo "no binary at $bin (cargo build --release)" >&2; exit 2; }
limit=$((2 * 1024 * 1024 * 1024))
slack=$((256 * 1024 * 1024))
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

gen() { # NAME PARAMS OBJECTS
    local vars="" objs="" i
    for ((i = 0; i < $2; i++)); do vars+=" ?p$i"; done
    for ((i = 1; i <= $3; i++)); do objs+=" o$i"; done
    mkdir -p "$work/$1"
    cat > "$work/$1/domain.pddl" <<PDDL
(define (domain blowup) (:requirements :strips :typing) (:types thing)
  (:predicates (ready) (done ?a - thing))
  (:action link :parameters ($vars - thing) :precondition (ready) :effect (done ?p0)))
PDDL
    cat > "$work/$1/problem.pddl" <<PDDL
(define (problem p) (:domain blowup) (:objects $objs - thing) (:init (ready)) (:goal (done o1)))
PDDL
}
gen six 6 40
gen five 5 25
gen four 5 20

fail=0
for task in six five four; do
    for cmd in plan analyze; do
        out="$work/$task-$cmd.out"
        # The peak resident memory of the child, from the kernel's accounting (ru_maxrss, KiB).
        peak_kib="$(python3 - "$bin" "$cmd" "$work/$task/domain.pddl" "$work/$task/problem.pddl" "$out" <<'PY'
import resource, subprocess, sys
binary, cmd, d, p, out = sys.argv[1:]
with open(out, "w") as f:
    subprocess.run([binary, cmd, d, p, "--timeout", "600"], stdout=f, stderr=subprocess.STDOUT)
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
PY
)"
        peak=$((peak_kib * 1024))
        first="$(grep -m1 -iE 'memory|timeout|plan|unsolvable|error' "$out" | cut -c1-160 || true)"
        printf '%-5s %-8s peak %6d MiB  %s\n' "$task" "$cmd" $((peak / 1024 / 1024)) "$first"
        if [ "$peak" -gt $((limit + slack)) ]; then
            echo "  FAIL: above 2 GiB + 256 MiB" >&2
            fail=1
        fi
    done
done
exit $fail
