//! A behaviour test suite run on the model of an iteration, as the journal keeps it (the suite's
//! path, each case's verdict and evidence, the counts), and the words a prompt, a progress line or
//! a report says about it.

use crate::behaviour::{read_suite, run_cases, CaseStatus, Evidence, UnderTest};
use crate::model::Model;
use crate::plan::Limits;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One case's verdict, as journaled.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseLine {
    pub label: String,
    pub status: CaseStatus,
    /// What the case expects: `solvable`, `unsolvable`, `valid`, `invalid`, `reference` or
    /// `expectedPlans`.
    pub expect: String,
    pub evidence: Evidence,
}

/// The suite's verdicts on one model. Bound to that model by the step-4 summary that holds it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BehaviourSummary {
    /// The manifest, as the run was given it (absolute).
    pub suite: String,
    /// Why no case ran: the manifest or a file it names could not be read or resolved.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    pub cases: Vec<CaseLine>,
    pub passed: usize,
    pub failed: usize,
    pub unknown: usize,
}

impl BehaviourSummary {
    /// Every case ran and passed.
    pub fn all_pass(&self) -> bool {
        self.error.is_none() && self.failed == 0 && self.unknown == 0
    }

    /// The cases that failed (a limit is `unknown`, never a failure: it is not fed back).
    pub fn failing(&self) -> impl Iterator<Item = &CaseLine> {
        self.cases.iter().filter(|c| c.status == CaseStatus::Fail)
    }

    /// One line: `behaviour: 3 of 4 cases pass, 1 fails` (or why the suite did not run).
    pub fn verdict_line(&self) -> String {
        if let Some(e) = &self.error {
            return format!("behaviour: the suite could not be run: {e}");
        }
        let n = self.cases.len();
        let mut s = format!(
            "behaviour: {} of {n} case{} pass",
            self.passed,
            if n == 1 { "" } else { "s" }
        );
        if self.failed > 0 {
            s.push_str(&format!(
                ", {} fail{}",
                self.failed,
                if self.failed == 1 { "s" } else { "" }
            ));
        }
        if self.unknown > 0 {
            s.push_str(&format!(", {} unknown (a limit)", self.unknown));
        }
        s
    }
}

/// Runs the suite at `suite` on `model`, in the manifest's order, within one budget of `limits`'
/// timeout (a case that gets no time is unknown). The manifest is read again each time, so an
/// edited suite counts from the next iteration on; a suite that cannot be read is a summary with
/// its `error`, not a failure of the model.
pub fn run_suite(model: &Model, suite: &Path, limits: &Limits) -> BehaviourSummary {
    let mut s = BehaviourSummary {
        suite: suite.display().to_string(),
        ..BehaviourSummary::default()
    };
    let under = UnderTest::Model(Box::new(model.clone()));
    let read = match read_suite(suite, Some(&under)) {
        Ok(r) => r,
        Err(e) => {
            s.error = Some(crate::text::sanitize_line(&e.to_string()).into_owned());
            return s;
        }
    };
    for r in run_cases(&read.cases, limits, |_, _| {}) {
        match r.status {
            CaseStatus::Pass => s.passed += 1,
            CaseStatus::Fail => s.failed += 1,
            CaseStatus::Unknown => s.unknown += 1,
        }
        s.cases.push(CaseLine {
            label: r.label,
            status: r.status,
            expect: r.expect.to_string(),
            evidence: r.evidence,
        });
    }
    s
}

/// The failing cases for the behaviour-feedback prompt: what each expects and what was found.
pub fn render_failing(b: &BehaviourSummary) -> String {
    let mut out = String::new();
    for (i, c) in b.failing().enumerate() {
        render_case(i + 1, c, &mut out);
    }
    out
}

