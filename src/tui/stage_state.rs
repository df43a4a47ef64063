//! What the behaviour stage steps through: the selected entry (a case or a witness), the state
//! shown, and the states once a worker computed them off the UI thread (`Effect::TraceStage`,
//! answered as `Msg::StageTraced`). Types only: the app changes them, the rows read them.

use crate::behaviour::stepping::SideBySide;
use crate::digest::Fingerprint;

/// An entry of the stage one can select: a case of the suite, a witness of the comparison with
/// the reference, or a witness of what the correction changed (against the previous model).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Entry {
    Case(usize),
    Witness(usize),
    Change(usize),
}

/// The states of the entry being stepped through.
#[derive(Clone, Debug, PartialEq)]
pub enum StageTrace {
    /// Asked for with this request id: the answer is `Msg::StageTraced`.
    Asked(u64),
    Ready(Box<SideBySide>),
    /// Why they cannot be shown.
    Failed(String),
}

/// Stepping through an entry's plan: which entry of which model's result, the state shown (0: the
/// initial state; `i`: after step `i`) and the states.
#[derive(Clone, Debug, PartialEq)]
pub struct Stepping {
    pub entry: Entry,
    pub fingerprint: Option<Fingerprint>,
    pub step: usize,
    pub states: StageTrace,
}
