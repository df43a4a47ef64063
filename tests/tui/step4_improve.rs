//! Step 4 improving its plan in the TUI: the pane follows each validated plan as it comes (which
//! iteration, its length and cost, how long step 4 has run), `Esc` once a plan exists stops the
//! improvement and keeps the best plan, and the result names the iteration that gave it.

use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::{EngineOptions, Event, PlanSummary, Progress};
use pddl_forge::plan::Status;
use pddl_forge::tui::app::App;
use pddl_forge::tui::msg::Msg;
use std::time::Duration;

/// Blocksworld p10 (from shared/benchmarks) as model JSON: its first plan has 42 steps, the
/// optimum 18.
pub fn blocksworld_p10() -> String {
    use pddl_forge::pddl::{import, Source};
    let read = |rel: &str| Source::new(rel, crate::util::read(&crate::util::bench(rel)));
    let m = import(
        &read("blocksworld/domain.pddl"),
        Some(&read("blocksworld/p10.pddl")),
    )
    .unwrap()
    .model;
    pddl_forge::model::to_json_string(&m)
}

/// Step 4 on blocksworld p10 improving its plan (the built-in planner, 120 s), every time zeroed;
/// computed once per test binary.
pub fn improved_p10() -> &'static PlanSummary {
    static S: std::sync::OnceLock<PlanSummary> = std::sync::OnceLock::new();
    S.get_or_init(|| {
        let model = pddl_forge::model::read_model(&blocksworld_p10())
            .model
            .expect("model");
        let dir = tempfile::tempdir().unwrap();
        let mut on_plan = |_: &pddl_forge::plan::ImprovedPlan| {};
        let improving = pddl_forge::plan::Improving {
            stop: Default::default(),
            on_plan: &mut on_plan,
        };
        let mut s = pddl_forge::pipeline::engine::summarize_improving(
            &model,
            &pddl_forge::pipeline::Planner::Builtin,
            &pddl_forge::plan::Limits::with_timeout(Duration::from_secs(120)),
            dir.path(),
            Some(improving),
        );
        s.seconds = 0.0;
        if let Some(i) = &mut s.improvement {
            for p in &mut i.plans {
                p.seconds = 0.0;
            }
        }
        s
    })
}

/// Blocksworld p10 opened, step 4 reported started (job 1) and the improvement's plans reported
/// as progress (those of a real run, times zeroed); the step-4 pane focused.
pub fn improving_app() -> App {
    let mut a = app();
    open(&mut a, &blocksworld_p10());
    let fingerprint = a.current().unwrap().fingerprint.clone();
    let started = Event::Step4Started {
        job: 1,
        planner: pddl_forge::planner_kind::PlannerKind::Builtin,
        timeout_seconds: 30.0,
        memory_bytes: None,
        fingerprint,
    };
    a.update(Msg::Engine(Progress::Event(Box::new(started))));
    let i = improved_p10().improvement.as_ref().expect("improved");
    for plan in &i.plans {
        a.update(Msg::Engine(Progress::Step4Plan {
            job: 1,
            plan: plan.clone(),
        }));
    }
    a.update(key('4'));
    a
}

/// The same once step 4 ended with the improved plan.
pub fn improved_app() -> App {
    let mut a = improving_app();
    let mut summary = improved_p10().clone();
    summary.fingerprint = Some(a.current().unwrap().fingerprint.clone());
    summary.model_at = Some(0);
    a.update(Msg::Engine(Progress::Event(Box::new(Event::Planned {
        job: Some(1),
        summary,
    }))));
    a
}

#[test]
fn the_pane_shows_each_plan_as_it_improves_then_the_plan_kept() {
    let i = improved_p10().improvement.as_ref().unwrap();
    assert!(i.plans.len() > 1, "{:?}", i.plans);
    let last = i.plans.last().unwrap();
    let text = render(&improving_app(), 160, 48);
    assert!(
        text.contains("improving with built-in for 00:00 (limit 30 s)"),
        "{text}"
    );
    let best = format!(
        "best so far: plan {} (weight {}), {} steps",
        last.iteration,
        last.weight.unwrap(),
        last.length
    );
    assert!(text.contains(&best), "{text}");
    assert!(text.contains("plan 0 (first): 42 steps, cost 42"), "{text}");
    assert!(
        text.contains("Esc stops improving and keeps this plan"),
        "{text}"
    );

    let a = improved_app();
    assert!(!render(&a, 160, 48).contains("best so far"));
    // The pane's rows unwrapped.
    let rows = pddl_forge::tui::step4_rows::rows(&a.step4_pane(), 1000).rows;
    let text: Vec<String> = rows.iter().map(|r| r.text()).collect();
    let text = text.join("\n");
    let kept = format!(
        "improved: plan {} of {} (weight {}) is kept, from 42 steps and cost 42 at first to cost {}",
        i.chosen,
        i.plans.len(),
        last.weight.unwrap(),
        last.cost.value
    );
    assert!(text.contains(&kept), "{text}");
    assert!(
        text.contains(&format!("plan ({} steps", last.length)),
        "{text}"
    );
}

/// A plan reported by a job that no longer runs (cancelled, replaced) is not shown.
#[test]
fn a_stale_jobs_plan_is_dropped() {
    let mut a = improving_app();
    let n = a.step4_plans.len();
    let plan = a.step4_plans[0].clone();
    a.update(Msg::Engine(Progress::Step4Plan { job: 7, plan }));
    assert_eq!(a.step4_plans.len(), n);
}

/// With the real engine: `p`, the first plans shown as they come, `Esc` keeps the best one and
/// step 4 ends with it and its analysis (not cancelled).
#[test]
fn esc_while_improving_keeps_the_best_plan() {
    let mut live = Live::open_with(
        &blocksworld_p10(),
        EngineOptions {
            improve: true,
            plan_timeout: Duration::from_secs(120),
            ..EngineOptions::default()
        },
    );
    live.send(key('p'));
    live.until(|p| matches!(p, Progress::Step4Plan { .. }));
    assert!(!live.app.step4_plans.is_empty());
    let text = render(&live.app, 100, 30);
    assert!(text.contains("best so far: plan 0 (first)"), "{text}");
    live.send(code(KeyCode::Esc));
    assert_eq!(
        live.app.notice_text(),
        Some("improvement stopped: the best plan so far is kept and analysed")
    );
    live.planned();
    let s = live.app.step4_summary().expect("step 4 ended with a plan");
    assert_eq!(s.status, Status::Solved, "{}", s.message);
    let i = s.improvement.as_ref().expect("the improvement is kept");
    assert_eq!(s.plan.len(), i.plans[i.chosen].length);
    assert!(s.verdict.is_some(), "analysed: {}", s.verdict_text);
    assert!(
        live.app.step4_plans.is_empty(),
        "progress ends with the job"
    );
    let text = render(&live.app, 100, 30);
    assert!(text.contains("improved: "), "{text}");
    live.quit();
}
