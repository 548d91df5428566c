//! Conditions and `where` values, evaluated in Rust from the compiled expression trees
//! (spec §5.3) with Lua's meaning for operators: `and`/`or` return an operand, only `nil` and
//! `false` are false, `%` is floored, `..` joins strings and numbers.

use crate::value::Value;
use lf_model::model::{Expr, Path};
use std::borrow::Cow;

/// What an expression can see: the scope state's data, its children and the services.
pub trait Scope {
    fn parameter(&mut self) -> Result<Value, String>;
    fn result(&mut self) -> Result<Value, String>;
    fn variable(&mut self) -> Result<Value, String>;
    fn child_port(&mut self, child: &str, port: &str) -> Result<bool, String>;
    fn child_result(&mut self, child: &str) -> Result<Value, String>;
    fn event(&mut self, service: &str, event: &str) -> Result<Value, String>;
    /// `status`, `result` or `error` of an operation as the scope state sees it.
    fn operation_field(
        &mut self,
        service: &str,
        operation: &str,
        field: &str,
    ) -> Result<Value, String>;
}

/// An intermediate: a value, or a reference that only a member or call completes. Names
/// written as literals are borrowed from the expression (no string is made per evaluation).
enum Term<'e> {
    Value(Value),
    Child(Cow<'e, str>),
    Service(Cow<'e, str>),
    Operation(Cow<'e, str>, Cow<'e, str>),
}

/// Parses and lowers `text` as one LF expression (a property's condition, a debugger's
/// evaluation) with the language's own front end; `Err` with the first message.
pub fn parse(text: &str) -> Result<Expr, String> {
    let fragment = lf_syntax::parse_expression(text);
    if let Some(error) = fragment.diagnostics.iter().find(|d| d.is_error()) {
        return Err(error.message.clone());
    }
    let node = fragment
        .node
        .ok_or_else(|| "not an expression".to_string())?;
    lf_model::lower_expression(&node, text).map_err(|e| {
        e.diagnostics
            .first()
            .map_or_else(|| "cannot be compiled".to_string(), |d| d.message.clone())
    })
}

pub fn eval(expr: &Expr, scope: &mut dyn Scope) -> Result<Value, String> {
    match term(expr, scope)? {
        Term::Value(v) => Ok(v),
        Term::Child(name) => Err(format!("`child(\"{name}\")` is not a value; use `.port(…)` or `.result`")),
        Term::Service(name) => Err(format!("`service(\"{name}\")` is not a value")),
        Term::Operation(s, o) => Err(format!(
            "`service(\"{s}\").operation(\"{o}\")` is not a value; use `.status`, `.result` or `.error`"
        )),
    }
}

fn term<'e>(expr: &'e Expr, scope: &mut dyn Scope) -> Result<Term<'e>, String> {
    Ok(Term::Value(match expr {
        Expr::Null => Value::Nil,
        Expr::Float(n) => Value::Number(*n),
        Expr::String(s) => Value::String(s.clone()),
        Expr::Bool(b) => Value::Bool(*b),
        Expr::Struct(fields) => {
            let mut out = Vec::new();
            for (name, field) in fields.iter() {
                let value = eval(field, scope)?;
                if !value.is_nil() {
                    out.push((name.to_string(), value));
                }
            }
            Value::Struct(out)
        }
        Expr::Array(items) => Value::Array(
            items
                .iter()
                .map(|item| eval(item, scope))
                .collect::<Result<_, _>>()?,
        ),
        Expr::AccessPath(path) => return access(path, scope),
        Expr::Funcall {
            access_path,
            arguments,
        } => return call(access_path, arguments, scope),
    }))
}

fn access<'e>(path: &'e Path, scope: &mut dyn Scope) -> Result<Term<'e>, String> {
    Ok(Term::Value(match path {
        Path::Identifier(name) => match name.as_str() {
            "parameter" => scope.parameter()?,
            "result" => scope.result()?,
            "variable" => scope.variable()?,
            "parent" => {
                return Err(
                    "`parent` is reserved: its meaning on the robot is unknown (spec §7.8)".into(),
                )
            }
            other => return Err(format!("unknown name `{other}`")),
        },
        Path::Member { name, expression } => match term(expression, scope)? {
            Term::Value(Value::Struct(fields)) => fields
                .into_iter()
                .find(|(k, _)| k == name)
                .map_or(Value::Nil, |(_, v)| v),
            Term::Value(Value::Nil) => {
                return Err(format!("attempt to index a nil value (reading `.{name}`)"))
            }
            Term::Value(other) => {
                return Err(format!(
                    "attempt to index {} (reading `.{name}`)",
                    other.kind()
                ))
            }
            Term::Child(child) if name == "result" => scope.child_result(&child)?,
            Term::Operation(s, o) => scope.operation_field(&s, &o, name)?,
            Term::Child(_) | Term::Service(_) => {
                return Err(format!("`.{name}` is not known here"))
            }
        },
        Path::Index { index, expression } => {
            let container = eval(expression, scope)?;
            let index = eval(index, scope)?;
            match (&container, &index) {
                (Value::Array(items), Value::Number(n)) => {
                    if n.fract() == 0.0 && *n >= 1.0 && (*n as usize) <= items.len() {
                        items[*n as usize - 1].clone()
                    } else {
                        Value::Nil
                    }
                }
                (Value::Struct(_), Value::String(name)) => {
                    container.field(name).cloned().unwrap_or(Value::Nil)
                }
                (Value::Nil, _) => return Err("attempt to index a nil value".into()),
                (other, index) => {
                    return Err(format!(
                        "cannot index {} with {}",
                        other.kind(),
                        index.kind()
                    ))
                }
            }
        }
    }))
}

