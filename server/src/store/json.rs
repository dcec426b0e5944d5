//! JSON columns, typed: a [`JsonText<T>`] is the text of a column that holds a `T` as JSON.
//! The store reads and writes the text as it is; the type says what it holds, and
//! [`JsonText::parse`] reads it where the caller chooses. A recording's analysis is megabytes
//! of JSON: it is parsed on the executor's threads by the fit that needs it, not on the async
//! runtime by the query, and a view sends the stored text as it is without parsing it.

use std::fmt;
use std::marker::PhantomData;

use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::value::RawValue;

/// The JSON text of a `T`.
pub struct JsonText<T> {
    text: String,
    of: PhantomData<fn() -> T>,
}

impl<T> JsonText<T> {
    /// The stored text, as it is.
    pub fn as_str(&self) -> &str {
        &self.text
    }

    /// The stored text as a raw JSON value, to embed in an answer without parsing it again
    /// (checked to be JSON: a scan, not a parse into values).
    pub fn raw(&self) -> Result<&RawValue, serde_json::Error> {
        serde_json::from_str(&self.text)
    }
}

impl<T: Serialize> JsonText<T> {
    /// `value` as JSON. A non-finite number is refused (serde_json would write `null`, and
    /// the value would not read back as itself).
    pub fn of(value: &T) -> Result<JsonText<T>, serde_json::Error> {
        Ok(JsonText {
            text: serde_json::to_string(value)?,
            of: PhantomData,
        })
    }
}

impl<T: DeserializeOwned> JsonText<T> {
    pub fn parse(&self) -> Result<T, serde_json::Error> {
        serde_json::from_str(&self.text)
    }
}

/// Bound as the text it is (for any database whose text columns take a `String`).
impl<T, DB: sqlx::Database> sqlx::Type<DB> for JsonText<T>
where
    String: sqlx::Type<DB>,
{
    fn type_info() -> DB::TypeInfo {
        <String as sqlx::Type<DB>>::type_info()
    }
}

impl<'q, T, DB: sqlx::Database> sqlx::Encode<'q, DB> for JsonText<T>
where
    String: sqlx::Encode<'q, DB>,
{
    fn encode_by_ref(
        &self,
        buf: &mut DB::ArgumentBuffer,
    ) -> Result<sqlx::encode::IsNull, sqlx::error::BoxDynError> {
        self.text.encode_by_ref(buf)
    }
}

/// What a column gives (`#[sqlx(try_from = "String")]` on a row's field).
impl<T> From<String> for JsonText<T> {
    fn from(text: String) -> JsonText<T> {
        JsonText {
            text,
            of: PhantomData,
        }
    }
}

impl<T> Clone for JsonText<T> {
    fn clone(&self) -> JsonText<T> {
        JsonText::from(self.text.clone())
    }
}

impl<T> PartialEq for JsonText<T> {
    fn eq(&self, other: &JsonText<T>) -> bool {
        self.text == other.text
    }
}

impl<T> fmt::Debug for JsonText<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // A column may be megabytes: its size, not its text.
        write!(
            f,
            "JsonText<{}>({} bytes)",
            std::any::type_name::<T>(),
            self.text.len()
        )
    }
}
