//! Where the session stands, as one value: no engine, an engine being started, or an engine that
//! serves the session (working, waiting for a review, or idle; perhaps stopping to be resumed). The
//! screens and the keys ask it; only the session's messages (`run.rs`) and the decisions change it.

/// The session's phase. Each variant holds what is true only in it, so "an engine that is stopping
/// to resume" without an engine, or "busy and waiting for a review" at once, cannot be written.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Session {
    /// No engine, and none being started: before the first start, after a start that failed, or
    /// after the engine ended.
    #[default]
    Closed,
    /// The shell was asked to start an engine (a run, an opened model, a resume) and has not said it
    /// did. `busy`: a run begins at once, so the clock and the spinner run meanwhile.
    Starting { busy: bool },
    /// An engine serves the session and takes commands.
    Open {
        activity: Activity,
        /// `r` stopped the engine to resume its session: the resume starts when the engine ended.
        resume_when_ended: bool,
    },
}

/// What an open engine is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Activity {
    /// Busy: an LLM call, a repair, ... (neither idle nor waiting for a review).
    Working,
    /// A proposal waits for the human's decision.
    Review,
    /// Waiting for commands.
    Idle,
}

impl Session {
    /// An engine serves the session (it takes commands).
    pub fn engine_open(self) -> bool {
        matches!(self, Session::Open { .. })
    }

    /// Work goes on: a run is being started, or the engine is busy.
    pub fn running(self) -> bool {
        matches!(
            self,
            Session::Starting { busy: true }
                | Session::Open {
                    activity: Activity::Working,
                    ..
                }
        )
    }

    /// A proposal waits for the human's review.
    pub fn review_waiting(self) -> bool {
        matches!(
            self,
            Session::Open {
                activity: Activity::Review,
                ..
            }
        )
    }

    /// The open engine's activity becomes `a` (nothing changes without an engine).
    pub fn set_activity(&mut self, a: Activity) {
        if let Session::Open { activity, .. } = self {
            *activity = a;
        }
    }

    /// Work begins: a start becomes busy, an open engine works (a review that waits still waits:
    /// its decision ends it, not the engine's going on).
    pub fn work_started(&mut self) {
        match self {
            Session::Starting { busy } => *busy = true,
            Session::Open { activity, .. } if *activity != Activity::Review => {
                *activity = Activity::Working
            }
            _ => {}
        }
    }

    /// The open engine was busy and is not any more (a review that waits still waits).
    pub fn work_done(&mut self) {
        if self.running() {
            *self = match *self {
                Session::Open {
                    resume_when_ended, ..
                } => Session::Open {
                    activity: Activity::Idle,
                    resume_when_ended,
                },
                _ => Session::Starting { busy: false },
            };
        }
    }

    /// A decision was made: a waiting review no longer waits.
    pub fn decided(&mut self) {
        if self.review_waiting() {
            self.set_activity(Activity::Idle);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_review_is_not_busy_and_a_decision_ends_it() {
        let mut s = Session::Open {
            activity: Activity::Review,
            resume_when_ended: false,
        };
        assert!(s.review_waiting() && !s.running() && s.engine_open());
        s.work_done();
        assert!(s.review_waiting(), "idleness does not decide a review");
        s.decided();
        assert_eq!(
            s,
            Session::Open {
                activity: Activity::Idle,
                resume_when_ended: false
            }
        );
    }

    #[test]
    fn without_an_engine_nothing_waits_and_activity_does_not_change() {
        let mut s = Session::Starting { busy: true };
        assert!(s.running() && !s.engine_open() && !s.review_waiting());
        s.set_activity(Activity::Review);
        assert_eq!(s, Session::Starting { busy: true });
        s.work_done();
        assert_eq!(s, Session::Starting { busy: false });
        assert!(!Session::Closed.running());
    }
}
