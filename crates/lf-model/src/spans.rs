//! Where each compiled part of a machine was written: emitted by the lowering itself
//! ([`crate::lower::lower_with_spans`]), so that the runner's error positions and the debugger's
//! breakpoint lines follow the compiler's own numbering — ports and actions in source order
//! (a port's index is its priority), the first `entry` and `exit` of a state, the first child of
//! a name — instead of re-deriving it from the AST.

use lf_syntax::ast::ScriptForm;
use lf_syntax::Span;
use std::collections::BTreeMap;

/// The spans of one file's states, by dotted state path from the root (`root.child`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SourceSpans {
    pub states: BTreeMap<String, StateSpans>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct StateSpans {
    /// The state's name; a barrier's `barrier` keyword.
    pub header: Span,
    /// The value of its `where`.
    pub where_clause: Option<Span>,
    /// By index (= priority).
    pub ports: Vec<PortSpans>,
    pub actions: Vec<ActionSpans>,
    pub entry: Option<ScriptSpans>,
    pub exit: Option<ScriptSpans>,
    /// A link's body: each port it connects, by name, in source order.
    pub link_ports: Vec<(String, Span)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PortSpans {
    /// The whole port, from its `port` keyword.
    pub port: Span,
    pub condition: Option<Span>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActionSpans {
    pub keyword: Span,
    pub condition: Option<Span>,
    pub script: ScriptSpans,
}

/// A script of an `entry`, `exit` or `action`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptSpans {
    /// `entry`, `exit` or `action`.
    pub keyword: Span,
    /// The whole script token (`@{ … }@`, or the legacy string).
    pub span: Span,
    /// Between the delimiters.
    pub content: Span,
    pub form: ScriptForm,
}

#[cfg(test)]
mod tests {
    use crate::model::Body;

    #[test]
    fn spans_follow_the_compiled_numbering() {
        let text = "m {\n  port a true\n  entry @{ first() }@\n  action true @{ x() }@\n  entry @{ second() }@\n  port b false -> c\n  c <- lib {} where { k: 1; }\n  barrier j { -> c }\n}\n";
        let parse = lf_syntax::parse(text);
        let (root, spans) = crate::lower_with_spans(&parse.file, text).expect("lowers");
        let Body::State(state) = &root.body else {
            panic!()
        };
        let m = &spans.states["m"];
        assert_eq!(m.ports.len(), state.ports.len());
        let at = |span: lf_syntax::Span| &text[span.range()];
        assert_eq!(at(m.ports[1].condition.unwrap()), "false");
        assert_eq!(at(m.actions[0].script.content).trim(), "x()");
        // The first entry is the compiled one.
        assert_eq!(at(m.entry.unwrap().content).trim(), "first()");
        assert_eq!(state.entry.as_deref(), Some("first()"));
        assert_eq!(at(spans.states["m.c"].header), "c");
        assert_eq!(at(spans.states["m.c"].where_clause.unwrap()), "{ k: 1; }");
        assert_eq!(at(spans.states["m.j"].header), "barrier");
        // Plain `lower` records nothing and compiles the same model.
        assert_eq!(crate::lower(&parse.file, text).expect("lowers"), root);
    }
}