/// Case `c` as item `n` of a behaviour-feedback prompt: what it expects, what was found, the
/// failing step and literal, the goals left false and the plan found.
pub fn render_case(n: usize, c: &CaseLine, out: &mut String) {
    out.push_str(&format!(
        "{n}. {} (expects {}): {}\n",
        c.label, c.expect, c.evidence.summary
    ));
    let e = &c.evidence;
    if let (Some(step), Some(action)) = (e.failing_step, &e.failing_action) {
        out.push_str(&format!("   step {step} {action} fails"));
        if let Some(l) = &e.failing_literal {
            out.push_str(&format!(": {l} is false there"));
        }
        out.push('\n');
    }
    if !e.goals_left_false.is_empty() {
        out.push_str(&format!(
            "   goals left false: {}\n",
            e.goals_left_false.join(", ")
        ));
    }
    if let Some(w) = &e.witness {
        out.push_str(&format!(
            "   witness ({}, accepted by the {}, parts at step {}):\n",
            w.kind,
            if w.accepted_by == "candidate" {
                "model"
            } else {
                w.accepted_by.as_str()
            },
            w.diverges_at
        ));
        for step in &w.candidate_plan {
            out.push_str(&format!("     {step}\n"));
        }
        if let Some(l) = &w.literal {
            out.push_str(&format!("   literal: {l}\n"));
        }
        return;
    }
    if !e.unaligned.is_empty() {
        out.push_str(&format!(
            "   names not aligned with the reference: {}\n",
            e.unaligned.join("; ")
        ));
    }
    if let Some(plan) = &e.plan {
        out.push_str("   plan found:\n");
        for step in plan {
            out.push_str(&format!("     {step}\n"));
        }
    }
}

/// One witness of a difference, as journaled: the steps in the model's vocabulary, which side
/// accepts them, the 1-based step where the sides part, and what differs there.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WitnessLine {
    pub kind: String,
    pub candidate_plan: Vec<String>,
    /// The same steps in the reference's vocabulary (empty in journals older than it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub reference_plan: Vec<String>,
    pub accepted_by: String,
    pub diverges_at: usize,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub literal: Option<String>,
    pub detail: String,
}

/// The largest reference file read (a PDDL domain or problem).
const MAX_REFERENCE_BYTES: u64 = 64 << 20;

/// The behavioural diff of an iteration's model against the run's reference domain (`--reference`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReferenceCheck {
    /// The reference's domain and problem files, as the run was given them (absolute).
    pub domain: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub problem: Option<String>,
    /// `differs`, `no-difference-found`, `cannot-compare` or `unknown` (a limit: never a finding).
    pub verdict: crate::behaviour::Verdict,
    /// The shares of random walks the other side accepts step for step: (model in reference,
    /// reference in model); `None` when no walk ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agreement: Option<(f64, f64)>,
    pub witnesses: Vec<WitnessLine>,
    /// Why it cannot compare or stopped, or what was explored.
    pub message: String,
    /// The names of the model and their counterparts in the reference, as the comparison aligned
    /// them (`None` in journals older than it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alignment: Option<crate::behaviour::Alignment>,
}

impl ReferenceCheck {
    /// The model behaves differently from the reference, with witnesses: what is fed back.
    pub fn differs(&self) -> bool {
        self.verdict == crate::behaviour::Verdict::Differs
    }

    /// The comparison ran to its bounds and found no difference.
    pub fn agrees(&self) -> bool {
        self.verdict == crate::behaviour::Verdict::NoDifferenceFound
    }

    /// One line: `reference: differs (2 witnesses; agreement 0.85 / 0.92)`.
    pub fn verdict_line(&self) -> String {
        let mut s = format!("reference: {}", self.verdict.word());
        let mut parts = Vec::new();
        if !self.witnesses.is_empty() {
            parts.push(format!(
                "{} witness{}",
                self.witnesses.len(),
                if self.witnesses.len() == 1 { "" } else { "es" }
            ));
        }
        if let Some((a, b)) = self.agreement {
            parts.push(format!("agreement {a:.2} / {b:.2}"));
        }
        if !parts.is_empty() {
            s.push_str(&format!(" ({})", parts.join("; ")));
        }
        s
    }
}

