//! Step 4 that improves its plan (the TUI's default, `run --improve`): each validated plan goes out
//! as progress while the job runs; the journal records the plan step 4 ends with — the cheapest,
//! validated on the model, with which iteration gave it and its cost — bound to the model's
//! fingerprint, and a resumed session shows the same. A human's cancel once a plan exists stops
//! the improvement and keeps the best plan (with its analysis), not a cancelled step 4.

use crate::util;
use pddl_forge::pipeline::{
    Backend, Command, Demo, Engine, EngineOptions, Event, PlanSummary, Planner, Progress, Script,
};
use pddl_forge::plan::{parse_plan, plan_cost, validate, ImprovedPlan, ImprovementEnd, Status};
use std::time::Duration;
use tokio::sync::mpsc;

/// Blocksworld p10: the first plan has 42 steps, the optimum 18 (tests/plan/improve.rs).
fn blocksworld_p10() -> pddl_forge::model::Model {
    use pddl_forge::pddl::{import, Source};
    let read = |rel: &str| Source::new(rel, util::read(&util::bench(rel)));
    import(
        &read("blocksworld/domain.pddl"),
        Some(&read("blocksworld/p10.pddl")),
    )
    .unwrap()
    .model
}

fn demo() -> Backend {
    Backend::Demo(Demo {
        script: Script::shipped("gripper").unwrap(),
        chunk_delay: Duration::ZERO,
    })
}

fn improving() -> EngineOptions {
    EngineOptions {
        improve: true,
        plan_timeout: Duration::from_secs(120),
        ..EngineOptions::default()
    }
}

/// A session opened on blocksworld p10 in `dir`, its engine serving commands: the command sender,
/// the progress receiver, and the engine's task.
fn serve(
    dir: &std::path::Path,
) -> (
    mpsc::UnboundedSender<Command>,
    mpsc::UnboundedReceiver<Progress>,
    tokio::task::JoinHandle<()>,
) {
    let json = pddl_forge::model::to_json_string(&blocksworld_p10());
    let mut e = Engine::start(dir, demo(), improving(), "(opened p10)", None).unwrap();
    e.open_model(&json, "p10").unwrap();
    let (ptx, prx) = mpsc::unbounded_channel();
    let (ctx, crx) = mpsc::unbounded_channel();
    let mut e = e.with_progress(ptx).with_commands(crx);
    let run = tokio::spawn(async move {
        e.run().await.unwrap();
    });
    (ctx, prx, run)
}

/// Progress until step 4 is journaled as ended (120 s at most): the plans reported on the way
/// (with their job) and the summary.
async fn until_planned(
    rx: &mut mpsc::UnboundedReceiver<Progress>,
    mut on_plan: impl FnMut(&ImprovedPlan),
) -> (Vec<(u64, ImprovedPlan)>, Option<u64>, PlanSummary) {
    let deadline = tokio::time::Instant::now() + Duration::from_secs(120);
    let mut plans = Vec::new();
    loop {
        let p = tokio::time::timeout_at(deadline, rx.recv())
            .await
            .expect("step 4 ended in time")
            .expect("the engine runs");
        match p {
            Progress::Step4Plan { job, plan } => {
                on_plan(&plan);
                plans.push((job, plan));
            }
            Progress::Event(e) => {
                if let Event::Planned { job, summary } = *e {
                    return (plans, job, summary);
                }
            }
            _ => {}
        }
    }
}

