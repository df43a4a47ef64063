//! The behavioural diff of a candidate model against a reference: align the vocabularies, run both
//! on one problem, search for witnesses (each side's plan on the other, breadth-first over the
//! states both reach by the same steps, random walks) and measure agreement, within one time limit.
//! The verdict is `differs` (with witnesses), `no-difference-found` (the exploration finished
//! within its bounds), `cannot-compare` (names left unaligned, a model the exploration cannot take)
//! or `unknown` (a limit cut the exploration short: never a finding).

use super::agreement::{walk, Walks};
use super::align::{propose, Alignment, Side, Unaligned};
use super::derived_sides::settle_initial_state;
use super::explore::{breadth_first, Bounds, Breadth, Found, Pair};
use super::settle::{settle, Unmatched};
use super::translate::{sides, Sides};
use super::witness::{parted, rejected, Kind, Witness};
use crate::model::Model;
use crate::plan::{solve, Limits, Outcome, Space, SpaceError};
use serde::Serialize;
use std::time::{Duration, Instant};

/// The exploration's bounds and the time limit.
#[derive(Clone, Copy, Debug)]
pub struct Options {
    pub timeout: Duration,
    pub bounds: Bounds,
    pub walks: Walks,
    /// Witnesses kept at most.
    pub keep: usize,
}

impl Options {
    /// The bounds `compare` uses, under `timeout`.
    pub fn standard(timeout: Duration) -> Options {
        Options {
            timeout,
            bounds: Bounds {
                depth: 8,
                states: 20_000,
            },
            walks: Walks {
                walks: 200,
                max_length: 20,
                seed: 2024,
            },
            keep: 8,
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, serde::Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    Differs,
    NoDifferenceFound,
    CannotCompare,
    /// A limit cut the exploration short (also the value before anything ran).
    #[default]
    Unknown,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Differs => "differs",
            Verdict::NoDifferenceFound => "no-difference-found",
            Verdict::CannotCompare => "cannot-compare",
            Verdict::Unknown => "unknown",
        }
    }
}

/// The share of each side's random walks the other side accepts step for step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Agreement {
    pub candidate_in_reference: f64,
    pub reference_in_candidate: f64,
}

/// One side's planner run on the problem.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanTried {
    pub side: &'static str,
    /// `solved`, `unsolvable` (proved) or `unknown` (a limit, or the planner could not decide).
    pub outcome: &'static str,
    /// The plan's length when solved.
    pub steps: Option<usize>,
    pub message: String,
}

/// What the comparison explored.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Explored {
    /// Whose problem both sides ran on: `reference` or `candidate` (`null` when nothing ran).
    pub problem: Option<&'static str>,
    pub plans: Vec<PlanTried>,
    /// The bounds of the breadth-first exploration, and what it covered.
    pub max_depth: usize,
    pub max_states: usize,
    pub breadth_first: Breadth,
    pub walks: Option<Walks>,
    /// Steps walked on each side.
    pub candidate_walk_steps: usize,
    pub reference_walk_steps: usize,
    /// Everything above ran to its bounds: no limit cut it short.
    pub complete: bool,
    /// What stopped it, when something did.
    pub stopped: Option<String>,
    pub seconds: f64,
}

#[derive(Debug, Serialize)]
pub struct Comparison {
    pub verdict: Verdict,
    pub alignment: Alignment,
    pub unaligned: Vec<Unaligned>,
    /// Names of either side with no counterpart on the other (compared through behaviour).
    pub without_counterpart: Vec<Unmatched>,
    /// Why the comparison cannot be made, beyond the names left unaligned.
    pub reason: Option<String>,
    pub witnesses: Vec<Witness>,
    pub agreement: Option<Agreement>,
    pub explored: Explored,
    /// The two models as run (the problem in each vocabulary), when they were built.
    #[serde(skip)]
    pub sides: Option<Sides>,
}

impl Comparison {
    fn cannot(
        alignment: Alignment,
        unaligned: Vec<Unaligned>,
        without_counterpart: Vec<Unmatched>,
        reason: Option<String>,
    ) -> Self {
        Comparison {
            verdict: Verdict::CannotCompare,
            alignment,
            unaligned,
            without_counterpart,
            reason,
            witnesses: Vec::new(),
            agreement: None,
            explored: Explored::default(),
            sides: None,
        }
    }
}

