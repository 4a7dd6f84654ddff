//! A JSON Schema validator for exactly the keywords the project's schemas use
//! (`docs/scene.schema.json`, `docs/output.schema.json`), with draft 2020-12 semantics; it
//! panics on any other keyword, so a schema edit that needs more cannot be silently ignored.
//!
//! The `jsonschema` crate was considered: with default features off it still pulls 53
//! crates the workspace does not have (the ICU/IDNA stack with three derive macros,
//! fancy-regex, uuid-simd, ahash, parking_lot), far more compile time than this check
//! deserves. `nbv-cli`'s integration tests include this file too (`#[path]`), so both
//! schemas are held by one validator.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, dead_code)] // Test code.

use serde_json::Value;

/// Keywords that only annotate (no effect on validity).
const ANNOTATIONS: &[&str] = &["$schema", "$id", "$defs", "title", "description", "default"];

/// A validator for one schema document (local `$ref`s resolve inside it).
pub(crate) struct Validator<'s> {
    root: &'s Value,
}

impl<'s> Validator<'s> {
    pub(crate) fn new(root: &'s Value) -> Self {
        Self { root }
    }

    /// Every violation, as `instance path: reason`; empty when valid.
    pub(crate) fn errors(&self, instance: &Value) -> Vec<String> {
        let mut out = Vec::new();
        self.check(self.root, instance, "", &mut out);
        out
    }

    fn is_valid(&self, schema: &Value, instance: &Value) -> bool {
        let mut out = Vec::new();
        self.check(schema, instance, "", &mut out);
        out.is_empty()
    }

