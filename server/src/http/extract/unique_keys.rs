//! JSON read with every object's keys unique. serde_json keeps the last of two equal keys, so
//! `{"role": "viewer", "role": "admin"}` made an admin token (issue 19, item 4): a client's
//! JSON and the server's reading of it must not disagree. A duplicate is an error naming its
//! path (`profile.adjustable[0].step_mm`).

use std::cell::RefCell;
use std::fmt;

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use serde_json::{Map, Value};

/// Why a body was not read: its syntax, or a key given twice (its path).
pub enum Unreadable {
    Syntax(serde_json::Error),
    DuplicateKey {
        path: String,
        error: serde_json::Error,
    },
}

/// Reads `bytes` as one JSON value whose objects have unique keys.
pub fn from_slice(bytes: &[u8]) -> Result<Value, Unreadable> {
    let duplicate = RefCell::new(None);
    let mut reader = serde_json::Deserializer::from_slice(bytes);
    let read = Unique {
        duplicate: &duplicate,
        path: String::new(),
    }
    .deserialize(&mut reader)
    .and_then(|value| reader.end().map(|()| value));
    read.map_err(|error| match duplicate.into_inner() {
        Some(path) => Unreadable::DuplicateKey { path, error },
        None => Unreadable::Syntax(error),
    })
}

/// The seed and visitor: the value at `path`, noting the first duplicate key.
struct Unique<'a> {
    duplicate: &'a RefCell<Option<String>>,
    path: String,
}

impl Unique<'_> {
    fn child(&self, part: &str) -> Self {
        let path = match (self.path.is_empty(), part.starts_with('[')) {
            (true, _) | (false, true) => format!("{}{part}", self.path),
            (false, false) => format!("{}.{part}", self.path),
        };
        Unique {
            duplicate: self.duplicate,
            path,
        }
    }
}

impl<'de> DeserializeSeed<'de> for Unique<'_> {
    type Value = Value;

    fn deserialize<D: de::Deserializer<'de>>(self, deserializer: D) -> Result<Value, D::Error> {
        deserializer.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Unique<'_> {
    type Value = Value;

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<Value, E> {
        Ok(Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_u64<E>(self, v: u64) -> Result<Value, E> {
        Ok(Value::from(v))
    }

    fn visit_f64<E>(self, v: f64) -> Result<Value, E> {
        Ok(serde_json::Number::from_f64(v).map_or(Value::Null, Value::Number))
    }

    fn visit_str<E>(self, v: &str) -> Result<Value, E> {
        Ok(Value::String(v.to_string()))
    }

    fn visit_string<E>(self, v: String) -> Result<Value, E> {
        Ok(Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_none<E>(self) -> Result<Value, E> {
        Ok(Value::Null)
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Value, A::Error> {
        let mut items = Vec::new();
        while let Some(item) = seq.next_element_seed(self.child(&format!("[{}]", items.len())))? {
            items.push(item);
        }
        Ok(Value::Array(items))
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Value, A::Error> {
        let mut object = Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let child = self.child(&key);
            if object.contains_key(&key) {
                let message = format!("the key `{}` is given twice", child.path);
                *self.duplicate.borrow_mut() = Some(child.path);
                return Err(de::Error::custom(message));
            }
            let value = map.next_value_seed(child)?;
            object.insert(key, value);
        }
        Ok(Value::Object(object))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn a_key_given_twice_is_named_with_its_path() {
        for (text, path) in [
            (r#"{"role":"viewer","role":"admin"}"#, "role"),
            (r#"{"a":{"b":1,"b":2}}"#, "a.b"),
            (r#"{"list":[{"x":1},{"x":1,"x":2}]}"#, "list[1].x"),
        ] {
            match from_slice(text.as_bytes()) {
                Err(Unreadable::DuplicateKey { path: found, .. }) => assert_eq!(found, path),
                _ => panic!("{text} was read"),
            }
        }
    }

    #[test]
    fn unique_keys_read_as_serde_json_reads_them() {
        let text = r#"{"a":[1,-2,3.5,true,null,"x"],"b":{"c":{}},"d":18446744073709551615}"#;
        let Ok(value) = from_slice(text.as_bytes()) else {
            panic!("not read");
        };
        assert_eq!(value, serde_json::from_str::<Value>(text).unwrap());
        assert_eq!(value["a"][2], json!(3.5));
        assert!(matches!(
            from_slice(b"{\"a\":1} trailing"),
            Err(Unreadable::Syntax(_))
        ));
        assert!(matches!(from_slice(b"{\"a\":"), Err(Unreadable::Syntax(_))));
    }
}
