//! A test-suite manifest (`*.ptest.json`) as the VS Code PDDL extension writes it, with the
//! `expect`, `plan`, `failsAt`, `reference`, `referenceProblem` and `align` fields added per case,
//! read strictly, and each case resolved to the domain and problem it runs on (paths relative to
//! the manifest; an omitted one is the model under test) and, for `expect: reference`, the
//! reference it is compared with.

use super::align::Alignment;
use super::settle::read_alignment;
pub use super::suite_error::SuiteError;
use super::suite_error::{CaseError, ManifestError, ReadError};
use crate::check::findings_of_text;
use crate::diagnostic::{has_errors, Diagnostic, Severity};
use crate::model::Model;
use crate::pddl::{compile_domain, compile_problem, import, Source};
use crate::plan::{parse_plan_file, PlanFile};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The largest manifest read, and the most cases it may hold.
const MAX_MANIFEST_BYTES: u64 = 4 << 20;
const MAX_CASES: usize = 10_000;
/// The largest domain, problem or plan file a case reads.
const MAX_FILE_BYTES: u64 = 64 << 20;

/// What a case expects.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "camelCase")]
pub enum Expect {
    /// A plan exists (the planner finds one and it validates).
    Solvable,
    /// No plan exists, proved (a limit is unknown, never a pass).
    Unsolvable,
    /// The case's `plan` applies step by step and reaches the goal.
    Valid,
    /// The case's `plan` does not (at step `failsAt` when given).
    Invalid,
    /// The comparison with the case's `reference` finds no difference.
    Reference,
    /// Only the case's `expectedPlans`, each of which must validate (a manifest without `expect`).
    ExpectedPlans,
}

impl Expect {
    pub fn word(self) -> &'static str {
        match self {
            Expect::Solvable => "solvable",
            Expect::Unsolvable => "unsolvable",
            Expect::Valid => "valid",
            Expect::Invalid => "invalid",
            Expect::Reference => "reference",
            Expect::ExpectedPlans => "expectedPlans",
        }
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct Manifest {
    default_domain: Option<String>,
    default_problem: Option<String>,
    /// Planner options for the extension's planners; the built-in planner takes none (kept, unused).
    #[allow(dead_code)]
    default_options: Option<String>,
    /// The extension's schema calls the list `tests`; its manifests write `cases`.
    #[serde(alias = "tests")]
    cases: Vec<CaseSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields, rename_all = "camelCase")]
struct CaseSpec {
    label: Option<String>,
    description: Option<String>,
    domain: Option<String>,
    problem: Option<String>,
    #[allow(dead_code)]
    options: Option<String>,
    #[serde(default)]
    expected_plans: Vec<String>,
    pre_process: Option<serde_json::Value>,
    expect: Option<String>,
    plan: Option<String>,
    fails_at: Option<usize>,
    /// `expect: reference`: the reference domain, its problem (both sides then run on it) and an
    /// alignment file as `compare --align` reads it.
    reference: Option<String>,
    reference_problem: Option<String>,
    align: Option<String>,
}

/// The model a suite tests: what a case without its own domain or problem runs on.
pub enum UnderTest {
    Model(Box<Model>),
    Pddl { domain: Source, problem: Source },
}

/// One case, ready to run.
pub struct SuiteCase {
    /// 1-based place in the manifest.
    pub number: usize,
    pub label: String,
    pub description: Option<String>,
    pub expect: Expect,
    /// `failsAt` of an `invalid` case.
    pub fails_at: Option<usize>,
    pub task: CaseTask,
    /// The `plan` of a `valid` or `invalid` case: its path and what it holds.
    pub plan: Option<(PathBuf, PlanFile)>,
    /// The `expectedPlans`: path and plan of each.
    pub expected_plans: Vec<(PathBuf, PlanFile)>,
    /// The reference of an `expect: reference` case.
    pub reference: Option<CaseReference>,
}

/// What an `expect: reference` case compares its model with.
pub struct CaseReference {
    pub model: Model,
    /// Both sides run on the reference's problem (`referenceProblem` given); else on the case's.
    pub own_problem: bool,
    /// The reference's files, for messages.
    pub from: String,
    /// The case's `align` file, read against both models (empty without one).
    pub alignment: Alignment,
}

/// The task a case runs on, and where its parts came from (for messages).
pub struct CaseTask {
    pub model: Model,
    pub domain_from: String,
    pub problem_from: String,
    /// Import warnings of PDDL parts.
    pub warnings: Vec<String>,
}

pub struct Suite {
    pub file: PathBuf,
    pub cases: Vec<SuiteCase>,
}

fn read_bounded(path: &Path, max: u64) -> Result<String, ReadError> {
    let io = |source| ReadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if meta.len() > max {
        return Err(ReadError::TooLarge {
            path: path.to_path_buf(),
            size: meta.len(),
            max,
        });
    }
    std::fs::read_to_string(path).map_err(io)
}

fn is_json(p: &Path) -> bool {
    p.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
}

