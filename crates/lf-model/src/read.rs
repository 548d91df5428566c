//! Reading compiled JSON back into the model (for decompile and library interfaces).
//!
//! The reader is strict: every key of §5.1 must be present with the right shape and no other
//! keys are allowed, so a file that reads cleanly decompiles without losing anything. Errors
//! carry the line and column of a JSON syntax error, or the path of the offending value
//! (`state.children.tara.state.ports[0].priority`).

use crate::model::{
    Action, BaseType, Body, Child, ClientData, Connection, Expr, Map, Path, Port, Root, State, Type,
};
use serde_json::Value;
use std::fmt::Write as _;

#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
pub enum ReadError {
    /// The bytes are not JSON.
    #[error("invalid JSON at line {line}, column {column}: {message}")]
    Syntax {
        line: usize,
        column: usize,
        message: String,
    },
    /// Valid JSON that is not a compiled state machine.
    #[error("{}: {message}", if path.is_empty() { "top level" } else { path.as_str() })]
    Schema { path: String, message: String },
}

impl ReadError {
    /// The path of a schema error (`""` for the top level or a syntax error).
    pub fn path(&self) -> &str {
        match self {
            ReadError::Syntax { .. } => "",
            ReadError::Schema { path, .. } => path,
        }
    }
}

/// Reads `statemachines/<Root>.json`.
pub fn from_json(bytes: &[u8]) -> Result<Root, ReadError> {
    let value: Value = serde_json::from_slice(bytes).map_err(|error| ReadError::Syntax {
        line: error.line(),
        column: error.column(),
        message: syntax_message(&error),
    })?;
    from_value(&value)
}

/// Converts an already parsed JSON value.
pub fn from_value(value: &Value) -> Result<Root, ReadError> {
    let mut reader = Reader {
        path: String::new(),
    };
    reader.root(value)
}

/// serde_json's message without its trailing " at line L column C".
fn syntax_message(error: &serde_json::Error) -> String {
    let text = error.to_string();
    match text.rfind(" at line ") {
        Some(at) => text[..at].to_string(),
        None => text,
    }
}

