//! Lists: a page of rows in insertion order, the opaque cursor of where the next page starts,
//! and "contains" search patterns.

use sqlx::FromRow;
use sqlx::sqlite::SqliteRow;

use super::versioned::Query;
use super::{ClinicId, Store, StoreError};

/// A list position: the internal sequence of the last row returned (lists are oldest
/// first: SQLite's rowid grows with every insert, and rows are never removed). Opaque to
/// clients (hex text).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Cursor {
    pub seq: i64,
}

impl Cursor {
    pub fn encode(&self) -> String {
        self.seq
            .to_string()
            .bytes()
            .map(|b| format!("{b:02x}"))
            .collect()
    }

    /// `None` for anything [`Cursor::encode`] did not write.
    pub fn decode(text: &str) -> Option<Cursor> {
        if !text.len().is_multiple_of(2) || text.len() > 64 {
            return None;
        }
        let bytes: Option<Vec<u8>> = (0..text.len())
            .step_by(2)
            .map(|i| u8::from_str_radix(text.get(i..i + 2)?, 16).ok())
            .collect();
        let digits = String::from_utf8(bytes?).ok()?;
        if !digits.bytes().all(|b| b.is_ascii_digit()) {
            return None;
        }
        Some(Cursor {
            seq: digits.parse().ok()?,
        })
    }
}

/// A page of a list: the rows, and where the next page starts.
#[derive(Debug)]
pub struct Page<T> {
    pub items: Vec<T>,
    pub next: Option<Cursor>,
}

/// Cuts `rows` (fetched with `limit + 1`) to a page.
pub(super) fn page<T>(mut rows: Vec<T>, limit: u32, key: impl Fn(&T) -> Cursor) -> Page<T> {
    let next = if rows.len() > limit as usize {
        rows.truncate(limit as usize);
        rows.last().map(key)
    } else {
        None
    };
    Page { items: rows, next }
}

/// `LIKE` pattern for "contains `q`", with `%`, `_` and `\` escaped.
pub(super) fn contains_pattern(q: &str) -> String {
    let mut p = String::from("%");
    for c in q.chars() {
        if matches!(c, '%' | '_' | '\\') {
            p.push('\\');
        }
        p.push(c);
    }
    p.push('%');
    p
}

/// A row listed under a parent: a patient's sessions, a session's recordings, a recording's
/// fits.
pub trait Child: for<'r> FromRow<'r, SqliteRow> + Send + Unpin {
    /// The rows not deleted of `?1` the clinic under `?2` the parent, from after `?3` the
    /// cursor's position (or NULL), at most `?4`, oldest first.
    #[doc(hidden)]
    const LIST: &'static str;
    fn seq(&self) -> i64;
}

/// Implements [`Child`] for `$row`, a row of `$table` read as `$columns`, under the parent
/// its `$parent_column` names.
macro_rules! child {
    ($row:ty, $table:literal, $parent_column:literal, $columns:expr) => {
        impl crate::store::Child for $row {
            const LIST: &'static str = concat!(
                "SELECT ",
                $columns,
                " FROM ",
                $table,
                " WHERE clinic_id = ?1 AND ",
                $parent_column,
                " = ?2 AND deleted_at IS NULL AND (?3 IS NULL OR rowid > ?3) \
                 ORDER BY rowid LIMIT ?4"
            );
            fn seq(&self) -> i64 {
                self.seq
            }
        }
    };
}
pub(super) use child;

impl Store {
    /// A page of the rows under the parent `parent` of `clinic` (the caller checks the
    /// parent).
    pub async fn children<T: Child>(
        &self,
        clinic: &ClinicId,
        parent: &str,
        limit: u32,
        after: Option<&Cursor>,
    ) -> Result<Page<T>, StoreError> {
        let query = sqlx::query_as(T::LIST).bind(&clinic.0).bind(parent);
        self.page_of(query, limit, after, T::seq).await
    }

    /// A page of the rows `query` lists: its own arguments bound, then the cursor's position
    /// (or NULL) and the page's size plus one.
    pub(super) async fn page_of<'q, T>(
        &self,
        query: Query<'q, T>,
        limit: u32,
        after: Option<&Cursor>,
        seq: fn(&T) -> i64,
    ) -> Result<Page<T>, StoreError>
    where
        T: for<'r> FromRow<'r, SqliteRow> + Send + Unpin,
    {
        let rows = query
            .bind(after.map(|c| c.seq))
            .bind(i64::from(limit) + 1)
            .fetch_all(self.reader())
            .await?;
        Ok(page(rows, limit, |r| Cursor { seq: seq(r) }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cursors_round_trip_and_garbage_is_refused() {
        let c = Cursor { seq: 1234 };
        assert_eq!(c.encode(), "31323334");
        assert_eq!(Cursor::decode(&c.encode()), Some(c));
        assert_eq!(Cursor::decode("zz"), None);
        assert_eq!(Cursor::decode("abc"), None);
        assert_eq!(Cursor::decode("2d31"), None); // "-1"
        assert_eq!(Cursor::decode("6162"), None); // "ab"
    }

    #[test]
    fn like_patterns_escape_wildcards() {
        assert_eq!(contains_pattern("a%b_c\\"), "%a\\%b\\_c\\\\%");
    }
}
