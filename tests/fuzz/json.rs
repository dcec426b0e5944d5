//! Strategies for JSON: arbitrary values (nested objects and arrays, long strings, control
//! characters, huge, negative and fractional numbers, the real field names with values of the
//! wrong type), valid bodies with a few things changed, and raw body bytes (valid text with
//! bytes flipped or cut, literals JSON does not have, deep nesting).

use proptest::prelude::*;
use serde_json::{Map, Number, Value};

/// A number as a client might send one: zero, small, fractional, huge, tiny, negative.
pub fn number() -> impl Strategy<Value = Value> {
    prop_oneof![
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        (-1000.0f64..1000.0).prop_map(Value::from),
        prop::sample::select(vec![
            0.0,
            -0.0,
            1e-320,
            5e-324,
            -1e-9,
            1e300,
            -1e300,
            f64::MAX,
            f64::MIN,
            1.5,
            0.5,
            2.5,
            172.0,
            150.0,
            700.0,
            700.0000001,
            149.9999999,
            36000.0,
            36001.0,
            9007199254740993.0,
        ])
        .prop_map(Value::from),
        any::<f64>()
            .prop_filter("finite", |f| f.is_finite())
            .prop_map(Value::from),
    ]
}

/// A string: a real name, a value the service knows, text with control characters, or long.
pub fn string(names: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(names).prop_map(str::to_string),
        prop::sample::select(vec![
            "",
            " ",
            "left",
            "right",
            "both",
            "auto",
            "female",
            "male",
            "other",
            "unknown",
            "default",
            "2026-02-30",
            "2026-13-01",
            "1899-12-31",
            "2100-12-31",
            "2009-01-01",
            "NaN",
            "Infinity",
            "-inf",
            "1e400",
            "null",
            "true",
            "\u{0}",
            "\u{1b}[31m",
            "\u{85}",
            "\u{feff}x",
            " padded ",
            "a\nb",
            "é",
            "😀",
            "x\u{7f}",
        ])
        .prop_map(str::to_string),
        "\\PC{0,40}",
        ".{0,40}",
        (0usize..3000, prop::char::any()).prop_map(|(n, c)| c.to_string().repeat(n)),
        (0usize..12000).prop_map(|n| "x".repeat(n)),
    ]
}

/// Any JSON value, with `names` as likely object keys and string values.
pub fn value(names: &'static [&'static str]) -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        number(),
        string(names).prop_map(Value::String),
    ];
    leaf.prop_recursive(4, 64, 8, move |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..8).prop_map(Value::Array),
            prop::collection::vec((key(names), inner), 0..8)
                .prop_map(|pairs| Value::Object(pairs.into_iter().collect())),
        ]
    })
}

/// An object key: mostly the real field names.
fn key(names: &'static [&'static str]) -> impl Strategy<Value = String> {
    prop_oneof![
        4 => prop::sample::select(names).prop_map(str::to_string),
        1 => string(names),
    ]
}

/// An object whose keys are the real field names (some of them), each with any value.
pub fn object_of(names: &'static [&'static str]) -> impl Strategy<Value = Value> {
    prop::collection::vec(
        (prop::sample::select(names), value(names)),
        0..names.len() + 2,
    )
    .prop_map(|pairs| Value::Object(pairs.into_iter().map(|(k, v)| (k.to_string(), v)).collect()))
}

/// One change to a valid body.
#[derive(Debug, Clone)]
pub enum Change {
    /// Drop the n-th field.
    Remove(usize),
    /// Give the n-th field another value.
    Set(usize, Value),
    /// Add a field (a real name or not).
    Add(String, Value),
    /// Change the n-th field's number: scaled, negated, made a string of itself.
    Number(usize, NumberChange),
}

#[derive(Debug, Clone, Copy)]
pub enum NumberChange {
    Scale(f64),
    Negate,
    AsString,
    AddTiny,
}

pub fn change(names: &'static [&'static str]) -> impl Strategy<Value = Change> {
    prop_oneof![
        any::<usize>().prop_map(Change::Remove),
        (any::<usize>(), value(names)).prop_map(|(i, v)| Change::Set(i, v)),
        (key(names), value(names)).prop_map(|(k, v)| Change::Add(k, v)),
        (
            any::<usize>(),
            prop_oneof![
                prop::sample::select(vec![0.0, 0.001, 0.5, 10.0, 1000.0, 1e200])
                    .prop_map(NumberChange::Scale),
                Just(NumberChange::Negate),
                Just(NumberChange::AsString),
                Just(NumberChange::AddTiny),
            ]
        )
            .prop_map(|(i, c)| Change::Number(i, c)),
    ]
}

/// `body` (an object) with `changes` made; nested objects are changed too when a change lands
/// on one (`base`, `profile`, `geometry`).
pub fn apply(body: &Value, changes: &[Change]) -> Value {
    let mut body = body.clone();
    for change in changes {
        change_object(&mut body, change, 0);
    }
    body
}

