//! What a name of an account is (a user's, a token's, a clinic's): trimmed, not empty, at most
//! so many characters, no control characters. The command line and the API ask this one rule.

/// The longest user or token name, in characters.
pub const MAX_NAME_CHARS: usize = 100;
/// The longest clinic name, in characters.
pub const MAX_CLINIC_NAME_CHARS: usize = 200;

/// Why a name is refused; `code` is the API's error code for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum NameRefusal {
    #[error("must not be empty")]
    Empty,
    #[error("{chars} characters, more than the {max} allowed")]
    TooLong { chars: usize, max: usize },
    #[error("must not contain control characters")]
    ControlCharacter,
}

impl NameRefusal {
    pub fn code(&self) -> &'static str {
        match self {
            NameRefusal::Empty => "empty",
            NameRefusal::TooLong { .. } => "too_long",
            NameRefusal::ControlCharacter => "control_character",
        }
    }
}

/// The rule in a sentence, for `what` ("the user name") at most `max_chars` long.
pub fn rule(what: &str, max_chars: usize) -> String {
    format!("{what} must be 1 to {max_chars} characters, without control characters")
}

/// The name as stored (trimmed), or why it is refused.
pub fn check(name: &str, max_chars: usize) -> Result<&str, NameRefusal> {
    let trimmed = name.trim();
    let chars = trimmed.chars().count();
    if trimmed.is_empty() {
        Err(NameRefusal::Empty)
    } else if trimmed.chars().any(char::is_control) {
        Err(NameRefusal::ControlCharacter)
    } else if chars > max_chars {
        Err(NameRefusal::TooLong {
            chars,
            max: max_chars,
        })
    } else {
        Ok(trimmed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_trimmed_and_bounded_without_control_characters() {
        assert_eq!(check("  alice ", MAX_NAME_CHARS), Ok("alice"));
        assert_eq!(check(" \t ", MAX_NAME_CHARS), Err(NameRefusal::Empty));
        assert_eq!(
            check("a\u{7}b", MAX_NAME_CHARS),
            Err(NameRefusal::ControlCharacter)
        );
        let long = "x".repeat(MAX_NAME_CHARS + 1);
        assert_eq!(check(&long, MAX_NAME_CHARS).unwrap_err().code(), "too_long");
        assert!(check(&long, MAX_CLINIC_NAME_CHARS).is_ok());
        assert_eq!(
            rule("the token's name", MAX_NAME_CHARS),
            "the token's name must be 1 to 100 characters, without control characters"
        );
    }
}
