//! Run-time values (spec §7.6) and how they meet declared types, JSON and humans.
//!
//! A value is plain data: the model's `nil`, booleans, numbers (all `f64`, as in the compiled
//! model), strings, arrays and structs (fields in a stable order). Struct equality ignores the
//! order of fields.

use lf_model::model::{BaseType, Type};
use std::fmt;

#[derive(Clone, Debug, Default)]
pub enum Value {
    #[default]
    Nil,
    Bool(bool),
    Number(f64),
    String(String),
    Array(Vec<Value>),
    /// Fields in insertion order; a field that is `nil` is absent.
    Struct(Vec<(String, Value)>),
}

impl PartialEq for Value {
    fn eq(&self, other: &Value) -> bool {
        match (self, other) {
            (Value::Nil, Value::Nil) => true,
            (Value::Bool(a), Value::Bool(b)) => a == b,
            (Value::Number(a), Value::Number(b)) => a == b,
            (Value::String(a), Value::String(b)) => a == b,
            (Value::Array(a), Value::Array(b)) => a == b,
            (Value::Struct(a), Value::Struct(b)) => {
                a.len() == b.len() && a.iter().all(|(k, v)| other.field(k) == Some(v))
            }
            _ => false,
        }
    }
}

impl Value {
    pub fn is_nil(&self) -> bool {
        matches!(self, Value::Nil)
    }

    /// Lua truthiness: everything but `nil` and `false`.
    pub fn truthy(&self) -> bool {
        !matches!(self, Value::Nil | Value::Bool(false))
    }

    pub fn field(&self, name: &str) -> Option<&Value> {
        match self {
            Value::Struct(fields) => fields.iter().find(|(k, _)| k == name).map(|(_, v)| v),
            _ => None,
        }
    }

    /// What kind of value this is, in messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Value::Nil => "nil",
            Value::Bool(_) => "a boolean",
            Value::Number(_) => "a number",
            Value::String(_) => "a string",
            Value::Array(_) => "an array",
            Value::Struct(_) => "a struct",
        }
    }

    /// `over` merged onto `self` (spec §7.2.4): fields of `over` win, recursively for structs;
    /// a `nil` in `over` keeps the default.
    pub fn merged(self, over: Value) -> Value {
        match (self, over) {
            (base, Value::Nil) => base,
            (Value::Struct(mut base), Value::Struct(over)) => {
                for (name, value) in over {
                    match base.iter_mut().find(|(k, _)| *k == name) {
                        Some(slot) => slot.1 = std::mem::take(&mut slot.1).merged(value),
                        None => base.push((name, value)),
                    }
                }
                Value::Struct(base)
            }
            (_, over) => over,
        }
    }

    pub fn to_json(&self) -> serde_json::Value {
        match self {
            Value::Nil => serde_json::Value::Null,
            Value::Bool(b) => serde_json::Value::Bool(*b),
            Value::Number(n) => number_json(*n),
            Value::String(s) => serde_json::Value::String(s.clone()),
            Value::Array(items) => items.iter().map(Value::to_json).collect(),
            Value::Struct(fields) => serde_json::Value::Object(
                fields
                    .iter()
                    .map(|(k, v)| (k.clone(), v.to_json()))
                    .collect(),
            ),
        }
    }

    /// A JSON value as a run-time value; `null` fields of objects are left out.
    pub fn from_json(json: &serde_json::Value) -> Value {
        match json {
            serde_json::Value::Null => Value::Nil,
            serde_json::Value::Bool(b) => Value::Bool(*b),
            serde_json::Value::Number(n) => Value::Number(n.as_f64().unwrap_or(f64::NAN)),
            serde_json::Value::String(s) => Value::String(s.clone()),
            serde_json::Value::Array(items) => {
                Value::Array(items.iter().map(Value::from_json).collect())
            }
            serde_json::Value::Object(fields) => Value::Struct(
                fields
                    .iter()
                    .filter(|(_, v)| !v.is_null())
                    .map(|(k, v)| (k.clone(), Value::from_json(v)))
                    .collect(),
            ),
        }
    }
}

/// Whole numbers print without a fraction (`120`, not `120.0`), like the compiled model.
fn number_json(n: f64) -> serde_json::Value {
    if n.fract() == 0.0 && n.abs() < 9.0e15 {
        serde_json::Value::from(n as i64)
    } else {
        serde_json::Number::from_f64(n)
            .map(serde_json::Value::Number)
            .unwrap_or(serde_json::Value::Null)
    }
}

/// Values print as compact JSON (`{"error_cause":"x"}`), `nil` as `nil`.
impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Nil => f.write_str("nil"),
            other => write!(f, "{}", other.to_json()),
        }
    }
}

/// Why a value does not fit a type: the path of the offending part and what was wrong.
#[derive(Clone, PartialEq, Debug)]
pub struct Misfit {
    /// `.pose[3]`-style path below the value's own name (empty: the value itself).
    pub path: String,
    pub message: String,
}

impl fmt::Display for Misfit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// How `nil` is judged by [`fits`].
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Nil {
    /// `nil` fits every type (results, variables, child parameters).
    Allowed,
    /// Every part the type asks for must be present: a root's parameter (spec §7.2.4).
    Rejected,
}

/// Checks that `value` fits `ty` (spec §7.6): numbers into `float` (and `int` when whole),
/// strings, booleans, arrays of the declared length, structs with only declared fields.
pub fn fits(value: &Value, ty: &Type, nil: Nil) -> Result<(), Misfit> {
    let mut path = String::new();
    fits_at(value, ty, nil, &mut path)
}