fn change_object(body: &mut Value, change: &Change, depth: usize) {
    let Value::Object(map) = body else { return };
    let keys: Vec<String> = map.keys().cloned().collect();
    let pick = |i: usize| (!keys.is_empty()).then(|| keys[i % keys.len()].clone());
    match change {
        Change::Remove(i) => {
            if let Some(k) = pick(*i) {
                // Half the time a change of a nested object's field instead.
                if depth < 2 && i % 2 == 1 && map[&k].is_object() {
                    change_object(map.get_mut(&k).unwrap(), change, depth + 1);
                } else {
                    map.remove(&k);
                }
            }
        }
        Change::Set(i, v) => {
            if let Some(k) = pick(*i) {
                if depth < 2 && i % 2 == 1 && map[&k].is_object() {
                    change_object(map.get_mut(&k).unwrap(), change, depth + 1);
                } else {
                    map.insert(k, v.clone());
                }
            }
        }
        Change::Add(k, v) => {
            map.insert(k.clone(), v.clone());
        }
        Change::Number(i, how) => {
            if let Some(k) = pick(*i) {
                let slot = map.get_mut(&k).unwrap();
                if slot.is_object() && depth < 2 {
                    change_object(slot, change, depth + 1);
                } else if let Some(x) = slot.as_f64() {
                    *slot = match how {
                        NumberChange::Scale(s) => finite(x * s),
                        NumberChange::Negate => finite(-x),
                        NumberChange::AsString => Value::String(slot.to_string()),
                        NumberChange::AddTiny => finite(x + x.abs() * 1e-12 + 1e-300),
                    };
                }
            }
        }
    }
}

/// A number value (JSON has no non-finite numbers: those become the largest finite one).
fn finite(x: f64) -> Value {
    Number::from_f64(x)
        .or_else(|| Number::from_f64(f64::MAX.copysign(x)))
        .map_or(Value::Null, Value::Number)
}

/// Raw body bytes: a valid body written out and then damaged, or text that is not JSON at all.
pub fn raw_body(valid: Vec<Value>) -> impl Strategy<Value = Vec<u8>> {
    let written: Vec<Vec<u8>> = valid.iter().map(|v| v.to_string().into_bytes()).collect();
    let damaged = (
        prop::sample::select(written),
        prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
        prop::option::of(any::<prop::sample::Index>()),
    )
        .prop_map(|(mut bytes, flips, cut)| {
            for (at, byte) in flips {
                let i = at.index(bytes.len());
                bytes[i] = byte;
            }
            if let Some(at) = cut {
                bytes.truncate(at.index(bytes.len() + 1));
            }
            bytes
        });
    prop_oneof![
        4 => damaged,
        1 => prop::sample::select(vec![
            b"{\"height_m\": NaN}".to_vec(),
            b"{\"height_m\": Infinity}".to_vec(),
            b"{\"height_m\": -Infinity}".to_vec(),
            b"{\"thigh_mm\": 1e400}".to_vec(),
            b"{\"samples\": 1e400}".to_vec(),
            b"{\"identifier\": \"a\", \"identifier\": \"b\"}".to_vec(),
            b"{\"identifier\": \"\\ud800\"}".to_vec(),
            b"{\"identifier\": \"\xff\xfe\"}".to_vec(),
            b"\xef\xbb\xbf{}".to_vec(),
            b"{} {}".to_vec(),
            b"".to_vec(),
            b"null".to_vec(),
            b"[]".to_vec(),
            "[".repeat(100_000).into_bytes(),
            format!("{}1{}", "{\"a\":".repeat(200), "}".repeat(200)).into_bytes(),
            format!("{{\"notes\": \"{}\"}}", "\\u0000".repeat(10_000)).into_bytes(),
        ]),
        1 => prop::collection::vec(any::<u8>(), 0..200),
    ]
}

/// Whether `value` holds any number that is not finite (serde_json writes those as `null`
/// when they come from a float, so a `null` where a number was stored is looked for too by
/// the callers).
pub fn numbers(value: &Value, out: &mut Vec<f64>) {
    match value {
        Value::Number(n) => out.push(n.as_f64().unwrap_or(f64::NAN)),
        Value::Array(items) => items.iter().for_each(|v| numbers(v, out)),
        Value::Object(map) => map.values().for_each(|v| numbers(v, out)),
        _ => {}
    }
}

/// An object's field, if `value` is an object.
pub fn field<'a>(value: &'a Value, name: &str) -> Option<&'a Value> {
    value
        .as_object()
        .and_then(|m: &Map<String, Value>| m.get(name))
}

/// A field-name list for [`value`] and its kin: the names given, then a device profile's own
/// (`name` ... `step_mm`, its adjustable ranges' included) and the fourteen dimensions of the
/// linkage (`AB` ... `Ey`): both fuzzed families of bodies carry a profile, and every body with
/// a geometry or a profile's `base` has the dimensions.
macro_rules! with_profile_and_dimensions {
    ($($name:literal),* $(,)?) => {
        &[
            $($name,)*
            "name", "base", "adjustable", "dimension", "min_mm", "max_mm", "step_mm",
            "AB", "BC", "BD", "EC", "DG", "DI", "FG", "FH", "HI", "HM", "Ax", "Ay", "Ex", "Ey",
        ]
    };
}
pub(crate) use with_profile_and_dimensions;
