//! `pddl-forge compare`: the behavioural diff of a model against a reference domain, with the
//! alignment of their names, the witnesses of each difference, and the agreement of random walks.

use super::schema::CompareJson;
use super::{input, Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::behaviour::{
    compare, read_alignment, Alignment, Comparison, Options, Verdict, Witness,
};
use pddl_forge::model::Model;
use pddl_forge::pddl::{import, Source};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The candidate: MODEL.json or DOMAIN.pddl PROBLEM.pddl as every command loads them, or a
/// domain alone (only with a reference problem, which both sides then run on).
/// `Err` is why it is unusable, and whether that was printed already.
fn candidate(
    files: &[PathBuf],
    reference_problem: bool,
) -> anyhow::Result<Result<Model, (String, bool)>> {
    match files {
        [d] if !super::task_input::is_json(d) => {
            if !reference_problem {
                return Ok(Err((format!(
                    "{}: a domain alone needs the reference's problem (--reference DOMAIN PROBLEM) to run on",
                    d.display()
                ), false)));
            }
            Ok(pddl_file(d, None, "the model")?.map_err(|e| (e, false)))
        }
        _ => Ok(match super::task_input::load_reported(files)? {
            Ok(t) => Ok(t.model),
            Err(u) => Err((u.0, true)),
        }),
    }
}

/// A PDDL domain, and its problem when given, imported (its warnings on stderr).
fn pddl_file(
    domain: &Path,
    problem: Option<&Path>,
    what: &str,
) -> anyhow::Result<Result<Model, String>> {
    let d = Source::new(domain.display().to_string(), input::read_text(domain)?);
    let p = match problem {
        Some(p) => Some(Source::new(p.display().to_string(), input::read_text(p)?)),
        None => None,
    };
    Ok(match import(&d, p.as_ref()) {
        Ok(i) => {
            for w in &i.warnings {
                err!("{w}");
            }
            Ok(i.model)
        }
        Err(e) => Err(format!("{what}: {e}")),
    })
}

/// The reference: its domain, and its problem when given.
fn reference(files: &[PathBuf]) -> anyhow::Result<Result<Model, String>> {
    pddl_file(
        &files[0],
        files.get(1).map(PathBuf::as_path),
        "the reference",
    )
}

fn print(doc: &CompareJson, format: Format) -> anyhow::Result<()> {
    match format {
        Format::Json => super::print_json(doc),
        Format::Human => {
            human(&doc.comparison);
            Ok(())
        }
    }
}

pub fn run(
    model: &[PathBuf],
    reference_files: &[PathBuf],
    align: Option<&Path>,
    timeout: f64,
    format: Format,
) -> anyhow::Result<u8> {
    let unusable = |why: String, printed: bool| -> anyhow::Result<u8> {
        if !printed {
            err!("{why}");
        }
        if format == Format::Json {
            super::print_json(&CompareJson::new(
                Comparison::unusable(why.clone()),
                Some(why),
            ))?;
        }
        Ok(EXIT_UNUSABLE)
    };
    // An unreadable file is unusable input too: said in the JSON as every other refusal.
    let candidate = match candidate(model, reference_files.len() == 2) {
        Ok(Ok(m)) => m,
        Ok(Err((why, printed))) => return unusable(why, printed),
        Err(e) => return unusable(format!("{e:#}"), false),
    };
    let reference_model = match reference(reference_files) {
        Ok(Ok(m)) => m,
        Ok(Err(why)) => return unusable(why, false),
        Err(e) => return unusable(format!("{e:#}"), false),
    };
    let fixed = match align.map(|p| (p, input::read_text(p))) {
        None => Alignment::default(),
        Some((_, Err(e))) => return unusable(format!("{e:#}"), false),
        Some((p, Ok(text))) => match read_alignment(&text, &candidate, &reference_model) {
            Ok(a) => a,
            Err(e) => return unusable(format!("{}: {e}", p.display()), false),
        },
    };
    let seconds = super::plan::limits(timeout)
        .timeout
        .unwrap_or(Duration::from_secs(10));
    let c = compare(
        &candidate,
        &reference_model,
        reference_files.len() == 2,
        &fixed,
        &Options::standard(seconds),
    );
    let code = match c.verdict {
        Verdict::NoDifferenceFound => EXIT_OK,
        Verdict::Differs | Verdict::Unknown => EXIT_PROBLEMS,
        Verdict::CannotCompare => EXIT_UNUSABLE,
    };
    print(&CompareJson::new(c, None), format)?;
    Ok(code)
}

fn pairs(kind: &str, map: &std::collections::BTreeMap<String, Option<String>>) {
    let shown: Vec<String> = map
        .iter()
        .map(|(c, r)| match r {
            Some(r) if r == c => c.clone(),
            Some(r) => format!("{c} -> {r}"),
            None => format!("{c} -> (none)"),
        })
        .collect();
    if !shown.is_empty() {
        out!("  {kind}: {}", shown.join(", "));
    }
}

fn witness(i: usize, w: &Witness) {
    out!(
        "witness {i} ({}, accepted by {}, parts at step {}): {}",
        serde_json::to_value(w.kind)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        w.accepted_by,
        w.diverges_at,
        w.detail
    );
    let width = w
        .candidate_plan
        .iter()
        .map(|s| s.chars().count())
        .max()
        .unwrap_or(0)
        .max("candidate".len());
    out!("  {:>3}  {:<width$}  reference", "", "candidate");
    for (k, (c, r)) in w.candidate_plan.iter().zip(&w.reference_plan).enumerate() {
        let mark = if k + 1 == w.diverges_at { " <-" } else { "" };
        out!("  {:>3}  {c:<width$}  {r}{mark}", k + 1);
    }
}

fn human(c: &Comparison) {
    out!("alignment (candidate -> reference):");
    pairs("types", &c.alignment.types);
    pairs("predicates", &c.alignment.predicates);
    pairs("actions", &c.alignment.actions);
    pairs("objects", &c.alignment.objects);
    let orders = &c.alignment.parameters;
    let shown: Vec<String> = [("predicate", &orders.predicates, &c.alignment.predicates)]
        .into_iter()
        .chain([("action", &orders.actions, &c.alignment.actions)])
        .flat_map(|(kind, map, names)| {
            map.iter().map(move |(n, p)| {
                let to = names.get(n).cloned().flatten().unwrap_or_default();
                let p: Vec<String> = p.iter().map(ToString::to_string).collect();
                format!("{kind} {n} -> {to} [{}]", p.join(", "))
            })
        })
        .collect();
    if !shown.is_empty() {
        out!(
            "  parameters: {} (argument i of the candidate's is argument p[i] of the reference's)",
            shown.join(", ")
        );
    }
    for u in &c.unaligned {
        out!(
            "unaligned {} {} ({}): {}",
            u.kind,
            u.name,
            u.side.word(),
            u.why
        );
    }
    for u in &c.without_counterpart {
        out!(
            "no counterpart: {} {} of the {} (compared through behaviour)",
            u.kind,
            u.name,
            u.side.word()
        );
    }
    if let Some(r) = &c.reason {
        out!("cannot compare: {r}");
    }
    out!("verdict: {}", c.verdict.word());
    for (i, w) in c.witnesses.iter().enumerate() {
        witness(i + 1, w);
    }
    if let Some(a) = &c.agreement {
        let walks = c.explored.walks.map_or(0, |w| w.walks);
        out!(
            "agreement: {:.2} of the candidate's random walks run on the reference, {:.2} of the reference's on the candidate ({walks} walks each)",
            a.candidate_in_reference,
            a.reference_in_candidate
        );
    }
    let e = &c.explored;
    if e.stopped.is_some() && e.plans.is_empty() {
        out!(
            "nothing explored: {}",
            e.stopped.as_deref().unwrap_or_default()
        );
        return;
    }
    if c.verdict != Verdict::CannotCompare {
        let plans: Vec<String> = e
            .plans
            .iter()
            .map(|p| match p.steps {
                Some(n) => format!("the {}'s planner found a plan of {n} step(s)", p.side),
                None => format!("the {}'s planner: {} ({})", p.side, p.outcome, p.message),
            })
            .collect();
        let b = &e.breadth_first;
        let breadth = if b.exhausted {
            format!(
                "breadth-first every pair of states both reach by the same steps ({}, none deeper than {} step(s))",
                b.states, b.depth
            )
        } else {
            format!(
                "breadth-first {} pair(s) of states, every step sequence up to {} step(s)",
                b.states, b.depth
            )
        };
        out!(
            "explored on the {}'s problem: {}; {breadth}; {:.2} s",
            e.problem.unwrap_or("?"),
            plans.join(", "),
            e.seconds
        );
        if let Some(s) = &e.stopped {
            out!("cut short: {s}");
        }
    }
}