fn fits_at(value: &Value, ty: &Type, nil: Nil, path: &mut String) -> Result<(), Misfit> {
    let misfit = |path: &str, message: String| Misfit {
        path: path.to_string(),
        message,
    };
    match (value, ty) {
        (Value::Nil, _) => match nil {
            Nil::Allowed => Ok(()),
            Nil::Rejected => Err(misfit(
                path,
                format!("is missing ({} expected)", type_name(ty)),
            )),
        },
        (Value::Number(n), Type::Base(BaseType::Int)) => {
            if n.fract() == 0.0 {
                Ok(())
            } else {
                Err(misfit(path, format!("is {n}, which does not fit `int`")))
            }
        }
        (Value::Number(_), Type::Base(BaseType::Float))
        | (Value::String(_), Type::Base(BaseType::String))
        | (Value::Bool(_), Type::Base(BaseType::Bool)) => Ok(()),
        (
            Value::Array(items),
            Type::Array {
                length,
                element_type,
            },
        ) => {
            if let Some(length) = length {
                if items.len() as u64 != *length {
                    return Err(misfit(
                        path,
                        format!(
                            "has {} items, `{}` wants {length}",
                            items.len(),
                            type_name(ty)
                        ),
                    ));
                }
            }
            for (i, item) in items.iter().enumerate() {
                let len = path.len();
                path.push_str(&format!("[{}]", i + 1));
                fits_at(item, element_type, nil, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        // An empty Lua table is an empty array as much as an empty struct.
        (Value::Struct(fields), Type::Array { .. }) if fields.is_empty() => {
            fits_at(&Value::Array(Vec::new()), ty, nil, path)
        }
        (Value::Array(items), Type::Struct(_)) if items.is_empty() => {
            fits_at(&Value::Struct(Vec::new()), ty, nil, path)
        }
        (Value::Struct(fields), Type::Struct(declared)) => {
            for (name, _) in fields {
                if !declared.contains_key(name) {
                    return Err(misfit(
                        &format!("{path}.{name}"),
                        format!("is not a field of `{}`", type_name(ty)),
                    ));
                }
            }
            for (name, field_type) in declared.iter() {
                let len = path.len();
                path.push('.');
                path.push_str(name);
                let field = value.field(name).unwrap_or(&Value::Nil);
                fits_at(field, field_type, nil, path)?;
                path.truncate(len);
            }
            Ok(())
        }
        (value, ty) => Err(misfit(
            path,
            format!("is {}, `{}` expected", value.kind(), type_name(ty)),
        )),
    }
}

/// The plainest value of a type: zeros, empty strings, `false`, arrays of their declared length
/// (unsized ones empty). A starting point for parameters of generated or large machines.
pub fn zero(ty: &Type) -> Value {
    match ty {
        Type::Base(BaseType::Int | BaseType::Float) => Value::Number(0.0),
        Type::Base(BaseType::String) => Value::String(String::new()),
        Type::Base(BaseType::Bool) => Value::Bool(false),
        Type::Array {
            length,
            element_type,
        } => Value::Array(vec![zero(element_type); length.unwrap_or(0) as usize]),
        Type::Struct(fields) => Value::Struct(
            fields
                .iter()
                .map(|(name, field)| (name.to_string(), zero(field)))
                .collect(),
        ),
    }
}

/// A type as the language writes it, shortened for messages.
pub fn type_name(ty: &Type) -> String {
    match ty {
        Type::Base(base) => base.as_str().to_string(),
        Type::Array {
            length,
            element_type,
        } => match length {
            Some(n) => format!("[{n}]{}", type_name(element_type)),
            None => format!("[]{}", type_name(element_type)),
        },
        Type::Struct(fields) => {
            let mut text = String::from("{");
            for (i, (name, field)) in fields.iter().enumerate() {
                if i == 3 {
                    text.push_str(" …");
                    break;
                }
                text.push_str(&format!(" {} {name};", type_name(field)));
            }
            text.push_str(" }");
            text
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lf_model::model::Map;

    fn struct_type(fields: &[(&str, Type)]) -> Type {
        Type::Struct(
            fields
                .iter()
                .cloned()
                .map(|(k, t)| (k.to_string(), t))
                .collect::<Map<_>>(),
        )
    }

    #[test]
    fn merging_keeps_defaults_under_user_fields() {
        let default = Value::from_json(&serde_json::json!({"a": 1, "b": {"c": 2, "d": 3}}));
        let user = Value::from_json(&serde_json::json!({"b": {"d": 4}}));
        let merged = default.merged(user);
        assert_eq!(
            merged.to_json(),
            serde_json::json!({"a": 1, "b": {"c": 2, "d": 4}})
        );
    }

    #[test]
    fn misfits_name_the_path() {
        let ty = struct_type(&[(
            "pose",
            Type::Array {
                length: Some(2),
                element_type: Box::new(Type::Base(BaseType::Int)),
            },
        )]);
        let value = Value::from_json(&serde_json::json!({"pose": [1, 2.5]}));
        let misfit = fits(&value, &ty, Nil::Allowed).unwrap_err();
        assert_eq!(misfit.path, ".pose[2]");
        let incomplete = Value::Struct(Vec::new());
        assert!(fits(&incomplete, &ty, Nil::Allowed).is_ok());
        let misfit = fits(&incomplete, &ty, Nil::Rejected).unwrap_err();
        assert_eq!(misfit.path, ".pose");
        assert!(misfit.message.contains("missing"));
    }

    #[test]
    fn struct_equality_ignores_field_order() {
        let a = Value::from_json(&serde_json::json!({"x": 1, "y": 2}));
        let b = Value::from_json(&serde_json::json!({"y": 2, "x": 1}));
        assert_eq!(a, b);
    }
}
