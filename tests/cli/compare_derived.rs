//! `pddl-forge compare` on models with derived predicates: IPC psr-middle (benchmarks-adl, the one
//! domain there with `:derived`) with itself, with a renamed copy, with a copy whose axiom drops a
//! condition and with a copy that writes one derived predicate inline; IPC blocksworld against a
//! copy where `clear` is derived. The independent validator (unified-planning 1.3) cannot read
//! `:derived`, so every witness is confirmed by our validator (the comparison's own check) and by
//! Fast Downward: each side's steps are forced in order (a counter `now-i` each step needs and
//! advances, its action bound to its arguments), and Fast Downward must find a plan to the step
//! (and the goal, or the literal) where the witness says the side gets, and prove unsolvable the
//! step (goal, literal) where it says the side does not.

use super::compare::{checks, model, on_candidate_problem, Check, Parted};
use crate::util;
use pddl_forge::behaviour::stepping::both_sides;
use pddl_forge::behaviour::{compare, Alignment, Comparison, Options, Verdict};
use pddl_forge::model::{Effect, Formula, Literal, Model, PredicateDecl, EQUALITY};
use pddl_forge::pddl::{compile_domain, compile_problem, import, Source};
use pddl_forge::plan::parse_plan;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn opts() -> Options {
    Options::standard(Duration::from_secs(120))
}

fn psr(file: &str) -> String {
    util::read(&util::benchmarks_adl_dir().join("psr-middle").join(file))
}

/// `text` with `from` replaced by `to` (which must occur).
fn edited(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from} is not in the text");
    text.replacen(from, to, 1)
}

/// Every name of psr renamed: predicates (derived ones too), actions, the domain, and the objects
/// `sdN` as `sdeviceN` (types and constants keep theirs).
fn renamed_psr(text: &str) -> String {
    let words = [
        ("upstream", "feeds-from"),
        ("unsafe", "at-risk"),
        ("affected", "tripped"),
        ("(fed ", "(powered "),
        ("closed", "shut"),
        ("breaker", "is-breaker"),
        ("faulty", "broken"),
        ("(con ", "(link "),
        ("(ext ", "(end "),
        ("(:action open", "(:action open-device"),
        ("(:action close", "(:action close-device"),
        ("(:action wait", "(:action wait-a-step"),
        ("domain psr", "domain power"),
    ];
    let mut t = words
        .iter()
        .fold(text.to_string(), |t, (a, b)| t.replace(a, b));
    for i in (1..=40).rev() {
        for end in [" ", ")", "\n"] {
            t = t.replace(&format!("sd{i}{end}"), &format!("sdevice{i}{end}"));
        }
    }
    t
}

fn agreement_is_one(c: &Comparison) {
    let a = c.agreement.unwrap();
    assert_eq!(
        (a.candidate_in_reference, a.reference_in_candidate),
        (1.0, 1.0),
        "{:#?}",
        c.explored
    );
}

#[test]
fn psr_with_itself_and_a_renamed_copy_shows_no_difference() {
    let (d, p) = (psr("domain.pddl"), psr("p01.pddl"));
    let same = on_candidate_problem(&d, &p, &d, &opts());
    assert_eq!(
        same.verdict,
        Verdict::NoDifferenceFound,
        "{:#?} {:#?}",
        same.reason,
        same.witnesses
    );
    let c = compare(
        &model(&d, Some(&p)),
        &model(&renamed_psr(&d), Some(&renamed_psr(&p))),
        true,
        &Alignment::default(),
        &opts(),
    );
    assert_eq!(
        c.verdict,
        Verdict::NoDifferenceFound,
        "{:#?} {:#?} {:#?}",
        c.unaligned,
        c.reason,
        c.witnesses
    );
    for x in [&same, &c] {
        agreement_is_one(x);
        assert!(x.explored.complete, "{:#?}", x.explored);
        // Past the first state: the derived atoms (`affected`) decide which actions apply there.
        assert!(x.explored.breadth_first.states > 100, "{:#?}", x.explored);
        assert!(x.explored.breadth_first.depth >= 4, "{:#?}", x.explored);
    }
    let al = &c.alignment;
    for (from, to) in [
        ("upstream", "feeds-from"),
        ("unsafe", "at-risk"),
        ("affected", "tripped"),
        ("fed", "powered"),
        ("closed", "shut"),
        ("con", "link"),
    ] {
        assert_eq!(al.predicates[from].as_deref(), Some(to), "{al:#?}");
    }
    assert_eq!(al.actions["wait"].as_deref(), Some("wait-a-step"));
    assert_eq!(al.objects["sd3"].as_deref(), Some("sdevice3"));
}