fn string_argument<'e>(
    arguments: &'e [Expr],
    what: &str,
    scope: &mut dyn Scope,
) -> Result<Cow<'e, str>, String> {
    match arguments {
        [Expr::String(s)] => Ok(Cow::Borrowed(s)),
        [argument] => match eval(argument, scope)? {
            Value::String(s) => Ok(Cow::Owned(s)),
            other => Err(format!("{what} wants a string, not {}", other.kind())),
        },
        _ => Err(format!("{what} takes one argument")),
    }
}

fn call<'e>(
    path: &'e Path,
    arguments: &'e [Expr],
    scope: &mut dyn Scope,
) -> Result<Term<'e>, String> {
    match path {
        Path::Identifier(name) => match name.as_str() {
            "child" => Ok(Term::Child(string_argument(arguments, "`child`", scope)?)),
            "service" => Ok(Term::Service(string_argument(
                arguments,
                "`service`",
                scope,
            )?)),
            "abs" => match arguments {
                [a] => match eval(a, scope)? {
                    Value::Number(n) => Ok(Term::Value(Value::Number(n.abs()))),
                    other => Err(format!("`abs` of {}", other.kind())),
                },
                _ => Err("`abs` takes one argument".into()),
            },
            op => operator(op, arguments, scope).map(Term::Value),
        },
        Path::Member { name, expression } => {
            let target = term(expression, scope)?;
            match (target, name.as_str()) {
                (Term::Child(child), "port") => {
                    let port = string_argument(arguments, "`.port`", scope)?;
                    Ok(Term::Value(Value::Bool(scope.child_port(&child, &port)?)))
                }
                (Term::Service(service), "event") => {
                    let event = string_argument(arguments, "`.event`", scope)?;
                    Ok(Term::Value(scope.event(&service, &event)?))
                }
                (Term::Service(service), "operation") => {
                    let operation = string_argument(arguments, "`.operation`", scope)?;
                    Ok(Term::Operation(service, operation))
                }
                (Term::Operation(..), "call") => {
                    Err("operations are called from scripts, not conditions".into())
                }
                (_, name) => Err(format!("`{name}(…)` is not a function here")),
            }
        }
        Path::Index { .. } => Err("only named functions can be called".into()),
    }
}

fn number(value: &Value, op: &str) -> Result<f64, String> {
    match value {
        Value::Number(n) => Ok(*n),
        // Lua converts numeric strings in arithmetic.
        Value::String(s) => s
            .trim()
            .parse()
            .map_err(|_| format!("attempt to perform arithmetic (`{op}`) on a string")),
        other => Err(format!(
            "attempt to perform arithmetic (`{op}`) on {}",
            other.kind()
        )),
    }
}

fn compare(a: &Value, b: &Value, op: &str) -> Result<std::cmp::Ordering, String> {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => x
            .partial_cmp(y)
            .ok_or_else(|| "attempt to compare NaN".to_string()),
        (Value::String(x), Value::String(y)) => Ok(x.cmp(y)),
        _ => Err(format!(
            "attempt to compare {} with {} (`{op}`)",
            a.kind(),
            b.kind()
        )),
    }
}

fn concat_text(value: &Value) -> Result<String, String> {
    match value {
        Value::String(s) => Ok(s.clone()),
        Value::Number(n) => Ok(if n.fract() == 0.0 && n.abs() < 1e15 {
            format!("{}", *n as i64)
        } else {
            n.to_string()
        }),
        other => Err(format!("attempt to concatenate {}", other.kind())),
    }
}

