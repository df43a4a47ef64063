#!/usr/bin/env python3
"""Built-in planner vs the real Fast Downward (--alias lama-first) on the benchmark problems.

Runs both planners on each problem one after the other, with the same wall-clock limit, as whole
processes (start to plan), and prints per problem the status, wall time and peak memory of each, and
the time ratio builtin/FD; then medians over the problems both solved.

  scripts/bench-planners.py [--timeout 30] [--set strips|adl] [--domains gripper,logistics,...]
                            [--problems p05,p06] [--also NAME=BINARY ...] [--no-fd] [--json OUT.json]

--set adl takes the beyond-STRIPS set ($PDDL_FORGE_BENCHMARKS_ADL, default ../shared/benchmarks-adl)
and its eight domains. --also runs another build of pddl-forge (e.g. the one before a change, copied
to /tmp) on each problem right after the current one, so before and after are measured in one run
under the same load; its status, time and memory get columns of their own and a median ratio to
the current build on the problems both solved. --no-fd leaves Fast Downward out.

Needs `cargo build --release` (target/release/pddl-forge) and Fast Downward
(scripts/install-fast-downward.sh, or FAST_DOWNWARD=/path/to/fast-downward.py).
"""
import argparse, json, os, statistics, subprocess, sys, tempfile, time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
BENCH_ADL = Path(os.environ.get("PDDL_FORGE_BENCHMARKS_ADL", BENCH.parent / "benchmarks-adl"))
ADL_DOMAINS = ["briefcaseworld", "caldera-sat18", "data-network-sat18", "fridge", "miconic-simpleadl",
               "nurikabe-sat18", "psr-middle", "spider-sat18"]
# The STRIPS/typing/negation/equality subset (action costs are ignored by the built-in planner).
DEFAULT_DOMAINS = ["gripper", "logistics", "blocks-typed", "blocksworld", "depots", "driverlog", "ferry",
                   "grid", "miconic", "rovers", "satellite", "zenotravel", "tyreworld", "freecell",
                   "grippers", "barman-llmp", "storage", "termes", "visitall", "childsnack",
                   "elevators", "sokoban", "barman", "floortile", "pizzaiolo", "logistics-guan",
                   "storage-llmp"]


