//! Rows of numbers in text: the layout is read off the data itself (`layout`: separator,
//! decimal mark, columns of text); the column-name line is the line just above the first run
//! of numeric rows (or above a line of units such as `s, deg, deg` there, which is never taken
//! for names).
//!
//! Reading is in two steps so that nothing is spent on columns nobody uses: [`read_table`]
//! finds the layout and the names, the caller decides which columns it needs, and
//! [`Table::read_columns`] parses only those (every other cell is only counted, so an empty or
//! odd cell in an unused column does not matter). A column the caller can do without is read
//! to its first bad cell and given back as that error, for the caller to leave it out. Limits are checked while reading: a line
//! longer than [`MAX_LINE_BYTES`] or wider than [`MAX_COLUMNS`] fields, or more rows than
//! [`MAX_SAMPLES`], is refused before anything is split or allocated for it.

use super::error::{ImportError, MAX_COLUMNS, MAX_LINE_BYTES, MAX_SAMPLES, Position};
use super::fields::cell_text;
pub(crate) use super::fields::{Separator, fields, parse_number};
pub(crate) use super::layout::Layout;
use super::layout::{detect_layout, is_units_line, numeric_count};

/// Lines above the data (file headers, notes) a text file may have besides its rows.
const MAX_HEADER_LINES: usize = 10_000;

/// A text table: what came before the column names, the names, and the rows (not yet parsed).
pub(crate) struct Table<'a> {
    /// (1-based line, text) of every non-empty line above the column names or data.
    pub header_lines: Vec<(usize, &'a str)>,
    /// Column names, or the 1-based column numbers as text when the file has no name line.
    pub names: Vec<String>,
    /// The unit each column's line of units states (`deg`, `s`), when the file has one just
    /// below its names.
    pub units: Option<Vec<String>>,
    /// 0-based columns that hold text, not numbers, in the rows the layout was read from.
    pub text_columns: Vec<usize>,
    layout: Layout,
    /// (1-based line, text) of each data row.
    rows: Vec<(usize, &'a str)>,
}

/// Where the column names are: detected, or on the first non-empty line (OpenSim).
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum NamesLine {
    Detect,
    First,
}

/// How strictly a row must match the width: plain tables need every field; Vicon Nexus
/// exports leave trailing cells out or empty.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum RowShape {
    Exact,
    Ragged,
}

/// Lines that hold notes rather than data, wherever they are.
fn is_comment(line: &str) -> bool {
    line.starts_with('#') || line.starts_with('%') || line.starts_with("//")
}

/// The non-empty, non-comment lines of `text` with their 1-based numbers (`first_line` is the
/// number of the first line of `text` in the whole file), trimmed. A line over
/// [`MAX_LINE_BYTES`] is refused here, before anything splits it; more lines than a recording
/// can hold are refused as too many samples. `keep_tabs`: trim only spaces and carriage
/// returns, so that leading empty fields of a tab-separated line stay fields.
pub(crate) fn lines(
    text: &str,
    first_line: usize,
    keep_tabs: bool,
) -> Result<Vec<(usize, &str)>, ImportError> {
    let mut out = Vec::new();
    for (i, line) in text.split('\n').enumerate() {
        let number = i + first_line;
        if line.len() > MAX_LINE_BYTES {
            return Err(ImportError::LineTooLong {
                line: number,
                limit: MAX_LINE_BYTES,
                found: line.len(),
            });
        }
        let line = if keep_tabs {
            line.trim_matches([' ', '\r'])
        } else {
            line.trim_end_matches('\r').trim()
        };
        if line.is_empty() || is_comment(line) {
            continue;
        }
        if out.len() >= MAX_SAMPLES + MAX_HEADER_LINES {
            // Count the rest without keeping it, for an honest figure.
            let rest = text
                .split('\n')
                .skip(i)
                .filter(|l| !l.trim().is_empty())
                .count();
            return Err(ImportError::TooManySamples {
                limit: MAX_SAMPLES,
                found: out.len() + rest,
            });
        }
        out.push((number, line));
    }
    Ok(out)
}

