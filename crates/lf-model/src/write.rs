//! The JSON writer: compact, the key order of §5.1/§5.6, aeson-style numbers (§5.4), standard
//! string escapes with lowercase `\u00xx` for other control characters (§5.1).

use crate::model::Root;
use serde::Serialize;
use std::io;

/// serde_json's compact output with §5.4 numbers. serde_json already escapes strings as §5.1
/// asks (`\"` `\\` `\b` `\f` `\n` `\r` `\t`, lowercase `\u00xx`, everything else raw).
struct Formatter;

impl serde_json::ser::Formatter for Formatter {
    fn write_f64<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f64) -> io::Result<()> {
        writer.write_all(crate::number::format(value).as_bytes())
    }

    fn write_f32<W: ?Sized + io::Write>(&mut self, writer: &mut W, value: f32) -> io::Result<()> {
        self.write_f64(writer, f64::from(value))
    }
}

/// Any serializable value in the writer's style.
pub fn to_json_value<T: Serialize + ?Sized>(value: &T) -> String {
    let mut out = Vec::new();
    let mut serializer = serde_json::Serializer::with_formatter(&mut out, Formatter);
    // Serializing the model into memory cannot fail: every map key is a string.
    if value.serialize(&mut serializer).is_err() {
        return String::new();
    }
    String::from_utf8(out).unwrap_or_default()
}

/// `statemachines/<Root>.json`: compact, no trailing newline.
pub fn to_json(root: &Root) -> String {
    to_json_value(root)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Body, Expr, Map, State};

    #[test]
    fn numbers_and_escapes() {
        let mut client_data = Map::new();
        client_data.insert("n", Expr::Float(0.05));
        client_data.insert("s", Expr::String("a\"b\\c\n\t\u{1}\u{1f}é/".to_string()));
        let root = Root {
            parameter: Expr::Array(vec![Expr::Float(-1.0), Expr::Float(120.0)]),
            body: Body::Link("lib".to_string()),
            client_data,
        };
        assert_eq!(
            to_json(&root),
            r#"{"parameter":{"array":[{"float":-1},{"float":120}]},"link":"lib","clientData":{"n":{"float":5.0e-2},"s":{"string":"a\"b\\c\n\t\u0001\u001fé/"}}}"#
        );
    }

    #[test]
    fn empty_state_in_key_order() {
        let root = Root {
            parameter: Expr::empty_struct(),
            body: Body::State(Box::default()),
            client_data: Map::new(),
        };
        let _ = State::default();
        assert_eq!(
            to_json(&root),
            r#"{"parameter":{"struct":{}},"state":{"entry":null,"variableType":{"structType":{}},"children":{},"exit":null,"connections":[],"actions":[],"ports":[],"resultType":{"structType":{}},"parameterType":{"structType":{}},"first":null},"clientData":{}}"#
        );
    }
}