#[test]
fn a_derived_predicate_written_inline_on_one_side_shows_no_difference() {
    // The candidate has no `affected`: its actions say what it means where the domain reads it.
    let d = psr("domain.pddl");
    let p = psr("p02.pddl");
    let inline =
        "(forall (?b - DEVICE) (not (and (breaker ?b) (exists (?sx - SIDE) (unsafe ?b ?sx)))))";
    let everywhere = "(forall (?b - DEVICE) (not (affected ?b)))";
    // The goal reads it too: both sides run on the problem that writes it inline.
    let p = edited(&p, everywhere, inline);
    let mut c = d.replace(everywhere, inline);
    c = edited(
        &c,
        "(exists (?b - DEVICE) (affected ?b))",
        "(exists (?b - DEVICE) (and (breaker ?b) (exists (?sx - SIDE) (unsafe ?b ?sx))))",
    );
    c = edited(
        &c,
        "(when (affected ?b)",
        "(when (and (breaker ?b) (exists (?sx - SIDE) (unsafe ?b ?sx)))",
    );
    let rule = c.find("(:derived (affected").unwrap();
    let end = c[rule..].find("(:derived (fed").unwrap();
    c.replace_range(rule..rule + end, "");
    c = edited(&c, "(affected ?x - DEVICE)", "");
    assert!(!c.contains("affected"));
    let cmp = compare(
        &model(&c, Some(&p)),
        &model(&d, Some(&p)),
        true,
        &Alignment::default(),
        &opts(),
    );
    assert_eq!(
        cmp.verdict,
        Verdict::NoDifferenceFound,
        "{:#?} {:#?} {:#?}",
        cmp.unaligned,
        cmp.reason,
        cmp.witnesses
    );
    agreement_is_one(&cmp);
    assert!(
        cmp.without_counterpart
            .iter()
            .any(|u| u.name == "affected" && u.side.word() == "reference"),
        "{:#?}",
        cmp.without_counterpart
    );
}

#[test]
fn an_axiom_with_a_condition_dropped_differs_and_every_witness_is_true() {
    let (d, p) = (psr("domain.pddl"), psr("p01.pddl"));
    // Every device with an unsafe side is affected, not only breakers.
    let loose = edited(
        &d,
        "(and (breaker ?x)\n             (exists (?sx - SIDE) (unsafe ?x ?sx))))",
        "(exists (?sx - SIDE) (unsafe ?x ?sx)))",
    );
    for (cand, refr, own) in [(&loose, &d, false), (&d, &loose, true)] {
        let c = compare(
            &model(cand, Some(&p)),
            &model(refr, own.then_some(p.as_str())),
            own,
            &Alignment::default(),
            &opts(),
        );
        assert_eq!(c.verdict, Verdict::Differs, "{:#?}", c.reason);
        assert!(
            c.witnesses.iter().any(|w| w.accepted_by == "candidate")
                && c.witnesses.iter().any(|w| w.accepted_by == "reference"),
            "{:#?}",
            c.witnesses
        );
        let a = c.agreement.unwrap();
        assert!(a.candidate_in_reference < 1.0, "{a:?}");
        fast_downward_confirms(&c);
    }
    // The goal reads derived atoms: a changed rule for `fed` makes it hold on one side only.
    let fed = edited(&d, "(or (breaker ?x)", "(or (closed ?x)");
    let c = on_candidate_problem(&fed, &p, &d, &opts());
    assert_eq!(c.verdict, Verdict::Differs, "{:#?}", c.reason);
    assert!(
        c.witnesses.iter().any(|w| w
            .literal
            .as_deref()
            .is_some_and(|l| l.starts_with("fed(") || l.starts_with("upstream("))),
        "{:#?}",
        c.witnesses
    );
    fast_downward_confirms(&c);
    // Stepped through side by side, the derived literal holds on the candidate only.
    let w = c
        .witnesses
        .iter()
        .find(|w| w.accepted_by == "both")
        .expect("an effects witness");
    let shown = both_sides(
        &model(&fed, Some(&p)),
        &model(&d, None),
        false,
        Some(&c.alignment),
        &w.candidate_plan,
        &pddl_forge::plan::Limits::default(),
    )
    .unwrap();
    let (rows, _) = shown.rows(w.diverges_at);
    let lit = w.literal.as_deref().unwrap();
    assert!(
        rows.iter()
            .any(|r| r.atom == lit && r.candidate != r.reference),
        "{lit}: {rows:?}"
    );
}