fn operator(op: &str, arguments: &[Expr], scope: &mut dyn Scope) -> Result<Value, String> {
    // `and` / `or` evaluate their right side only when needed.
    match (op, arguments) {
        ("and", [a, b]) => {
            let left = eval(a, scope)?;
            return if left.truthy() {
                eval(b, scope)
            } else {
                Ok(left)
            };
        }
        ("or", [a, b]) => {
            let left = eval(a, scope)?;
            return if left.truthy() {
                Ok(left)
            } else {
                eval(b, scope)
            };
        }
        _ => {}
    }
    let values: Vec<Value> = arguments
        .iter()
        .map(|a| eval(a, scope))
        .collect::<Result<_, _>>()?;
    use std::cmp::Ordering::*;
    Ok(match (op, values.as_slice()) {
        ("not", [a]) => Value::Bool(!a.truthy()),
        ("-", [a]) => Value::Number(-number(a, "-")?),
        ("#", [a]) => match a {
            Value::String(s) => Value::Number(s.len() as f64),
            Value::Array(items) => Value::Number(items.len() as f64),
            Value::Struct(fields) if fields.is_empty() => Value::Number(0.0),
            other => return Err(format!("attempt to get the length of {}", other.kind())),
        },
        ("==", [a, b]) => Value::Bool(a == b),
        ("~=", [a, b]) => Value::Bool(a != b),
        ("<", [a, b]) => Value::Bool(compare(a, b, op)? == Less),
        ("<=", [a, b]) => Value::Bool(compare(a, b, op)? != Greater),
        (">", [a, b]) => Value::Bool(compare(a, b, op)? == Greater),
        (">=", [a, b]) => Value::Bool(compare(a, b, op)? != Less),
        ("+", [a, b]) => Value::Number(number(a, op)? + number(b, op)?),
        ("-", [a, b]) => Value::Number(number(a, op)? - number(b, op)?),
        ("*", [a, b]) => Value::Number(number(a, op)? * number(b, op)?),
        ("/", [a, b]) => Value::Number(number(a, op)? / number(b, op)?),
        ("%", [a, b]) => {
            let (x, y) = (number(a, op)?, number(b, op)?);
            Value::Number(x - (x / y).floor() * y)
        }
        ("..", [a, b]) => Value::String(concat_text(a)? + &concat_text(b)?),
        (op, values) => {
            return Err(format!(
                "unknown function `{op}` with {} argument(s)",
                values.len()
            ))
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Fixed(Value);

    impl Scope for Fixed {
        fn parameter(&mut self) -> Result<Value, String> {
            Ok(self.0.clone())
        }
        fn result(&mut self) -> Result<Value, String> {
            Ok(Value::Nil)
        }
        fn variable(&mut self) -> Result<Value, String> {
            Ok(Value::Nil)
        }
        fn child_port(&mut self, child: &str, port: &str) -> Result<bool, String> {
            Ok(child == "a" && port == "done")
        }
        fn child_result(&mut self, _child: &str) -> Result<Value, String> {
            Ok(Value::Number(4.0))
        }
        fn event(&mut self, _s: &str, _e: &str) -> Result<Value, String> {
            Err("no world".into())
        }
        fn operation_field(&mut self, _s: &str, _o: &str, _f: &str) -> Result<Value, String> {
            Ok(Value::Nil)
        }
    }

    fn parse_expr(text: &str) -> Expr {
        super::parse(text).unwrap_or_else(|e| panic!("{text}: {e}"))
    }

    fn run(text: &str) -> Result<Value, String> {
        let parameter = Value::from_json(&serde_json::json!({"x": 2, "list": [10, 20], "s": "ab"}));
        eval(&parse_expr(text), &mut Fixed(parameter))
    }

    #[test]
    fn operators_follow_lua() {
        assert_eq!(run("parameter.x + 1 == 3"), Ok(Value::Bool(true)));
        assert_eq!(run("nil or parameter.x"), Ok(Value::Number(2.0)));
        assert_eq!(
            run("false and parameter.nothing.deeper"),
            Ok(Value::Bool(false))
        );
        assert_eq!(run("-7 % 3"), Ok(Value::Number(2.0)));
        assert_eq!(run("parameter.list[2]"), Ok(Value::Number(20.0)));
        assert_eq!(run("#parameter.list"), Ok(Value::Number(2.0)));
        assert_eq!(
            run("parameter.s .. parameter.x"),
            Ok(Value::String("ab2".into()))
        );
        assert_eq!(
            run("not child(\"a\").port(\"done\")"),
            Ok(Value::Bool(false))
        );
        assert_eq!(run("child(\"a\").result >= 4"), Ok(Value::Bool(true)));
    }

    #[test]
    fn errors_say_why() {
        assert!(run("parameter.nothing.deeper").unwrap_err().contains("nil"));
        assert!(run("parameter.s < 1").unwrap_err().contains("compare"));
        assert!(run("service(\"arm\").event(\"x\")")
            .unwrap_err()
            .contains("no world"));
        assert!(run("parent").unwrap_err().contains("reserved"));
    }
}
