//! Rows of numbers in text: the separator (tab, semicolon, comma or spaces) and the decimal
//! mark (point, or comma when the separator is not a comma) are read off the data itself; the
//! column-name line is the line just above the first run of numeric rows; every cell after it
//! must be a finite number, or the error names its line and column.

use super::error::{ImportError, MAX_SAMPLES, Position};

/// A text table split into what came before the column names, the names, and the numbers.
pub(crate) struct Table {
    /// (1-based line, text) of every non-empty line above the column names or data.
    pub header_lines: Vec<(usize, String)>,
    /// Column names, or the 1-based column numbers as text when the file has no name line.
    pub names: Vec<String>,
    /// The line the column names are on (or the first data line when there are none).
    pub names_line: usize,
    pub columns: Vec<Vec<f64>>,
    /// The 1-based line of each row.
    pub row_lines: Vec<usize>,
}

/// Where the column names are: detected, or on the first non-empty line (OpenSim).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum NamesLine {
    Detect,
    First,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Separator {
    Byte(u8),
    Whitespace,
}

/// Lines that hold notes rather than data, wherever they are.
fn is_comment(line: &str) -> bool {
    line.starts_with('#') || line.starts_with('%') || line.starts_with("//")
}

/// `first_line` is the 1-based number of the first line of `text` in the whole file.
pub(crate) fn read_table(
    text: &str,
    first_line: usize,
    names_line: NamesLine,
) -> Result<Table, ImportError> {
    let lines: Vec<(usize, &str)> = text
        .split('\n')
        .enumerate()
        .map(|(i, l)| (i + first_line, l.trim_end_matches('\r').trim()))
        .filter(|(_, l)| !l.is_empty() && !is_comment(l))
        .collect();
    let sample: Vec<&str> = lines.iter().rev().take(10).map(|(_, l)| *l).collect();
    let (separator, decimal_comma, width) =
        detect_layout(&sample).ok_or_else(|| ImportError::NoData {
            reason: "no rows of numbers separated by tabs, semicolons, commas or spaces".into(),
        })?;
    let is_row = |line: &str| {
        let fields = split(line, separator);
        fields.len() == width && numeric_share(&fields, decimal_comma) >= 0.5
    };
    let start = match names_line {
        NamesLine::First => 1.min(lines.len()),
        NamesLine::Detect => {
            let mut start = (0..lines.len())
                .find(|&k| {
                    lines[k..].iter().take(3).all(|(_, l)| {
                        split(l, separator).len() == width
                            && numeric_share(&split(l, separator), decimal_comma) == 1.0
                    })
                })
                .unwrap_or(lines.len());
            // Rows just above that are mostly numbers are data with a bad cell, not names.
            while start > 0 && is_row(lines[start - 1].1) {
                start -= 1;
            }
            start
        }
    };
    let has_names = start > 0 && {
        let fields = split(lines[start - 1].1, separator);
        fields.len() == width || names_line == NamesLine::First
    };
    let (names, names_line_number, header_end) = if has_names {
        let (number, line) = lines[start - 1];
        let names: Vec<String> = split(line, separator)
            .iter()
            .map(|s| s.to_string())
            .collect();
        if names.len() != width {
            return Err(ImportError::WrongFieldCount {
                line: number,
                expected: width,
                found: names.len(),
            });
        }
        (names, number, start - 1)
    } else {
        let names = (1..=width).map(|n| n.to_string()).collect();
        let number = lines.get(start).map(|(n, _)| *n).unwrap_or(first_line);
        (names, number, start)
    };
    let header_lines = lines[..header_end]
        .iter()
        .map(|(n, l)| (*n, l.to_string()))
        .collect();

    let rows = lines.len() - start;
    if rows > MAX_SAMPLES {
        return Err(ImportError::TooManySamples {
            limit: MAX_SAMPLES,
            found: rows,
        });
    }
    let mut columns: Vec<Vec<f64>> = (0..width).map(|_| Vec::with_capacity(rows)).collect();
    let mut row_lines = Vec::with_capacity(rows);
    for &(number, line) in &lines[start..] {
        let mut count = 0;
        for (c, field) in fields(line, separator).enumerate() {
            if c < width {
                columns[c].push(parse_cell(field, decimal_comma, number, c, &names)?);
            }
            count += 1;
        }
        if count != width {
            return Err(ImportError::WrongFieldCount {
                line: number,
                expected: width,
                found: count,
            });
        }
        row_lines.push(number);
    }
    if row_lines.is_empty() {
        return Err(ImportError::NoData {
            reason: format!("no numeric rows after the column names on line {names_line_number}"),
        });
    }
    Ok(Table {
        header_lines,
        names,
        names_line: names_line_number,
        columns,
        row_lines,
    })
}

