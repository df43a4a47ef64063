#!/usr/bin/env python3
"""Plan cost with the same time: `pddl-forge plan --improve` against Fast Downward's anytime LAMA.

Per problem, one after the other, as whole processes with the same wall-clock limit T:
  - the built-in planner, first plan (`plan`) and improved (`plan --improve --timeout T`);
  - Fast Downward `--alias lama-first` (first plan) and `--alias lama` (anytime; its best plan is the
    last `sas_plan.N` it wrote), both with `--overall-time-limit T`.
Prints each cost (steps for unit-cost tasks) and, over the problems both anytime runs solved, how
often the built-in planner's improved plan costs no more than anytime LAMA's, and the median
cost ratio.

  scripts/bench-improve.py [--timeout 20] [--domains gripper,blocksworld,...] [--problems p01,p02]
                           [--bench DIR] [--before BINARY] [--json OUT.json]

--before runs another build of pddl-forge (e.g. the one before a change, copied to /tmp) the same
way right after the current one, so before and after are measured in one run: its costs get columns
of their own and the summary lines are printed for it too. --bench reads the problems from DIR
instead of shared/benchmarks (every domain folder in it unless --domains is given).

Needs `cargo build --release` and Fast Downward (FAST_DOWNWARD or scripts/install-fast-downward.sh).
"""
import argparse, glob, json, os, statistics, subprocess, sys, tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
DOMAINS = ["gripper", "logistics", "blocks-typed", "blocksworld", "depots", "driverlog", "ferry",
           "grid", "miconic", "rovers", "satellite", "zenotravel", "elevators", "sokoban",
           "barman", "childsnack", "visitall"]


def forge(exe, d, p, timeout, improve):
    args = [str(exe), "plan", str(d), str(p), "--timeout", str(timeout), "--format", "json"]
    if improve:
        args.append("--improve")
    try:
        out = subprocess.run(args, capture_output=True, text=True, timeout=timeout + 30).stdout
        v = json.loads(out)
    except Exception:
        return None
    return v["cost"]["value"] if v.get("status") == "solved" else None


def fd(driver, alias, d, p, timeout):
    with tempfile.TemporaryDirectory() as tmp:
        try:
            subprocess.run(["python3", driver, "--overall-time-limit", f"{int(timeout)}s", "--alias", alias,
                            str(d), str(p)], cwd=tmp, capture_output=True, timeout=timeout + 30)
        except subprocess.TimeoutExpired:
            pass
        plans = sorted(glob.glob(os.path.join(tmp, "sas_plan*")),
                       key=lambda f: int(f.rsplit(".", 1)[1]) if f.rsplit(".", 1)[-1].isdigit() else 0)
        if not plans:
            return None
        last = Path(plans[-1]).read_text().strip().splitlines()[-1]
        return int(last.split("=")[1].split()[0])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--domains", default=",".join(DOMAINS))
    ap.add_argument("--problems")
    ap.add_argument("--json")
    ap.add_argument("--before")
    ap.add_argument("--bench")
    args = ap.parse_args()
    bench = Path(args.bench) if args.bench else BENCH
    if args.bench and args.domains == ",".join(DOMAINS):
        args.domains = ",".join(sorted(d.name for d in bench.iterdir() if (d / "domain.pddl").exists()))
    exe = ROOT / "target" / "release" / "pddl-forge"
    if not exe.exists():
        sys.exit("build first: cargo build --release")
    driver = os.environ.get("FAST_DOWNWARD") or subprocess.check_output(
        ["bash", str(ROOT / "scripts" / "install-fast-downward.sh")], text=True).strip()
    only = set(args.problems.split(",")) if args.problems else None
    rows = []
    before = f" {'b.first':>7} {'b.impr':>7}" if args.before else ""
    print(f"{'problem':<24} {'first':>7} {'improved':>9} {'FD first':>9} {'FD lama':>8}{before}")
    for dom in args.domains.split(","):
        d = bench / dom / "domain.pddl"
        for p in sorted((bench / dom).glob("p*.pddl")):
            if only and p.stem not in only:
                continue
            row = {"problem": f"{dom}/{p.stem}",
                   "first": forge(exe, d, p, args.timeout, False),
                   "improved": forge(exe, d, p, args.timeout, True),
                   "fd_first": fd(driver, "lama-first", d, p, args.timeout),
                   "fd_lama": fd(driver, "lama", d, p, args.timeout)}
            if args.before:
                row["before_first"] = forge(args.before, d, p, args.timeout, False)
                row["before_improved"] = forge(args.before, d, p, args.timeout, True)
            rows.append(row)
            show = lambda x: "-" if x is None else str(x)
            extra = (f" {show(row['before_first']):>7} {show(row['before_improved']):>7}"
                     if args.before else "")
            print(f"{row['problem']:<24} {show(row['first']):>7} {show(row['improved']):>9} "
                  f"{show(row['fd_first']):>9} {show(row['fd_lama']):>8}{extra}", flush=True)
    builds = [("", "first", "improved")]
    if args.before:
        builds.append(("before: ", "before_first", "before_improved"))
    for label, first, improved in builds:
        both = [r for r in rows if r[improved] is not None and r["fd_lama"] is not None]
        firsts = [r for r in rows if r[first] is not None and r["fd_first"] is not None]
        if firsts:
            print(f"{label}first plans, both solved {len(firsts)}: median cost ratio built-in/FD "
                  f"lama-first {statistics.median(r[first] / max(r['fd_first'], 1) for r in firsts):.2f}")
        if both:
            ok = sum(r[improved] <= r["fd_lama"] for r in both)
            print(f"{label}anytime, both solved {len(both)}: built-in --improve costs no more than FD "
                  f"lama on {ok} ({100 * ok / len(both):.0f}%); median cost ratio "
                  f"{statistics.median(r[improved] / max(r['fd_lama'], 1) for r in both):.2f}")
            worse = [f"{r['problem']} ({r[improved]} vs {r['fd_lama']})" for r in both
                     if r[improved] > r["fd_lama"]]
            print(f"{label}costlier than FD lama: " + (", ".join(worse) or "none"))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
