//! The typed AST (spec §3). Every node has the byte span of the source it came from; names carry
//! their text because every later stage compares them. Elements keep source order, which the
//! compiler (port priorities, connection order) and the formatter need.

use crate::span::Span;
use serde::Serialize;

/// A name as written: a state, port, field, key or member name.
#[derive(Clone, PartialEq, Eq, Debug, Serialize)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

/// A parsed file: at most one root state machine.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct File {
    pub root: Option<State>,
    pub span: Span,
}

/// A state of any kind: the root, an inline child, a link or a barrier.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct State {
    pub name: Name,
    /// The span of a leading `-->`, marking the first child.
    pub first: Option<Span>,
    pub kind: StateKind,
    pub where_clause: Option<Where>,
    /// From the `-->` or name to the end of the `where` value.
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum StateKind {
    Inline(StateBody),
    Link(Link),
    Barrier(Barrier),
}

/// `{ element… }` of an inline state.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct StateBody {
    pub elements: Vec<Element>,
    /// From `{` to `}` inclusive (to the end of the file when unclosed).
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum Element {
    Port(Port),
    Entry(ScriptElement),
    Exit(ScriptElement),
    Action(Action),
    TypeDecl(TypeDecl),
    ClientData(ClientData),
    Child(State),
}

impl Element {
    pub fn span(&self) -> Span {
        match self {
            Element::Port(port) => port.span,
            Element::Entry(script) | Element::Exit(script) => script.span,
            Element::Action(action) => action.span,
            Element::TypeDecl(decl) => decl.span,
            Element::ClientData(data) => data.span,
            Element::Child(state) => state.span,
        }
    }
}

/// `port name condition [-> target]`; in a link body the condition is absent.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Port {
    pub name: Name,
    /// `None` in link bodies, or after LF0015 (a missing condition).
    pub condition: Option<Expr>,
    pub target: Option<Target>,
    pub span: Span,
}

/// `-> name`: the arrow and the sibling it leads to.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Target {
    pub arrow: Span,
    pub name: Name,
}

/// `entry …` or `exit …`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct ScriptElement {
    pub keyword: Span,
    pub script: Script,
    pub span: Span,
}

/// A script block `@{ … }@`, or the legacy string form (`entry "f()"`, LF0020).
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Script {
    /// The whole token.
    pub span: Span,
    /// Between the delimiters: `@{`/`}@` or the quotes (to the end for an unclosed one).
    pub content: Span,
    pub form: ScriptForm,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, Serialize)]
pub enum ScriptForm {
    Block,
    /// A string literal; its value is the unescaped content.
    String,
}

/// `action condition @{ … }@`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Action {
    pub keyword: Span,
    /// `None` after LF0016 (the script followed `action` directly).
    pub condition: Option<Expr>,
    pub script: Script,
    pub span: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Serialize)]
pub enum TypeDeclKind {
    Parameter,
    Result,
    Variable,
}

impl TypeDeclKind {
    pub fn keyword(self) -> &'static str {
        match self {
            TypeDeclKind::Parameter => "parameterType",
            TypeDeclKind::Result => "resultType",
            TypeDeclKind::Variable => "variableType",
        }
    }
}

/// `parameterType T`, `resultType T`, `variableType T`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct TypeDecl {
    pub kind: TypeDeclKind,
    pub keyword: Span,
    pub ty: Type,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Type {
    pub kind: TypeKind,
    pub span: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Serialize)]
pub enum BaseType {
    Int,
    Float,
    String,
    Bool,
}

impl BaseType {
    pub fn from_word(word: &str) -> Option<BaseType> {
        Some(match word {
            "int" => BaseType::Int,
            "float" => BaseType::Float,
            "string" => BaseType::String,
            "bool" => BaseType::Bool,
            _ => return None,
        })
    }

    pub fn as_str(self) -> &'static str {
        match self {
            BaseType::Int => "int",
            BaseType::Float => "float",
            BaseType::String => "string",
            BaseType::Bool => "bool",
        }
    }
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum TypeKind {
    Base(BaseType),
    /// `[N]T` (`length` is `Some`) or `[]T`.
    Array {
        length: Option<ArrayLength>,
        element: Box<Type>,
    },
    /// `{ T name; … }`.
    Struct(Vec<Field>),
    /// `{ port p … parameterType T … }`, a state interface (spec §3.6).
    Interface(Vec<Member>),
    /// Unparseable; a diagnostic was reported.
    Error,
}

