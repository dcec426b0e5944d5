//! Tagged variants written out: serde's internally tagged enums (`"code": "assembly"` beside
//! the fields of another type) come out of utoipa as `allOf: [{"$ref": X}, {code}]` inside a
//! `oneOf`. The document means the same with the variant as one object (X's properties and
//! `code`), and standard client generators read only that form: openapi-python-client
//! 0.29 could not parse `SweepError`, `DynamicsError`, `FitError` and `ClosestSetting` from the
//! `allOf` (tests/client shows a generated client at work).

use std::collections::BTreeMap;

use utoipa::openapi::schema::{Object, Schema};
use utoipa::openapi::{OpenApi as Document, RefOr};

/// Writes out every `oneOf` alternative of a component schema that is an `allOf` of a
/// reference to a plain object and an inline object.
pub struct TaggedVariants;

impl utoipa::Modify for TaggedVariants {
    fn modify(&self, doc: &mut Document) {
        let Some(components) = doc.components.as_mut() else {
            return;
        };
        let objects = components.schemas.clone();
        for schema in components.schemas.values_mut() {
            let RefOr::T(Schema::OneOf(one_of)) = schema else {
                continue;
            };
            for alternative in &mut one_of.items {
                if let Some(merged) = written_out(alternative, &objects) {
                    *alternative = RefOr::T(Schema::Object(merged));
                }
            }
        }
    }
}

/// `allOf: [{"$ref": X}, {inline}]` as one object, when X is a plain object.
fn written_out(
    alternative: &RefOr<Schema>,
    components: &BTreeMap<String, RefOr<Schema>>,
) -> Option<Object> {
    let RefOr::T(Schema::AllOf(all_of)) = alternative else {
        return None;
    };
    let [RefOr::Ref(reference), RefOr::T(Schema::Object(inline))] = all_of.items.as_slice() else {
        return None;
    };
    let name = reference.ref_location.rsplit('/').next()?;
    let Some(RefOr::T(Schema::Object(base))) = components.get(name) else {
        return None;
    };
    let mut merged = base.clone();
    for (key, property) in &inline.properties {
        merged.properties.insert(key.clone(), property.clone());
    }
    for key in &inline.required {
        if !merged.required.contains(key) {
            merged.required.push(key.clone());
        }
    }
    Some(merged)
}
