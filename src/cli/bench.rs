//! `pddl-forge bench`: repeats `run` per scenario and prints the paper's Table II (mean ± sd, ranges,
//! rates) and Table I's error-type rates, as Markdown and JSON.

use super::provider_args::{EngineArgs, ProviderArgs};
use super::run::{execute, RunArgs};
use super::EXIT_OK;
use pddl_forge::pipeline::scenario::{names as scenario_names, scenario};
use pddl_forge::pipeline::RunReport;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

fn mean_sd(v: &[f64]) -> (f64, f64) {
    if v.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64;
    (m, var.sqrt())
}

fn ms(v: &[f64]) -> String {
    let (m, s) = mean_sd(v);
    if m.is_nan() {
        "–".into()
    } else {
        format!("{m:.2} ± {s:.2}")
    }
}

fn range(v: &[f64]) -> String {
    if v.is_empty() {
        return "–".into();
    }
    let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    if lo == hi {
        format!("{lo}")
    } else {
        format!("{lo}-{hi}")
    }
}

fn rate(n: usize, of: usize) -> String {
    if of == 0 {
        return "–".into();
    }
    format!("{:.0}% ({n}/{of})", 100.0 * n as f64 / of as f64)
}

/// Table II as Markdown, one column per scenario.
pub fn table2(results: &BTreeMap<String, Vec<RunReport>>) -> String {
    let cols: Vec<&String> = results.keys().collect();
    let mut out = String::new();
    let _ = writeln!(
        out,
        "| Scenario | {} |",
        cols.iter()
            .map(|c| c.as_str())
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let _ = writeln!(out, "|---|{}", "---|".repeat(cols.len()));
    type Row = (&'static str, fn(&[RunReport]) -> String);
    let f = |rs: &[RunReport], g: fn(&RunReport) -> Option<f64>| -> Vec<f64> {
        rs.iter().filter_map(g).collect()
    };
    let rows: Vec<Row> = vec![
        ("Actions count range", |r| {
            range(&r.iter().map(|x| x.action_count as f64).collect::<Vec<_>>())
        }),
        ("Mean duration (step 1) [s]", |r| {
            ms(&r.iter().map(|x| x.step1_seconds).collect::<Vec<_>>())
        }),
        ("Mean duration (step 2) [s]", |r| {
            ms(&r.iter().map(|x| x.step2_seconds).collect::<Vec<_>>())
        }),
        ("Mean full duration (step 3) [s]", |r| {
            ms(&r.iter().map(|x| x.step3_seconds).collect::<Vec<_>>())
        }),
        ("Mean duration of correction iteration (step 3) [s]", |r| {
            ms(&r
                .iter()
                .filter_map(|x| x.step3_mean_iteration_seconds)
                .collect::<Vec<_>>())
        }),
        ("Mean duration (step 4) [s]", |r| {
            ms(&r.iter().map(|x| x.step4_seconds).collect::<Vec<_>>())
        }),
        ("Initial error count (step 2)", |r| {
            ms(&r
                .iter()
                .filter_map(|x| x.initial_error_count.map(|v| v as f64))
                .collect::<Vec<_>>())
        }),
        ("Initial error count range (step 2)", |r| {
            range(
                &r.iter()
                    .filter_map(|x| x.initial_error_count.map(|v| v as f64))
                    .collect::<Vec<_>>(),
            )
        }),
        ("Correction iterations count (step 3)", |r| {
            ms(&r
                .iter()
                .map(|x| x.correction_iterations as f64)
                .collect::<Vec<_>>())
        }),
        ("Correction iterations count range (step 3)", |r| {
            range(
                &r.iter()
                    .map(|x| x.correction_iterations as f64)
                    .collect::<Vec<_>>(),
            )
        }),
        ("Rate of non completed generations (step 3)", |r| {
            rate(r.iter().filter(|x| !x.completed).count(), r.len())
        }),
        ("Rate of non-reachable goals (step 4)", |r| {
            rate(
                r.iter().filter(|x| x.goal_reachable == Some(false)).count(),
                r.len(),
            )
        }),
        (
            "Rate of goals without a verdict (step 4 stopped or not run)",
            |r| {
                rate(
                    r.iter().filter(|x| x.goal_reachable.is_none()).count(),
                    r.len(),
                )
            },
        ),
        ("Rate of actions involved in a plan (step 4)", |r| {
            let v: Vec<f64> = r.iter().filter_map(|x| x.involved_actions_rate).collect();
            let (m, _) = mean_sd(&v);
            if m.is_nan() {
                "–".into()
            } else {
                format!("{:.0}%", m * 100.0)
            }
        }),
    ];
    let _ = f;
    for (name, cell) in rows {
        let cells: Vec<String> = cols.iter().map(|c| cell(&results[*c])).collect();
        let _ = writeln!(out, "| {name} | {} |", cells.join(" | "));
    }
    out
}

/// Table I's "Rate" column: the share of each error type among all initial errors of all runs.
pub fn table1(results: &BTreeMap<String, Vec<RunReport>>) -> String {
    let mut by_kind: BTreeMap<String, usize> = BTreeMap::new();
    for r in results.values().flatten() {
        for (k, n) in &r.initial_errors_by_kind {
            *by_kind.entry(k.clone()).or_default() += n;
        }
    }
    let total: usize = by_kind.values().sum();
    let mut rows: Vec<(String, usize)> = by_kind.into_iter().collect();
    rows.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut out = String::from("| Error Type | Count | Rate |\n|---|---|---|\n");
    for (k, n) in rows {
        let _ = writeln!(
            out,
            "| {k} | {n} | {:.2}% |",
            100.0 * n as f64 / total.max(1) as f64
        );
    }
    out
}

/// The scenario names of `--scenarios`, each known and named once, or why not: everything is checked
/// before the first LLM call.
pub fn scenario_list(list: &str) -> anyhow::Result<Vec<String>> {
    let mut names: Vec<String> = Vec::new();
    for part in list.split(',').map(str::trim) {
        if part.is_empty() {
            anyhow::bail!(
                "--scenarios '{list}': an empty name; give comma-separated names from: {}",
                scenario_names().join(", ")
            );
        }
        let Some(s) = scenario(part) else {
            anyhow::bail!(
                "--scenarios: unknown scenario '{part}' (known: {})",
                scenario_names().join(", ")
            );
        };
        if names.iter().any(|n| n == s.name) {
            anyhow::bail!("--scenarios: '{}' is named twice", s.name);
        }
        names.push(s.name.to_string());
    }
    Ok(names)
}

pub async fn run(
    scenarios: &str,
    runs: usize,
    out: &Path,
    provider: &ProviderArgs,
    engine: &EngineArgs,
) -> anyhow::Result<u8> {
    // Everything that can be refused is refused before the first run.
    anyhow::ensure!(runs >= 1, "--runs {runs}: at least one run per scenario");
    let names = scenario_list(scenarios)?;
    engine.options()?;
    for name in &names {
        super::provider_args::backend(provider, Some(name))?;
        for k in 1..=runs {
            let dir = out.join(name).join(format!("run-{k}"));
            if dir.exists() {
                anyhow::bail!("{} exists; choose an empty --out directory", dir.display());
            }
        }
    }
    let mut results: BTreeMap<String, Vec<RunReport>> = BTreeMap::new();
    let mut demo = false;
    for name in &names {
        for k in 1..=runs {
            let dir = out.join(name).join(format!("run-{k}"));
            err!("{name} run {k}/{runs} ...");
            let (code, report) = execute(RunArgs {
                scenario: Some(name),
                goal: None,
                out: Some(&dir),
                resume: None,
                provider,
                engine,
                improve: false,
                quiet: true,
            })
            .await?;
            match report {
                Some(r) => {
                    demo |= r.scripted_replay;
                    results.entry(name.to_string()).or_default().push(r);
                }
                None => return Ok(code),
            }
        }
    }
    let mut md = String::new();
    if demo {
        md.push_str("_Scripted replay by the offline demo provider: these figures show the pipeline, not a model._\n\n");
    }
    let first = results.values().flatten().next();
    if let Some(r) = first {
        let none = "none called";
        let _ = writeln!(
            md,
            "Provider: {} — model: {}\n",
            r.provider.as_deref().unwrap_or(none),
            r.model.as_deref().unwrap_or(none)
        );
    }
    md.push_str("### Table II\n\n");
    md.push_str(&table2(&results));
    md.push_str("\n### Table I error-type rates (initial errors of all runs)\n\n");
    md.push_str(&table1(&results));
    super::write_stdout(&pddl_forge::text::sanitize(&md));
    pddl_forge::atomic::write_atomic(&out.join("table2.md"), md.as_bytes())?;
    let json = serde_json::to_string_pretty(&results)?;
    pddl_forge::atomic::write_atomic(&out.join("bench.json"), json.as_bytes())?;
    err!(
        "wrote {} and {}",
        out.join("table2.md").display(),
        out.join("bench.json").display()
    );
    Ok(EXIT_OK)
}

#[cfg(test)]
mod tests {
    use super::scenario_list;

    #[test]
    fn the_scenario_list_is_checked_as_a_whole() {
        assert_eq!(
            scenario_list(" gripper, logistics ").unwrap(),
            ["gripper", "logistics"]
        );
        for bad in [
            "",
            ",",
            "gripper,",
            "gripper,nope",
            "nope",
            "gripper,gripper",
        ] {
            let e = scenario_list(bad).expect_err(bad).to_string();
            assert!(e.starts_with("--scenarios"), "{bad}: {e}");
        }
        let e = scenario_list("gripper,nope").unwrap_err().to_string();
        assert!(e.contains("'nope'") && e.contains("tyreworld"), "{e}");
    }
}
