#!/usr/bin/env python3
"""Instructions executed by two builds of pddl-forge on the same `plan` runs, counted by valgrind.

Wall time on a shared machine is noisy; an instruction count is not (the same binary, input and
environment give the same count whatever else runs). This compares the current build with another
one (e.g. the build before a change, copied to /tmp) problem by problem, and prints each count, the
ratio current/other, and the median and extremes of the ratios.

  scripts/bench-instructions.py --other /tmp/pddl-forge-before [--set strips|adl]
                                [--domains gripper,logistics] [--max-seconds 0.3] [--json OUT.json]

Only problems the current build solves within --max-seconds (wall, measured first without valgrind)
are counted: valgrind runs about 50x slower. Needs valgrind and `cargo build --release`.
"""
import argparse, json, os, re, statistics, subprocess, sys, time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
BENCH_ADL = Path(os.environ.get("PDDL_FORGE_BENCHMARKS_ADL", BENCH.parent / "benchmarks-adl"))


def domains_of(set_name):
    """The domain lists of bench-planners.py, so both scripts measure the same problems."""
    import importlib.util
    spec = importlib.util.spec_from_file_location("bp", ROOT / "scripts" / "bench-planners.py")
    bp = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bp)
    return (bp.ADL_DOMAINS, BENCH_ADL) if set_name == "adl" else (bp.DEFAULT_DOMAINS, BENCH)


def instructions(binary, domain, problem):
    """Instructions of one `plan` run under callgrind, or None when valgrind reports none."""
    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", str(binary),
                        "plan", str(domain), str(problem), "--timeout", "600"],
                       stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    m = re.search(r"Collected : (\d+)", r.stderr)
    return int(m.group(1)) if m else None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--other", required=True, help="the other build's binary")
    ap.add_argument("--set", default="strips", choices=["strips", "adl"])
    ap.add_argument("--domains")
    ap.add_argument("--max-seconds", type=float, default=0.3)
    ap.add_argument("--json")
    ap.add_argument("--current", default=str(ROOT / "target" / "release" / "pddl-forge"),
                    help="this build's binary (default target/release/pddl-forge)")
    args = ap.parse_args()
    current = Path(args.current)
    doms, base = domains_of(args.set)
    if args.domains:
        doms = args.domains.split(",")
    rows = []
    print(f"{'problem':28} {'current':>14} {'other':>14} {'ratio':>7}")
    for d in doms:
        for prob in sorted((base / d).glob("p*.pddl")):
            dom = base / d / "domain.pddl"
            start = time.perf_counter()
            try:
                code = subprocess.run([str(current), "plan", str(dom), str(prob), "--timeout",
                                       str(args.max_seconds * 4)], stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL, timeout=args.max_seconds * 4 + 5).returncode
            except subprocess.TimeoutExpired:
                continue
            if code != 0 or time.perf_counter() - start > args.max_seconds:
                continue
            a, b = instructions(current, dom, prob), instructions(args.other, dom, prob)
            if not a or not b:
                continue
            name = f"{d}/{prob.stem}"
            rows.append({"problem": name, "current": a, "other": b, "ratio": a / b})
            print(f"{name:28} {a:>14,} {b:>14,} {a / b:>7.3f}", flush=True)
    if rows:
        r = [x["ratio"] for x in rows]
        worst = max(rows, key=lambda x: x["ratio"])
        print(f"{len(rows)} problems: median ratio current/other {statistics.median(r):.3f}, "
              f"min {min(r):.3f}, max {max(r):.3f} ({worst['problem']}); "
              f"{sum(1 for x in r if x > 1.0)} above 1.0")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