/// Reads and resolves a suite; `under_test` serves the cases that name no domain or problem.
pub fn read_suite(file: &Path, under_test: Option<&UnderTest>) -> Result<Suite, SuiteError> {
    let name = file.display().to_string();
    let manifest = read_manifest(file)?;
    let base = file.parent().unwrap_or(Path::new(".")).to_path_buf();
    let mut cases = Vec::with_capacity(manifest.cases.len());
    for (i, spec) in manifest.cases.into_iter().enumerate() {
        let number = i + 1;
        let label = spec
            .label
            .clone()
            .map(|l| crate::text::sanitize(&l).into_owned())
            .unwrap_or_else(|| format!("case {number}"));
        let case_error = |error: CaseError| SuiteError::Case {
            file: name.clone(),
            number,
            label: label.clone(),
            error,
        };
        cases.push(
            resolve_case(
                spec,
                number,
                &label,
                &base,
                &manifest.default_domain,
                &manifest.default_problem,
                under_test,
            )
            .map_err(case_error)?,
        );
    }
    Ok(Suite {
        file: file.to_path_buf(),
        cases,
    })
}

/// Reads a manifest strictly without resolving its cases: how many cases it has, or why it cannot
/// be used (what a run checks before it starts; the files the cases name are read when it runs).
pub fn check_manifest(file: &Path) -> Result<usize, SuiteError> {
    read_manifest(file).map(|m| m.cases.len())
}

fn read_manifest(file: &Path) -> Result<Manifest, SuiteError> {
    let manifest_error = |error: ManifestError| SuiteError::Manifest {
        file: file.display().to_string(),
        error,
    };
    let text = read_bounded(file, MAX_MANIFEST_BYTES)
        .map_err(|e| manifest_error(ManifestError::from(e)))?;
    let manifest: Manifest = serde_json::from_str(&text).map_err(|e| {
        manifest_error(ManifestError::Json {
            line: e.line(),
            column: e.column(),
            message: crate::text::sanitize(&e.to_string()).into_owned(),
        })
    })?;
    if manifest.cases.is_empty() {
        return Err(manifest_error(ManifestError::NoCases));
    }
    if manifest.cases.len() > MAX_CASES {
        return Err(manifest_error(ManifestError::TooManyCases {
            count: manifest.cases.len(),
            max: MAX_CASES,
        }));
    }
    Ok(manifest)
}

fn resolve_case(
    spec: CaseSpec,
    number: usize,
    label: &str,
    base: &Path,
    default_domain: &Option<String>,
    default_problem: &Option<String>,
    under_test: Option<&UnderTest>,
) -> Result<SuiteCase, CaseError> {
    if spec.pre_process.is_some() {
        return Err(CaseError::PreProcess);
    }
    let expect = match spec.expect.as_deref() {
        None if spec.expected_plans.is_empty() => Expect::Solvable,
        None => Expect::ExpectedPlans,
        Some("solvable") => Expect::Solvable,
        Some("unsolvable") => Expect::Unsolvable,
        Some("valid") => Expect::Valid,
        Some("invalid") => Expect::Invalid,
        Some("reference") => Expect::Reference,
        Some(other) => {
            return Err(CaseError::UnknownExpect(
                crate::text::sanitize(other).into_owned(),
            ))
        }
    };
    let needs_plan = matches!(expect, Expect::Valid | Expect::Invalid);
    if needs_plan && spec.plan.is_none() {
        return Err(CaseError::PlanMissing(expect.word()));
    }
    if !needs_plan && spec.plan.is_some() {
        return Err(CaseError::PlanNotRead);
    }
    match spec.fails_at {
        Some(_) if expect != Expect::Invalid => return Err(CaseError::FailsAtNotRead),
        Some(0) => return Err(CaseError::FailsAtZero),
        _ => {}
    }
    let compares = spec.reference.is_some() || spec.reference_problem.is_some();
    if expect == Expect::Reference && spec.reference.is_none() {
        return Err(CaseError::ReferenceMissing);
    }
    if expect != Expect::Reference && (compares || spec.align.is_some()) {
        return Err(CaseError::ReferenceNotRead);
    }
    let domain = spec.domain.as_ref().or(default_domain.as_ref());
    let problem = spec.problem.as_ref().or(default_problem.as_ref());
    let mut task = case_task(base, domain, problem, under_test)?;
    let reference = match &spec.reference {
        Some(rel) => Some(case_reference(
            base,
            rel,
            spec.reference_problem.as_ref(),
            spec.align.as_ref(),
            &mut task,
        )?),
        None => None,
    };
    let read_plan = |rel: &String| -> Result<(PathBuf, PlanFile), CaseError> {
        let p = base.join(rel);
        let text = read_bounded(&p, MAX_FILE_BYTES)?;
        let plan = parse_plan_file(&text).map_err(|e| CaseError::Plan {
            path: p.clone(),
            line: e.line,
            message: crate::text::sanitize(&e.message).into_owned(),
        })?;
        Ok((p, plan))
    };
    let plan = spec.plan.as_ref().map(read_plan).transpose()?;
    let expected_plans = spec
        .expected_plans
        .iter()
        .map(read_plan)
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SuiteCase {
        number,
        label: label.to_string(),
        description: spec
            .description
            .map(|d| crate::text::sanitize(&d).into_owned()),
        expect,
        fails_at: spec.fails_at,
        task,
        plan,
        expected_plans,
        reference,
    })
}

