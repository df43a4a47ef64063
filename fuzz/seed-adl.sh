#!/bin/sh
# Seeds the fuzz corpora from ../shared/benchmarks-adl (or $PDDL_FORGE_BENCHMARKS_ADL), without
# copying benchmark files into the repository (fuzz/corpus is ignored by git):
#   corpus/pddl_import/   domain NUL problem, one per benchmark pair
#   corpus/model_reader/  the JSON model `pddl-forge import` makes of each pair
#   corpus/adl_formula/   every formula, effect, cost and numeric value in those models, one a file
# Usage (from the repository root): fuzz/seed-adl.sh   (builds the debug binary if needed)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
adl=${PDDL_FORGE_BENCHMARKS_ADL:-$root/../shared/benchmarks-adl}
[ -d "$adl" ] || { echo "no benchmarks at $adl (set PDDL_FORGE_BENCHMARKS_ADL)" >&2; exit 2; }
bin=$root/target/debug/pddl-forge
[ -x "$bin" ] || (cd "$root" && cargo build --quiet)
out=$root/fuzz/corpus
mkdir -p "$out/pddl_import" "$out/model_reader" "$out/adl_formula"
n=0
for d in "$adl"/*/; do
  set_name=$(basename "$d")
  for p in "$d"p*.pddl; do
    [ -f "$p" ] || continue
    name=$set_name-$(basename "$p" .pddl)
    { cat "$d/domain.pddl"; printf '\000'; cat "$p"; } > "$out/pddl_import/$name"
    "$bin" import "$d/domain.pddl" "$p" --out "$out/model_reader/$name.json" > /dev/null 2>&1
    n=$((n + 1))
  done
done
python3 - "$out" <<'PY'
import hashlib, json, os, sys
out = sys.argv[1]
seen = set()
def keep(s):
    if isinstance(s, (int, str)) and str(s) not in seen:
        seen.add(str(s))
for f in sorted(os.listdir(os.path.join(out, "model_reader"))):
    m = json.load(open(os.path.join(out, "model_reader", f)))
    for a in m.get("actions", []):
        for s in a.get("preconditions", []) + a.get("effects", []):
            keep(s)
        if "cost" in a:
            keep(a["cost"])
    for d in m.get("derived", []):
        keep(d.get("formula", ""))
    p = m.get("problem", {})
    for s in p.get("goal", []) + [i for i in p.get("init", []) if "=" in i]:
        keep(s)
for s in sorted(seen):
    if len(s) > 4000:
        continue
    name = hashlib.sha1(s.encode()).hexdigest()[:16]
    open(os.path.join(out, "adl_formula", name), "w").write(s)
print(f"{len(seen)} formula seeds")
PY
echo "$n benchmark pairs seeded into $out"