/// The journaled plan validates on the model and costs what is journaled.
fn check_plan(summary: &PlanSummary) {
    let m = blocksworld_p10();
    let plan = parse_plan(&summary.plan.join("\n")).unwrap();
    assert!(validate(&m, &plan).valid, "the journaled plan validates");
    assert_eq!(Some(plan_cost(&m, &plan).unwrap()), summary.cost);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_journaled_plan_is_the_improved_one_and_a_resume_shows_it() {
    let dir = tempfile::tempdir().unwrap();
    let (ctx, mut prx, run) = serve(dir.path());
    ctx.send(Command::Plan(Planner::Builtin)).unwrap();
    let (plans, job, summary) = until_planned(&mut prx, |_| {}).await;
    assert_eq!(summary.status, Status::Solved, "{}", summary.message);
    let i = summary
        .improvement
        .clone()
        .expect("the improvement is journaled");
    // Progress said each plan as it came, for this job, in order; the journal lists the same.
    assert!(plans.iter().all(|(j, _)| Some(*j) == job));
    let said: Vec<ImprovedPlan> = plans.into_iter().map(|(_, p)| p).collect();
    assert_eq!(said, i.plans);
    assert!(i.plans.len() > 1, "improved: {:?}", i.plans);
    assert_eq!(i.chosen, i.plans.len() - 1);
    let (first, kept) = (&i.plans[0], &i.plans[i.chosen]);
    assert!(kept.cost.value < first.cost.value);
    assert_eq!(first.length, 42);
    assert!(kept.weight.is_some());
    // The plan step 4 ends with is the chosen one: its length and cost, validated on the model.
    assert_eq!(summary.plan.len(), kept.length);
    assert_eq!(summary.cost, Some(kept.cost));
    check_plan(&summary);
    // The analysis is of that plan: every action is used by it (blocksworld needs all four).
    assert!(summary.verdict.is_some(), "{}", summary.verdict_text);
    assert!(
        summary.unused_actions.is_empty(),
        "{:?}",
        summary.unused_actions
    );
    let fingerprint = summary.fingerprint.clone().expect("bound to its model");
    drop(ctx);
    run.await.unwrap();

    // A resumed session trusts the journal (the plan and its cost are checked again) and shows
    // the same result for the same model.
    let e = Engine::resume(dir.path(), demo(), improving()).unwrap();
    let shown = e
        .state()
        .plan_for_current()
        .expect("the result for the current model");
    assert_eq!(shown.fingerprint.as_ref(), Some(&fingerprint));
    assert_eq!(shown.improvement.as_ref(), Some(&i));
    assert_eq!(shown.plan, summary.plan);
    // The run's files say it too: report.json's `plan_improvement` is the journaled record, and
    // report.md names the plan kept against the first and how the improvement ended.
    let files = pddl_forge::pipeline::outputs::files(e.state());
    let file = |name: &str| &files.iter().find(|(n, _)| n == name).unwrap().1;
    let report: serde_json::Value = serde_json::from_str(file("report.json")).unwrap();
    assert_eq!(
        report["plan_improvement"],
        serde_json::to_value(&i).unwrap()
    );
    let line = format!(
        "- improvement: plan {} of {}, from iteration {} (weighted A*, weight {}) at {:.2} s; \
         the first plan had 42 steps, cost {}; {}\n",
        i.chosen + 1,
        i.plans.len(),
        kept.iteration,
        kept.weight.unwrap(),
        kept.seconds,
        first.cost.value,
        i.ended_message
    );
    assert!(file("report.md").contains(&line), "{}", file("report.md"));
    drop(e);

    // A journal whose improvement record names another plan than the one journaled is refused.
    let path = dir.path().join("journal.jsonl");
    let text = std::fs::read_to_string(&path).unwrap();
    let edited: String = text
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            if v["event"] == "planned" {
                v["summary"]["improvement"]["chosen"] = 0.into();
            }
            format!("{v}\n")
        })
        .collect();
    std::fs::write(&path, edited).unwrap();
    let Err(refused) = Engine::resume(dir.path(), demo(), improving()) else {
        panic!("an improvement that is not the plan is trusted");
    };
    assert!(
        refused
            .to_string()
            .contains("the journaled improvement's chosen plan (plan 0) is not the journaled plan"),
        "{refused}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_cancel_once_a_plan_exists_keeps_the_best_plan() {
    let dir = tempfile::tempdir().unwrap();
    let (ctx, mut prx, run) = serve(dir.path());
    ctx.send(Command::Plan(Planner::Builtin)).unwrap();
    // The cancel goes out as soon as the first plan is reported.
    let cancel = ctx.clone();
    let mut sent = false;
    let (plans, _, summary) = until_planned(&mut prx, |_| {
        if !sent {
            cancel.send(Command::CancelStep4).unwrap();
            sent = true;
        }
    })
    .await;
    assert!(sent && !plans.is_empty());
    assert_eq!(summary.status, Status::Solved, "{}", summary.message);
    let i = summary
        .improvement
        .clone()
        .expect("the improvement is journaled");
    assert_eq!(i.chosen, i.plans.len() - 1);
    assert_eq!(summary.plan.len(), i.plans[i.chosen].length);
    check_plan(&summary);
    assert!(
        summary.verdict.is_some(),
        "analysed: {}",
        summary.verdict_text
    );
    // Stopped by the cancel, unless the improvement had ended before it arrived.
    match i.ended {
        ImprovementEnd::Cancelled => assert!(
            i.ended_message.starts_with("stopped by you"),
            "{}",
            i.ended_message
        ),
        ImprovementEnd::ProvedOptimal => {}
        other => panic!("{other:?}: {}", i.ended_message),
    }
    // The journal holds one step 4, ended with the plan (no cancelled line).
    let planned: Vec<PlanSummary> = util::journal_events(dir.path())
        .into_iter()
        .filter_map(|e| match e {
            Event::Planned { summary, .. } => Some(summary),
            _ => None,
        })
        .collect();
    assert_eq!(planned.len(), 1);
    assert_eq!(planned[0].status, Status::Solved);
    drop((cancel, ctx));
    run.await.unwrap();
}