/// The reference of an `expect: reference` case: its domain (and problem), PDDL or a JSON model,
/// imported (its warnings among the case's), and the case's `align` file read against it and the
/// case's model.
fn case_reference(
    base: &Path,
    domain: &String,
    problem: Option<&String>,
    align: Option<&String>,
    task: &mut CaseTask,
) -> Result<CaseReference, CaseError> {
    let (d, from) = part(base, Some(domain), None, true)?;
    let p = problem
        .map(|rel| part(base, Some(rel), None, false))
        .transpose()?;
    let imported = import(&d, p.as_ref().map(|x| &x.0)).map_err(|e| {
        CaseError::ReferenceImport(crate::text::sanitize(&e.to_string()).into_owned())
    })?;
    task.warnings.extend(
        imported
            .warnings
            .iter()
            .map(|w| format!("the reference: {}", crate::text::sanitize(&w.to_string()))),
    );
    let alignment = match align {
        None => Alignment::default(),
        Some(rel) => {
            let path = base.join(rel);
            let text = read_bounded(&path, MAX_FILE_BYTES)?;
            read_alignment(&text, &task.model, &imported.model).map_err(|e| CaseError::Align {
                message: crate::text::sanitize(&e.to_string()).into_owned(),
                path,
            })?
        }
    };
    Ok(CaseReference {
        model: imported.model,
        own_problem: p.is_some(),
        from: match &p {
            Some((_, pf)) => format!("{from} with {pf}"),
            None => from,
        },
        alignment,
    })
}

/// A JSON model read and checked: `None` and the error lines when it has errors.
fn checked_model(path: &Path) -> Result<Model, CaseError> {
    let text = read_bounded(path, MAX_FILE_BYTES)?;
    let (model, diags) = findings_of_text(&text);
    match model {
        Some(m) if !has_errors(&diags) => Ok(m),
        _ => Err(errors_of(&path.display().to_string(), &diags)),
    }
}

fn errors_of(what: &str, diags: &[Diagnostic]) -> CaseError {
    CaseError::Inconsistent {
        what: what.to_string(),
        errors: diags
            .iter()
            .filter(|d| d.severity == Severity::Error)
            .take(5)
            .map(|d| format!("{} {}", d.path, d.message))
            .collect(),
    }
}

/// The domain part as PDDL text and where it came from.
fn part(
    base: &Path,
    rel: Option<&String>,
    under_test: Option<&UnderTest>,
    domain: bool,
) -> Result<(Source, String), CaseError> {
    let what = if domain { "domain" } else { "problem" };
    match rel {
        Some(rel) => {
            let p = base.join(rel);
            let name = p.display().to_string();
            let text = if is_json(&p) {
                let m = checked_model(&p)?;
                if domain {
                    compile_domain(&m)
                } else {
                    compile_problem(&m)
                }
            } else {
                read_bounded(&p, MAX_FILE_BYTES)?
            };
            Ok((Source::new(name.clone(), text), name))
        }
        None => match under_test {
            None => Err(CaseError::NoPart(what)),
            Some(UnderTest::Model(m)) => {
                let text = if domain {
                    compile_domain(m)
                } else {
                    compile_problem(m)
                };
                Ok((
                    Source::new(format!("the model under test ({what})"), text),
                    "the model under test".into(),
                ))
            }
            Some(UnderTest::Pddl {
                domain: d,
                problem: p,
            }) => {
                let s = if domain { d } else { p };
                Ok((s.clone(), s.name.clone()))
            }
        },
    }
}

fn case_task(
    base: &Path,
    domain: Option<&String>,
    problem: Option<&String>,
    under_test: Option<&UnderTest>,
) -> Result<CaseTask, CaseError> {
    if let (None, None, Some(UnderTest::Model(m))) = (domain, problem, under_test) {
        return Ok(CaseTask {
            model: (**m).clone(),
            domain_from: "the model under test".into(),
            problem_from: "the model under test".into(),
            warnings: Vec::new(),
        });
    }
    let (d, domain_from) = part(base, domain, under_test, true)?;
    let (p, problem_from) = part(base, problem, under_test, false)?;
    let imported = import(&d, Some(&p))
        .map_err(|e| CaseError::Import(crate::text::sanitize(&e.to_string()).into_owned()))?;
    let model = imported.model;
    let diags = crate::check::findings(&model);
    if has_errors(&diags) {
        return Err(errors_of(
            &format!("the task of {domain_from} and {problem_from}"),
            &diags,
        ));
    }
    Ok(CaseTask {
        model,
        domain_from,
        problem_from,
        warnings: imported
            .warnings
            .iter()
            .map(|w| crate::text::sanitize(&w.to_string()).into_owned())
            .collect(),
    })
}