def run(cmd, timeout, cwd):
    """Runs cmd, returns (exit code or None on timeout, wall seconds, peak RSS in MiB, stdout); the CPU
    seconds (user + system) of the last run are in run.cpu (robust to a loaded machine)."""
    start = time.perf_counter()
    with tempfile.TemporaryFile() as out:
        p = subprocess.Popen(cmd, cwd=cwd, stdout=out, stderr=subprocess.DEVNULL, start_new_session=True)
        deadline = start + timeout + 5
        code = None
        while True:
            pid, status, usage = os.wait4(p.pid, os.WNOHANG)
            if pid:
                code = os.waitstatus_to_exitcode(status)
                break
            if time.perf_counter() > deadline:
                os.killpg(p.pid, 9)
                pid, status, usage = os.wait4(p.pid, 0)
                break
            time.sleep(0.002)
        p.returncode = code if code is not None else -9
        wall = time.perf_counter() - start
        run.cpu = usage.ru_utime + usage.ru_stime
        out.seek(0)
        return code, wall, usage.ru_maxrss / 1024.0, out.read().decode("utf-8", "replace")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--set", choices=["strips", "adl"], default="strips")
    ap.add_argument("--domains")
    ap.add_argument("--problems", help="comma-separated problem names (p05,p06); default all")
    ap.add_argument("--also", action="append", default=[], metavar="NAME=BINARY")
    ap.add_argument("--no-fd", action="store_true")
    ap.add_argument("--json")
    ap.add_argument("--current", default=str(ROOT / "target" / "release" / "pddl-forge"),
                    help="this build's binary (default target/release/pddl-forge)")
    args = ap.parse_args()
    bench = BENCH_ADL if args.set == "adl" else BENCH
    domains = args.domains or ",".join(ADL_DOMAINS if args.set == "adl" else DEFAULT_DOMAINS)
    only = set(args.problems.split(",")) if args.problems else None
    also = [a.split("=", 1) for a in args.also]
    exe = Path(args.current)
    if not exe.exists():
        sys.exit("build first: cargo build --release")
    fd = None if args.no_fd else os.environ.get("FAST_DOWNWARD") or subprocess.check_output(
        ["bash", str(ROOT / "scripts" / "install-fast-downward.sh")], text=True).strip()
    rows = []
    extra = "".join(f" {n[:10]:>10} {'time s':>8} {'MiB':>6}  " for n, _ in also)
    print(f"{'problem':<26} {'builtin':>10} {'time s':>8} {'MiB':>6}  {extra} {'FD':>10} {'time s':>8} {'MiB':>6}  {'ratio':>6}")

    cpu = {}

    def builtin(binary, d, prob):
        with tempfile.TemporaryDirectory() as tmp:
            code, w, m, out = run([str(binary), "plan", str(d / "domain.pddl"), str(prob), "--timeout",
                                   str(args.timeout), "--format", "json"], args.timeout, tmp)
            try:
                status = json.loads(out)["status"]
            except Exception:
                status = "timeout" if code is None else f"exit{code}"
        cpu[binary] = run.cpu
        return status, w, m

    for dom in domains.split(","):
        d = bench / dom
        for prob in sorted(d.glob("p*.pddl")):
            if prob.name.startswith("p_example") or prob.name.startswith("domain"):
                continue
            if only and prob.stem not in only:
                continue
            name = f"{dom}/{prob.stem}"
            bstatus, bw, bm = builtin(exe, d, prob)
            bcpu = cpu[exe]
            others = {}
            for n, b in also:
                others[n] = builtin(b, d, prob)
                others[n] += (cpu[b],)
            if fd is None:
                row = dict(problem=name, builtin=bstatus, builtin_s=bw, builtin_mib=bm, fd="none",
                           fd_s=float("nan"), fd_mib=float("nan"), ratio=float("nan"))
                row["builtin_cpu"] = bcpu
                for n, (st, w, m, c) in others.items():
                    row.update({n: st, n + "_s": w, n + "_mib": m, n + "_cpu": c})
                rows.append(row)
                cols = "".join(f" {st:>10} {w:8.3f} {m:6.1f}  cpu {c:7.3f}" for st, w, m, c in others.values())
                print(f"{name:<26} {bstatus:>10} {bw:8.3f} {bm:6.1f}  cpu {bcpu:7.3f}{cols}", flush=True)
                continue
            with tempfile.TemporaryDirectory() as tmp:
                code, fw, fm, _ = run([sys.executable, fd, "--overall-time-limit", f"{int(args.timeout)}s",
                                       "--alias", "lama-first", str(d / "domain.pddl"), str(prob)],
                                      args.timeout, tmp)
                fstatus = {0: "solved", 10: "unsolvable", 11: "unsolvable", 12: "unsolvable",
                           23: "timeout", 22: "memory"}.get(code, "timeout" if code is None else f"exit{code}")
            ratio = bw / fw if fw > 0 else float("nan")
            row = dict(problem=name, builtin=bstatus, builtin_s=bw, builtin_mib=bm,
                       fd=fstatus, fd_s=fw, fd_mib=fm, ratio=ratio)
            row["builtin_cpu"] = bcpu
            for n, (st, w, m, c) in others.items():
                row.update({n: st, n + "_s": w, n + "_mib": m, n + "_cpu": c})
            rows.append(row)
            cols = "".join(f" {st:>10} {w:8.3f} {m:6.1f}  " for st, w, m, c in others.values())
            print(f"{name:<26} {bstatus:>10} {bw:8.3f} {bm:6.1f}  {cols} {fstatus:>10} {fw:8.3f} {fm:6.1f}  {ratio:6.2f}",
                  flush=True)
    both = [r for r in rows if r["builtin"] == "solved" and r["fd"] == "solved"]
    fd_only = [r["problem"] for r in rows if r["fd"] == "solved" and r["builtin"] != "solved"]
    print()
    for n, _ in also:
        pair = [r for r in rows if r["builtin"] == "solved" and r[n] == "solved"]
        lost = [r["problem"] for r in rows if r[n] == "solved" and r["builtin"] != "solved"]
        won = [r["problem"] for r in rows if r["builtin"] == "solved" and r[n] != "solved"]
        print(f"{n}: solved {sum(r[n] == 'solved' for r in rows)}; current build solved "
              f"{sum(r['builtin'] == 'solved' for r in rows)}")
        if pair:
            print(f"  median wall time on problems both solved: current {statistics.median(r['builtin_s'] for r in pair):.3f} s, "
                  f"{n} {statistics.median(r[n + '_s'] for r in pair):.3f} s; median per-problem ratio current/{n} "
                  f"{statistics.median(r['builtin_s'] / r[n + '_s'] for r in pair):.2f}")
            print(f"  median per-problem CPU-time ratio current/{n} "
                  f"{statistics.median(r['builtin_cpu'] / max(r[n + '_cpu'], 1e-3) for r in pair):.2f}")
            slower = [f"{r['problem']} ({r['builtin_cpu']:.2f} vs {r[n + '_cpu']:.2f} s CPU)" for r in pair
                      if r["builtin_cpu"] > 1.2 * r[n + "_cpu"] and r["builtin_cpu"] > 0.05]
            print("  current more than 1.2x slower in CPU time: " + (", ".join(slower) or "none"))
        print(f"  solved by {n} only: " + (", ".join(lost) or "none"))
        print(f"  solved by the current build only: " + (", ".join(won) or "none"))
    if fd is None:
        if args.json:
            Path(args.json).write_text(json.dumps(rows, indent=2))
        return
    print(f"problems: {len(rows)}; FD solved {sum(r['fd'] == 'solved' for r in rows)}; "
          f"builtin solved {sum(r['builtin'] == 'solved' for r in rows)}; both {len(both)}")
    if both:
        mb = statistics.median(r["builtin_s"] for r in both)
        mf = statistics.median(r["fd_s"] for r in both)
        print(f"median wall time on problems both solved: builtin {mb:.3f} s, FD {mf:.3f} s, ratio {mb / mf:.2f}")
        print(f"median peak memory: builtin {statistics.median(r['builtin_mib'] for r in both):.1f} MiB, "
              f"FD {statistics.median(r['fd_mib'] for r in both):.1f} MiB")
    print("solved by FD but not by builtin: " + (", ".join(fd_only) or "none"))
    ours_only = [r["problem"] for r in rows if r["builtin"] == "solved" and r["fd"] != "solved"]
    print("solved by builtin but not by FD: " + (", ".join(ours_only) or "none"))
    heavier = [f"{r['problem']} ({r['builtin_mib']:.0f} vs {r['fd_mib']:.0f} MiB)"
               for r in both if r["builtin_mib"] > r["fd_mib"]]
    print("both solved, builtin peak memory higher: " + (", ".join(heavier) or "none"))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=2))


if __name__ == "__main__":
    main()
