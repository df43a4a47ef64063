//! Several items per feedback round: `Space` marks the chosen failing case or witness (`✓` beside
//! the selection marker), refuses a pass and a mark beyond what one round carries, unmarks on a
//! second press; `f` sends every marked item in the stage's order (none marked: the chosen one),
//! and the marks go with the result they were made on.

use crate::behaviour_stage::stage_app;
use crate::tui_support::*;
use crossterm::event::KeyCode;
use pddl_forge::pipeline::behaviour_feedback::{ChosenItem, MAX_ITEMS};
use pddl_forge::pipeline::{Command, Event};
use pddl_forge::tui::msg::Effect;

fn sent(fx: &[Effect]) -> &[ChosenItem] {
    match fx {
        [Effect::Command(Command::SendFeedback { items, .. })] => items,
        _ => panic!("f sends feedback: {fx:?}"),
    }
}

#[test]
fn space_marks_failing_items_and_f_sends_them_all_as_one_round() {
    let mut a = stage_app();
    a.update(key('5'));
    // The first case passes: it cannot be marked.
    a.update(key(' '));
    assert!(a
        .notice_text()
        .unwrap()
        .contains("passes: only a failing case"));
    assert!(a.stage.marked.is_empty());
    // The witness first, then the failing case: f sends both, in the stage's order.
    a.update(code(KeyCode::Down));
    a.update(code(KeyCode::Down));
    a.update(key(' '));
    assert!(a.notice_text().unwrap().contains("1 marked"));
    a.update(code(KeyCode::Up));
    a.update(key(' '));
    let screen = render(&a, 80, 24);
    assert!(screen.contains("▶✓fail"), "{screen}");
    assert!(screen.contains(" ✓witness 1"), "{screen}");
    insta::assert_snapshot!("behaviour_marked_80x24", screen);
    let fx = a.update(key('f'));
    assert_eq!(
        sent(&fx),
        [
            ChosenItem::Case {
                index: 1,
                label: "a ball nobody carries is not dropped".into()
            },
            ChosenItem::Witness { index: 0 }
        ]
    );
    let said = a.notice_text().unwrap();
    assert!(
        said.contains("sending 2 items (case 'a ball nobody carries is not dropped', witness 1 of the reference)"),
        "{said}"
    );
    assert!(a.stage.marked.is_empty(), "sent: the marks go");
}

#[test]
fn a_second_space_unmarks_and_a_new_result_drops_the_marks() {
    let mut a = stage_app();
    a.update(key('5'));
    a.update(code(KeyCode::Down));
    a.update(key(' '));
    a.update(key(' '));
    assert!(a.stage.marked.is_empty());
    assert!(a.notice_text().unwrap().contains("unmarked; 0 marked"));
    // None marked: f sends the chosen one alone, as before.
    let fx = a.update(key('f'));
    assert_eq!(sent(&fx).len(), 1);
    a.update(key(' '));
    assert_eq!(a.stage.marked.len(), 1);
    let summary = a.run.plan_for_current().unwrap().clone();
    feed(&mut a, &[Event::Planned { job: None, summary }]);
    assert!(
        a.stage.marked.is_empty(),
        "a new result: its entries are not the marked ones"
    );
}

#[test]
fn no_more_marks_than_one_round_carries() {
    let mut a = stage_app();
    a.update(key('5'));
    let entries = pddl_forge::tui::behaviour_rows::entries(a.run.plan_for_current().unwrap());
    // As many failing entries as there are: each marked (the stage has fewer than the bound).
    assert!(entries.len() <= MAX_ITEMS);
    a.stage.marked = vec![entries[1]; MAX_ITEMS];
    a.update(code(KeyCode::Down));
    a.update(code(KeyCode::Down));
    a.update(key(' '));
    let said = a.notice_text().unwrap();
    assert!(
        said.contains(&format!(
            "{MAX_ITEMS} are marked, as many as one feedback round carries"
        )),
        "{said}"
    );
    assert_eq!(a.stage.marked.len(), MAX_ITEMS);
}
