#!/usr/bin/env python3
"""An independent plan validator for pddl-forge's tests: unified-planning's PDDL reader and its
SequentialPlanValidator (pure Python; it shares nothing with pddl-forge's own code).

    cross_validate.py DOMAIN PROBLEM PLAN [PLAN...]
    cross_validate.py --tasks FILE      (one task a line: DOMAIN PROBLEM PLAN... separated by tabs)

Prints one line per plan, in order: `valid (N steps)` or `valid (N steps, cost C)` when the task
has a metric, `invalid: REASON`, or `error: REASON` when there is no verdict: the domain or the
problem cannot be read, or lies beyond what the validator supports, or the plan file cannot be
read. Exits 2 if any line is an error, else 1 if any plan is invalid, else 0. Several plans and
tasks in one call share one start of Python, which is most of the time a call takes.

A plan is one action a line, `(name arg ...)`; empty lines and `;` comments are skipped. A plan
that names an unknown action or object, or has a wrong arity or an argument of the wrong type, is
invalid. Run it with the Python that scripts/install-cross-validator.sh prints.
"""
import re
import sys
import warnings

# Initial values left undefined (a cost for road segments that do not exist, as in elevators):
# the validator can still decide every plan that never reads one, and its support check refuses
# such tasks only for the case it cannot decide. Reading an undefined value fails: no verdict.
UNDEFINED = "UNDEFINED_INITIAL_NUMERIC"


def one_line(e):
    text = " ".join(str(e).split())
    return f"{type(e).__name__}: {text}" if text else type(e).__name__


def loose(caught):
    """The warnings that mean the task was read loosely: not a parser's deprecations, nor a name
    used twice (see main)."""
    return [
        w
        for w in caught
        if not issubclass(w.category, DeprecationWarning)
        and not re.match(r"Name .* already defined!", str(w.message))
    ]


class Task:
    """One domain and problem, read once; `verdict` judges plans on it."""

    def __init__(self, domain, problem):
        from unified_planning.engines import SequentialPlanValidator
        from unified_planning.io import PDDLReader

        self.reader = PDDLReader()
        # A warning while reading (a feature read loosely) counts as not read: no verdict is given
        # on a task the reader may have misunderstood.
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            self.problem = self.reader.parse_problem(domain, problem)
            kind = self.problem.kind
        if loose(caught):
            raise ValueError(f"the task was read with a warning: {loose(caught)[0].message}")
        self.validator = SequentialPlanValidator()
        kind.unset_initial_state(UNDEFINED)
        if not self.validator.supports(kind):
            raise ValueError(f"the validator does not support this task: {sorted(kind.features)}")
        # Its own check would refuse the task for an undefined value alone (see UNDEFINED).
        self.validator.skip_checks = True

    def verdict(self, text):
        """(valid, line) for one plan's text."""
        from unified_planning.engines import ValidationResultStatus

        try:
            plan = self.reader.parse_plan_string(self.problem, text)
        except Exception as e:  # unknown action or object, arity, type
            return False, f"invalid: the plan does not fit the task: {one_line(e)}"
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            result = self.validator.validate(self.problem, plan)
        if loose(caught):
            raise ValueError(f"the validator warned: {loose(caught)[0].message}")
        if result.status == ValidationResultStatus.VALID:
            steps = f"{len(plan.actions)} steps"
            costs = list((result.metric_evaluations or {}).values())
            return True, f"valid ({steps}, cost {costs[0]})" if costs else f"valid ({steps})"
        reason = "; ".join(" ".join(m.message.split()) for m in result.log_messages)
        return False, f"invalid: {reason or result.reason}"


def judge(domain, problem, plan_files):
    """One line per plan of one task."""
    texts = []
    for p in plan_files:
        try:
            with open(p, encoding="utf-8") as f:
                texts.append(f.read())
        except OSError as e:
            texts.append(e)
    try:
        task = Task(domain, problem)
    except Exception as e:  # the reader raises many kinds (pyparsing, UP, assertions)
        return [f"error: cannot read the task: {one_line(e)}"] * len(plan_files)
    lines = []
    for text in texts:
        if isinstance(text, OSError):
            lines.append(f"error: cannot read the plan: {one_line(text)}")
            continue
        try:
            lines.append(task.verdict(text)[1])
        except Exception as e:
            lines.append(f"error: the validator failed: {one_line(e)}")
    return lines


def tasks(argv):
    if len(argv) == 3 and argv[1] == "--tasks":
        with open(argv[2], encoding="utf-8") as f:
            rows = [line.rstrip("\n").split("\t") for line in f if line.strip()]
    else:
        rows = [argv[1:]]
    if not rows or any(len(r) < 3 for r in rows):
        raise ValueError("usage: cross_validate.py DOMAIN PROBLEM PLAN [PLAN...] | --tasks FILE")
    return rows


def main(argv):
    rows = tasks(argv)
    try:
        from unified_planning.environment import get_environment
    except ImportError as e:
        print(f"error: unified-planning is not installed: {one_line(e)}")
        return 2
    env = get_environment()
    env.credits_stream = None
    # PDDL keeps actions, predicates and functions in separate name spaces (spider has an action
    # and a predicate both named collect-card); unified-planning raises on a name used twice
    # unless told not to, and then warns.
    env.error_used_name = False
    lines = [line for r in rows for line in judge(r[0], r[1], r[2:])]
    print("\n".join(lines))
    if any(line.startswith("error:") for line in lines):
        return 2
    return 0 if all(line.startswith("valid") for line in lines) else 1


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except Exception as e:  # never exit 1 (a verdict) on a crash
        print(f"error: {one_line(e)}")
        sys.exit(2)