    fn resolve(&self, reference: &str) -> &'s Value {
        let pointer = reference
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("only local $ref is supported, got {reference:?}"));
        self.root
            .pointer(pointer)
            .unwrap_or_else(|| panic!("$ref {reference:?} does not resolve"))
    }

    fn check(&self, schema: &Value, instance: &Value, path: &str, out: &mut Vec<String>) {
        let schema = match schema {
            Value::Bool(true) => return,
            Value::Bool(false) => {
                out.push(format!("{path}: no value is allowed here"));
                return;
            }
            Value::Object(map) => map,
            other => panic!("a schema must be an object or a boolean, got {other}"),
        };
        let mut fail = |reason: String| out.push(format!("{path}: {reason}"));
        let mut nested = Vec::new();
        for (keyword, value) in schema {
            match keyword.as_str() {
                k if ANNOTATIONS.contains(&k) => {}
                "$ref" => {
                    let target = self.resolve(value.as_str().expect("$ref is a string"));
                    self.check(target, instance, path, &mut nested);
                }
                "type" => {
                    let allowed: Vec<&str> = match value {
                        Value::String(t) => vec![t.as_str()],
                        Value::Array(ts) => ts.iter().map(|t| t.as_str().unwrap()).collect(),
                        other => panic!("bad type keyword {other}"),
                    };
                    if !allowed.iter().any(|t| has_type(instance, t)) {
                        fail(format!("expected type {allowed:?}, got {instance}"));
                    }
                }
                "const" => {
                    if !json_equal(value, instance) {
                        fail(format!("expected the constant {value}, got {instance}"));
                    }
                }
                "enum" => {
                    let options = value.as_array().expect("enum is an array");
                    if !options.iter().any(|o| json_equal(o, instance)) {
                        fail(format!("{instance} is not one of {value}"));
                    }
                }
                "minimum" | "maximum" | "exclusiveMinimum" | "exclusiveMaximum" => {
                    let bound = value.as_f64().expect("a numeric bound");
                    if let Some(x) = instance.as_f64() {
                        let ok = match keyword.as_str() {
                            "minimum" => x >= bound,
                            "maximum" => x <= bound,
                            "exclusiveMinimum" => x > bound,
                            _ => x < bound,
                        };
                        if !ok {
                            fail(format!("{x} violates {keyword} {bound}"));
                        }
                    }
                }
                "minLength" | "maxLength" => {
                    let bound = value.as_u64().expect("a length") as usize;
                    if let Some(s) = instance.as_str() {
                        let n = s.chars().count();
                        if (keyword == "minLength" && n < bound)
                            || (keyword == "maxLength" && n > bound)
                        {
                            fail(format!("length {n} violates {keyword} {bound}"));
                        }
                    }
                }
                "minItems" | "maxItems" => {
                    let bound = value.as_u64().expect("a count") as usize;
                    if let Some(items) = instance.as_array() {
                        let n = items.len();
                        if (keyword == "minItems" && n < bound)
                            || (keyword == "maxItems" && n > bound)
                        {
                            fail(format!("{n} items violate {keyword} {bound}"));
                        }
                    }
                }
                "items" => {
                    if let Some(items) = instance.as_array() {
                        for (i, item) in items.iter().enumerate() {
                            self.check(value, item, &format!("{path}/{i}"), &mut nested);
                        }
                    }
                }
                "required" => {
                    if let Some(object) = instance.as_object() {
                        for name in value.as_array().expect("required is an array") {
                            let name = name.as_str().expect("required names are strings");
                            if !object.contains_key(name) {
                                fail(format!("missing required property {name:?}"));
                            }
                        }
                    }
                }
                "properties" => {
                    if let Some(object) = instance.as_object() {
                        let properties = value.as_object().expect("properties is an object");
                        for (name, sub) in properties {
                            if let Some(v) = object.get(name) {
                                self.check(sub, v, &format!("{path}/{name}"), &mut nested);
                            }
                        }
                    }
                }
                "additionalProperties" => {
                    if let Some(object) = instance.as_object() {
                        let known = schema.get("properties").and_then(Value::as_object);
                        for (name, v) in object {
                            if known.is_some_and(|k| k.contains_key(name)) {
                                continue;
                            }
                            let sub_path = format!("{path}/{name}");
                            if value == &Value::Bool(false) {
                                nested.push(format!("{sub_path}: unknown property"));
                            } else {
                                self.check(value, v, &sub_path, &mut nested);
                            }
                        }
                    }
                }
                "allOf" | "anyOf" | "oneOf" => {
                    let branches = value.as_array().expect("a list of schemas");
                    let passing = branches
                        .iter()
                        .filter(|b| self.is_valid(b, instance))
                        .count();
                    let ok = match keyword.as_str() {
                        "allOf" => passing == branches.len(),
                        "anyOf" => passing >= 1,
                        _ => passing == 1,
                    };
                    if !ok {
                        fail(format!(
                            "{keyword}: {passing} of {} branches match",
                            branches.len()
                        ));
                    }
                }
                "not" => {
                    if self.is_valid(value, instance) {
                        fail(format!("matches the schema under \"not\": {value}"));
                    }
                }
                other => panic!("keyword {other:?} is not implemented by this test's validator"),
            }
        }
        out.append(&mut nested);
    }
}

/// JSON Schema's type test (an integer is any number with no fractional part).
fn has_type(instance: &Value, type_name: &str) -> bool {
    match type_name {
        "null" => instance.is_null(),
        "boolean" => instance.is_boolean(),
        "string" => instance.is_string(),
        "array" => instance.is_array(),
        "object" => instance.is_object(),
        "number" => instance.is_number(),
        "integer" => {
            instance.is_i64()
                || instance.is_u64()
                || instance
                    .as_f64()
                    .is_some_and(|x| x.is_finite() && x.fract() == 0.0)
        }
        other => panic!("unknown type {other:?}"),
    }
}

/// Equality as JSON Schema defines it: numbers by value (1 == 1.0).
fn json_equal(a: &Value, b: &Value) -> bool {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x.as_f64() == y.as_f64(),
        (Value::Array(x), Value::Array(y)) => {
            x.len() == y.len() && x.iter().zip(y).all(|(p, q)| json_equal(p, q))
        }
        (Value::Object(x), Value::Object(y)) => {
            x.len() == y.len()
                && x.iter()
                    .all(|(k, v)| y.get(k).is_some_and(|w| json_equal(v, w)))
        }
        _ => a == b,
    }
}
