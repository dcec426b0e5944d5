//! Random secrets from the operating system, and how they are stored.
//!
//! Every secret is 32 random bytes (256 bits) from the OS (`getrandom`), written as
//! unpadded base64url (43 characters); API tokens carry the prefix `exo_` so that a leaked
//! one is recognisable (secret scanners, logs). Only [`sha256_hex`] of a secret's text is
//! stored, and a presented secret is looked up by that hash: a copy of the database does not
//! let anyone sign in. (A fast hash is enough here, unlike for passwords: 256 random bits
//! cannot be guessed.)

use base64::Engine;
use base64::engine::general_purpose::URL_SAFE_NO_PAD;
use sha2::{Digest, Sha256};

/// The prefix of every API token.
pub const TOKEN_PREFIX: &str = "exo_";

/// The random bytes in every secret.
pub const SECRET_BYTES: usize = 32;

/// The length of a secret's text without prefix: 32 bytes in unpadded base64url.
pub const SECRET_CHARS: usize = 43;

/// A new random secret: 43 characters of base64url.
///
/// Panics only if the OS has no random source, when nothing secure can be done at all.
pub fn new_secret() -> String {
    let mut bytes = [0u8; SECRET_BYTES];
    getrandom::fill(&mut bytes).expect("the operating system's random source failed");
    URL_SAFE_NO_PAD.encode(bytes)
}

/// A new API token: `exo_` and a [`new_secret`].
pub fn new_token() -> String {
    format!("{TOKEN_PREFIX}{}", new_secret())
}

/// Lower-case hex SHA-256 of the secret's text: what the database stores and looks up.
pub fn sha256_hex(secret: &str) -> String {
    Sha256::digest(secret.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// Whether `text` has the form of an API token (no database look-up for obvious garbage).
pub fn looks_like_token(text: &str) -> bool {
    text.strip_prefix(TOKEN_PREFIX)
        .is_some_and(looks_like_secret)
}

/// Whether `text` has the form of a [`new_secret`].
pub fn looks_like_secret(text: &str) -> bool {
    text.len() == SECRET_CHARS
        && text
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn secrets_are_32_bytes_of_base64url_and_differ() {
        let a = new_secret();
        let b = new_secret();
        assert_ne!(a, b);
        assert_eq!(a.len(), SECRET_CHARS);
        assert_eq!(URL_SAFE_NO_PAD.decode(&a).unwrap().len(), 32);
        assert!(looks_like_secret(&a));
        let t = new_token();
        assert!(t.starts_with("exo_") && t.len() == 47);
        assert!(looks_like_token(&t));
        assert!(!looks_like_token(&a));
        assert!(!looks_like_token("exo_short"));
        assert!(!looks_like_secret(&format!("{}=", &a[..42])));
    }

    #[test]
    fn hashes_are_hex_sha256() {
        // SHA-256("abc") from FIPS 180-2, appendix B.1.
        assert_eq!(
            sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
