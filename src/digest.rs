//! Content hashes: the SHA-256 of exported files, and model fingerprints (the hash of a model's
//! canonical JSON) that bind every verdict to the model it was computed for.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

/// Lower-case hex SHA-256 of `bytes`.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let d = Sha256::digest(bytes);
    let mut s = String::with_capacity(64);
    for b in d {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// The fingerprint of a model: the SHA-256 of its canonical JSON (`model::to_json_string`), so two
/// models have the same fingerprint exactly when their canonical texts are equal. It is what binds
/// a step-4 verdict or an export to the model it was made for; journals hold it as its hex text.
#[derive(Clone, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Fingerprint(String);

impl Fingerprint {
    /// The fingerprint of a model given as its canonical JSON.
    pub fn of(canonical_json: &str) -> Fingerprint {
        Fingerprint(sha256_hex(canonical_json.as_bytes()))
    }

    /// The hex text, as journaled.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The short form shown to humans (first 8 hex digits).
    pub fn short(&self) -> &str {
        self.0.get(..8).unwrap_or(&self.0)
    }
}

/// A fingerprint as a journal line holds it (its hex text, taken as it is).
impl From<&str> for Fingerprint {
    fn from(hex: &str) -> Fingerprint {
        Fingerprint(hex.to_string())
    }
}

impl std::fmt::Display for Fingerprint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Serde for an `Option<Fingerprint>` journaled as a string that is empty for "no model": `None`
/// writes `""`, and `""` reads as `None` (the journal format predates the option).
pub mod or_empty {
    use super::Fingerprint;
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<Fingerprint>, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(v.as_ref().map_or("", Fingerprint::as_str))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Fingerprint>, D::Error> {
        let hex = String::deserialize(d)?;
        Ok((!hex.is_empty()).then_some(Fingerprint(hex)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_vector() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert_eq!(Fingerprint::of("x").short().len(), 8);
        assert_ne!(Fingerprint::of("a"), Fingerprint::of("b"));
        assert_eq!(Fingerprint::of("abc").as_str(), sha256_hex(b"abc"));
    }
}