/// The reference model: `domain` (and `problem`) read, bounded, and imported; `Err` says why it
/// cannot be, naming the file.
pub fn read_reference(domain: &Path, problem: Option<&Path>) -> Result<Model, String> {
    let read = |p: &Path| -> Result<crate::pddl::Source, String> {
        let fail = |e: String| format!("{}: {e}", p.display());
        let len = std::fs::metadata(p).map_err(|e| fail(e.to_string()))?.len();
        if len > MAX_REFERENCE_BYTES {
            return Err(fail(format!(
                "{len} bytes, more than the {MAX_REFERENCE_BYTES} this reads"
            )));
        }
        std::fs::read_to_string(p)
            .map(|t| crate::pddl::Source::new(p.display().to_string(), t))
            .map_err(|e| fail(e.to_string()))
    };
    read(domain)
        .and_then(|d| {
            let p = problem.map(read).transpose()?;
            crate::pddl::import(&d, p.as_ref()).map_err(|e| e.to_string())
        })
        .map(|i| i.model)
        .map_err(|e| crate::text::sanitize_line(&e).into_owned())
}

/// Compares `model` with the reference at `domain` (and `problem`, which both sides then run on)
/// within the time limit of `limits`. Files that cannot be read make a `cannot-compare` with the
/// reason, not a finding about the model.
pub fn compare_reference(
    model: &Model,
    domain: &Path,
    problem: Option<&Path>,
    limits: &Limits,
) -> ReferenceCheck {
    compare_reference_aligned(model, domain, problem, None, limits)
}

/// [`compare_reference`] with the alignment file `align` (as `compare --align` reads it, read
/// again each time): one that cannot be read or names what does not exist makes a
/// `cannot-compare` naming it.
pub fn compare_reference_aligned(
    model: &Model,
    domain: &Path,
    problem: Option<&Path>,
    align: Option<&Path>,
    limits: &Limits,
) -> ReferenceCheck {
    compare_reference_given(model, domain, problem, align, None, limits)
}

/// [`compare_reference_aligned`] with the alignment a human gave in the TUI (`given`), which takes
/// the place of the file: its entries whose names this model and the reference have, read as the
/// file would be (what still cannot be read makes a `cannot-compare` saying so).
pub fn compare_reference_given(
    model: &Model,
    domain: &Path,
    problem: Option<&Path>,
    align: Option<&Path>,
    given: Option<&crate::behaviour::Alignment>,
    limits: &Limits,
) -> ReferenceCheck {
    let mut r = ReferenceCheck {
        domain: domain.display().to_string(),
        problem: problem.map(|p| p.display().to_string()),
        ..ReferenceCheck::default()
    };
    let reference = match read_reference(domain, problem) {
        Ok(m) => m,
        Err(e) => {
            r.verdict = crate::behaviour::Verdict::CannotCompare;
            r.message = e;
            return r;
        }
    };
    let fixed = match given {
        Some(g) => {
            let fitted = super::given_alignment::fit(g, model, &reference);
            super::given_alignment::check(&fitted, model, &reference)
                .map(Some)
                .map_err(|e| format!("the alignment given in the TUI: {e}"))
        }
        None => align.map(|p| read_align(p, model, &reference)).transpose(),
    };
    let fixed = match fixed {
        Ok(a) => a.unwrap_or_default(),
        Err(e) => {
            r.verdict = crate::behaviour::Verdict::CannotCompare;
            r.message = e;
            return r;
        }
    };
    compare_into(&mut r, model, &reference, problem.is_some(), &fixed, limits);
    r
}

/// The alignment file at `p`, bounded, read against both models; `Err` names the file.
pub fn read_align(
    p: &Path,
    model: &Model,
    reference: &Model,
) -> Result<crate::behaviour::Alignment, String> {
    let fail =
        |e: String| crate::text::sanitize_line(&format!("{}: {e}", p.display())).into_owned();
    let len = std::fs::metadata(p).map_err(|e| fail(e.to_string()))?.len();
    if len > MAX_REFERENCE_BYTES {
        return Err(fail(format!(
            "{len} bytes, more than the {MAX_REFERENCE_BYTES} this reads"
        )));
    }
    let text = std::fs::read_to_string(p).map_err(|e| fail(e.to_string()))?;
    crate::behaviour::read_alignment(&text, model, reference).map_err(|e| fail(e.to_string()))
}