/// `first_line` is the 1-based number of the first line of `text` in the whole file.
pub(crate) fn read_table(
    text: &str,
    first_line: usize,
    names_line: NamesLine,
) -> Result<Table<'_>, ImportError> {
    let lines = lines(text, first_line, false)?;
    // Where the names are known to be the first line (OpenSim), the layout is read off the
    // rows alone: a one-row file (a static pose) is still a table.
    let rows_from = usize::from(names_line == NamesLine::First).min(lines.len());
    let sample: Vec<(usize, &str)> = lines[rows_from..].iter().rev().take(10).copied().collect();
    let detected = detect_layout(&sample)?.ok_or_else(|| ImportError::NoData {
        reason: "no rows of numbers separated by tabs, semicolons, commas or spaces".into(),
    })?;
    let (layout, text_columns) = (detected.layout, detected.text_columns);
    let mut text_mask = vec![false; text_columns.last().map_or(0, |&c| c + 1)];
    for &c in &text_columns {
        text_mask[c] = true;
    }
    let Layout {
        separator,
        decimal_comma,
        width,
    } = layout;
    let is_row = |line: &str| {
        let (count, numeric) = numeric_count(line, separator, decimal_comma, &text_mask);
        count == width && numeric * 2 >= count
    };
    let start = match names_line {
        NamesLine::First => 1.min(lines.len()),
        NamesLine::Detect => {
            // The first run of three fully numeric rows of the width; each line is looked at
            // at most three times.
            let full = |line: &str| {
                numeric_count(line, separator, decimal_comma, &text_mask) == (width, width)
            };
            let mut run = 0;
            let mut start = lines.len();
            for (k, (_, line)) in lines.iter().enumerate() {
                run = if full(line) { run + 1 } else { 0 };
                if run == 3 || (run > 0 && k + 1 == lines.len()) {
                    start = k + 1 - run;
                    break;
                }
            }
            // Rows just above that are mostly numbers are data with a bad cell, not names.
            while start > 0 && is_row(lines[start - 1].1) {
                start -= 1;
            }
            start
        }
    };
    let field_count = |line: &str| fields(line, separator).take(MAX_COLUMNS + 1).count();
    // A line of units just above the data (`s, deg, deg`) belongs to the names above it.
    let units_above = names_line == NamesLine::Detect
        && start >= 2
        && field_count(lines[start - 1].1) == width
        && field_count(lines[start - 2].1) == width
        && is_units_line(lines[start - 1].1, separator);
    let names_index = start.checked_sub(1 + usize::from(units_above));
    let has_names = names_index
        .is_some_and(|i| names_line == NamesLine::First || field_count(lines[i].1) == width);
    let (names, names_line_number, header_end) = match names_index {
        Some(i) if has_names => {
            let (number, line) = lines[i];
            let found = field_count(line);
            if found != width {
                return Err(ImportError::WrongFieldCount {
                    line: number,
                    expected: width,
                    found,
                });
            }
            let names: Vec<String> = fields(line, separator).map(str::to_string).collect();
            (names, number, i)
        }
        _ => {
            let names = (1..=width).map(|n| n.to_string()).collect();
            let number = lines.get(start).map(|(n, _)| *n).unwrap_or(first_line);
            (names, number, start)
        }
    };
    let units = (units_above && has_names).then(|| {
        fields(lines[start - 1].1, separator)
            .map(str::to_string)
            .collect()
    });
    let header_lines = lines[..header_end].to_vec();
    let rows = lines[start..].to_vec();
    if rows.len() > MAX_SAMPLES {
        return Err(ImportError::TooManySamples {
            limit: MAX_SAMPLES,
            found: rows.len(),
        });
    }
    if rows.is_empty() {
        return Err(ImportError::NoData {
            reason: format!("no numeric rows after the column names on line {names_line_number}"),
        });
    }
    Ok(Table {
        header_lines,
        names,
        units,
        text_columns,
        layout,
        rows,
    })
}

/// The values of one wanted column, or the first reason it cannot be read.
pub(crate) type ColumnRead = Result<Vec<f64>, ImportError>;

impl Table<'_> {
    /// The values of the columns `wanted` (0-based, in that order) and the 1-based line of
    /// each row. Cells of other columns are counted, not read. A bad cell in a column
    /// `optional` marks is that column's result; in any other column, the error.
    pub fn read_columns(
        &self,
        wanted: &[usize],
        optional: &[bool],
    ) -> Result<(Vec<ColumnRead>, Vec<usize>), ImportError> {
        read_rows(
            &self.rows,
            self.layout,
            &self.names,
            wanted,
            optional,
            RowShape::Exact,
        )
    }

    /// The first non-empty cell of a column, with its line: an example for a message.
    pub fn first_cell(&self, column: usize) -> Option<(usize, &str)> {
        self.rows.iter().find_map(|&(line, text)| {
            fields(text, self.layout.separator)
                .nth(column)
                .filter(|f| !f.is_empty())
                .map(|f| (line, f))
        })
    }
}

