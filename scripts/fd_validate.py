#!/usr/bin/env python3
"""Validates a plan with Fast Downward itself: the plan becomes a task whose only solution is the
plan, and Fast Downward's translator and search (blind A*) decide whether it is solvable.

  scripts/fd_validate.py FAST_DOWNWARD_DRIVER DOMAIN.pddl PROBLEM.pddl PLAN

Step i of the plan `(act o1 ... ok)` becomes the action `act--step-i`: `act` with the same
parameters, preconditions and effects, plus `(arg-i-1 ?p1) ... (arg-i-k ?pk)` and `(step-i)` in its
precondition and `(not (step-i)) (step-i+1)` in its effect; the initial state gains `(step-0)` and
`(arg-i-j oj)` (a problem's objects cannot be named in the domain), and the goal `(step-n)`. Nothing of the domain's semantics is re-implemented here: quantifiers,
conditional effects, derived predicates (axioms), types and costs are Fast Downward's own. So the
plan is valid exactly when this task has a solution: each step applicable in turn with its objects of
the right types, and the goal true at the end (derived predicates included).

Prints one JSON object: {"valid": true|false, "cost": N or null, "why": "..."}; exit 0 either way,
2 when the input cannot be read.
"""
import json, os, re, subprocess, sys, tempfile


def tokens(text):
    text = re.sub(r";[^\n]*", " ", text)
    return re.findall(r"\(|\)|[^\s()]+", text)


def parse(text):
    stack, cur = [], []
    for t in tokens(text):
        if t == "(":
            stack.append(cur)
            cur = []
        elif t == ")":
            if not stack:
                raise ValueError("unbalanced ')'")
            done, cur = cur, stack.pop()
            cur.append(done)
        else:
            cur.append(t.lower())
    if stack or len(cur) != 1:
        raise ValueError("unbalanced parentheses or more than one top-level form")
    return cur[0]


def show(x):
    return "(" + " ".join(show(y) for y in x) + ")" if isinstance(x, list) else x


def params_of(plist):
    """The parameter names of a typed list `(?a ?b - t ?c)`."""
    return [x for x in plist if isinstance(x, str) and x.startswith("?")]


def key(form, name):
    """The value after keyword `name` in an action's list, or None."""
    for i, x in enumerate(form):
        if x == name and i + 1 < len(form):
            return form[i + 1]
    return None


def sequenced(domain, problem, steps):
    actions = {}
    out = []
    for part in domain:
        if isinstance(part, list) and part and part[0] == ":action":
            actions[part[1]] = part
            continue
        if isinstance(part, list) and part and part[0] == ":requirements":
            part = part + [r for r in (":negative-preconditions",) if r not in part]
        if isinstance(part, list) and part and part[0] == ":predicates":
            part = part + new_predicates(steps)
        out.append(part)
    if not any(isinstance(p, list) and p and p[0] == ":predicates" for p in out):
        out.insert(3, [":predicates"] + new_predicates(steps))
    for i, (name, args) in enumerate(steps):
        a = actions.get(name)
        if a is None:
            return None, f"step {i + 1}: no action named {name}"
        ps = params_of(key(a, ":parameters") or [])
        if len(ps) != len(args):
            return None, f"step {i + 1}: {name} takes {len(ps)} arguments, the plan gives {len(args)}"
        pre = key(a, ":precondition")
        pre = [] if pre is None or pre == [] else [pre]
        eff = key(a, ":effect")
        eff = [] if eff is None or eff == [] else [eff]
        out.append([":action", f"{name}--step-{i}", ":parameters", key(a, ":parameters") or [],
                    ":precondition", ["and", [f"step-{i}"]] + [[f"arg-{i}-{k}", p] for k, p in enumerate(ps)] + pre,
                    ":effect", ["and", ["not", [f"step-{i}"]], [f"step-{i + 1}"]] + eff])
    prob = []
    for part in problem:
        if isinstance(part, list) and part and part[0] == ":init":
            part = part + [["step-0"]] + [[f"arg-{i}-{k}", o] for i, (_, args) in enumerate(steps)
                                          for k, o in enumerate(args)]
        if isinstance(part, list) and part and part[0] == ":goal":
            part = [":goal", ["and", part[1], [f"step-{len(steps)}"]]]
        prob.append(part)
    return (out, prob), None


def new_predicates(steps):
    """`(step-i)` for i = 0..n and `(arg-i-k ?x)` for every argument of every step."""
    return ([[f"step-{i}"] for i in range(len(steps) + 1)]
            + [[f"arg-{i}-{k}", "?x"] for i, (_, args) in enumerate(steps) for k in range(len(args))])


def read_plan(text):
    steps = []
    for line in text.splitlines():
        line = line.split(";", 1)[0].strip()
        if not line:
            continue
        form = parse(line)
        if not isinstance(form, list) or not form:
            raise ValueError(f"not a plan step: {line}")
        steps.append((form[0], form[1:]))
    return steps


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    driver, dom, prob, plan = sys.argv[1:]
    try:
        domain = parse(open(dom).read())
        problem = parse(open(prob).read())
        steps = read_plan(open(plan).read())
    except (OSError, ValueError) as e:
        print(f"fd_validate: {e}", file=sys.stderr)
        sys.exit(2)
    task, why = sequenced(domain, problem, steps)
    if task is None:
        print(json.dumps({"valid": False, "cost": None, "why": why}))
        return
    with tempfile.TemporaryDirectory() as d:
        df, pf = os.path.join(d, "domain.pddl"), os.path.join(d, "problem.pddl")
        open(df, "w").write(show(task[0]) + "\n")
        open(pf, "w").write(show(task[1]) + "\n")
        r = subprocess.run([sys.executable, driver, "--plan-file", os.path.join(d, "sas_plan"), df, pf,
                            "--search", "astar(blind())"], cwd=d, capture_output=True, text=True)
        if r.returncode == 0:
            cost = None
            m = re.search(r"; cost = (\d+)", open(os.path.join(d, "sas_plan")).read())
            if m:
                cost = int(m.group(1))
            print(json.dumps({"valid": True, "cost": cost, "why": "Fast Downward solves the sequenced task"}))
        elif r.returncode in (10, 11, 12):
            print(json.dumps({"valid": False, "cost": None,
                              "why": f"Fast Downward proves the sequenced task unsolvable (exit {r.returncode})"}))
        else:
            tail = (r.stdout + r.stderr).strip().splitlines()[-5:]
            print(f"fd_validate: Fast Downward failed (exit {r.returncode}): {' | '.join(tail)}", file=sys.stderr)
            sys.exit(2)


if __name__ == "__main__":
    main()