/// Reads the reference at `domain` (and `problem`) and, when `file` is given, the alignment file
/// there against `model` and the reference (as `--align` reads it). `Err` names the file and the
/// problem.
pub fn read_alignment_sources(
    model: &Model,
    domain: &std::path::Path,
    problem: Option<&std::path::Path>,
    file: Option<&std::path::Path>,
) -> Result<super::given_alignment::Sources, String> {
    let reference = read_reference(domain, problem)?;
    let loaded = file.map(|f| read_align(f, model, &reference)).transpose()?;
    Ok(super::given_alignment::Sources { reference, loaded })
}

/// Compares `model` with `reference` (on the reference's problem when `reference_problem`), the
/// alignment proposed around `fixed`, within the time limit of `limits`, into `r`'s verdict,
/// agreement, witnesses, alignment and message. No time left is `unknown`.
pub fn compare_into(
    r: &mut ReferenceCheck,
    model: &Model,
    reference: &Model,
    reference_problem: bool,
    fixed: &crate::behaviour::Alignment,
    limits: &Limits,
) {
    let timeout = limits.timeout.unwrap_or(std::time::Duration::from_secs(30));
    if timeout.is_zero() {
        r.verdict = crate::behaviour::Verdict::Unknown;
        r.message =
            "the time budget of the behaviour checks was spent before this comparison ran".into();
        return;
    }
    let c = crate::behaviour::compare(
        model,
        reference,
        reference_problem,
        fixed,
        &crate::behaviour::Options::standard(timeout),
    );
    r.verdict = c.verdict;
    r.agreement = c
        .agreement
        .as_ref()
        .map(|a| (a.candidate_in_reference, a.reference_in_candidate));
    r.witnesses = c
        .witnesses
        .iter()
        .map(|w| {
            let r = crate::behaviour::WitnessRecord::from(w);
            WitnessLine {
                kind: r.kind,
                candidate_plan: r.candidate_plan,
                reference_plan: r.reference_plan,
                accepted_by: r.accepted_by,
                diverges_at: r.diverges_at,
                literal: r.literal,
                detail: r.detail,
            }
        })
        .collect();
    r.alignment = Some(c.alignment.clone());
    let unaligned = (!c.unaligned.is_empty()).then(|| {
        let names: Vec<String> = c
            .unaligned
            .iter()
            .take(5)
            .map(|u| format!("{} {} ({}): {}", u.kind, u.name, u.side.word(), u.why))
            .collect();
        let more = c.unaligned.len().saturating_sub(names.len());
        let more = if more > 0 {
            format!("; and {more} more")
        } else {
            String::new()
        };
        format!("unaligned {}{more}", names.join("; "))
    });
    r.message = c.reason.clone().or(unaligned).unwrap_or_else(|| {
        c.explored
            .stopped
            .clone()
            .unwrap_or_else(|| format!("explored for {:.1} s", c.explored.seconds))
    });
}

/// The witnesses for the behaviour-feedback prompt: the steps, which side accepts them, and
/// where the model parts from the reference.
pub fn render_witnesses(r: &ReferenceCheck) -> String {
    let mut out = format!(
        "The model behaves differently from the reference domain {}:\n",
        r.domain
    );
    for (i, w) in r.witnesses.iter().enumerate() {
        render_witness(i + 1, w, "the reference", &mut out);
    }
    out
}

/// Witness `w` as item `n` of a behaviour-feedback prompt: which side accepts its steps (the
/// model's or `other`'s, "the reference"), where the sides part and what differs there, the
/// literal and the steps.
pub fn render_witness(n: usize, w: &WitnessLine, other: &str, out: &mut String) {
    let who = match w.accepted_by.as_str() {
        "candidate" => format!("your model accepts these steps and {other} does not"),
        "reference" => format!("{other} accepts these steps and your model does not"),
        _ => "both accept these steps, with other effects".to_string(),
    };
    out.push_str(&format!(
        "{n}. ({}) {who}; they part at step {}: {}\n",
        w.kind, w.diverges_at, w.detail
    ));
    if let Some(l) = &w.literal {
        out.push_str(&format!("   literal: {l}\n"));
    }
    for step in &w.candidate_plan {
        out.push_str(&format!("     {step}\n"));
    }
}
