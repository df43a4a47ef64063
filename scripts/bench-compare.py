#!/usr/bin/env python3
"""How long `pddl-forge compare` takes to decide on blocksworld-size comparisons (the target: within
1 s), as whole processes (start to verdict), release build.

  scripts/bench-compare.py [--runs 11] [--binary target/release/pddl-forge]

Comparisons: blocksworld p05, p10 and p15 against the same domain (no difference found) and against
a copy with a missing precondition injected (stack onto a block that is not clear: differs), 12
blocks all on the table (generated; the breadth-first search reaches its 20,000 state pairs), a
renamed copy of p05 (every name changed: no difference found), and GPT-4's blocksworld against the
golden IPC domain (../shared/llm-outputs). Prints per comparison the verdict, the median, fastest
and slowest wall time over the runs, the time the comparison itself reports (`explored.seconds`),
and the breadth-first states; then the median over all comparisons and the slowest median.

Needs `cargo build --release` (target/release/pddl-forge).
"""
import argparse, json, os, re, statistics, subprocess, sys, tempfile, time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
BENCH = Path(os.environ.get("PDDL_FORGE_BENCHMARKS", ROOT.parent / "shared" / "benchmarks"))
LLM = BENCH.parent / "llm-outputs" / "tyrel2024"


def renamed(domain, problem):
    words = [("(clear", "(free"), ("on-table", "ontable"), ("arm-empty", "handempty"),
             ("holding", "held"), ("pickup", "pick-up"), ("putdown", "put-down"),
             ("unstack", "take-off"), ("(on ", "(on-top "), ("blocksworld-4ops", "bw-renamed")]
    for a, b in words:
        domain, problem = domain.replace(a, b), problem.replace(a, b)
    problem = re.sub(r"\bb(\d+)\b", r"block\1", problem)
    return domain, problem


def cases(tmp):
    bw = BENCH / "blocksworld"
    domain = (bw / "domain.pddl").read_text()
    loose = tmp / "no-clear-check.pddl"
    loose.write_text(domain.replace("(and (clear ?underob) (holding ?ob))", "(holding ?ob)", 1))
    rd, rp = renamed(domain, (bw / "p05.pddl").read_text())
    (tmp / "renamed.pddl").write_text(rd)
    (tmp / "renamed-p05.pddl").write_text(rp)
    golden_p01 = tmp / "golden-p01.pddl"
    golden_p01.write_text((BENCH / "blocks-typed" / "p01.pddl").read_text().replace(" - block", ""))
    out = []
    for p in ["p05", "p10", "p15"]:
        out.append((f"blocksworld {p} itself", [bw / "domain.pddl", bw / f"{p}.pddl", "--reference", bw / "domain.pddl"]))
        out.append((f"blocksworld {p} missing precondition", [loose, bw / f"{p}.pddl", "--reference", bw / "domain.pddl"]))
    flat = tmp / "flat12.pddl"
    blocks = [f"b{i}" for i in range(1, 13)]
    flat.write_text("(define (problem flat12) (:domain blocksworld-4ops) (:objects " + " ".join(blocks)
                    + ") (:init (arm-empty) " + " ".join(f"(on-table {b}) (clear {b})" for b in blocks)
                    + ") (:goal (and " + " ".join(f"(on {a} {b})" for a, b in zip(blocks, blocks[1:])) + ")))")
    out.append(("12 blocks on the table itself", [bw / "domain.pddl", flat, "--reference", bw / "domain.pddl"]))
    out.append(("blocksworld p05 renamed copy", [bw / "domain.pddl", bw / "p05.pddl", "--reference", tmp / "renamed.pddl", tmp / "renamed-p05.pddl"]))
    out.append(("GPT-4 blocks vs golden", [LLM / "gpt-4" / "blocks" / "default" / "domain.pddl", "--reference", LLM / "golden" / "blocks.pddl", golden_p01]))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=11)
    ap.add_argument("--binary", default=str(ROOT / "target" / "release" / "pddl-forge"))
    a = ap.parse_args()
    if not Path(a.binary).exists():
        sys.exit(f"{a.binary} is missing: cargo build --release")
    medians = []
    with tempfile.TemporaryDirectory() as t:
        for name, args in cases(Path(t)):
            times, doc = [], None
            for _ in range(a.runs):
                start = time.perf_counter()
                o = subprocess.run([a.binary, "compare", *map(str, args), "--format", "json"],
                                   capture_output=True, text=True)
                times.append(time.perf_counter() - start)
                doc = json.loads(o.stdout)
            med = statistics.median(times)
            medians.append(med)
            print(f"{name:40} {doc['verdict']:20} median {med:.3f} s  (min {min(times):.3f}, max {max(times):.3f}; "
                  f"reported {doc['explored']['seconds']:.3f} s, {doc['explored']['breadth_first']['states']} state pairs)")
    print(f"median over the comparisons {statistics.median(medians):.3f} s, slowest median {max(medians):.3f} s")


if __name__ == "__main__":
    main()