/// One side's state space within what is left before `deadline` (of `timeout`): `Err` says
/// whether the model is refused (else a limit stopped it) and why.
fn space(
    m: &Model,
    side: Side,
    deadline: Instant,
    timeout: Duration,
) -> Result<Space, (bool, String)> {
    let left = deadline.saturating_duration_since(Instant::now());
    Space::new(m, &Limits::standard(left.max(Duration::from_millis(1))))
        .map_err(|e| said(e, side, deadline, timeout))
}

/// A space not built for `side`: whether it is refused (else a limit stopped it) and why.
fn said(e: SpaceError, side: Side, deadline: Instant, timeout: Duration) -> (bool, String) {
    match e {
        SpaceError::Refused(why) => (true, format!("the {}: {why}", side.word())),
        SpaceError::Stopped(_) if Instant::now() >= deadline => (
            false,
            format!(
                "the time limit of {} s was reached while grounding the {}",
                timeout.as_secs_f64(),
                side.word()
            ),
        ),
        SpaceError::Stopped(why) => (false, format!("grounding the {}: {why}", side.word())),
    }
}

/// Compares `candidate` with `reference` (its problem used when `reference_problem`), with the
/// alignment proposed around the entries of `fixed`.
pub fn compare(
    candidate: &Model,
    reference: &Model,
    reference_problem: bool,
    fixed: &Alignment,
    opts: &Options,
) -> Comparison {
    let started = Instant::now();
    let deadline = started + opts.timeout;
    let mut alignment = propose(candidate, reference, fixed);
    let (bad, unmatched) = settle(candidate, reference, &mut alignment);
    if !bad.is_empty() {
        return Comparison::cannot(alignment, bad, unmatched, None);
    }
    let mut sides = match sides(candidate, reference, reference_problem, &alignment) {
        Ok(s) => s,
        Err(bad) => return Comparison::cannot(alignment, bad, unmatched, None),
    };
    alignment.objects = sides
        .objects
        .iter()
        .map(|(c, r)| (c.clone(), Some(r.clone())))
        .collect();
    let left = || {
        Limits::standard(
            deadline
                .saturating_duration_since(Instant::now())
                .max(Duration::from_millis(1)),
        )
    };
    let mut explored = Explored {
        problem: Some(sides.problem_of.word()),
        max_depth: opts.bounds.depth,
        max_states: opts.bounds.states,
        ..Explored::default()
    };
    let built = settle_initial_state(&mut sides, &left())
        .map_err(|e| said(e, sides.problem_of, deadline, opts.timeout))
        .and_then(|()| space(&sides.candidate, Side::Candidate, deadline, opts.timeout))
        .and_then(|c| {
            Ok((
                c,
                space(&sides.reference, Side::Reference, deadline, opts.timeout)?,
            ))
        });
    let (cs, rs) = match built {
        Ok(x) => x,
        Err((true, why)) => {
            let mut c = Comparison::cannot(alignment, Vec::new(), unmatched, Some(why));
            c.sides = Some(sides);
            return c;
        }
        Err((false, why)) => {
            explored.stopped = Some(why);
            explored.seconds = started.elapsed().as_secs_f64();
            return Comparison {
                verdict: Verdict::Unknown,
                alignment,
                unaligned: Vec::new(),
                without_counterpart: unmatched,
                reason: None,
                witnesses: Vec::new(),
                agreement: None,
                explored,
                sides: Some(sides),
            };
        }
    };
    let pair = Pair::new(&cs, &rs, &sides);
    let mut witnesses: Vec<Witness> = Vec::new();
    let mut complete = true;
    let mut stopped = Vec::new();

    // Each side's planner, its plan on the other side.
    let mut plans = Vec::new();
    for (side, m) in [
        (Side::Candidate, &sides.candidate),
        (Side::Reference, &sides.reference),
    ] {
        let share = opts.timeout / 4;
        let limits = Limits::standard(
            share
                .min(deadline.saturating_duration_since(Instant::now()))
                .max(Duration::from_millis(1)),
        );
        let report = solve(m, &limits);
        plans.push((side, report.outcome));
    }
    for (side, outcome) in &plans {
        let (word, steps, message) = match outcome {
            Outcome::Solved(p) => ("solved", Some(p.steps.len()), String::new()),
            Outcome::Unsolvable(why) => ("unsolvable", None, why.clone()),
            other => {
                complete = false;
                stopped.push(format!(
                    "the {}'s planner: {}",
                    side.word(),
                    other.message()
                ));
                ("unknown", None, other.message())
            }
        };
        explored.plans.push(PlanTried {
            side: side.word(),
            outcome: word,
            steps,
            message,
        });
        if let Outcome::Solved(p) = outcome {
            let note = match &plans.iter().find(|(s, _)| s != side).map(|x| &x.1) {
                Some(Outcome::Unsolvable(why)) => {
                    format!(
                        "the {} proves the goal unreachable ({why})",
                        side.other().word()
                    )
                }
                _ => String::new(),
            };
            if let Some(w) = rejected(Kind::Plan, &p.steps, *side, true, &sides, &note, &left()) {
                witnesses.push(w);
            }
        }
    }

    // Breadth-first over the states both reach by the same steps.
    let bfs_deadline = started + opts.timeout.mul_f64(0.75);
    let (breadth, found) = breadth_first(&pair, opts.bounds, bfs_deadline.min(deadline), opts.keep);
    if breadth.cut_short {
        complete = false;
        stopped.push("the time limit cut the breadth-first exploration short".into());
    }
    explored.breadth_first = breadth;
    // Differences the exploration saw that the validator did not confirm in both vocabularies
    // (never reported as witnesses, and never a `no-difference-found` either).
    let mut unconfirmed = 0usize;
    for f in found {
        let w = match f {
            Found::Step { side, steps } => {
                rejected(Kind::Step, &steps, side, false, &sides, "", &left())
            }
            Found::Effects {
                side,
                steps,
                literal,
            } => parted(&steps, side, Some(literal), false, &sides, &left()),
            Found::Goal { side, steps } => parted(&steps, side, None, true, &sides, &left()),
        };
        unconfirmed += usize::from(w.is_none());
        witnesses.extend(w);
    }

    // Random walks: agreement, and the shortest walk each side rejects.
    let mut shares = [1.0, 1.0];
    for (k, side) in [Side::Candidate, Side::Reference].into_iter().enumerate() {
        let w = walk(&pair, side, opts.walks, deadline);
        if w.cut_short {
            complete = false;
            stopped.push(format!(
                "the time limit stopped the {}'s random walks after {} of {}",
                side.word(),
                w.walks,
                opts.walks.walks
            ));
        }
        shares[k] = w.share();
        match side {
            Side::Candidate => explored.candidate_walk_steps = w.steps,
            Side::Reference => explored.reference_walk_steps = w.steps,
        }
        if let Some(steps) = &w.shortest_rejected {
            let last = steps.last().map(|s| s.action.clone());
            let known = witnesses.iter().any(|x| {
                x.kind == Kind::Step
                    && x.accepted_by == side.word()
                    && last.as_deref() == action_of(x, side)
            });
            if !known && witnesses.len() < opts.keep {
                let w = rejected(
                    Kind::Step,
                    steps,
                    side,
                    false,
                    &sides,
                    "found by a random walk",
                    &left(),
                );
                unconfirmed += usize::from(w.is_none());
                witnesses.extend(w);
            }
        }
    }
    explored.walks = Some(opts.walks);
    if witnesses.is_empty() && (unconfirmed > 0 || shares != [1.0, 1.0]) {
        complete = false;
        stopped.push(format!(
            "the exploration saw {} difference(s) that the validator does not confirm in both \
             vocabularies (a step of an action without a counterpart whose name the other side \
             uses?)",
            unconfirmed.max(1)
        ));
    }
    explored.complete = complete;
    explored.stopped = (!stopped.is_empty()).then(|| stopped.join("; "));
    explored.seconds = started.elapsed().as_secs_f64();
    let verdict = if !witnesses.is_empty() {
        Verdict::Differs
    } else if complete {
        Verdict::NoDifferenceFound
    } else {
        Verdict::Unknown
    };
    drop(pair);
    Comparison {
        verdict,
        alignment,
        unaligned: Vec::new(),
        without_counterpart: unmatched,
        reason: None,
        witnesses,
        agreement: Some(Agreement {
            candidate_in_reference: shares[0],
            reference_in_candidate: shares[1],
        }),
        explored,
        sides: Some(sides),
    }
}

/// The action of a witness's last step, in `side`'s vocabulary.
fn action_of(w: &Witness, side: Side) -> Option<&str> {
    let plan = match side {
        Side::Candidate => &w.candidate_plan,
        Side::Reference => &w.reference_plan,
    };
    plan.last()?
        .trim_start_matches('(')
        .split([' ', ')'])
        .next()
}

impl Comparison {
    /// The comparison of inputs that could not be used (`reason` says why): `cannot-compare`.
    pub fn unusable(reason: String) -> Comparison {
        Comparison::cannot(Alignment::default(), Vec::new(), Vec::new(), Some(reason))
    }
}
