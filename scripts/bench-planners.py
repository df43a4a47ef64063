#!/usr/bin/env python3
"""Built-in planner vs the real Fast Downward (--alias lama-first) on the benchmark problems.

Runs both planners on each problem one after the other, with the same wall-clock limit, as whole
processes (start to plan), and prints per problem the status, wall time and peak memory of each, and
the time ratio builtin/FD; then medians over the problems both solved.

  scripts/bench-planners.py [--timeout 30] [--domains gripper,logistics,...] [--json OUT.json]

Needs `cargo build --release` (target/release/pddl-forge) and Fast Downward
(scripts/install-fast-downward.sh, or FAST_DOWNWARD=/path/to/fast-downward.py).
"""
import argparse, json, os, statistics, subprocess, sys, tempfile, time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
# The STRIPS/typing/negation/equality subset (action costs are ignored by the built-in planner).
DEFAULT_DOMAINS = ["gripper", "logistics", "blocks-typed", "blocksworld", "depots", "driverlog", "ferry",
                   "grid", "miconic", "rovers", "satellite", "zenotravel", "tyreworld", "freecell",
                   "grippers", "barman-llmp", "storage", "termes", "visitall", "childsnack",
                   "elevators", "sokoban", "barman", "floortile", "pizzaiolo", "logistics-guan",
                   "storage-llmp"]


def run(cmd, timeout, cwd):
    """Runs cmd, returns (exit code or None on timeout, wall seconds, peak RSS in MiB, stdout)."""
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
        out.seek(0)
        return code, wall, usage.ru_maxrss / 1024.0, out.read().decode("utf-8", "replace")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--domains", default=",".join(DEFAULT_DOMAINS))
    ap.add_argument("--json")
    args = ap.parse_args()
    exe = ROOT / "target" / "release" / "pddl-forge"
    if not exe.exists():
        sys.exit("build first: cargo build --release")
    fd = os.environ.get("FAST_DOWNWARD") or subprocess.check_output(
        ["bash", str(ROOT / "scripts" / "install-fast-downward.sh")], text=True).strip()
    rows = []
    print(f"{'problem':<26} {'builtin':>10} {'time s':>8} {'MiB':>6}   {'FD':>10} {'time s':>8} {'MiB':>6}  {'ratio':>6}")
    for dom in args.domains.split(","):
        d = BENCH / dom
        for prob in sorted(d.glob("p*.pddl")):
            if prob.name.startswith("p_example") or prob.name.startswith("domain"):
                continue
            name = f"{dom}/{prob.stem}"
            with tempfile.TemporaryDirectory() as tmp:
                code, bw, bm, out = run([str(exe), "plan", str(d / "domain.pddl"), str(prob), "--timeout",
                                         str(args.timeout), "--format", "json"], args.timeout, tmp)
                try:
                    bstatus = json.loads(out)["status"]
                except Exception:
                    bstatus = "timeout" if code is None else f"exit{code}"
            with tempfile.TemporaryDirectory() as tmp:
                code, fw, fm, _ = run([sys.executable, fd, "--overall-time-limit", f"{int(args.timeout)}s",
                                       "--alias", "lama-first", str(d / "domain.pddl"), str(prob)],
                                      args.timeout, tmp)
                fstatus = {0: "solved", 10: "unsolvable", 11: "unsolvable", 12: "unsolvable",
                           23: "timeout", 22: "memory"}.get(code, "timeout" if code is None else f"exit{code}")
            ratio = bw / fw if fw > 0 else float("nan")
            rows.append(dict(problem=name, builtin=bstatus, builtin_s=bw, builtin_mib=bm,
                             fd=fstatus, fd_s=fw, fd_mib=fm, ratio=ratio))
            print(f"{name:<26} {bstatus:>10} {bw:8.3f} {bm:6.1f}   {fstatus:>10} {fw:8.3f} {fm:6.1f}  {ratio:6.2f}",
                  flush=True)
    both = [r for r in rows if r["builtin"] == "solved" and r["fd"] == "solved"]
    fd_only = [r["problem"] for r in rows if r["fd"] == "solved" and r["builtin"] != "solved"]
    print()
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
