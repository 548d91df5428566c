//! The AST visitor: it reaches every node, in source order, and an override that does not walk
//! prunes the subtree.

mod common;

use lf_syntax::{ast::*, visit, visit::Visitor, Span, TokenKind};

/// Records every visited node as `kind text` (text: the node's source, whitespace collapsed).
struct Trace<'s> {
    src: &'s str,
    lines: Vec<String>,
}

impl Trace<'_> {
    fn note(&mut self, kind: &str, span: Span) {
        let text: Vec<&str> = span.text(self.src).split_whitespace().collect();
        self.lines.push(format!("{kind} {}", text.join(" ")));
    }
}

impl<'a> Visitor<'a> for Trace<'_> {
    fn visit_state(&mut self, state: &'a State) {
        self.note("state", state.name.span);
        visit::walk_state(self, state);
    }
    fn visit_port(&mut self, port: &'a Port) {
        self.note("port", port.name.span);
        visit::walk_port(self, port);
    }
    fn visit_target(&mut self, target: &'a Target) {
        self.note("target", target.name.span);
    }
    fn visit_script_element(&mut self, element: &'a ScriptElement, is_entry: bool) {
        self.note(if is_entry { "entry" } else { "exit" }, element.keyword);
        visit::walk_script_element(self, element);
    }
    fn visit_action(&mut self, action: &'a Action) {
        self.note("action", action.keyword);
        visit::walk_action(self, action);
    }
    fn visit_script(&mut self, script: &'a Script) {
        self.note("script", script.span);
    }
    fn visit_type_decl(&mut self, decl: &'a TypeDecl) {
        self.note("type_decl", decl.keyword);
        visit::walk_type_decl(self, decl);
    }
    fn visit_type(&mut self, ty: &'a Type) {
        self.note("type", ty.span);
        visit::walk_type(self, ty);
    }
    fn visit_field(&mut self, field: &'a Field) {
        self.note("field", field.name.span);
        visit::walk_field(self, field);
    }
    fn visit_client_data(&mut self, data: &'a ClientData) {
        self.note("client_data", data.keyword);
        visit::walk_client_data(self, data);
    }
    fn visit_data_entry(&mut self, entry: &'a Entry) {
        self.note("data_entry", entry.key.span);
        visit::walk_data_entry(self, entry);
    }
    fn visit_link(&mut self, link: &'a Link) {
        self.note("link", link.arrow);
        visit::walk_link(self, link);
    }
    fn visit_barrier(&mut self, barrier: &'a Barrier) {
        self.note("barrier", barrier.keyword);
        visit::walk_barrier(self, barrier);
    }
    fn visit_where(&mut self, clause: &'a Where) {
        self.note("where", clause.keyword);
        visit::walk_where(self, clause);
    }
    fn visit_expr(&mut self, expr: &'a Expr) {
        self.note("expr", expr.span);
        visit::walk_expr(self, expr);
    }
    fn visit_field_value(&mut self, field: &'a FieldValue) {
        self.note("field_value", field.name.span);
        visit::walk_field_value(self, field);
    }
}

fn trace(src: &str) -> String {
    let parse = lf_syntax::parse(src);
    let mut trace = Trace {
        src,
        lines: Vec::new(),
    };
    trace.visit_file(&parse.file);
    trace.lines.join("\n")
}

#[test]
fn every_node_kind_in_source_order() {
    let src = r#"m {
  port done child("a").port("ok") or x[1] -> b
  parameterType { int n; [2]{ float f; } pair; }
  entry @{ go() }@
  exit @{ stop() }@
  action -n > 1 @{ tick() }@
  clientData { k: { f: [1, "s"]; }; }
  --> a <- lib { port ok -> c } where { n: (2 + 3) * 4; }
  c <- parameter.machine { }
  barrier b { -> a -> c }
}"#;
    let expected = r#"state m
port done
expr child("a").port("ok") or x[1]
expr child("a").port("ok")
expr child("a").port
expr child("a")
expr child
expr "a"
expr "ok"
expr x[1]
expr x
expr 1
target b
type_decl parameterType
type { int n; [2]{ float f; } pair; }
field n
type int
field pair
type [2]{ float f; }
type { float f; }
field f
type float
entry entry
script @{ go() }@
exit exit
script @{ stop() }@
action action
expr -n > 1
expr -n
expr n
expr 1
script @{ tick() }@
client_data clientData
data_entry k
expr { f: [1, "s"]; }
field_value f
expr [1, "s"]
expr 1
expr "s"
state a
link <-
port ok
target c
where where
expr { n: (2 + 3) * 4; }
field_value n
expr (2 + 3) * 4
expr (2 + 3)
expr 2 + 3
expr 2
expr 3
expr 4
state c
link <-
expr parameter.machine
expr parameter
state b
barrier barrier
target a
target c"#;
    assert_eq!(trace(src), expected);
}

#[test]
fn an_override_without_walk_prunes_the_subtree() {
    /// Counts states but does not enter links' or `b`'s contents.
    struct Shallow(Vec<String>);
    impl<'a> Visitor<'a> for Shallow {
        fn visit_state(&mut self, state: &'a State) {
            self.0.push(state.name.text.clone());
            if state.name.text != "b" {
                visit::walk_state(self, state);
            }
        }
        fn visit_link(&mut self, _: &'a Link) {}
    }
    let parse = lf_syntax::parse("m { a { x { } } b { y { } } c <- d { } }");
    let mut shallow = Shallow(Vec::new());
    shallow.visit_file(&parse.file);
    assert_eq!(shallow.0, ["m", "a", "x", "b", "c"]);
}

/// Counts what the walk reaches of the literal tokens.
#[derive(Default)]
struct Literals {
    scripts: Vec<Span>,
    numbers: usize,
    strings: usize,
}

impl<'a> Visitor<'a> for Literals {
    fn visit_script(&mut self, script: &'a Script) {
        self.scripts.push(script.span);
        if script.form == ScriptForm::String {
            self.strings += 1;
        }
    }
    fn visit_type(&mut self, ty: &'a Type) {
        if let TypeKind::Array {
            length: Some(_), ..
        } = ty.kind
        {
            self.numbers += 1;
        }
        visit::walk_type(self, ty);
    }
    fn visit_expr(&mut self, expr: &'a Expr) {
        match expr.kind {
            ExprKind::Number(_) => self.numbers += 1,
            ExprKind::String(_) => self.strings += 1,
            _ => {}
        }
        visit::walk_expr(self, expr);
    }
}

/// In files without errors every literal token is in the AST, so the walk must meet each once.
#[test]
fn the_walk_reaches_every_literal_of_the_corpus_and_valid_fixtures() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let mut files = common::corpus_files();
    files.extend(common::fixture_files("valid"));
    assert!(files.len() >= 13, "corpus and valid fixtures found");
    for path in files {
        let text = std::fs::read_to_string(&path).unwrap();
        let parse = lf_syntax::parse(&text);
        let count = |kind: TokenKind| parse.tokens.iter().filter(|t| t.kind == kind).count();
        let mut literals = Literals::default();
        literals.visit_file(&parse.file);
        let name = path.display();
        assert_eq!(literals.scripts.len(), count(TokenKind::Script), "{name}");
        assert_eq!(literals.numbers, count(TokenKind::Number), "{name}");
        assert_eq!(literals.strings, count(TokenKind::String), "{name}");
        assert!(
            literals.scripts.windows(2).all(|w| w[0].end <= w[1].start),
            "{name}: scripts visited in source order"
        );
    }
}
