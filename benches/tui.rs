//! Benchmark: TUI frames and key handling while the LLM streams (all in a 160x48 `TestBackend`).
//! Targets: a frame with 1,000 diagnostics and a 5,000-line model under 10 ms; a key press plus one
//! frame, handled after 1,000 queued stream deltas, well under 50 ms.
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/tui_support/mod.rs"]
mod tui_support;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use pddl_forge::pipeline::{Event, Progress, Step};
use pddl_forge::tui::app::{App, Pane};
use pddl_forge::tui::msg::Msg;
use ratatui::backend::TestBackend;
use ratatui::Terminal;
use std::hint::black_box;
use tui_support::*;

/// A model whose canonical JSON has about `lines` lines and whose every action carries errors
/// (an untyped parameter, two undefined predicates), so the checker finds plenty of diagnostics.
fn big_model(lines: usize) -> String {
    let types = 20;
    let preds = 60;
    let mut predicates: Vec<String> = (0..preds)
        .map(|j| format!("\"p{j}(a: T{}, b: T{})\"", j % types, (j + 1) % types))
        .collect();
    predicates.push("\"done(a: T0)\"".into());
    // Each action is about 14.4 lines of canonical JSON.
    let n = lines * 10 / 144;
    let actions: Vec<String> = (0..n)
        .map(|i| {
            let j = (i * 7) % preds;
            let (ta, tb) = (j % types, (j + 1) % types);
            format!(
                r#"{{"signature": "act{i}(a: T{ta}, b: T{tb}, c)",
  "description": "Generated action {i}.",
  "preconditions": ["p{j}(a, b)", "missing{i}(a)", "not p{}(a, b)"],
  "effects": ["p{}(a, b)", "not p{j}(a, b)", "undefined{i}(c)"]}}"#,
                (j + preds / 2) % preds,
                (j + 1) % preds
            )
        })
        .collect();
    let objects: Vec<String> = (0..types).map(|k| format!("\"o{k}: T{k}\"")).collect();
    format!(
        r#"{{"domain": "big",
 "types": [{}],
 "constants": [],
 "predicates": [{}],
 "actions": [{}],
 "problem": {{"name": "big-1", "objects": [{}], "init": ["p0(o0, o1)"], "goal": ["done(o0)"]}}}}"#,
        (0..types)
            .map(|k| format!("\"T{k}\""))
            .collect::<Vec<_>>()
            .join(", "),
        predicates.join(", "),
        actions.join(",\n"),
        objects.join(", ")
    )
}

/// The big model opened, trimmed to exactly 1,000 diagnostics, the middle one selected.
fn big_app() -> App {
    let mut a = app();
    open(&mut a, &big_model(5_000));
    let cur = a.run.current.as_mut().expect("opened");
    assert!(
        cur.diagnostics.len() >= 1_000,
        "{} diagnostics",
        cur.diagnostics.len()
    );
    cur.diagnostics.truncate(1_000);
    let lines = cur.json.lines().count();
    eprintln!(
        "big model: {lines} lines, {} actions, 1000 of its diagnostics kept",
        cur.model.actions.len()
    );
    assert!((4_500..=5_500).contains(&lines), "{lines} lines");
    a.update(Msg::Resized(160, 48));
    a.focus = Pane::Diagnostics;
    a.diag_sel = 500;
    a.scroll[Pane::Model.index()] = 2_500;
    a
}

fn frames(c: &mut Criterion) {
    let mut g = c.benchmark_group("tui_frame_160x48");
    g.sample_size(50);
    let mut app = big_app();
    let mut term = Terminal::new(TestBackend::new(160, 48)).unwrap();
    g.bench_function("1000_diagnostics_5000_line_model_diag_focused", |b| {
        b.iter(|| {
            term.draw(|f| pddl_forge::tui::view::render(black_box(&app), f))
                .unwrap();
        })
    });
    app.focus = Pane::Model;
    g.bench_function("1000_diagnostics_5000_line_model_model_focused", |b| {
        b.iter(|| {
            term.draw(|f| pddl_forge::tui::view::render(black_box(&app), f))
                .unwrap();
        })
    });
    g.finish();
}

/// An app mid-run: step 2's prompt went out, its reply is streaming; `already` bytes streamed.
fn streaming_app(already: usize) -> App {
    let mut a = app();
    a.update(code(crossterm::event::KeyCode::Enter));
    let ev = gripper_events();
    let i = nth(ev, 0, |e| {
        matches!(
            e,
            Event::PromptSent {
                step: Step::Model,
                ..
            }
        )
    });
    feed(&mut a, &ev[..=i]);
    a.update(Msg::Resized(160, 48));
    let line = "    \"at_robot(room: ROOM)\",\n";
    let mut text = String::with_capacity(already + line.len());
    while text.len() < already {
        text.push_str(line);
    }
    a.update(Msg::Engine(Progress::Delta {
        step: Step::Model,
        text,
    }));
    a
}

/// 1,000 queued deltas, each applied with `update` as the runtime does, then a key, then a frame.
fn key_while_streaming(c: &mut Criterion) {
    let mut g = c.benchmark_group("tui_key_while_streaming");
    g.sample_size(30);
    let deltas: Vec<String> = (0..1_000)
        .map(|i| format!("      \"p{}(a, b)\",\n", i % 97))
        .collect();
    for (name, already) in [
        ("fresh_stream", 0usize),
        ("after_900kb_streamed", 900 * 1024),
    ] {
        let probe = render(&streaming_app(already), 160, 48);
        assert!(probe.contains("LLM writing"), "not streaming:\n{probe}");
        g.bench_function(format!("1000_deltas_then_key_and_frame_{name}"), |b| {
            let mut term = Terminal::new(TestBackend::new(160, 48)).unwrap();
            b.iter_batched(
                || {
                    let msgs: Vec<Msg> = deltas
                        .iter()
                        .map(|t| {
                            Msg::Engine(Progress::Delta {
                                step: Step::Model,
                                text: t.clone(),
                            })
                        })
                        .collect();
                    (streaming_app(already), msgs)
                },
                |(mut app, msgs)| {
                    for m in msgs {
                        black_box(app.update(m));
                    }
                    black_box(app.update(key('j')));
                    term.draw(|f| pddl_forge::tui::view::render(&app, f))
                        .unwrap();
                    app
                },
                BatchSize::LargeInput,
            )
        });
        // The key and the frame alone, with the same stream already applied.
        g.bench_function(format!("key_and_frame_only_{name}"), |b| {
            let mut term = Terminal::new(TestBackend::new(160, 48)).unwrap();
            let mut app = streaming_app(already);
            for t in &deltas {
                app.update(Msg::Engine(Progress::Delta {
                    step: Step::Model,
                    text: t.clone(),
                }));
            }
            b.iter(|| {
                black_box(app.update(key('j')));
                term.draw(|f| pddl_forge::tui::view::render(&app, f))
                    .unwrap();
            })
        });
    }
    g.finish();
}

criterion_group!(benches, frames, key_while_streaming);
criterion_main!(benches);