fn parse_cell(
    field: &str,
    decimal_comma: bool,
    line: usize,
    column: usize,
    names: &[String],
) -> Result<f64, ImportError> {
    match parse_number(field, decimal_comma) {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(ImportError::NotFinite {
            at: Position::Cell {
                line,
                column: column + 1,
                column_name: names[column].clone(),
            },
            text: field.to_string(),
        }),
        None => Err(ImportError::NotANumber {
            line,
            column: column + 1,
            column_name: names[column].clone(),
            text: field.to_string(),
        }),
    }
}

/// A number with a decimal point, or a decimal comma when `decimal_comma`. NaN and infinity
/// parse (so the caller can name them), anything else is None.
pub(crate) fn parse_number(field: &str, decimal_comma: bool) -> Option<f64> {
    let field = field.trim().trim_matches('"').trim();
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

/// Which separator, decimal mark and field count make the sample lines rows of numbers.
fn detect_layout(sample: &[&str]) -> Option<(Separator, bool, usize)> {
    let candidates = [
        Separator::Byte(b'\t'),
        Separator::Byte(b';'),
        Separator::Byte(b','),
        Separator::Whitespace,
    ];
    for separator in candidates {
        let decimal_comma = separator != Separator::Byte(b',')
            && sample
                .iter()
                .any(|l| split(l, separator).iter().any(|f| f.contains(',')));
        let widths: Vec<usize> = sample
            .iter()
            .filter(|l| numeric_share(&split(l, separator), decimal_comma) == 1.0)
            .map(|l| split(l, separator).len())
            .collect();
        // Most of the sample, or at least three lines of it (a short file's header lines
        // are in the sample too), must be numeric rows of one width of at least two fields;
        // a stray bad row is reported later, with its position.
        if let Some(&width) = widths.first()
            && width >= 2
            && (widths.len() * 2 > sample.len() || widths.len() >= 3)
            && widths.iter().all(|&w| w == width)
        {
            return Some((separator, decimal_comma, width));
        }
    }
    None
}

fn numeric_share(fields: &[&str], decimal_comma: bool) -> f64 {
    if fields.is_empty() {
        return 0.0;
    }
    let numeric = fields
        .iter()
        .filter(|f| parse_number(f, decimal_comma).is_some())
        .count();
    numeric as f64 / fields.len() as f64
}

fn fields(line: &str, separator: Separator) -> Box<dyn Iterator<Item = &str> + '_> {
    match separator {
        Separator::Byte(b) => Box::new(line.split(b as char).map(str::trim)),
        Separator::Whitespace => Box::new(line.split_whitespace()),
    }
}

/// Fields of a line, honouring double quotes around a field (so a quoted name may hold the
/// separator) and stripping them.
fn split(line: &str, separator: Separator) -> Vec<&str> {
    let Separator::Byte(sep) = separator else {
        return line.split_whitespace().collect();
    };
    if !line.contains('"') {
        return line.split(sep as char).map(str::trim).collect();
    }
    let mut out = Vec::new();
    let mut start = 0;
    let mut quoted = false;
    for (i, b) in line.bytes().enumerate() {
        if b == b'"' {
            quoted = !quoted;
        } else if b == sep && !quoted {
            out.push(unquote(&line[start..i]));
            start = i + 1;
        }
    }
    out.push(unquote(&line[start..]));
    out
}

fn unquote(field: &str) -> &str {
    let field = field.trim();
    field
        .strip_prefix('"')
        .and_then(|f| f.strip_suffix('"'))
        .unwrap_or(field)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimal_commas_with_semicolons_and_tabs() {
        for text in [
            "t;a;b\n0,01;12,5;3\n0,02;13,5;4\n",
            "t\ta\tb\n0,01\t12,5\t3\n0,02\t13,5\t4\n",
        ] {
            let table = read_table(text, 1, NamesLine::Detect).unwrap();
            assert_eq!(table.names, ["t", "a", "b"]);
            assert_eq!(table.columns[1], [12.5, 13.5]);
            assert_eq!(table.row_lines, [2, 3]);
        }
    }

    #[test]
    fn header_lines_above_names_are_kept_apart() {
        let text = "Biometrics DataLOG\nSample rate: 100 Hz\n\nTime L Knee\n0 1\n0.01 2\n0.02 3\n";
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        // Whitespace-separated names with spaces in them cannot be split: the line stays a
        // header line and the columns are numbered instead.
        assert_eq!(table.header_lines.len(), 3);
        assert_eq!(table.names, ["1", "2"]);
    }

    #[test]
    fn a_bad_cell_in_the_first_row_is_reported_not_taken_for_names() {
        let text = "time,hip,knee\n0.00,1.0,abc\n0.01,2.0,3.0\n0.02,2.0,3.0\n0.03,2.0,3.0\n";
        let err = read_table(text, 1, NamesLine::Detect).err().unwrap();
        assert!(
            matches!(
                err,
                ImportError::NotANumber {
                    line: 2,
                    column: 3,
                    ..
                }
            ),
            "{err:?}"
        );
    }
}
