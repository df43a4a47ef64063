#!/usr/bin/env python3
"""Wall time and peak resident memory of `plan`, `analyze` and `validate` on generated pathological
tasks: what the time limit and the memory bound hold (README, "Limits").

    scripts/bench-limits.py [--bin target/release/pddl-forge] [--runs 3] [--timeout 5] [--only NAME]
    scripts/bench-limits.py --write DIR      (only write the tasks, one directory each)

Build the release binary first (`cargo build --release`). Each command runs `--runs` times under
/usr/bin/time -v; the table gives the medians of the wall time and of the peak RSS, the exit code
and the status the JSON output reports (`validate` gets the same `--timeout`). Tasks:

  pre-N          one STRIPS action with N ground preconditions (p o1) ... (p oN)
  forall-pre-N   one action whose precondition is (forall (?x - thing) (p ?x)) over N objects
  forall-goal-N  the goal (forall (?x - thing) (p ?x)) over N objects
  effects-N      one action with eight (forall (?x ?y - thing) (rK ?x ?y)) effects over N objects
                 (N*N each, under the expansion bound; together 8*N*N ground adds)
"""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))


def objects(n):
    return " ".join(f"o{i}" for i in range(1, n + 1))


def task_pre(n):
    pre = " ".join(f"(p o{i})" for i in range(1, n + 1))
    init = " ".join(f"(p o{i})" for i in range(2, n + 1))
    domain = f"""(define (domain wide) (:requirements :strips :typing) (:types thing)
  (:predicates (p ?x - thing) (done))
  (:action fix :parameters (?x - thing) :precondition (and) :effect (p ?x))
  (:action finish :parameters () :precondition (and {pre}) :effect (done)))"""
    problem = f"""(define (problem w) (:domain wide) (:objects {objects(n)} - thing)
  (:init {init}) (:goal (done)))"""
    return domain, problem, "(fix o1)\n(finish)\n"


def task_forall_pre(n):
    domain = """(define (domain wide) (:requirements :adl :typing) (:types thing)
  (:predicates (p ?x - thing) (done))
  (:action fix :parameters (?x - thing) :precondition (and) :effect (p ?x))
  (:action finish :parameters () :precondition (forall (?x - thing) (p ?x)) :effect (done)))"""
    init = " ".join(f"(p o{i})" for i in range(2, n + 1))
    problem = f"""(define (problem w) (:domain wide) (:objects {objects(n)} - thing)
  (:init {init}) (:goal (done)))"""
    return domain, problem, "(fix o1)\n(finish)\n"


def task_forall_goal(n):
    domain = """(define (domain wide) (:requirements :adl :typing) (:types thing)
  (:predicates (p ?x - thing))
  (:action fix :parameters (?x - thing) :precondition (and) :effect (p ?x)))"""
    init = " ".join(f"(p o{i})" for i in range(2, n + 1))
    problem = f"""(define (problem w) (:domain wide) (:objects {objects(n)} - thing)
  (:init {init}) (:goal (forall (?x - thing) (p ?x))))"""
    return domain, problem, "(fix o1)\n"


def task_effects(n):
    preds = " ".join(f"(r{k} ?x ?y - thing)" for k in range(1, 9))
    effs = " ".join(f"(forall (?x ?y - thing) (r{k} ?x ?y))" for k in range(1, 9))
    domain = f"""(define (domain wide) (:requirements :adl :typing) (:types thing)
  (:predicates (ready) {preds})
  (:action blow :parameters () :precondition (ready) :effect (and {effs})))"""
    problem = f"""(define (problem w) (:domain wide) (:objects {objects(n)} - thing)
  (:init (ready)) (:goal (r8 o1 o{n})))"""
    return domain, problem, "(blow)\n"


MAKERS = {"pre": task_pre, "forall-pre": task_forall_pre, "forall-goal": task_forall_goal, "effects": task_effects}
DEFAULT = ["pre-700", "pre-1000", "forall-pre-700", "forall-goal-700", "effects-1300"]


def make(name):
    kind, _, n = name.rpartition("-")
    if kind not in MAKERS or not n.isdigit():
        raise SystemExit(f"unknown task {name!r}: one of {', '.join(k + '-N' for k in MAKERS)}")
    return MAKERS[kind](int(n))


def write(name, root):
    d = os.path.join(root, name)
    os.makedirs(d, exist_ok=True)
    domain, problem, plan = make(name)
    paths = [os.path.join(d, f) for f in ("domain.pddl", "problem.pddl", "plan.txt")]
    for p, text in zip(paths, (domain, problem, plan)):
        with open(p, "w") as f:
            f.write(text)
    return paths


def run_once(cmd):
    """(wall seconds, peak RSS in MiB, exit code, JSON status or '')."""
    r = subprocess.run(["/usr/bin/time", "-v"] + cmd, capture_output=True, text=True)
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", r.stderr)
    h, m, s = wall.groups()
    seconds = int(h or 0) * 3600 + int(m) * 60 + float(s)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", r.stderr).group(1)) / 1024
    code = r.returncode
    status = ""
    try:
        j = json.loads(r.stdout)
        status = (
            j.get("status")
            or (j.get("planner") or {}).get("status")
            or (f"stopped: {j['stopped']}" if j.get("stopped") else None)
            or ("valid" if j.get("valid") else (j.get("failure") or {}).get("kind", "invalid"))
        )
        if "analysis_stopped" in j and j["analysis_stopped"]:
            status += f" (analysis: {j['analysis_stopped']})"
    except (json.JSONDecodeError, AttributeError):
        status = r.stderr.strip().splitlines()[0][:60] if r.stderr.strip() else ""
    return seconds, rss, code, status


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default=os.path.join(HERE, "..", "target", "release", "pddl-forge"))
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=5.0)
    ap.add_argument("--only", action="append", help="a task name (repeatable)")
    ap.add_argument("--commands", default="plan,analyze,validate")
    ap.add_argument("--write", metavar="DIR", help="only write the tasks into DIR")
    a = ap.parse_args()
    names = a.only or DEFAULT
    if a.write:
        for n in names:
            print(" ".join(write(n, a.write)))
        return 0
    if not os.access(a.bin, os.X_OK):
        print(f"no binary at {a.bin} (cargo build --release)", file=sys.stderr)
        return 2
    print(f"| task | command | wall s (median of {a.runs}) | peak RSS MiB (median) | exit | status |")
    print("| --- | --- | --- | --- | --- | --- |")
    with tempfile.TemporaryDirectory() as root:
        for n in names:
            d, p, plan = write(n, root)
            for c in a.commands.split(","):
                files = [d, p, plan] if c == "validate" else [d, p]
                cmd = [a.bin, c, *files, "--timeout", str(a.timeout), "--format", "json"]
                runs = [run_once(cmd) for _ in range(a.runs)]
                wall = statistics.median(r[0] for r in runs)
                rss = statistics.median(r[1] for r in runs)
                codes = sorted({r[2] for r in runs})
                status = runs[-1][3]
                print(f"| {n} | {c} | {wall:.2f} | {rss:.0f} | {','.join(map(str, codes))} | {status} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