/// Blocksworld (IPC, 4 operators) with `clear` derived: nothing on it and not held.
fn blocksworld_derived_clear() -> (String, String, String, String) {
    let d = util::read(&util::bench("blocksworld/domain.pddl"));
    let p = util::read(&util::bench("blocksworld/p05.pddl"));
    let mut dd = edited(
        &d,
        "(:requirements :strips)",
        "(:requirements :strips :derived-predicates :negative-preconditions :existential-preconditions)",
    );
    // Every effect on `clear` dropped (the preconditions keep reading it): from each `:effect`
    // to the next action.
    let parts: Vec<String> = dd
        .split(":effect")
        .enumerate()
        .map(|(i, part)| {
            let cut = part.find("(:action").unwrap_or(part.len());
            let (effect, rest) = part.split_at(if i == 0 { 0 } else { cut });
            let effect = [
                "(not (clear ?ob))",
                "(not (clear ?underob))",
                "(clear ?ob)",
                "(clear ?underob)",
            ]
            .iter()
            .fold(effect.to_string(), |t, e| t.replace(e, ""));
            effect + rest
        })
        .collect();
    dd = parts.join(":effect");
    dd = edited(
        &dd,
        "(:action pickup",
        "(:derived (clear ?x) (and (not (holding ?x)) (not (exists (?y) (on ?y ?x)))))\n\n(:action pickup",
    );
    let pd: String = p
        .lines()
        .map(|l| {
            let mut l = l.to_string();
            while let Some(i) = l.find("(clear ") {
                let j = i + l[i..].find(')').unwrap();
                l.replace_range(i..=j, "");
            }
            l
        })
        .collect::<Vec<_>>()
        .join("\n");
    (d, p, dd, pd)
}

#[test]
fn a_predicate_derived_on_one_side_and_plain_on_the_other_is_compared_atom_for_atom() {
    let (d, p, dd, pd) = blocksworld_derived_clear();
    // The plain side's effects on `clear` are gone from the derived side.
    assert!(!dd.contains("(not (clear"), "{dd}");
    assert!(!pd.contains("(clear"), "{pd}");
    // On either side's problem: the derived side's initial `clear` atoms are the plain side's.
    for (c, r, own) in [
        (model(&d, Some(&p)), model(&dd, Some(&pd)), true),
        (model(&dd, Some(&pd)), model(&d, None), false),
        (model(&d, Some(&p)), model(&dd, None), false),
    ] {
        let cmp = compare(&c, &r, own, &Alignment::default(), &opts());
        assert_eq!(
            cmp.verdict,
            Verdict::NoDifferenceFound,
            "{:#?} {:#?} {:#?}",
            cmp.unaligned,
            cmp.reason,
            cmp.witnesses
        );
        agreement_is_one(&cmp);
        assert_eq!(cmp.alignment.predicates["clear"].as_deref(), Some("clear"));
    }
    // Stepping through steps side by side: the same `clear` atoms in every state on both sides.
    let steps = ["(unstack b4 b1)", "(putdown b4)", "(unstack b1 b2)"].map(String::from);
    let shown = both_sides(
        &model(&dd, Some(&pd)),
        &model(&d, None),
        false,
        None,
        &steps,
        &pddl_forge::plan::Limits::default(),
    )
    .unwrap();
    for i in 0..=steps.len() {
        let (rows, _) = shown.rows(i);
        assert!(
            rows.iter().any(|r| r.atom.starts_with("clear(")),
            "{rows:?}"
        );
        assert!(
            rows.iter().all(|r| r.candidate == r.reference),
            "state {i}: {rows:?}"
        );
    }
    // A problem that says a block under another is clear: the derived side's initial state
    // parts from it, a difference of no step.
    let wrong = edited(&p, "(clear b4)", "(clear b4) (clear b1)");
    let cmp = on_candidate_problem(&d, &wrong, &dd, &opts());
    assert_eq!(cmp.verdict, Verdict::Differs, "{:#?}", cmp.reason);
    let w = cmp
        .witnesses
        .iter()
        .find(|w| w.candidate_plan.is_empty())
        .unwrap_or_else(|| panic!("{:#?}", cmp.witnesses));
    assert_eq!(
        (w.accepted_by, w.diverges_at, w.literal.as_deref()),
        ("both", 0, Some("clear(b1)")),
        "{:#?}",
        cmp.witnesses
    );
    assert!(w
        .detail
        .starts_with("in the initial state clear(b1) holds on the candidate"));
    fast_downward_confirms(&cmp);
    // A candidate that keeps `clear` of a block it stacks on: the derived side says otherwise.
    let sticky = edited(
        &d,
        "(not (clear ?underob)) (not (holding ?ob))",
        "(not (holding ?ob))",
    );
    let cmp = on_candidate_problem(&sticky, &p, &dd, &opts());
    assert_eq!(cmp.verdict, Verdict::Differs, "{:#?}", cmp.reason);
    assert!(
        cmp.witnesses.iter().any(|w| w
            .literal
            .as_deref()
            .is_some_and(|l| l.starts_with("clear("))),
        "{:#?}",
        cmp.witnesses
    );
    fast_downward_confirms(&cmp);
}

