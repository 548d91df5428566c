//! Decompile: the compiled model back to `.lf` source. It builds the `lf_syntax` AST of the
//! machine and prints it with the formatter ([`lf_syntax::format::print`]), so the layout is
//! `lfc fmt`'s; what is decided here is the content: names, element order, the spelling of
//! numbers, strings and scripts, and the parentheses the operators need.
//!
//! Compiling the output gives back an equal JSON value. Element order inside a state is fixed:
//! ports, clientData, types, entry/exit, actions, children, with a blank line between the
//! groups. Children are ordered so that their arrows come out in the order of the parent's
//! `connections` (the first child first where that keeps the order).

use crate::dedent::dedent;
use crate::model::{Body, Child, ClientData, Connection, Expr, Map, Path, Root, State, Type};
use lf_syntax::ast::{self, BinaryOp, UnaryOp};
use lf_syntax::{Span, TokenKind};

/// Why a model has no source form.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecompileError {
    #[error("`{name}` cannot be written as {what} in .lf source")]
    Name { name: String, what: &'static str },
    #[error("connection from `{state}` via port `{port}`, which `{state}` does not have")]
    DanglingConnection { state: String, port: String },
    #[error("connection from `{0}`, which is not a child")]
    UnknownSource(String),
    #[error("{0} cannot be written in .lf source")]
    Inexpressible(String),
}

const WIDTH: usize = lf_syntax::format::MAX_WIDTH;

/// Binding strength of `.name`, `[i]` and calls: above every operator of the table.
const POSTFIX: u8 = UnaryOp::PRECEDENCE + 1;

/// The kind of token `text` lexes to when it is one word.
fn word_kind(text: &str) -> Option<TokenKind> {
    let lexed = lf_syntax::lexer::lex(text);
    match lexed.tokens.as_slice() {
        [token] if token.kind.is_word() && token.span.len() as usize == text.len() => {
            Some(token.kind)
        }
        _ => None,
    }
}

/// IDENT: a word that is no keyword (state names, link targets, identifiers).
fn is_ident(text: &str) -> bool {
    word_kind(text) == Some(TokenKind::Ident)
}

/// Name = IDENT | STRUCT_KW (ports, fields, clientData keys).
fn is_name(text: &str) -> bool {
    word_kind(text).is_some_and(|kind| kind == TokenKind::Ident || kind.is_structural_keyword())
}

fn check(ok: bool, name: &str, what: &'static str) -> Result<(), DecompileError> {
    if ok {
        Ok(())
    } else {
        Err(DecompileError::Name {
            name: name.to_string(),
            what,
        })
    }
}

/// The source of the machine `name` (the file stem of its JSON).
pub fn decompile(root: &Root, name: &str) -> Result<String, DecompileError> {
    check(is_ident(name), name, "a state name")?;
    let mut builder = Builder::default();
    let head = Head {
        name,
        first: false,
        client_data: &root.client_data,
        parameter: &root.parameter,
        outgoing: &[],
        level: 0,
    };
    let state = match &root.body {
        Body::State(state) => builder.inline_state(head, state)?,
        Body::Link(target) => {
            check(is_ident(target), target, "a link target")?;
            builder.link(head, target)?
        }
    };
    Ok(lf_syntax::format::print(&state, &builder.src))
}

/// What a state is given by its parent: its name, whether it is the first child, its
/// clientData, its `where` value, its outgoing connections, and its nesting depth.
#[derive(Clone, Copy)]
struct Head<'m> {
    name: &'m str,
    first: bool,
    client_data: &'m ClientData,
    parameter: &'m Expr,
    outgoing: &'m [&'m Connection],
    /// 0 for the root; its elements print at `level + 1`.
    level: usize,
}

/// Builds the AST and the text its leaves point into: every token is appended to `src` (with
/// a space after it) and its node spans what was appended for it, so the tree reads like a
/// parsed one. An empty line in `src` between two elements asks the printer for a blank line.
#[derive(Default)]
struct Builder {
    src: String,
}

impl Builder {
    fn mark(&self) -> u32 {
        self.src.len() as u32
    }

    /// Appends one token's text; its span.
    fn token(&mut self, text: &str) -> Span {
        let start = self.mark();
        self.src.push_str(text);
        let span = Span::new(start, self.mark());
        self.src.push(' ');
        span
    }

