//! Query strings: read as name-value pairs (a name may repeat, as `map=` does), every name
//! checked against the route's list, so a misspelt parameter is refused rather than ignored.

use crate::http::problem::{FieldError, Kind, Problem};
use crate::store::Cursor;

/// The most items a list answers at once, and the number when `limit` is not given.
pub const MAX_LIMIT: u32 = 100;
pub const DEFAULT_LIMIT: u32 = 50;

/// The pairs of a query string, percent-decoded, in order.
pub fn pairs(raw: Option<&str>) -> Vec<(String, String)> {
    form_urlencoded::parse(raw.unwrap_or("").as_bytes())
        .map(|(k, v)| (k.into_owned(), v.into_owned()))
        .collect()
}

/// A 400 answer naming the bad parameters.
pub fn bad_parameters(errors: Vec<FieldError>) -> Problem {
    let detail = errors
        .iter()
        .map(|e| format!("{}: {}", e.field, e.message))
        .collect::<Vec<_>>()
        .join("; ");
    Problem {
        errors,
        ..Problem::new(Kind::BadRequest, format!("bad query parameters: {detail}"))
    }
}

/// The longest cursor accepted: 18 digits, hex-encoded (this service's rowids never reach
/// 10^18; the document's pattern says the same, so every cursor it allows decodes).
const MAX_CURSOR_CHARS: usize = 36;

/// `limit` and `cursor`, for the document (what [`ListParams::parse`] reads).
#[allow(dead_code)]
#[derive(utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct PageQuery {
    /// How many items at most (1 to 100; 50 when left out).
    #[param(minimum = 1, maximum = 100, example = 20)]
    limit: Option<u32>,
    /// The `next_cursor` of the previous page, as it was given.
    #[param(pattern = "^(3[0-9]){1,18}$")]
    cursor: Option<String>,
}

/// `q`, `limit` and `cursor`, for the document.
#[allow(dead_code)]
#[derive(utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SearchQuery {
    /// Searches identifiers and display names (case-insensitive, anywhere in the text);
    /// blank is no search.
    #[param(max_length = 100, example = "P-00")]
    q: Option<String>,
    /// How many items at most (1 to 100; 50 when left out).
    #[param(minimum = 1, maximum = 100, example = 20)]
    limit: Option<u32>,
    /// The `next_cursor` of the previous page, as it was given.
    #[param(pattern = "^(3[0-9]){1,18}$")]
    cursor: Option<String>,
}

/// The query's pairs with each name once: a name given again is an error in `errors` and its
/// later values are left out.
pub fn unique_pairs(raw: Option<&str>, errors: &mut Vec<FieldError>) -> Vec<(String, String)> {
    let mut seen: Vec<String> = Vec::new();
    let mut unique = Vec::new();
    for (name, value) in pairs(raw) {
        if seen.contains(&name) {
            errors.push(FieldError::new(&name, "repeated", "given more than once"));
        } else {
            seen.push(name.clone());
            unique.push((name, value));
        }
    }
    unique
}

/// Reads the page parameters every list takes: `limit` (1 to [`MAX_LIMIT`]) into `limit`,
/// `cursor` (a `next_cursor` this service gave) into `cursor`. False when `name` is neither.
pub fn page_parameter(
    name: &str,
    value: &str,
    limit: &mut u32,
    cursor: &mut Option<Cursor>,
    errors: &mut Vec<FieldError>,
) -> bool {
    match name {
        "limit" => match value.parse::<u32>() {
            Ok(n) if (1..=MAX_LIMIT).contains(&n) => *limit = n,
            _ => errors.push(FieldError::new(
                "limit",
                "out_of_range",
                format!("expected a whole number from 1 to {MAX_LIMIT}"),
            )),
        },
        "cursor" => match Some(value)
            .filter(|v| v.len() <= MAX_CURSOR_CHARS)
            .and_then(Cursor::decode)
        {
            Some(c) => *cursor = Some(c),
            None => errors.push(FieldError::new(
                "cursor",
                "invalid",
                "not a cursor this service gave (use next_cursor as it is)",
            )),
        },
        _ => return false,
    }
    true
}

/// `limit`, `cursor` and, where the list searches, `q`.
#[derive(Debug, Clone, PartialEq)]
pub struct ListParams {
    pub limit: u32,
    pub cursor: Option<Cursor>,
    pub q: Option<String>,
}

impl ListParams {
    pub fn parse(raw: Option<&str>, searchable: bool) -> Result<ListParams, Problem> {
        let mut params = ListParams {
            limit: DEFAULT_LIMIT,
            cursor: None,
            q: None,
        };
        let mut errors = Vec::new();
        for (name, value) in unique_pairs(raw, &mut errors) {
            if page_parameter(
                &name,
                &value,
                &mut params.limit,
                &mut params.cursor,
                &mut errors,
            ) {
                continue;
            }
            match name.as_str() {
                "q" if searchable => {
                    // The length as sent (the document's maxLength), then trimmed.
                    let q = value.trim();
                    if value.chars().count() > 100 {
                        errors.push(FieldError::new("q", "too_long", "at most 100 characters"));
                    } else if !q.is_empty() {
                        params.q = Some(q.to_string());
                    }
                }
                _ => {
                    let known = if searchable {
                        "q, limit, cursor"
                    } else {
                        "limit, cursor"
                    };
                    errors.push(FieldError::new(
                        &name,
                        "unknown_parameter",
                        format!("no such parameter; the parameters are {known}"),
                    ));
                }
            }
        }
        if errors.is_empty() {
            Ok(params)
        } else {
            Err(bad_parameters(errors))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cursors_beyond_eighteen_digits_and_long_searches_are_refused() {
        let ok = ListParams::parse(Some(&format!("cursor={}", "31".repeat(18))), false);
        assert_eq!(ok.unwrap().cursor.unwrap().seq, 111_111_111_111_111_111);
        assert!(ListParams::parse(Some(&format!("cursor={}", "31".repeat(19))), false).is_err());
        // The length as sent counts, as the document's maxLength does.
        let padded = format!("q={}x", "%20".repeat(100));
        assert!(ListParams::parse(Some(&padded), true).is_err());
        let q = ListParams::parse(Some("q=%20ab%20"), true).unwrap().q;
        assert_eq!(q.as_deref(), Some("ab"));
    }
}