/// `m` with the steps of `plan` forced in order: `now-0` .. `now-N` (N the plan's length) count the
/// steps, an action applies only as the step `now-i` names with that step's arguments (the
/// problem's objects become the domain's constants so the actions can name them), and the goal is
/// `now-N` and the goal `m` had.
fn forced(m: &Model, plan: &[String]) -> Model {
    let steps = parse_plan(&plan.join("\n")).unwrap().steps;
    let mut m = m.clone();
    let objects = std::mem::take(&mut m.problem.objects);
    m.constants.extend(objects);
    let now = |i: usize| Literal::pos(format!("now-{i}"), &[]);
    for i in 0..=steps.len() {
        m.predicates.push(PredicateDecl {
            name: format!("now-{i}"),
            params: Vec::new(),
        });
    }
    m.actions
        .retain(|a| steps.iter().any(|s| s.action == a.name));
    for a in &mut m.actions {
        let mut when = Vec::new();
        let mut count = Vec::new();
        for (i, s) in steps.iter().enumerate().filter(|(_, s)| s.action == a.name) {
            let mut conj = vec![Formula::Lit(now(i))];
            for (p, o) in a.params.iter().zip(&s.args) {
                conj.push(Formula::Lit(Literal::pos(
                    EQUALITY,
                    &[p.name.as_str(), o.as_str()],
                )));
            }
            when.push(Formula::And(conj));
            let mut done = now(i);
            done.negated = true;
            count.push(Effect::When(
                Formula::Lit(now(i)),
                Box::new(Effect::And(vec![
                    Effect::Lit(done),
                    Effect::Lit(now(i + 1)),
                ])),
            ));
        }
        a.precondition_formulas.push(Formula::Or(when));
        a.compound_effects.extend(count);
    }
    m.problem.init.push(now(0));
    m.problem.goal.push(now(steps.len()));
    m
}