    fn name(&mut self, text: &str) -> ast::Name {
        ast::Name {
            text: text.to_string(),
            span: self.token(text),
        }
    }

    /// What was appended since `start`.
    fn since(&self, start: u32) -> Span {
        Span::new(start, self.mark())
    }

    /// Separates element groups: the printer keeps one empty line here.
    fn group_break(&mut self, elements_before: bool) {
        if elements_before {
            self.src.push_str("\n\n");
        }
    }

    fn first_marker(&mut self, first: bool) -> Option<Span> {
        first.then(|| self.token("-->"))
    }
}

fn is_default_parameter(parameter: &Expr) -> bool {
    matches!(parameter, Expr::Struct(fields) if fields.is_empty())
}

/// Children in an order that keeps the parent's connection order (see the module docs).
fn child_order(state: &State) -> Vec<&str> {
    let names: Vec<&str> = state.children.keys().collect();
    // Keep the stored order when it already gives the connections back (lfc's own output),
    // so that decompiling and compiling again reproduces the bytes.
    if emitted_connections(state, &names) == state.connections.iter().collect::<Vec<_>>() {
        return names;
    }
    let source_at = |name: &str| state.connections.iter().position(|c| c.source == name);
    let destination_at = |name: &str| state.connections.iter().position(|c| c.destination == name);
    let first_source = state.connections.first().map(|c| c.source.as_str());
    let mut keyed: Vec<(f64, usize, &str)> = names
        .iter()
        .enumerate()
        .map(|(i, &name)| {
            let key = if state.first.as_deref() == Some(name)
                && (source_at(name).is_none() || first_source == Some(name))
            {
                -1.0
            } else if let Some(at) = source_at(name) {
                at as f64
            } else if let Some(at) = destination_at(name) {
                at as f64 + 0.5
            } else {
                f64::MAX
            };
            (key, i, name)
        })
        .collect();
    keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    keyed.into_iter().map(|(_, _, name)| name).collect()
}

/// The connections as the printer emits them for children in `order`: an inline child's in
/// port priority order, a link's and a barrier's in stored order.
fn emitted_connections<'s>(state: &'s State, order: &[&str]) -> Vec<&'s Connection> {
    let mut out = Vec::new();
    for &name in order {
        let outgoing = state.connections.iter().filter(|c| c.source == name);
        match state.children.get(name) {
            Some(Child::Machine {
                body: Body::State(inner),
                ..
            }) => {
                let mut ports: Vec<_> = inner.ports.iter().collect();
                ports.sort_by_key(|port| port.priority);
                let outgoing: Vec<_> = outgoing.collect();
                for port in ports {
                    out.extend(
                        outgoing
                            .iter()
                            .copied()
                            .filter(|c| c.port.as_deref() == Some(port.name.as_str())),
                    );
                }
            }
            _ => out.extend(outgoing),
        }
    }
    out
}

mod states;
mod values;

use values::{quote, script_block};

#[cfg(test)]
mod tests {
    use super::values::number;
    use super::*;

    fn call(op: &str, arguments: Vec<Expr>) -> Expr {
        Expr::Funcall {
            access_path: Path::Identifier(op.to_string()),
            arguments,
        }
    }

    fn name(n: &str) -> Expr {
        Expr::AccessPath(Path::Identifier(n.to_string()))
    }

    /// The expression as the formatter prints it.
    fn expression(expr: &Expr) -> Result<String, DecompileError> {
        let mut builder = Builder::default();
        let ast = builder.expr(expr, 0)?;
        Ok(lf_syntax::format::flat(&ast, &builder.src))
    }

