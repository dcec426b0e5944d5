//! Text from a file or a request, made safe to quote in a message: an error names the cell or
//! the profile that is wrong, but must not echo a 10 MB cell or a terminal escape sequence back
//! to the caller's screen or log.

/// The most characters of the original an excerpt keeps.
pub const EXCERPT_CHARS: usize = 40;

/// `text` quoted, with control and other non-printing characters escaped (`\u{1b}`), cut to
/// [`EXCERPT_CHARS`] characters with an ellipsis and the full length when it is longer:
/// `"abc"`, `"aaaa…" (10485760 characters)`.
pub fn excerpt(text: &str) -> String {
    let total = text.chars().count();
    let mut out = String::with_capacity(EXCERPT_CHARS + 16);
    out.push('"');
    for c in text.chars().take(EXCERPT_CHARS) {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if c.is_control() || is_invisible(c) => {
                out.extend(c.escape_unicode());
            }
            c => out.push(c),
        }
    }
    if total > EXCERPT_CHARS {
        out.push('…');
        out.push('"');
        out.push_str(&format!(" ({total} characters)"));
    } else {
        out.push('"');
    }
    out
}

/// Characters that print nothing or reorder text (bidirectional overrides, zero-width marks,
/// the byte-order mark): escaped so the message shows what is really there.
fn is_invisible(c: char) -> bool {
    matches!(c, '\u{200B}'..='\u{200F}' | '\u{202A}'..='\u{202E}' | '\u{2066}'..='\u{2069}' | '\u{FEFF}')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_text_is_quoted_as_it_is() {
        assert_eq!(excerpt("12,5 deg"), "\"12,5 deg\"");
        assert_eq!(excerpt(""), "\"\"");
    }

    #[test]
    fn escape_codes_and_quotes_are_escaped() {
        assert_eq!(excerpt("\u{1b}[31mred"), "\"\\u{1b}[31mred\"");
        assert_eq!(excerpt("a\"b\\c"), "\"a\\\"b\\\\c\"");
        assert_eq!(excerpt("\u{202E}evil"), "\"\\u{202e}evil\"");
    }

    #[test]
    fn long_text_is_cut_and_its_length_given() {
        let long = "x".repeat(10 * 1024 * 1024);
        let quoted = excerpt(&long);
        assert!(quoted.len() < 80, "{quoted}");
        assert!(quoted.ends_with("…\" (10485760 characters)"), "{quoted}");
    }
}
