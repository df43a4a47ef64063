//! `Secret`: an API key that never shows itself in Debug/Display output, logs, errors or serialized data.
//!
//! It deliberately does not implement `Serialize`: a config struct holding one cannot be written out
//! by accident. The only way to read the value is [`Secret::expose`], used where the header is built.

use std::fmt;

/// A secret string (API key). Debug and Display print `***`.
#[derive(Clone, PartialEq, Eq, serde::Deserialize)]
#[serde(transparent)]
pub struct Secret(String);

impl Secret {
    pub fn new(value: impl Into<String>) -> Self {
        Secret(value.into())
    }

    /// The secret value itself: only for putting it into a request header.
    pub fn expose(&self) -> &str {
        &self.0
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `text` with every occurrence of the secret replaced by `***` (for messages that may echo it,
    /// such as a provider's "invalid API key sk-..." reply).
    pub fn redact(&self, text: &str) -> String {
        if self.0.len() < 4 {
            // Too short to search for without mangling ordinary words; keys are never this short.
            return text.to_string();
        }
        text.replace(&self.0, "***")
    }
}

impl fmt::Debug for Secret {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("***")
    }
}

impl fmt::Display for Secret {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("***")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn never_prints_itself() {
        let s = Secret::new("sk-very-secret-123");
        assert_eq!(format!("{s:?}"), "***");
        assert_eq!(format!("{s}"), "***");
        assert_eq!(format!("{:?}", Some(s.clone())), "Some(***)");
        assert_eq!(s.expose(), "sk-very-secret-123");
        assert_eq!(
            s.redact("bad key sk-very-secret-123 given"),
            "bad key *** given"
        );
        let parsed: Secret = serde_json::from_str("\"abc-def\"").unwrap();
        assert_eq!(parsed.expose(), "abc-def");
    }
}
