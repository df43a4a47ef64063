#!/usr/bin/env python3
"""What a behaviour test suite costs against planning its problems one by one.

Writes a 20-case `*.ptest.json` over IPC problems of ../shared/benchmarks (every case names its own
domain and problem and expects `solvable`), then, in one sitting and alternating, runs
`pddl-forge test SUITE --format json` and `pddl-forge plan DOMAIN PROBLEM --format json` for each of
the 20 problems (whole processes, release build), `--rounds` times each. Prints the median wall time of
the suite, the median of the summed plan runs, and their ratio; and the suite's verdicts (every case must
pass, or the figures mean nothing and the script exits 1).

  scripts/bench-suite.py [--rounds 5] [--timeout 30] [--binary target/release/pddl-forge]

Needs `cargo build --release`.
"""
import argparse, json, os, statistics, subprocess, sys, tempfile, time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
# 20 IPC problems that each plan in well under a second and together in about one.
CASES = [("gripper", p) for p in ("p03", "p04", "p05", "p06")] + \
        [("logistics", p) for p in ("p03", "p04", "p05", "p06")] + \
        [("blocks-typed", p) for p in ("p03", "p04", "p05")] + \
        [("depots", p) for p in ("p01", "p02", "p03")] + \
        [("driverlog", p) for p in ("p02", "p03", "p04")] + \
        [("satellite", p) for p in ("p02", "p03", "p04")]


def timed(cmd):
    start = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    return time.perf_counter() - start, p


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--binary", default=str(ROOT / "target" / "release" / "pddl-forge"))
    args = ap.parse_args()
    exe = Path(args.binary)
    if not exe.exists():
        sys.exit("build first: cargo build --release")
    assert len(CASES) == 20
    with tempfile.TemporaryDirectory() as tmp:
        suite = Path(tmp) / "ipc.ptest.json"
        cases = [{"label": f"{d}/{p}", "domain": str(BENCH / d / "domain.pddl"),
                  "problem": str(BENCH / d / f"{p}.pddl"), "expect": "solvable"} for d, p in CASES]
        suite.write_text(json.dumps({"cases": cases}, indent=1))
        suite_times, plan_sums = [], []
        for _ in range(args.rounds):
            w, p = timed([str(exe), "test", str(suite), "--timeout", str(args.timeout), "--format", "json"])
            report = json.loads(p.stdout)
            if p.returncode != 0 or report["passed"] != 20:
                print(p.stdout, p.stderr, file=sys.stderr)
                sys.exit(f"the suite did not pass: exit {p.returncode}")
            suite_times.append(w)
            total = 0.0
            for d, prob in CASES:
                w, p = timed([str(exe), "plan", str(BENCH / d / "domain.pddl"), str(BENCH / d / f"{prob}.pddl"),
                              "--timeout", str(args.timeout), "--format", "json"])
                if json.loads(p.stdout)["status"] != "solved":
                    sys.exit(f"{d}/{prob} was not solved by plan")
                total += w
            plan_sums.append(total)
    s, t = statistics.median(suite_times), statistics.median(plan_sums)
    print(f"20-case suite: median {s:.3f} s over {args.rounds} rounds "
          f"(min {min(suite_times):.3f}, max {max(suite_times):.3f})")
    print(f"20 plan runs, summed: median {t:.3f} s (min {min(plan_sums):.3f}, max {max(plan_sums):.3f})")
    print(f"ratio suite / summed plan runs: {s / t:.2f}")


if __name__ == "__main__":
    main()