/// Whether Fast Downward finds a plan for `m` (`false`: it proves there is none; anything else
/// fails the test). Blind A*, complete, so an exhausted search is a proof (its exit code 12).
fn fast_downward_solves(m: &Model, what: &str) -> bool {
    let dir = tempfile::tempdir().unwrap();
    let (d, p) = (
        dir.path().join("domain.pddl"),
        dir.path().join("problem.pddl"),
    );
    std::fs::write(&d, compile_domain(m)).unwrap();
    std::fs::write(&p, compile_problem(m)).unwrap();
    let out = Command::new("python3")
        .arg(util::fast_downward())
        .arg(&d)
        .arg(&p)
        .args(["--search", "astar(blind())"])
        .current_dir(dir.path())
        .output()
        .unwrap();
    let said = String::from_utf8_lossy(&out.stdout);
    match out.status.code() {
        Some(0) => true,
        Some(12) => false,
        // Blind A* without pruning stops without a plan only when nothing is left to expand
        // (also when the translator proved the goal unreachable: the initial state is then a dead
        // end), which this build reports with exit code 11 and these words.
        Some(11)
            if said.contains("Search terminated -- no plan exists!")
                || said.contains("Initial state is a dead end") =>
        {
            false
        }
        other => panic!(
            "{what}: Fast Downward gave no verdict ({other:?}):\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ),
    }
}

/// Every witness of `c` confirmed by Fast Downward: each check the independent-validator tests make
/// (`compare::checks`), its plan forced on its task.
fn fast_downward_confirms(c: &Comparison) {
    assert!(!c.witnesses.is_empty());
    let sides = c.sides.as_ref().unwrap();
    let across = |l: &Literal, to_reference: bool| super::compare::across(l, c, to_reference);
    let dir = tempfile::tempdir().unwrap();
    for (i, w) in c.witnesses.iter().enumerate() {
        let w = Parted::from(w);
        for ch in checks(
            dir.path(),
            i + 1,
            (&sides.candidate, &sides.reference),
            &across,
            &w,
        ) {
            let task = read_task(&ch);
            assert_eq!(
                fast_downward_solves(&forced(&task, &ch.plan), &ch.what),
                ch.valid,
                "{}: plan {:?}\nwitnesses: {:#?}",
                ch.what,
                ch.plan,
                c.witnesses
            );
        }
    }
}

fn read_task(ch: &Check) -> Model {
    let text = |p: &Path| std::fs::read_to_string(p).unwrap();
    import(
        &Source::new("domain.pddl", text(&ch.domain)),
        Some(&Source::new("problem.pddl", text(&ch.problem))),
    )
    .unwrap()
    .model
}

#[test]
fn fast_downward_tells_a_forced_sequence_that_runs_from_one_that_does_not() {
    // The check itself can fail: on blocksworld p05, `(pickup X)` first runs only for a clear
    // block on the table, and a plan the built-in planner finds runs to its goal.
    let d = util::read(&util::bench("blocksworld/domain.pddl"));
    let p = util::read(&util::bench("blocksworld/p05.pddl"));
    let m = model(&d, Some(&p));
    let report = pddl_forge::plan::solve(&m, &pddl_forge::plan::Limits::default());
    let pddl_forge::plan::Outcome::Solved(plan) = report.outcome else {
        panic!("{:?}", report.outcome)
    };
    let steps: Vec<String> = plan.steps.iter().map(ToString::to_string).collect();
    assert!(fast_downward_solves(&forced(&m, &steps), "the plan"));
    let mut no_goal = m.clone();
    no_goal.problem.goal.clear();
    let first = &steps[..1];
    assert!(fast_downward_solves(
        &forced(&no_goal, first),
        "its first step"
    ));
    // The first step twice: the hand is not empty (nor the block where it was) for the second.
    let twice = [steps[0].clone(), steps[0].clone()];
    assert!(!fast_downward_solves(
        &forced(&no_goal, &twice),
        "its first step twice"
    ));
    // Its steps without the goal's last one: not at the goal.
    assert!(!fast_downward_solves(
        &forced(&m, &steps[..steps.len() - 1]),
        "the plan without its last step"
    ));
}

#[test]
fn a_limit_on_a_model_with_derived_predicates_is_unknown() {
    // psr p06 (the largest here) against itself in 50 ms: never a finding, never no difference.
    let (d, p) = (psr("domain.pddl"), psr("p06.pddl"));
    let c = compare(
        &model(&d, Some(&p)),
        &model(&d, None),
        false,
        &Alignment::default(),
        &Options::standard(Duration::from_millis(50)),
    );
    assert_eq!(c.verdict, Verdict::Unknown, "{:#?}", c.explored);
    assert!(c.witnesses.is_empty());
    assert!(!c.explored.complete);
    assert!(c.explored.stopped.is_some());
}