/// The values of the columns `wanted` of `rows` (see [`Table::read_columns`]). An empty cell
/// in a wanted column is a missing value, named by its line and column; with
/// [`RowShape::Ragged`], so is a row that ends before it. `optional[k]` (missing: false)
/// says whether wanted column `k` may fail on its own.
pub(crate) fn read_rows(
    rows: &[(usize, &str)],
    layout: Layout,
    names: &[String],
    wanted: &[usize],
    optional: &[bool],
    shape: RowShape,
) -> Result<(Vec<ColumnRead>, Vec<usize>), ImportError> {
    let width = layout.width;
    let mut slot = vec![None; width];
    for (k, &c) in wanted.iter().enumerate() {
        if let Some(s) = slot.get_mut(c) {
            *s = Some(k);
        }
    }
    let cell = |line, column: usize| Position::Cell {
        line,
        column: column + 1,
        column_name: names.get(column).cloned().unwrap_or_default(),
    };
    // `rows` are lines already in memory (at most the sample limit), not a count from the
    // file: reserving for them is safe and saves the copies of growing.
    let mut columns: Vec<Vec<f64>> = wanted
        .iter()
        .map(|_| Vec::with_capacity(rows.len()))
        .collect();
    let mut failed: Vec<Option<ImportError>> = wanted.iter().map(|_| None).collect();
    let may_fail = |k: usize| optional.get(k).copied().unwrap_or(false);
    let mut row_lines = Vec::with_capacity(rows.len());
    for &(number, line) in rows {
        let mut count = 0;
        let mut last_non_empty = 0;
        for (c, field) in fields(line, layout.separator).enumerate() {
            count = c + 1;
            if !field.is_empty() {
                last_non_empty = c + 1;
            }
            if count > width {
                if shape == RowShape::Exact {
                    break;
                }
                continue;
            }
            let Some(k) = slot[c] else { continue };
            if failed[k].is_some() {
                continue;
            }
            let value = if field.is_empty() {
                Err(ImportError::MissingValue {
                    at: cell(number, c),
                })
            } else {
                parse_cell(field, layout.decimal_comma, number, c, names)
            };
            match value {
                Ok(v) => columns[k].push(v),
                Err(why) if may_fail(k) => failed[k] = Some(why),
                Err(why) => return Err(why),
            }
        }
        let wrong = match shape {
            RowShape::Exact => count != width,
            RowShape::Ragged => last_non_empty > width,
        };
        if wrong {
            return Err(ImportError::WrongFieldCount {
                line: number,
                expected: width,
                found: if shape == RowShape::Exact {
                    fields(line, layout.separator).count()
                } else {
                    last_non_empty
                },
            });
        }
        // A ragged row that ended before a wanted column left it without a value.
        for (k, &c) in wanted.iter().enumerate() {
            if failed[k].is_none() && columns[k].len() <= row_lines.len() {
                let why = ImportError::MissingValue {
                    at: cell(number, c),
                };
                if !may_fail(k) {
                    return Err(why);
                }
                failed[k] = Some(why);
            }
        }
        row_lines.push(number);
    }
    let read = columns
        .into_iter()
        .zip(failed)
        .map(|(values, failed)| match failed {
            Some(why) => Err(why),
            None => Ok(values),
        })
        .collect();
    Ok((read, row_lines))
}

