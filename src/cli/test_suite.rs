//! `pddl-forge test`: run a behaviour test suite on a model and say, per case, pass, fail or
//! unknown with its evidence.

use super::schema::TestJson;
use super::{input, Format, EXIT_OK, EXIT_PROBLEMS, EXIT_UNUSABLE};
use pddl_forge::behaviour::{read_suite, run_cases, CaseStatus, UnderTest};
use pddl_forge::pddl::Source;
use std::path::{Path, PathBuf};

/// The model under test from `MODEL.json` or `DOMAIN.pddl PROBLEM.pddl` (none: every case names
/// its own domain and problem).
fn under_test(files: &[PathBuf]) -> anyhow::Result<Result<Option<UnderTest>, String>> {
    Ok(match files {
        [] => Ok(None),
        [d, p]
            if !d
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("json")) =>
        {
            Ok(Some(UnderTest::Pddl {
                domain: Source::new(d.display().to_string(), input::read_text(d)?),
                problem: Source::new(p.display().to_string(), input::read_text(p)?),
            }))
        }
        _ => match super::task_input::load_reported(files)? {
            Ok(task) => Ok(Some(UnderTest::Model(Box::new(task.model)))),
            Err(u) => Err(u.0),
        },
    })
}

pub fn run(suite: &Path, model: &[PathBuf], timeout: f64, format: Format) -> anyhow::Result<u8> {
    let unusable = |why: &str| -> anyhow::Result<u8> {
        err!("{why}");
        if format == Format::Json {
            super::print_json(&TestJson::error(suite, why))?;
        }
        Ok(EXIT_UNUSABLE)
    };
    let under = match under_test(model)? {
        Ok(u) => u,
        Err(why) => {
            // load_reported has printed it already
            if format == Format::Json {
                super::print_json(&TestJson::error(suite, &why))?;
            }
            return Ok(EXIT_UNUSABLE);
        }
    };
    let suite_read = match read_suite(suite, under.as_ref()) {
        Ok(s) => s,
        Err(e) => return unusable(&e.to_string()),
    };
    for case in &suite_read.cases {
        for w in &case.task.warnings {
            err!(
                "{}: case {} ({}): {w}",
                suite.display(),
                case.number,
                case.label
            );
        }
    }
    // One budget for the whole suite: each case gets what the cases before it left.
    let limits = super::plan::limits(timeout);
    let results = run_cases(&suite_read.cases, &limits, |_, r| {
        if format == Format::Human {
            out!(
                "{} {} (expect {}): {}",
                r.status.word(),
                r.label,
                r.expect,
                r.evidence.summary
            );
            if let Some(plan) = &r.evidence.plan {
                for step in plan {
                    out!("    {step}");
                }
            }
        }
    });
    let doc = TestJson::new(suite, results);
    match format {
        Format::Json => super::print_json(&doc)?,
        Format::Human => out!(
            "{} case(s): {} passed, {} failed, {} unknown",
            doc.cases.len(),
            doc.passed,
            doc.failed,
            doc.unknown
        ),
    }
    Ok(if doc.cases.iter().all(|c| c.status == CaseStatus::Pass) {
        EXIT_OK
    } else {
        EXIT_PROBLEMS
    })
}
