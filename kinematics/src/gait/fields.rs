//! The cells of a line of text: split at a separator outside double quotes (or at runs of
//! whitespace), trimmed and unquoted; and a cell read as a number with a decimal point or
//! comma.

/// How the cells of a line are separated.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(crate) enum Separator {
    Byte(u8),
    Whitespace,
}

/// The fields of a line: split at the separator (outside double quotes, so a quoted name may
/// hold the separator), trimmed and unquoted; or at runs of whitespace.
pub(crate) fn fields(line: &str, separator: Separator) -> Fields<'_> {
    Fields {
        rest: Some(line),
        separator,
    }
}

pub(crate) struct Fields<'a> {
    rest: Option<&'a str>,
    separator: Separator,
}

impl<'a> Iterator for Fields<'a> {
    type Item = &'a str;

    fn next(&mut self) -> Option<&'a str> {
        let rest = self.rest?;
        match self.separator {
            Separator::Whitespace => {
                let trimmed = rest.trim_start();
                if trimmed.is_empty() {
                    self.rest = None;
                    return None;
                }
                let end = trimmed.find(char::is_whitespace).unwrap_or(trimmed.len());
                self.rest = Some(&trimmed[end..]);
                Some(&trimmed[..end])
            }
            Separator::Byte(sep) => {
                let mut quoted = false;
                for (i, b) in rest.bytes().enumerate() {
                    if b == b'"' {
                        quoted = !quoted;
                    } else if b == sep && !quoted {
                        self.rest = Some(&rest[i + 1..]);
                        return Some(unquote(&rest[..i]));
                    }
                }
                self.rest = None;
                Some(unquote(rest))
            }
        }
    }
}

fn unquote(field: &str) -> &str {
    let field = field.trim();
    field
        .strip_prefix('"')
        .and_then(|f| f.strip_suffix('"'))
        .unwrap_or(field)
}

/// A number with a decimal point, or a decimal comma when `decimal_comma`. NaN and infinity
/// parse (so the caller can name them), anything else is None.
pub(crate) fn parse_number(field: &str, decimal_comma: bool) -> Option<f64> {
    let mut field = field.trim();
    if field.starts_with('"') || field.ends_with('"') {
        field = field.trim_matches('"').trim();
    }
    if field.len() > 64 {
        return None;
    }
    if decimal_comma && field.contains(',') {
        let mut buffer = [0u8; 64];
        let bytes = field.as_bytes();
        let target = buffer.get_mut(..bytes.len())?;
        for (t, &b) in target.iter_mut().zip(bytes) {
            *t = if b == b',' { b'.' } else { b };
        }
        return std::str::from_utf8(target).ok()?.parse().ok();
    }
    field.parse().ok()
}

/// A cell for an error's `text`: as found, or its first 200 characters and an ellipsis (the
/// message quotes less still: `crate::excerpt`).
pub(crate) fn cell_text(field: &str) -> String {
    const KEPT: usize = 200;
    match field.char_indices().nth(KEPT) {
        Some((end, _)) => format!("{}…", &field[..end]),
        None => field.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_may_hold_the_separator() {
        let got: Vec<&str> = fields("\"a,b\", c ,\"d\"", Separator::Byte(b',')).collect();
        assert_eq!(got, ["a,b", "c", "d"]);
        let got: Vec<&str> = fields("  1  2\t3 ", Separator::Whitespace).collect();
        assert_eq!(got, ["1", "2", "3"]);
    }

    #[test]
    fn numbers_with_a_decimal_point_or_comma() {
        assert_eq!(parse_number("12,5", true), Some(12.5));
        assert_eq!(parse_number("12,5", false), None);
        assert_eq!(parse_number("\"3.5\"", false), Some(3.5));
        assert_eq!(parse_number("True", false), None);
    }
}