    #[test]
    fn operators_get_parentheses_only_where_needed() {
        let a_or_b = call("or", vec![name("a"), name("b")]);
        let and = call("and", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&and).unwrap(), "(a or b) and c");
        let chain = call("or", vec![a_or_b.clone(), name("c")]);
        assert_eq!(expression(&chain).unwrap(), "a or b or c");
        let right = call("or", vec![name("c"), a_or_b]);
        assert_eq!(expression(&right).unwrap(), "c or (a or b)");
        let not = call("not", vec![call("==", vec![name("a"), name("b")])]);
        assert_eq!(expression(&not).unwrap(), "not (a == b)");
        let neg = call("-", vec![name("x")]);
        assert_eq!(expression(&neg).unwrap(), "-x");
        let minus = call("-", vec![name("x"), Expr::Float(-1.0)]);
        assert_eq!(expression(&minus).unwrap(), "x - -1");
        let negated = call("-", vec![Expr::Float(-1.0)]);
        assert_eq!(expression(&negated).unwrap(), "- -1");
        let cat = call(
            "..",
            vec![call("..", vec![name("a"), name("b")]), name("c")],
        );
        assert_eq!(expression(&cat).unwrap(), "(a .. b) .. c");
        let cat = call(
            "..",
            vec![name("a"), call("..", vec![name("b"), name("c")])],
        );
        assert_eq!(expression(&cat).unwrap(), "a .. b .. c");
    }

    #[test]
    fn numbers_lex_back_to_the_same_value() {
        assert_eq!(number(1.0).unwrap(), "1");
        assert_eq!(number(-0.0).unwrap(), "0");
        assert_eq!(number(0.05).unwrap(), "0.05");
        assert_eq!(number(1e-7).unwrap(), "1e-7");
        assert_eq!(number(1e300).unwrap(), "1e300");
        assert!(number(f64::NAN).is_err());
    }

    #[test]
    fn paths_and_calls() {
        let child = Expr::Funcall {
            access_path: Path::Identifier("child".into()),
            arguments: vec![Expr::String("x".into())],
        };
        let port = Expr::Funcall {
            access_path: Path::Member {
                name: "port".into(),
                expression: Box::new(child),
            },
            arguments: vec![Expr::String("p".into())],
        };
        assert_eq!(expression(&port).unwrap(), "child(\"x\").port(\"p\")");
        let index = Expr::AccessPath(Path::Index {
            index: Box::new(Expr::Float(2.0)),
            expression: Box::new(Expr::Float(1.0)),
        });
        assert_eq!(expression(&index).unwrap(), "(1)[2]");
        let bad = Expr::AccessPath(Path::Identifier("not".into()));
        assert!(expression(&bad).is_err());
        let keyword_member = Expr::AccessPath(Path::Member {
            name: "port".into(),
            expression: Box::new(name("x")),
        });
        assert_eq!(expression(&keyword_member).unwrap(), "x.port");
    }

    #[test]
    fn names_follow_the_lexer() {
        assert!(is_ident("plug_in"));
        assert!(!is_ident("port") && is_name("port"));
        assert!(!is_name("true") && !is_name("and"));
        assert!(!is_name("a b") && !is_name("1a") && !is_name(""));
    }

    #[test]
    fn strings_and_scripts() {
        assert_eq!(quote("a\"b\\\n"), "\"a\\\"b\\\\\\n\"");
        assert_eq!(script_block("f(1)", true, 0, 0).unwrap(), "@{ f(1) }@");
        assert_eq!(
            script_block("a\n  b", true, 0, 0).unwrap(),
            "@{\n  a\n    b\n}@"
        );
        assert_eq!(
            script_block("a", true, 1, 0).unwrap(),
            "@{ a }@",
            "short scripts stay on one line"
        );
        let long = "x".repeat(WIDTH);
        assert_eq!(
            script_block(&long, true, 1, 0).unwrap(),
            format!("@{{\n    {long}\n  }}@")
        );
        assert_eq!(script_block("  a\n  b", true, 0, 0), None);
        assert_eq!(script_block("x }@ y", true, 0, 0), None);
        assert_eq!(script_block("", true, 0, 0).unwrap(), "@{}@");
    }

    #[test]
    fn a_small_machine() {
        let mut children = Map::new();
        children.insert(
            "a",
            Child::Machine {
                parameter: Expr::Float(1.0),
                body: Body::Link("lib".into()),
                client_data: Map::new(),
            },
        );
        let state = State {
            children,
            first: Some("a".into()),
            ports: vec![crate::model::Port {
                condition: Expr::Bool(true),
                priority: 0,
                name: "done".into(),
            }],
            ..State::default()
        };
        let root = Root {
            parameter: Expr::empty_struct(),
            body: Body::State(Box::new(state)),
            client_data: Map::new(),
        };
        assert_eq!(
            decompile(&root, "m").unwrap(),
            "m {\n  port done true\n\n  --> a <- lib {} where 1\n}\n"
        );
        assert!(decompile(&root, "port").is_err());
    }
}
