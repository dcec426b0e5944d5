//! What a new password must be (NIST SP 800-63B's rules: length, and not a known common
//! password; no composition rules):
//! - at least [`MIN_CHARS`] characters (Unicode scalar values), at most [`MAX_BYTES`] bytes
//!   of UTF-8 (argon2 would take more, but a bound keeps sign-in's cost fixed);
//! - not one of the 30,000 most common passwords (`common_passwords.txt`, provenance and
//!   licence in `common_passwords.md`), compared case-insensitively.

use std::collections::HashSet;
use std::sync::OnceLock;

/// The shortest password accepted, in characters.
pub const MIN_CHARS: usize = 12;
/// The longest password accepted, in bytes of UTF-8.
pub const MAX_BYTES: usize = 256;

static LIST: &str = include_str!("common_passwords.txt");

/// Why a password is refused: the sentence says what to do.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum Refusal {
    #[error("the password is too short: {found} characters, at least {MIN_CHARS} are needed")]
    TooShort { found: usize },
    #[error("the password is too long: {found} bytes, at most {MAX_BYTES} are accepted")]
    TooLong { found: usize },
    #[error("the password is one of the most common passwords: choose another")]
    Common,
}

impl Refusal {
    /// A short code for programs (`too_short`, `too_long`, `common`).
    pub fn code(&self) -> &'static str {
        match self {
            Refusal::TooShort { .. } => "too_short",
            Refusal::TooLong { .. } => "too_long",
            Refusal::Common => "common",
        }
    }
}

fn common() -> &'static HashSet<&'static str> {
    static SET: OnceLock<HashSet<&'static str>> = OnceLock::new();
    SET.get_or_init(|| LIST.lines().filter(|l| !l.is_empty()).collect())
}

/// Ok if `password` may be chosen.
pub fn check(password: &str) -> Result<(), Refusal> {
    if password.len() > MAX_BYTES {
        return Err(Refusal::TooLong {
            found: password.len(),
        });
    }
    let chars = password.chars().count();
    if chars < MIN_CHARS {
        return Err(Refusal::TooShort { found: chars });
    }
    if common().contains(password.to_lowercase().as_str()) {
        return Err(Refusal::Common);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_list_has_thirty_thousand_lower_case_entries() {
        assert_eq!(common().len(), 30_000);
        assert!(LIST.lines().all(|l| l == l.to_lowercase()));
    }

    #[test]
    fn length_is_counted_in_characters_and_bounded_in_bytes() {
        assert_eq!(check("elevenchars"), Err(Refusal::TooShort { found: 11 }));
        assert_eq!(check("twelve chars"), Ok(()));
        // 12 characters of 2 bytes each: 24 bytes, accepted.
        assert_eq!(check(&"é".repeat(12)), Ok(()));
        assert_eq!(check(&"é".repeat(11)), Err(Refusal::TooShort { found: 11 }));
        assert_eq!(check(&"a".repeat(256)), Ok(()));
        assert_eq!(
            check(&"a".repeat(257)),
            Err(Refusal::TooLong { found: 257 })
        );
    }

    #[test]
    fn common_passwords_are_refused_whatever_their_case() {
        // Entries of the list at least 12 characters long.
        assert_eq!(check("qwerty123456"), Err(Refusal::Common));
        assert_eq!(check("1q2w3e4r5t6y"), Err(Refusal::Common));
        assert_eq!(check("QWERTY123456"), Err(Refusal::Common));
        assert_eq!(Refusal::Common.code(), "common");
        assert_eq!(check("qwerty1234567"), Ok(()));
    }
}
