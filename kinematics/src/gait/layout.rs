//! How a text table is laid out, read off its rows: the separator (tab, semicolon, comma or
//! spaces), the decimal mark (point, or comma when the separator is not a comma), the number
//! of fields, and which columns hold text rather than numbers (a `True`/`False` flag, a
//! label): those are left for the caller to ignore, by name, instead of making the file look
//! as if it had no rows of numbers.

use super::error::{ImportError, MAX_COLUMNS};
use super::fields::{Separator, fields, parse_number};

#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub separator: Separator,
    pub decimal_comma: bool,
    pub width: usize,
}

/// A layout and the 0-based columns that held text in the rows it was read from.
pub(crate) struct Detected {
    pub layout: Layout,
    pub text_columns: Vec<usize>,
}

/// Which separator, decimal mark and field count make the sample lines rows of numbers. Rows
/// wholly of numbers are looked for first (every layout that was ever read keeps being read
/// the same way); failing that, rows of numbers with the same columns of text in each, as
/// long as most fields and at least two are numbers. A numeric row wider than
/// [`MAX_COLUMNS`] is refused.
pub(crate) fn detect_layout(sample: &[(usize, &str)]) -> Result<Option<Detected>, ImportError> {
    if let Some(layout) = detect(sample, false)? {
        return Ok(Some(layout));
    }
    detect(sample, true)
}

fn detect(sample: &[(usize, &str)], allow_text: bool) -> Result<Option<Detected>, ImportError> {
    let candidates = [
        Separator::Byte(b'\t'),
        Separator::Byte(b';'),
        Separator::Byte(b','),
        Separator::Whitespace,
    ];
    for separator in candidates {
        let decimal_comma = separator != Separator::Byte(b',')
            && sample.iter().any(|(_, l)| {
                fields(l, separator)
                    .take(MAX_COLUMNS + 1)
                    .any(|f| f.contains(','))
            });
        let mut widths = Vec::new();
        // By column: a mask, so that a wide row of many text cells stays linear.
        let mut text_mask: Vec<bool> = Vec::new();
        for &(number, line) in sample {
            let (count, numeric) = numeric_count(line, separator, decimal_comma, &[]);
            if count > MAX_COLUMNS && numeric == count {
                return Err(ImportError::TooManyColumns {
                    limit: MAX_COLUMNS,
                    line: number,
                });
            }
            if count == numeric {
                widths.push(count);
            } else if allow_text {
                let text = text_positions(line, separator, decimal_comma);
                if numeric >= 2 && numeric > text.len() && text.len() + numeric == count {
                    widths.push(count);
                    for c in text {
                        if text_mask.len() <= c {
                            text_mask.resize(c + 1, false);
                        }
                        text_mask[c] = true;
                    }
                }
            }
        }
        // Most of the sample, or at least three lines of it (a short file's header lines
        // are in the sample too), must be rows of one width of at least two fields; a stray
        // bad row is reported later, with its position.
        if let Some(&width) = widths.first()
            && width >= 2
            && (widths.len() * 2 > sample.len() || widths.len() >= 3)
            && widths.iter().all(|&w| w == width)
        {
            let text_columns: Vec<usize> = (0..text_mask.len()).filter(|&c| text_mask[c]).collect();
            if width < text_columns.len() + 2 {
                continue;
            }
            return Ok(Some(Detected {
                layout: Layout {
                    separator,
                    decimal_comma,
                    width,
                },
                text_columns,
            }));
        }
    }
    Ok(None)
}

/// The 0-based fields of a line that are neither empty nor numbers.
fn text_positions(line: &str, separator: Separator, decimal_comma: bool) -> Vec<usize> {
    fields(line, separator)
        .take(MAX_COLUMNS + 1)
        .enumerate()
        .filter(|(_, f)| !f.is_empty() && parse_number(f, decimal_comma).is_none())
        .map(|(c, _)| c)
        .collect()
}

/// (fields, fields that are numbers or empty, or in a column `text` marks) of a line, counting
/// no further than one past [`MAX_COLUMNS`]. Empty cells count as numbers (a gap, or an
/// unused column left blank: whether it matters is decided when the column is read); a line
/// of nothing but empty cells, or with fewer than two numbers, counts as having none.
pub(crate) fn numeric_count(
    line: &str,
    separator: Separator,
    decimal_comma: bool,
    text: &[bool],
) -> (usize, usize) {
    let mut count = 0;
    let mut numeric = 0;
    let mut accepted = 0;
    for (c, field) in fields(line, separator).take(MAX_COLUMNS + 1).enumerate() {
        count += 1;
        if field.is_empty() || text.get(c).copied().unwrap_or(false) {
            accepted += 1;
        } else if parse_number(field, decimal_comma).is_some() {
            numeric += 1;
        }
    }
    if numeric < 2 {
        return (count, numeric);
    }
    (count, numeric + accepted)
}

/// Whether a line is a line of units rather than of names: at least one field an angle or
/// time unit (`deg`, `rad`, `s`, `ms`), every other one empty or shaped like a unit (a short
/// word without spaces: `mm`, `N.mm/kg`, `W`, `%`, `m/s^2`).
pub(crate) fn is_units_line(line: &str, separator: Separator) -> bool {
    let mut any = false;
    for field in fields(line, separator).take(MAX_COLUMNS + 1) {
        let f = field.to_ascii_lowercase();
        let f = f.trim_matches(|c| c == '(' || c == ')' || c == '[' || c == ']');
        match f {
            "" => {}
            "deg" | "degree" | "degrees" | "°" | "rad" | "radian" | "radians" | "s" | "sec"
            | "ms" => any = true,
            unit if unit.chars().count() <= 10
                && unit
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || "./^%°²*-".contains(c)) => {}
            _ => return false,
        }
    }
    any
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(text: &str) -> Vec<(usize, &str)> {
        text.lines().enumerate().map(|(i, l)| (i + 1, l)).collect()
    }

    #[test]
    fn a_column_of_true_and_false_is_a_text_column_of_a_numeric_table() {
        let rows = sample("0.0,1.5,True,2\n0.1,1.6,False,3\n0.2,1.7,True,4\n");
        let detected = detect_layout(&rows).unwrap().unwrap();
        assert_eq!(detected.layout.width, 4);
        assert_eq!(detected.layout.separator, Separator::Byte(b','));
        assert_eq!(detected.text_columns, [2]);
        // Rows wholly of numbers keep their layout and have no text column.
        let rows = sample("0.0,1.5,2\n0.1,1.6,3\n0.2,1.7,4\n");
        assert!(
            detect_layout(&rows)
                .unwrap()
                .unwrap()
                .text_columns
                .is_empty()
        );
    }

    #[test]
    fn lines_mostly_of_words_are_not_rows() {
        let rows = sample("a,b,1,2,c\nd,e,3,4,f\ng,h,5,6,i\n");
        assert!(detect_layout(&rows).unwrap().is_none());
        let rows = sample("Subject: P12\nGenerated by DataLOG 5.0\nTrial 3\n");
        assert!(detect_layout(&rows).unwrap().is_none());
    }
}