#[derive(Clone, Copy, PartialEq, Debug, Serialize)]
pub struct ArrayLength {
    /// The value; for a non-whole spelling (LF0025) the truncated value.
    pub value: u64,
    pub span: Span,
}

/// `T name;` in a struct type.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Field {
    pub ty: Type,
    pub name: Name,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum Member {
    Port(Name),
    TypeDecl(TypeDecl),
}

/// `clientData { key: value; … }`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct ClientData {
    pub keyword: Span,
    pub entries: Vec<Entry>,
    pub span: Span,
}

/// `key: value` in clientData.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Entry {
    pub key: Name,
    pub value: Expr,
    pub span: Span,
}

/// `name <- target { … }`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Link {
    pub arrow: Span,
    pub target: LinkTarget,
    pub body: LinkBody,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum LinkTarget {
    /// A state machine by name.
    Static(Name),
    /// `<- parameter.get_name_state { … }` (spec §3.6).
    Dynamic(Expr),
}

/// The body of a link: condition-less ports and clientData, in source order.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct LinkBody {
    pub items: Vec<LinkItem>,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum LinkItem {
    /// Its `condition` is `None` unless one was written (LF0017).
    Port(Port),
    ClientData(ClientData),
}

/// `barrier name { -> a -> b }`.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Barrier {
    pub keyword: Span,
    pub targets: Vec<Target>,
    /// The braces.
    pub body: Span,
}

/// `where value` after a state.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Where {
    pub keyword: Span,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, PartialEq, Debug, Serialize)]
pub enum ExprKind {
    /// A NUMBER; its spelling is the span's text.
    Number(Number),
    /// A STRING, unescaped.
    String(String),
    /// A SCRIPT used as a value.
    Script(Script),
    Bool(bool),
    Nil,
    Name(Name),
    /// `{ a: 1; b: 2; }`.
    Struct(Vec<FieldValue>),
    /// `[1, 2]`.
    Array(Vec<Expr>),
    /// `( e )`, kept for the formatter; the compiler sees through it.
    Paren(Box<Expr>),
    /// `e.name`.
    Member {
        object: Box<Expr>,
        name: Name,
    },
    /// `e[index]`.
    Index {
        object: Box<Expr>,
        index: Box<Expr>,
    },
    /// `callee(args…)`.
    Call {
        callee: Box<Expr>,
        args: Vec<Expr>,
    },
    Unary {
        op: UnaryOp,
        op_span: Span,
        operand: Box<Expr>,
    },
    Binary {
        op: BinaryOp,
        op_span: Span,
        lhs: Box<Expr>,
        rhs: Box<Expr>,
    },
    /// `{ port done true }` as a value (LF0021), parsed for recovery.
    AnonState(StateBody),
    /// Unparseable; a diagnostic was reported.
    Error,
}

#[derive(Clone, Copy, PartialEq, Debug, Serialize)]
pub struct Number {
    pub value: f64,
    /// Written with `.` or an exponent (`2.0`, `1e3`).
    pub float_spelled: bool,
}

impl Number {
    pub fn is_integral(self) -> bool {
        self.value.fract() == 0.0
    }
}

/// `name: value` in a struct literal.
#[derive(Clone, PartialEq, Debug, Serialize)]
pub struct FieldValue {
    pub name: Name,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Serialize)]
pub enum UnaryOp {
    Not,
    Neg,
    Len,
}

impl UnaryOp {
    pub const ALL: [UnaryOp; 3] = [UnaryOp::Not, UnaryOp::Neg, UnaryOp::Len];

    /// Binding strength: tighter than every binary operator, looser than postfix `.`/`[]`/`()`.
    pub const PRECEDENCE: u8 = 7;

    /// The operator a compiled JSON call names (`"not"`, `"-"`, `"#"`).
    pub fn from_symbol(symbol: &str) -> Option<UnaryOp> {
        UnaryOp::ALL.into_iter().find(|op| op.as_str() == symbol)
    }

