//! The alignment editor (`g` in the behaviour stage), driven by keys: a comparison that cannot be
//! made names the key; the editor opens with the reference a worker read, the names left unaligned
//! first; a counterpart is picked from a list filtered as typed; an alignment file loads into it
//! (its error names the file); `Ctrl-S` sends the alignment and the model's fingerprint to the
//! engine, and closes with its answer. Snapshots at 80x24.

use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::behaviour_check::{compare_reference, read_alignment_sources};
use pddl_forge::pipeline::{Actor, Command, Event, Progress};
use pddl_forge::tui::app::{App, Overlay};
use pddl_forge::tui::msg::{Effect, Msg};
use std::path::PathBuf;
use std::time::Duration;

const LAMP: &str = include_str!("../fixtures/models/lamp.json");

fn lamp_reference() -> (PathBuf, PathBuf) {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/pddl/lamp");
    (d.join("domain.pddl"), d.join("problem.pddl"))
}

/// The lamp model opened with the lamp reference chosen, and its step 4 with the comparison (which
/// cannot be made: two predicates of each side could be either of the other's), the stage shown.
fn lamp_app() -> App {
    let (rd, rp) = lamp_reference();
    let model = pddl_forge::model::read_model(LAMP).model.unwrap();
    let limits = pddl_forge::plan::Limits::with_timeout(Duration::from_secs(30));
    let mut summary = step4_of(LAMP);
    let mut r = compare_reference(&model, &rd, Some(&rp), &limits);
    assert_eq!(r.verdict, pddl_forge::behaviour::Verdict::CannotCompare);
    r.domain = "/work/ref/lamp-domain.pddl".into();
    r.problem = Some("/work/ref/lamp-problem.pddl".into());
    summary.reference = Some(Box::new(r));
    let mut a = app();
    open(&mut a, LAMP);
    feed(
        &mut a,
        &[
            Event::ReferenceChosen {
                reference: vec![rd.display().to_string(), rp.display().to_string()],
                by: Actor::Human,
            },
            Event::Planned { job: None, summary },
        ],
    );
    a.update(key('5'));
    a
}

/// `g`, answered as the runtime's worker answers it.
fn open_editor(a: &mut App) {
    let fx = a.update(key('g'));
    let [Effect::ReadAlignmentSources {
        id,
        model,
        domain,
        problem,
        file,
    }] = &fx[..]
    else {
        panic!("g asks for the reference: {fx:?}")
    };
    assert_eq!((domain.clone(), problem.clone()), {
        let (d, p) = lamp_reference();
        (d, Some(p))
    });
    assert_eq!(*file, None, "no --align file to start from");
    let read = read_alignment_sources(model, domain, problem.as_deref(), None).map(Box::new);
    a.update(Msg::AlignmentSourcesRead { id: *id, read });
}

fn editor(a: &App) -> &pddl_forge::tui::app::AlignEditor {
    match &a.overlay {
        Some(Overlay::Align(ed)) => ed,
        o => panic!("the alignment editor is open: {o:?}"),
    }
}

#[test]
fn a_cannot_compare_names_g_and_the_editor_aligns_what_is_unaligned() {
    let mut a = lamp_app();
    let stage = render(&a, 80, 24);
    assert!(stage.contains("with g (or"), "{stage}");
    assert!(stage.contains("g opens the alignment editor"), "{stage}");
    insta::assert_snapshot!("alignment_stage_80x24", stage);

    open_editor(&mut a);
    let ed = editor(&a);
    assert_eq!(ed.sheet.unaligned(), 4);
    let screen = render(&a, 80, 24);
    assert!(
        screen.contains("4 left unaligned (!), listed first"),
        "{screen}"
    );
    assert!(screen.contains("▶! predicate red → ?"), "{screen}");
    assert!(
        screen.contains("it could be the reference's crimson or large"),
        "{screen}"
    );
    insta::assert_snapshot!("alignment_editor_80x24", screen);

    // Enter: the reference's predicates to pick from, filtered as typed.
    a.update(code(KeyCode::Enter));
    assert!(render(&a, 80, 24).contains("(no counterpart)"));
    type_text(&mut a, "CRIM");
    let picking = render(&a, 80, 24);
    assert!(picking.contains("counterpart of red: CRIM▏"), "{picking}");
    assert!(
        picking.contains("▶ crimson") && !picking.contains("large\n"),
        "{picking}"
    );
    insta::assert_snapshot!("alignment_picking_80x24", picking);
    a.update(code(KeyCode::Enter));
    // Given; with it, the proposal pairs the two names left on each side.
    let ed = editor(&a);
    assert_eq!(ed.given.predicates["red"].as_deref(), Some("crimson"));
    assert_eq!(ed.sheet.unaligned(), 0, "{:?}", ed.sheet.rows);
    let big = ed.sheet.rows.iter().find(|r| r.name == "big").unwrap();
    assert_eq!(big.counterpart, Some(Some("large".into())));
    assert!(!big.given);
    let done = render(&a, 80, 24);
    assert!(
        done.contains("every name the comparison needs is aligned"),
        "{done}"
    );
    assert!(done.contains("predicate red → crimson (given)"), "{done}");

    // Ctrl-S: the whole alignment and the model's fingerprint to the engine; the answer closes it.
    let fp = a.current().unwrap().fingerprint.clone();
    let fx = a.update(ctrl('s'));
    let [Effect::Command(Command::ChooseAlignment {
        fingerprint,
        alignment: Some(given),
    })] = &fx[..]
    else {
        panic!("Ctrl-S confirms: {fx:?}")
    };
    assert_eq!(*fingerprint, fp);
    assert_eq!(given.predicates.len(), 1);
    assert_eq!(given.predicates["red"].as_deref(), Some("crimson"));
    assert!(editor(&a).checking);
    a.update(Msg::Engine(Progress::BehaviourChosen(Ok(
        "the alignment you gave (1 name) is used; the behaviour checks run again".into(),
    ))));
    assert!(a.overlay.is_none());
    assert!(a.notice_text().unwrap().contains("the alignment you gave"));

    // Journaled (as the engine reports it, and as a resume folds it): g starts from it.
    feed(
        &mut a,
        &[Event::AlignmentChosen {
            fingerprint: fp,
            alignment: Some((**given).clone()),
            by: Actor::Human,
        }],
    );
    assert!(a.run.given_alignment.is_some());
    open_editor(&mut a);
    let again = render(&a, 80, 24);
    assert!(again.contains("predicate red → crimson (given)"), "{again}");
}

