//! Messages to the user: the one on the message line (info, warning or error) and a short history
//! of them (`M` shows it). Every refusal, result and failure goes through `info`, `warn` or `error`,
//! so nothing is said only in the status line, where it could fall off the edge.

use super::App;
use crate::diagnostic::Severity;

/// How many messages the history keeps (the oldest are dropped).
pub const HISTORY: usize = 100;

/// One message: how serious it is and what it says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Notice {
    pub severity: Severity,
    pub text: String,
}

fn rank(s: Severity) -> u8 {
    match s {
        Severity::Info => 1,
        Severity::Warning => 2,
        Severity::Error => 3,
    }
}

impl App {
    /// Says something on the message line and keeps it in the history. A message less serious
    /// than the one on the line (an info after a warning, say) does not hide it before the next
    /// key: it is in the history.
    pub fn say(&mut self, severity: Severity, text: impl Into<String>) {
        let n = Notice {
            severity,
            text: text.into(),
        };
        if self.messages.len() >= HISTORY {
            self.messages.remove(0);
        }
        self.messages.push(n.clone());
        let shown = self.notice.as_ref().map_or(0, |c| rank(c.severity));
        if rank(severity) >= shown {
            self.notice = Some(n);
        }
    }

    pub fn info(&mut self, text: impl Into<String>) {
        self.say(Severity::Info, text)
    }

    /// A refusal or something to look at (the request was not carried out).
    pub fn warn(&mut self, text: impl Into<String>) {
        self.say(Severity::Warning, text)
    }

    /// Something failed.
    pub fn error(&mut self, text: impl Into<String>) {
        self.say(Severity::Error, text)
    }

    /// The text on the message line, if any.
    pub fn notice_text(&self) -> Option<&str> {
        self.notice.as_ref().map(|n| n.text.as_str())
    }
}
