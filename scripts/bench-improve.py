#!/usr/bin/env python3
"""Plan length and cost with the same time: `pddl-forge plan` and `plan --improve` against Fast
Downward's lama-first and anytime LAMA, measured in one run.

Per problem, one after the other, as whole processes with the same wall-clock limit T (Fast
Downward's own limit is CPU time, so it is also killed at T wall seconds: on a loaded machine both
get the same time and the same share of the cores):
  - the built-in planner, first plan (`plan`) and improved (`plan --improve --timeout T`);
  - Fast Downward `--alias lama-first` (first plan) and `--alias lama` (anytime; its best plan is the
    last `sas_plan.N` it wrote), both with `--overall-time-limit T`.
Prints each plan's cost, with its length in steps where that differs (action costs), and:
  - over the problems both first-plan runs solve, the median cost ratio built-in / lama-first;
  - over every problem lama-first solves (the issue's target set), on how many `--improve` costs no
    more than anytime LAMA (a problem `--improve` does not solve counts against it, one anytime LAMA
    does not solve for it), and the median cost ratio over those both anytime runs solve; the median
    length ratio too.

  scripts/bench-improve.py [--timeout 20] [--domains gripper,blocksworld,...] [--problems p01,p02]
                           [--bench DIR] [--before BINARY] [--json OUT.json] [--markdown OUT.md]

--before runs another build of pddl-forge (e.g. the one before a change, copied to /tmp) the same
way right after the current one, so before and after are measured in one run: its costs get columns
of their own and the summary lines are printed for it too. --bench reads the problems from DIR
instead of shared/benchmarks (every domain folder in it unless --domains is given). --markdown writes
the table and the summary as Markdown (what docs/performance.md holds).

Needs `cargo build --release` and Fast Downward (FAST_DOWNWARD or scripts/install-fast-downward.sh).
"""
import argparse, glob, json, os, signal, statistics, subprocess, sys, tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
DOMAINS = ["gripper", "logistics", "blocks-typed", "blocksworld", "depots", "driverlog", "ferry",
           "grid", "miconic", "rovers", "satellite", "zenotravel", "elevators", "sokoban",
           "barman", "childsnack", "visitall"]


def forge(exe, d, p, timeout, improve):
    """(cost, steps) of the plan `pddl-forge plan` validated and printed, or None."""
    args = [str(exe), "plan", str(d), str(p), "--timeout", str(timeout), "--format", "json"]
    if improve:
        args.append("--improve")
    try:
        out = subprocess.run(args, capture_output=True, text=True, timeout=timeout + 30).stdout
        v = json.loads(out)
    except Exception:
        return None
    if v.get("status") != "solved":
        return None
    return (v["cost"]["value"], len(v["plan"]))


def fd(driver, alias, d, p, timeout):
    """(cost, steps) of the last plan Fast Downward wrote (`sas_plan`, or the last `sas_plan.N`)
    within `timeout` seconds of wall-clock time. Its own `--overall-time-limit` limits CPU time
    (RLIMIT_CPU), which on a loaded machine is far more wall time than the built-in planner's
    `--timeout` gives it; so its process group is killed at `timeout` wall seconds, and what it
    wrote by then counts (anytime LAMA writes each plan as it finds it)."""
    with tempfile.TemporaryDirectory() as tmp:
        proc = subprocess.Popen(["python3", driver, "--overall-time-limit", f"{int(timeout)}s", "--alias",
                                 alias, str(d), str(p)], cwd=tmp, stdout=subprocess.DEVNULL,
                                stderr=subprocess.DEVNULL, start_new_session=True)
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        plans = sorted(glob.glob(os.path.join(tmp, "sas_plan*")),
                       key=lambda f: int(f.rsplit(".", 1)[1]) if f.rsplit(".", 1)[-1].isdigit() else 0)
        # The last complete plan file (one killed while being written has no cost line yet).
        for f in reversed(plans):
            lines = [l for l in Path(f).read_text().strip().splitlines() if l.strip()]
            if lines and lines[-1].startswith("; cost ="):
                steps = sum(1 for l in lines if not l.startswith(";"))
                return (int(lines[-1].split("=")[1].split()[0]), steps)
        return None


def cell(x):
    """A plan as a table cell: its cost, and its length where that differs; `-` for none."""
    if x is None:
        return "-"
    cost, steps = x
    return str(cost) if cost == steps else f"{cost} ({steps})"


def median_ratio(rows, a, b, what=0):
    pairs = [(r[a][what], r[b][what]) for r in rows if r[a] is not None and r[b] is not None]
    if not pairs:
        return None, 0
    return statistics.median(x / max(y, 1) for x, y in pairs), len(pairs)


def summary(rows, label, first, improved):
    """The summary lines for one build: first plans against lama-first, and `--improve` against
    anytime LAMA over every problem lama-first solves."""
    out = []
    m, n = median_ratio(rows, first, "fd_first")
    if n:
        ml, _ = median_ratio(rows, first, "fd_first", 1)
        out.append(f"{label}first plans, {n} both solve: median ratio built-in / lama-first cost "
                   f"{m:.2f}, length {ml:.2f}")
    target = [r for r in rows if r["fd_first"] is not None]
    if target:
        ok = [r for r in target if r[improved] is not None
              and (r["fd_lama"] is None or r[improved][0] <= r["fd_lama"][0])]
        m, n = median_ratio(target, improved, "fd_lama")
        ml, _ = median_ratio(target, improved, "fd_lama", 1)
        ratios = f"; median ratio --improve / lama over the {n} both solve: cost {m:.2f}, length {ml:.2f}" if n else ""
        out.append(f"{label}anytime, over the {len(target)} lama-first solves: --improve costs no more "
                   f"than anytime lama on {len(ok)} ({100 * len(ok) / len(target):.0f}%){ratios}")
        worse = [f"{r['problem']} ({cell(r[improved])} vs {cell(r['fd_lama'])})" for r in target
                 if r not in ok]
        out.append(f"{label}costlier than anytime lama or unsolved: " + (", ".join(worse) or "none"))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--domains", default=",".join(DOMAINS))
    ap.add_argument("--problems")
    ap.add_argument("--json")
    ap.add_argument("--markdown")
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
    cols = [("first", "first"), ("improved", "--improve"), ("fd_first", "lama-first"),
            ("fd_lama", "lama")]
    if args.before:
        cols += [("before_first", "b.first"), ("before_improved", "b.improve")]
    print(f"{'problem':<24}" + "".join(f" {h:>11}" for _, h in cols))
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
            print(f"{row['problem']:<24}" + "".join(f" {cell(row[k]):>11}" for k, _ in cols),
                  flush=True)
    builds = [("", "first", "improved")]
    if args.before:
        builds.append(("before: ", "before_first", "before_improved"))
    lines = [l for label, first, improved in builds for l in summary(rows, label, first, improved)]
    for l in lines:
        print(l)
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    if args.markdown:
        md = [f"Cost of each plan (its length in steps in brackets where that differs), "
              f"`--timeout {args.timeout:g}`; `-`: no plan in the time.", "",
              "| problem | " + " | ".join(h for _, h in cols) + " |",
              "|---|" + "---:|" * len(cols)]
        md += [f"| {r['problem']} | " + " | ".join(cell(r[k]) for k, _ in cols) + " |" for r in rows]
        md += [""] + [f"- {l}" for l in lines]
        Path(args.markdown).write_text("\n".join(md) + "\n")


if __name__ == "__main__":
    main()