    pub fn as_str(self) -> &'static str {
        match self {
            UnaryOp::Not => "not",
            UnaryOp::Neg => "-",
            UnaryOp::Len => "#",
        }
    }
}

#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Serialize)]
pub enum BinaryOp {
    Or,
    And,
    Eq,
    NotEq,
    Lt,
    LtEq,
    Gt,
    GtEq,
    Concat,
    Add,
    Sub,
    Mul,
    Div,
    Mod,
}

impl BinaryOp {
    pub const ALL: [BinaryOp; 14] = {
        use BinaryOp::*;
        [
            Or, And, Eq, NotEq, Lt, LtEq, Gt, GtEq, Concat, Add, Sub, Mul, Div, Mod,
        ]
    };

    /// The operator a compiled JSON call names (see [`BinaryOp::as_str`]).
    pub fn from_symbol(symbol: &str) -> Option<BinaryOp> {
        BinaryOp::ALL.into_iter().find(|op| op.as_str() == symbol)
    }

    /// The operator as written, which is also its name in the compiled JSON.
    pub fn as_str(self) -> &'static str {
        use BinaryOp::*;
        match self {
            Or => "or",
            And => "and",
            Eq => "==",
            NotEq => "~=",
            Lt => "<",
            LtEq => "<=",
            Gt => ">",
            GtEq => ">=",
            Concat => "..",
            Add => "+",
            Sub => "-",
            Mul => "*",
            Div => "/",
            Mod => "%",
        }
    }

    /// Binding strength, 1 (`or`) to 6 (`*`), spec §3.4.
    pub fn precedence(self) -> u8 {
        use BinaryOp::*;
        match self {
            Or => 1,
            And => 2,
            Eq | NotEq | Lt | LtEq | Gt | GtEq => 3,
            Concat => 4,
            Add | Sub => 5,
            Mul | Div | Mod => 6,
        }
    }

    pub fn is_comparison(self) -> bool {
        self.precedence() == 3
    }

    /// `..` groups to the right (`a .. b .. c` is `a .. (b .. c)`); the others to the left.
    pub fn is_right_associative(self) -> bool {
        self == BinaryOp::Concat
    }
}

// Convenience accessors used by every later stage.

impl State {
    pub fn body(&self) -> Option<&StateBody> {
        match &self.kind {
            StateKind::Inline(body) => Some(body),
            _ => None,
        }
    }

    pub fn is_barrier(&self) -> bool {
        matches!(self.kind, StateKind::Barrier(_))
    }

    /// Children of an inline state, in source order.
    pub fn children(&self) -> impl Iterator<Item = &State> {
        self.body().into_iter().flat_map(|body| body.children())
    }

    /// Ports of an inline state or a link body, in source order.
    pub fn ports(&self) -> Vec<&Port> {
        match &self.kind {
            StateKind::Inline(body) => body.ports().collect(),
            StateKind::Link(link) => link.body.ports().collect(),
            StateKind::Barrier(_) => Vec::new(),
        }
    }

    /// The clientData blocks of this state (more than one is LF1009/LF4011 material).
    pub fn client_data(&self) -> Vec<&ClientData> {
        match &self.kind {
            StateKind::Inline(body) => body
                .elements
                .iter()
                .filter_map(|e| match e {
                    Element::ClientData(data) => Some(data),
                    _ => None,
                })
                .collect(),
            StateKind::Link(link) => link
                .body
                .items
                .iter()
                .filter_map(|item| match item {
                    LinkItem::ClientData(data) => Some(data),
                    _ => None,
                })
                .collect(),
            StateKind::Barrier(_) => Vec::new(),
        }
    }

    /// The first declaration of a type of this state, if any.
    pub fn type_decl(&self, kind: TypeDeclKind) -> Option<&TypeDecl> {
        self.body()?.type_decls().find(|decl| decl.kind == kind)
    }
}

impl StateBody {
    pub fn children(&self) -> impl Iterator<Item = &State> {
        self.elements.iter().filter_map(|e| match e {
            Element::Child(state) => Some(state),
            _ => None,
        })
    }