#[test]
fn the_editor_loads_a_file_forgets_an_entry_and_esc_changes_nothing() {
    let mut a = lamp_app();
    open_editor(&mut a);
    let t = tempfile::tempdir().unwrap();
    let bad = t.path().join("bad.json");
    std::fs::write(&bad, r#"{"predicates": {"red": "scarlet"}}"#).unwrap();
    let good = t.path().join("good.json");
    std::fs::write(
        &good,
        r#"{"predicates": {"red": "large", "big": "crimson"}}"#,
    )
    .unwrap();
    let load = |a: &mut App, path: &std::path::Path| {
        a.update(key('o'));
        a.update(ctrl('u'));
        let fx = type_text(a, &path.display().to_string());
        assert!(fx.is_empty());
        let fx = a.update(code(KeyCode::Enter));
        let [Effect::ReadAlignmentSources {
            id,
            model,
            domain,
            problem,
            file: Some(file),
        }] = &fx[..]
        else {
            panic!("Enter reads the file: {fx:?}")
        };
        assert_eq!(file, path);
        let read =
            read_alignment_sources(model, domain, problem.as_deref(), Some(file)).map(Box::new);
        a.update(Msg::AlignmentSourcesRead { id: *id, read });
    };
    load(&mut a, &bad);
    let e = editor(&a).error.clone().unwrap();
    assert!(e.starts_with(&bad.display().to_string()), "{e}");
    assert!(
        e.contains("the reference has no predicate named scarlet"),
        "{e}"
    );
    let screen = render(&a, 80, 24);
    assert!(screen.contains("scarlet"), "{screen}");
    a.update(code(KeyCode::Esc)); // leaves the file field, not the editor
    load(&mut a, &good);
    let ed = editor(&a);
    assert_eq!(ed.error, None);
    assert_eq!(ed.sheet.unaligned(), 0, "{:?}", ed.sheet.rows);
    assert_eq!(ed.given.predicates["red"].as_deref(), Some("large"));
    // A file of argument orders alone, loaded over what is given: its orders join it.
    let orders = t.path().join("orders.json");
    std::fs::write(&orders, r#"{"parameters": {"predicates": {"big": [0]}}}"#).unwrap();
    load(&mut a, &orders);
    let ed = editor(&a);
    assert_eq!(ed.error, None);
    assert_eq!(ed.given.parameters.predicates["big"], vec![0]);
    assert_eq!(ed.given.predicates["red"].as_deref(), Some("large"));
    // Del on red: back to the proposal (which pairs it with what big leaves).
    let at = ed.sheet.rows.iter().position(|r| r.name == "red").unwrap();
    for _ in 0..at {
        a.update(code(KeyCode::Down));
    }
    a.update(code(KeyCode::Delete));
    let ed = editor(&a);
    assert!(!ed.given.predicates.contains_key("red"));
    let red = ed.sheet.rows.iter().find(|r| r.name == "red").unwrap();
    assert!(!red.given);
    assert_eq!(red.counterpart, Some(Some("large".into())));
    assert_eq!(
        ed.sheet.rows[ed.sel].name, "red",
        "the selection stays on it"
    );
    // ? shows the help over the editor; closing it comes back to the editor as it was.
    a.update(key('?'));
    assert!(matches!(a.overlay, Some(Overlay::Help { .. })));
    assert!(render(&a, 100, 40).contains("Alignment editor (g in the behaviour stage)"));
    a.update(code(KeyCode::Esc));
    assert_eq!(editor(&a).sheet.rows[editor(&a).sel].name, "red");
    // Esc: nothing sent.
    assert!(a.update(code(KeyCode::Esc)).is_empty());
    assert!(a.overlay.is_none());
    assert!(a.notice_text().unwrap().contains("nothing confirmed"));
}

#[test]
fn g_needs_a_reference() {
    let mut a = app();
    open(&mut a, LAMP);
    a.update(key('5'));
    assert!(a.update(key('g')).is_empty());
    assert!(a
        .notice_text()
        .unwrap()
        .contains("the run has no reference to align with: d chooses one"));
}