fn parse_cell(
    field: &str,
    decimal_comma: bool,
    line: usize,
    column: usize,
    names: &[String],
) -> Result<f64, ImportError> {
    // The name is cloned only for an error: this runs once per cell of every used column.
    let column_name = || names.get(column).cloned().unwrap_or_default();
    match parse_number(field, decimal_comma) {
        Some(v) if v.is_finite() => Ok(v),
        Some(_) => Err(ImportError::NotFinite {
            at: Position::Cell {
                line,
                column: column + 1,
                column_name: column_name(),
            },
            text: cell_text(field),
        }),
        None => Err(ImportError::NotANumber {
            line,
            column: column + 1,
            column_name: column_name(),
            text: cell_text(field),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all(table: &Table<'_>) -> Vec<Vec<f64>> {
        let wanted: Vec<usize> = (0..table.names.len()).collect();
        let (read, _) = table.read_columns(&wanted, &[]).unwrap();
        read.into_iter().map(Result::unwrap).collect()
    }

    #[test]
    fn decimal_commas_with_semicolons_and_tabs() {
        for text in [
            "t;a;b\n0,01;12,5;3\n0,02;13,5;4\n",
            "t\ta\tb\n0,01\t12,5\t3\n0,02\t13,5\t4\n",
        ] {
            let table = read_table(text, 1, NamesLine::Detect).unwrap();
            assert_eq!(table.names, ["t", "a", "b"]);
            assert_eq!(all(&table)[1], [12.5, 13.5]);
            assert_eq!(table.read_columns(&[0], &[]).unwrap().1, [2, 3]);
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
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        assert_eq!(table.names, ["time", "hip", "knee"]);
        let err = table.read_columns(&[0, 1, 2], &[]).err().unwrap();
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
        // An unused column is not read at all.
        assert!(table.read_columns(&[0, 1], &[]).is_ok());
        // An optional one is read to its first bad cell, and that is its result.
        let (read, lines) = table.read_columns(&[0, 2], &[false, true]).unwrap();
        assert_eq!(lines, [2, 3, 4, 5]);
        assert!(read[0].is_ok());
        assert!(
            matches!(
                read[1],
                Err(ImportError::NotANumber {
                    line: 2,
                    column: 3,
                    ..
                })
            ),
            "{read:?}"
        );
    }

    #[test]
    fn a_column_of_true_and_false_leaves_the_names_and_rows_where_they_are() {
        let text = "# results\nStudy.t,hip,flag,knee\n0.00,1.0,True,5\n0.01,2.0,False,6\n\
                    0.02,3.0,True,7\n0.03,4.0,True,8\n";
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        assert_eq!(table.names, ["Study.t", "hip", "flag", "knee"]);
        assert_eq!(table.text_columns, [2]);
        assert_eq!(table.first_cell(2), Some((3, "True")));
        let (read, lines) = table.read_columns(&[0, 1, 3], &[]).unwrap();
        assert_eq!(lines, [3, 4, 5, 6]);
        assert_eq!(read[2].as_ref().unwrap(), &[5.0, 6.0, 7.0, 8.0]);
        // Asked for, the text column is an error naming its first bad cell.
        let err = table.read_columns(&[2], &[]).err().unwrap();
        assert!(
            matches!(&err, ImportError::NotANumber { line: 3, column: 3, text, .. } if text == "True"),
            "{err:?}"
        );
    }

    #[test]
    fn a_units_line_is_never_the_names() {
        let text = "time,L Hip,L Knee\ns,deg,deg\n0,1,2\n0.01,2,3\n0.02,3,4\n";
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        assert_eq!(table.names, ["time", "L Hip", "L Knee"]);
        assert_eq!(table.units.as_deref().unwrap(), ["s", "deg", "deg"]);
        let text =
            "time;L Knee;L Knee Moment;Fz\n[s];[deg];[N.m/kg];N\n0;1;2;3\n0,01;2;3;4\n0,02;2;3;4\n";
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        assert_eq!(table.names, ["time", "L Knee", "L Knee Moment", "Fz"]);
        // Names are not units, even short ones.
        let text = "t,hip,knee\n0,1,2\n0.01,2,3\n0.02,3,4\n";
        let table = read_table(text, 1, NamesLine::Detect).unwrap();
        assert_eq!(table.names, ["t", "hip", "knee"]);
        assert!(table.units.is_none());
    }

    #[test]
    fn an_overlong_line_is_refused_before_it_is_split() {
        let text = format!("t,a\n0,{}\n", "1".repeat(MAX_LINE_BYTES + 1));
        let err = read_table(&text, 1, NamesLine::Detect).err().unwrap();
        assert!(
            matches!(err, ImportError::LineTooLong { line: 2, .. }),
            "{err:?}"
        );
    }

    #[test]
    fn a_table_wider_than_the_column_limit_is_refused() {
        let row = vec!["1"; MAX_COLUMNS + 1].join(",");
        let text = format!("{row}\n{row}\n{row}\n");
        let err = read_table(&text, 1, NamesLine::Detect).err().unwrap();
        assert!(
            matches!(err, ImportError::TooManyColumns { line: 3, .. }),
            "{err:?}"
        );
    }
}