fn kind(value: &Value) -> &'static str {
    match value {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

type Object = serde_json::Map<String, Value>;

struct Reader {
    /// The current path; segments are appended and truncated again.
    path: String,
}

impl Reader {
    fn error(&self, message: impl Into<String>) -> ReadError {
        ReadError::Schema {
            path: self.path.clone(),
            message: message.into(),
        }
    }

    /// Runs `f` with `.key` appended to the path.
    fn key<T>(
        &mut self,
        key: &str,
        f: impl FnOnce(&mut Self) -> Result<T, ReadError>,
    ) -> Result<T, ReadError> {
        let len = self.path.len();
        if !self.path.is_empty() {
            self.path.push('.');
        }
        self.path.push_str(key);
        let result = f(self);
        self.path.truncate(len);
        result
    }

    /// Runs `f` with `[index]` appended to the path.
    fn index<T>(
        &mut self,
        index: usize,
        f: impl FnOnce(&mut Self) -> Result<T, ReadError>,
    ) -> Result<T, ReadError> {
        let len = self.path.len();
        let _ = write!(self.path, "[{index}]");
        let result = f(self);
        self.path.truncate(len);
        result
    }

    fn object<'v>(&self, value: &'v Value, what: &str) -> Result<&'v Object, ReadError> {
        value.as_object().ok_or_else(|| {
            self.error(format!(
                "expected {what} (an object), found {}",
                kind(value)
            ))
        })
    }

    /// Checks that `object` has exactly the keys `keys`.
    fn exact_keys(&self, object: &Object, keys: &[&str], what: &str) -> Result<(), ReadError> {
        for key in keys {
            if !object.contains_key(*key) {
                return Err(self.error(format!("{what} lacks the key `{key}`")));
            }
        }
        for key in object.keys() {
            if !keys.contains(&key.as_str()) {
                return Err(self.error(format!("unexpected key `{key}` in {what}")));
            }
        }
        Ok(())
    }

    fn field<'v, T>(
        &mut self,
        object: &'v Object,
        key: &str,
        f: impl FnOnce(&mut Self, &'v Value) -> Result<T, ReadError>,
    ) -> Result<T, ReadError> {
        match object.get(key) {
            Some(value) => self.key(key, |r| f(r, value)),
            None => Err(self.error(format!("missing key `{key}`"))),
        }
    }

    fn string(&self, value: &Value) -> Result<String, ReadError> {
        value
            .as_str()
            .map(str::to_string)
            .ok_or_else(|| self.error(format!("expected a string, found {}", kind(value))))
    }

    fn optional_string(&self, value: &Value) -> Result<Option<String>, ReadError> {
        match value {
            Value::Null => Ok(None),
            Value::String(text) => Ok(Some(text.clone())),
            other => Err(self.error(format!("expected a string or null, found {}", kind(other)))),
        }
    }

    fn unsigned(&self, value: &Value) -> Result<u64, ReadError> {
        value.as_u64().ok_or_else(|| {
            self.error(format!(
                "expected a whole number ≥ 0, found {}",
                describe(value)
            ))
        })
    }

    fn array<'v>(&self, value: &'v Value) -> Result<&'v Vec<Value>, ReadError> {
        value
            .as_array()
            .ok_or_else(|| self.error(format!("expected an array, found {}", kind(value))))
    }

    fn list<T>(
        &mut self,
        value: &Value,
        mut f: impl FnMut(&mut Self, &Value) -> Result<T, ReadError>,
    ) -> Result<Vec<T>, ReadError> {
        let items = self.array(value)?;
        let mut out = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            out.push(self.index(i, |r| f(r, item))?);
        }
        Ok(out)
    }

    fn map<T>(
        &mut self,
        value: &Value,
        what: &str,
        mut f: impl FnMut(&mut Self, &Value) -> Result<T, ReadError>,
    ) -> Result<Map<T>, ReadError> {
        let object = self.object(value, what)?;
        let mut out = Map::new();
        for (key, item) in object {
            let item = self.key(key, |r| f(r, item))?;
            out.insert(key.clone(), item);
        }
        Ok(out)
    }

    fn root(&mut self, value: &Value) -> Result<Root, ReadError> {
        let object = self.object(value, "a state machine")?;
        let (parameter, body, client_data) = self.machine(object, "a state machine")?;
        Ok(Root {
            parameter,
            body,
            client_data,
        })
    }

    /// `{parameter, state|link, clientData}`.
    fn machine(
        &mut self,
        object: &Object,
        what: &str,
    ) -> Result<(Expr, Body, ClientData), ReadError> {
        let body_key = if object.contains_key("link") {
            "link"
        } else {
            "state"
        };
        self.exact_keys(object, &["parameter", body_key, "clientData"], what)?;
        let parameter = self.field(object, "parameter", |r, v| r.expr(v))?;
        let body = if body_key == "link" {
            Body::Link(self.field(object, "link", |r, v| r.string(v))?)
        } else {
            Body::State(Box::new(self.field(object, "state", |r, v| r.state(v))?))
        };
        let client_data = self.field(object, "clientData", |r, v| r.client_data(v))?;
        Ok((parameter, body, client_data))
    }

    fn client_data(&mut self, value: &Value) -> Result<ClientData, ReadError> {
        self.map(value, "clientData", |r, v| r.expr(v))
    }

    fn state(&mut self, value: &Value) -> Result<State, ReadError> {
        let object = self.object(value, "a state")?;
        self.exact_keys(
            object,
            &[
                "entry",
                "variableType",
                "children",
                "exit",
                "connections",
                "actions",
                "ports",
                "resultType",
                "parameterType",
                "first",
            ],
            "a state",
        )?;
        Ok(State {
            entry: self.field(object, "entry", |r, v| r.optional_string(v))?,
            variable_type: self.field(object, "variableType", |r, v| r.ty(v))?,
            children: self.field(object, "children", |r, v| {
                r.map(v, "children", |r, v| r.child(v))
            })?,
            exit: self.field(object, "exit", |r, v| r.optional_string(v))?,
            connections: self.field(object, "connections", |r, v| {
                r.list(v, |r, v| r.connection(v))
            })?,
            actions: self.field(object, "actions", |r, v| r.list(v, |r, v| r.action(v)))?,
            ports: self.field(object, "ports", |r, v| r.list(v, |r, v| r.port(v)))?,
            result_type: self.field(object, "resultType", |r, v| r.ty(v))?,
            parameter_type: self.field(object, "parameterType", |r, v| r.ty(v))?,
            first: self.field(object, "first", |r, v| r.optional_string(v))?,
        })
    }

    fn child(&mut self, value: &Value) -> Result<Child, ReadError> {
        let object = self.object(value, "a child")?;
        if object.contains_key("barrier") {
            self.exact_keys(object, &["barrier", "clientData"], "a barrier")?;
            let barrier = self.field(object, "barrier", |_, v| Ok(v.clone()))?;
            if !barrier.is_null() {
                return Err(self.key("barrier", |r| {
                    Err(r.error(format!("expected null, found {}", kind(&barrier))))
                })?);
            }
            let client_data = self.field(object, "clientData", |r, v| r.client_data(v))?;
            return Ok(Child::Barrier { client_data });
        }
        let (parameter, body, client_data) = self.machine(object, "a child")?;
        Ok(Child::Machine {
            parameter,
            body,
            client_data,
        })
    }

    fn connection(&mut self, value: &Value) -> Result<Connection, ReadError> {
        let object = self.object(value, "a connection")?;
        let keys: &[&str] = if object.contains_key("port") {
            &["source", "destination", "port"]
        } else {
            &["source", "destination"]
        };
        self.exact_keys(object, keys, "a connection")?;
        Ok(Connection {
            source: self.field(object, "source", |r, v| r.string(v))?,
            destination: self.field(object, "destination", |r, v| r.string(v))?,
            port: match object.get("port") {
                Some(_) => Some(self.field(object, "port", |r, v| r.string(v))?),
                None => None,
            },
        })
    }

    fn action(&mut self, value: &Value) -> Result<Action, ReadError> {
        let object = self.object(value, "an action")?;
        self.exact_keys(object, &["condition", "function"], "an action")?;
        Ok(Action {
            condition: self.field(object, "condition", |r, v| r.expr(v))?,
            function: self.field(object, "function", |r, v| r.string(v))?,
        })
    }

    fn port(&mut self, value: &Value) -> Result<Port, ReadError> {
        let object = self.object(value, "a port")?;
        self.exact_keys(object, &["condition", "priority", "name"], "a port")?;
        Ok(Port {
            condition: self.field(object, "condition", |r, v| r.expr(v))?,
            priority: self.field(object, "priority", |r, v| r.unsigned(v))?,
            name: self.field(object, "name", |r, v| r.string(v))?,
        })
    }

    /// An object with exactly one key, one of `tags`.
    fn tagged<'v>(
        &self,
        value: &'v Value,
        what: &str,
        tags: &[&str],
    ) -> Result<(&'v str, &'v Value), ReadError> {
        let object = self.object(value, what)?;
        let mut entries = object.iter();
        match (entries.next(), entries.next()) {
            (Some((key, inner)), None) if tags.contains(&key.as_str()) => Ok((key, inner)),
            (Some((key, _)), None) => Err(self.error(format!(
                "unknown {what} `{key}`; expected one of {}",
                tags.join(", ")
            ))),
            _ => Err(self.error(format!(
                "{what} must have exactly one key, one of {}",
                tags.join(", ")
            ))),
        }
    }

    fn ty(&mut self, value: &Value) -> Result<Type, ReadError> {
        let (tag, inner) =
            self.tagged(value, "a type", &["baseType", "structType", "arrayType"])?;
        self.key(tag, |r| match tag {
            "baseType" => {
                let name = r.string(inner)?;
                BaseType::from_name(&name)
                    .map(Type::Base)
                    .ok_or_else(|| r.error(format!("unknown base type `{name}`")))
            }
            "structType" => Ok(Type::Struct(r.map(inner, "structType", |r, v| r.ty(v))?)),
            _ => {
                let object = r.object(inner, "arrayType")?;
                r.exact_keys(object, &["length", "elementType"], "arrayType")?;
                let length = r.field(object, "length", |r, v| match v {
                    Value::Null => Ok(None),
                    other => r.unsigned(other).map(Some),
                })?;
                let element_type = r.field(object, "elementType", |r, v| r.ty(v))?;
                Ok(Type::Array {
                    length,
                    element_type: Box::new(element_type),
                })
            }
        })
    }

    fn expr(&mut self, value: &Value) -> Result<Expr, ReadError> {
        if value.is_null() {
            return Ok(Expr::Null);
        }
        let (tag, inner) = self.tagged(
            value,
            "an expression",
            &[
                "float",
                "string",
                "bool",
                "struct",
                "array",
                "accessPath",
                "funcall",
            ],
        )?;
        self.key(tag, |r| match tag {
            "float" => inner
                .as_f64()
                .map(Expr::Float)
                .ok_or_else(|| r.error(format!("expected a number, found {}", kind(inner)))),
            "string" => r.string(inner).map(Expr::String),
            "bool" => inner
                .as_bool()
                .map(Expr::Bool)
                .ok_or_else(|| r.error(format!("expected a boolean, found {}", kind(inner)))),
            "struct" => Ok(Expr::Struct(r.map(inner, "struct", |r, v| r.expr(v))?)),
            "array" => Ok(Expr::Array(r.list(inner, |r, v| r.expr(v))?)),
            "accessPath" => Ok(Expr::AccessPath(r.path_value(inner)?)),
            _ => {
                let object = r.object(inner, "funcall")?;
                r.exact_keys(object, &["accessPath", "arguments"], "funcall")?;
                let access_path = r.field(object, "accessPath", |r, v| r.path_value(v))?;
                let arguments = r.field(object, "arguments", |r, v| r.list(v, |r, v| r.expr(v)))?;
                Ok(Expr::Funcall {
                    access_path,
                    arguments,
                })
            }
        })
    }

    fn path_value(&mut self, value: &Value) -> Result<Path, ReadError> {
        let object = self.object(value, "an access path")?;
        if object.contains_key("identifier") {
            self.exact_keys(object, &["identifier"], "an access path")?;
            return Ok(Path::Identifier(self.field(
                object,
                "identifier",
                |r, v| r.string(v),
            )?));
        }
        if object.contains_key("index") {
            self.exact_keys(object, &["index", "expression"], "an access path")?;
            let index = self.field(object, "index", |r, v| r.expr(v))?;
            let expression = self.field(object, "expression", |r, v| r.expr(v))?;
            return Ok(Path::Index {
                index: Box::new(index),
                expression: Box::new(expression),
            });
        }
        if object.contains_key("name") {
            self.exact_keys(object, &["name", "expression"], "an access path")?;
            let name = self.field(object, "name", |r, v| r.string(v))?;
            let expression = self.field(object, "expression", |r, v| r.expr(v))?;
            return Ok(Path::Member {
                name,
                expression: Box::new(expression),
            });
        }
        Err(self.error("an access path needs `identifier`, `name` or `index`"))
    }
}

