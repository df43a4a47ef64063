//! Content hashes: the SHA-256 of exported files, and model fingerprints (the hash of a model's
//! canonical JSON) that bind every verdict to the model it was computed for.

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

/// The fingerprint of a model given as its canonical JSON (`model::to_json_string`): two models have
/// the same fingerprint exactly when their canonical texts are equal.
pub fn fingerprint(canonical_json: &str) -> String {
    sha256_hex(canonical_json.as_bytes())
}

/// The short form shown to humans (first 8 hex digits).
pub fn short(fingerprint: &str) -> &str {
    fingerprint.get(..8).unwrap_or(fingerprint)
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
        assert_eq!(short(&fingerprint("x")).len(), 8);
        assert_ne!(fingerprint("a"), fingerprint("b"));
    }
}