    pub fn ports(&self) -> impl Iterator<Item = &Port> {
        self.elements.iter().filter_map(|e| match e {
            Element::Port(port) => Some(port),
            _ => None,
        })
    }

    pub fn actions(&self) -> impl Iterator<Item = &Action> {
        self.elements.iter().filter_map(|e| match e {
            Element::Action(action) => Some(action),
            _ => None,
        })
    }

    pub fn type_decls(&self) -> impl Iterator<Item = &TypeDecl> {
        self.elements.iter().filter_map(|e| match e {
            Element::TypeDecl(decl) => Some(decl),
            _ => None,
        })
    }

    pub fn entry(&self) -> Option<&ScriptElement> {
        self.elements.iter().find_map(|e| match e {
            Element::Entry(script) => Some(script),
            _ => None,
        })
    }

    pub fn exit(&self) -> Option<&ScriptElement> {
        self.elements.iter().find_map(|e| match e {
            Element::Exit(script) => Some(script),
            _ => None,
        })
    }
}

impl LinkBody {
    pub fn ports(&self) -> impl Iterator<Item = &Port> {
        self.items.iter().filter_map(|item| match item {
            LinkItem::Port(port) => Some(port),
            _ => None,
        })
    }
}

impl Expr {
    /// The expression without surrounding parentheses.
    pub fn unparen(&self) -> &Expr {
        match &self.kind {
            ExprKind::Paren(inner) => inner.unparen(),
            _ => self,
        }
    }

    /// `name("s", …)` → `s`: a call of the plain name `name` whose first argument is a string
    /// literal (the robot's `child("x")`, `service("s")`); parentheses around either are allowed.
    pub fn string_call(&self, name: &str) -> Option<&str> {
        let ExprKind::Call { callee, args } = &self.unparen().kind else {
            return None;
        };
        match &callee.unparen().kind {
            ExprKind::Name(callee) if callee.text == name => first_string(args),
            _ => None,
        }
    }

    /// `object.method("s", …)` → (`object`, `s`), the first argument a string literal
    /// (`child("x").port("p")`, `service("s").event("e")`).
    pub fn method_string_call(&self, method: &str) -> Option<(&Expr, &str)> {
        let ExprKind::Call { callee, args } = &self.unparen().kind else {
            return None;
        };
        match &callee.unparen().kind {
            ExprKind::Member { object, name } if name.text == method => {
                Some((object, first_string(args)?))
            }
            _ => None,
        }
    }
}

fn first_string(args: &[Expr]) -> Option<&str> {
    match &args.first()?.unparen().kind {
        ExprKind::String(value) => Some(value),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    /// The condition of the root's one port in `a { port p CONDITION }`.
    fn condition(text: &str) -> super::Expr {
        let parse = crate::parse(&format!("a {{\n  port p {text}\n}}\n"));
        let root = parse.file.root.expect("a root");
        let port = root.ports()[0].clone();
        port.condition.expect("a condition")
    }

    #[test]
    fn string_calls_take_the_first_argument_when_it_is_a_string() {
        let call = |text: &str, name: &str| condition(text).string_call(name).map(str::to_string);
        assert_eq!(call("child(\"x\")", "child").as_deref(), Some("x"));
        assert_eq!(call("(child)((\"x\"), 2)", "child").as_deref(), Some("x"));
        assert_eq!(call("child(\"x\")", "service"), None);
        assert_eq!(call("child(x)", "child"), None);
        assert_eq!(call("child()", "child"), None);
        assert_eq!(call("a.child(\"x\")", "child"), None);
    }

    #[test]
    fn method_string_calls_give_their_object_and_first_string() {
        let expr = condition("service(\"s\").event((\"e\"))");
        let (object, item) = expr.method_string_call("event").expect("a method call");
        assert_eq!(item, "e");
        assert_eq!(object.string_call("service"), Some("s"));
        assert!(expr.method_string_call("operation").is_none());
        assert!(condition("event(\"e\")")
            .method_string_call("event")
            .is_none());
        assert!(condition("s.event(1)")
            .method_string_call("event")
            .is_none());
    }
}