fn describe(value: &Value) -> String {
    match value {
        Value::Number(number) => format!("`{number}`"),
        other => kind(other).to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let error = from_json(b"{\n  \"parameter\": ,\n}").unwrap_err();
        match error {
            ReadError::Syntax { line, column, .. } => {
                assert_eq!(line, 2);
                assert_eq!(column, 16);
            }
            other => panic!("expected a syntax error, got {other:?}"),
        }
    }

    #[test]
    fn schema_errors_carry_the_path() {
        let json = br#"{"parameter":null,"state":{"entry":null,"variableType":{"structType":{}},
            "children":{"tara":{"parameter":null,"state":{"entry":null,
            "variableType":{"structType":{}},"children":{},"exit":null,"connections":[],
            "actions":[],"ports":[{"condition":null,"priority":"0","name":"p"}],
            "resultType":{"structType":{}},"parameterType":{"structType":{}},"first":null},
            "clientData":{}}},"exit":null,"connections":[],"actions":[],"ports":[],
            "resultType":{"structType":{}},"parameterType":{"structType":{}},"first":"tara"},
            "clientData":{}}"#;
        let error = from_json(json).unwrap_err();
        assert_eq!(error.path(), "state.children.tara.state.ports[0].priority");
        assert!(
            error.to_string().contains("expected a whole number"),
            "{error}"
        );
    }

    #[test]
    fn unknown_and_missing_keys_are_errors() {
        let error =
            from_json(br#"{"parameter":null,"link":"x","clientData":{},"extra":1}"#).unwrap_err();
        assert!(
            error.to_string().contains("unexpected key `extra`"),
            "{error}"
        );
        let error = from_json(br#"{"parameter":null,"link":"x"}"#).unwrap_err();
        assert!(error.to_string().contains("`clientData`"), "{error}");
        let error = from_json(br#"[]"#).unwrap_err();
        assert_eq!(error.path(), "");
    }

    #[test]
    fn expressions_and_types_read_back() {
        let json = br#"{"parameter":{"struct":{"a":{"array":[{"float":5.0e-2},{"bool":true},
            {"accessPath":{"index":{"float":2},"expression":{"accessPath":{"identifier":"p"}}}}]}}},
            "link":"lib","clientData":{"t":{"string":"x"}}}"#;
        let root = from_json(json).unwrap();
        assert_eq!(root.link_target(), Some("lib"));
        let Expr::Struct(fields) = &root.parameter else {
            panic!("expected a struct")
        };
        let Some(Expr::Array(items)) = fields.get("a") else {
            panic!("expected an array")
        };
        assert_eq!(items[0], Expr::Float(0.05));
        assert_eq!(items[1], Expr::Bool(true));
        assert!(matches!(&items[2], Expr::AccessPath(Path::Index { .. })));
        let error =
            from_json(br#"{"parameter":{"float":1,"string":"x"},"link":"l","clientData":{}}"#)
                .unwrap_err();
        assert_eq!(error.path(), "parameter");
    }
}
