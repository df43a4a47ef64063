#!/usr/bin/env python3
"""The built-in planner before and after a change, on the whole benchmark set, in one run.

For each problem it runs `BEFORE plan` and `AFTER plan` (whole processes, the same wall-clock limit)
alternately `--repeat` times, and prints the median wall time and the status of each, and the ratio
after/before; then the problems lost or won and those slower by more than `--slower` (ratio) and
0.05 s. Exits 1 when a problem is lost, so a script can gate on it.

  scripts/bench-before-after.py --before /tmp/pddl-forge-before [--after target/release/pddl-forge]
      [--set strips|adl] [--timeout 30] [--repeat 3] [--domains a,b] [--json OUT.json]
"""
import argparse, importlib.util, json, os, statistics, sys, tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("bench_planners", ROOT / "scripts" / "bench-planners.py")
bp = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(bp)

ADL_DOMAINS = ["briefcaseworld", "caldera-sat18", "data-network-sat18", "fridge", "miconic-simpleadl",
               "nurikabe-sat18", "psr-middle", "spider-sat18"]


def problems(bench, domains):
    for dom in domains:
        d = bench / dom
        for prob in sorted(d.glob("p*.pddl")):
            if not prob.name.startswith("p_example"):
                yield dom, d / "domain.pddl", prob


def once(exe, domain, prob, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        code, wall, _, out = bp.run([str(exe), "plan", str(domain), str(prob), "--timeout", str(timeout),
                                     "--format", "json"], timeout, tmp)
    try:
        return json.loads(out)["status"], wall
    except Exception:
        return ("timeout" if code is None else f"exit{code}"), wall


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", required=True)
    ap.add_argument("--after", default=str(ROOT / "target" / "release" / "pddl-forge"))
    ap.add_argument("--set", choices=["strips", "adl"], default="strips")
    ap.add_argument("--domains")
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--slower", type=float, default=1.2)
    ap.add_argument("--json")
    args = ap.parse_args()
    if args.set == "adl":
        bench = Path(os.environ.get("PDDL_FORGE_BENCHMARKS_ADL", ROOT.parent / "shared" / "benchmarks-adl"))
        domains = ADL_DOMAINS
    else:
        bench = bp.BENCH
        domains = bp.DEFAULT_DOMAINS
    if args.domains:
        domains = args.domains.split(",")
    for exe in (args.before, args.after):
        if not Path(exe).exists():
            sys.exit(f"no binary at {exe}")
    rows = []
    print(f"{'problem':<26} {'before':>10} {'s':>8}   {'after':>10} {'s':>8}  {'ratio':>6}")
    for dom, domain, prob in problems(bench, domains):
        runs = {"before": [], "after": []}
        for _ in range(args.repeat):
            for which, exe in (("before", args.before), ("after", args.after)):
                if len(runs[which]) >= args.repeat:
                    continue
                runs[which].append(once(exe, domain, prob, args.timeout))
                if runs[which][-1][0] == "timeout" and args.repeat > 1:
                    # A timeout is not repeated: its time is the limit.
                    runs[which] += [runs[which][-1]] * (args.repeat - len(runs[which]))
        row = dict(problem=f"{dom}/{prob.stem}")
        for which, rs in runs.items():
            statuses = {s for s, _ in rs}
            row[which] = rs[0][0] if len(statuses) == 1 else "/".join(sorted(statuses))
            row[which + "_s"] = statistics.median(w for _, w in rs)
        row["ratio"] = row["after_s"] / row["before_s"] if row["before_s"] > 0 else float("nan")
        rows.append(row)
        print(f"{row['problem']:<26} {row['before']:>10} {row['before_s']:8.3f}   {row['after']:>10} "
              f"{row['after_s']:8.3f}  {row['ratio']:6.2f}", flush=True)
    solved = lambda r, w: r[w] == "solved"
    lost = [r["problem"] for r in rows if solved(r, "before") and not solved(r, "after")]
    won = [r["problem"] for r in rows if solved(r, "after") and not solved(r, "before")]
    both = [r for r in rows if solved(r, "before") and solved(r, "after")]
    slower = [f"{r['problem']} ({r['before_s']:.3f} -> {r['after_s']:.3f} s)" for r in both
              if r["ratio"] > args.slower and r["after_s"] - r["before_s"] > 0.05]
    print()
    print(f"problems: {len(rows)}; solved before {sum(solved(r, 'before') for r in rows)}, "
          f"after {sum(solved(r, 'after') for r in rows)}")
    if both:
        print(f"median wall time on problems both solved: before {statistics.median(r['before_s'] for r in both):.3f} s, "
              f"after {statistics.median(r['after_s'] for r in both):.3f} s; "
              f"median ratio {statistics.median(r['ratio'] for r in both):.2f}")
    print("lost (solved before, not after): " + (", ".join(lost) or "none"))
    print("won (solved after, not before): " + (", ".join(won) or "none"))
    print(f"slower than {args.slower}x and 0.05 s: " + (", ".join(slower) or "none"))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))
    sys.exit(1 if lost else 0)


if __name__ == "__main__":
    main()
