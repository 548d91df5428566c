//! What a script means (issue 14): one walk over its Lua 5.3 syntax tree (`full_moon`) that
//! records every use of the robot API (`parameter.a.b`, `child("x").result.f`, `.port("p")`,
//! `setResult{…}` keys, `service("s")`), locals with what they hold (so `local g = child("x")`
//! makes `g.result.f` the child's field), globals, and the checks LF3101–LF3111 (warnings at
//! most, spec §4.5.4). Positions are the `.lf` file's bytes: the script's content start plus
//! the byte offset full_moon gives.
//!
//! Lua's verdict on syntax stays with mlua (`lua.rs`); a script full_moon cannot parse still
//! gives the uses of the tree it recovered (for the editor while typing), but no checks.

use super::stdlib;
use crate::names::suggest;
use crate::services::{Catalog, Kind};
use crate::ty::Ty;
use crate::types::scope::Scope;
use full_moon::ast::{
    self, Call, Expression, Field, FunctionArgs, FunctionBody, Index, LastStmt, Parameter, Prefix,
    Stmt, Suffix, Var,
};
use full_moon::node::Node;
use full_moon::tokenizer::{Symbol, TokenReference, TokenType};
use full_moon::LuaVersion;
use lf_syntax::ast::TypeDeclKind;
use lf_syntax::{Code, Diagnostic, Span};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// A use of a name inside a script, before lf-check's model resolves it.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum LuaUse {
    /// `parameter.a.b` (at `b`, `fields` = [a, b]), a key of a `setResult{…}` table, or of a
    /// local holding one of them.
    Member {
        span: Span,
        decl: TypeDeclKind,
        fields: Vec<String>,
    },
    /// The name inside `child("x")`.
    ChildRef { span: Span, name: String },
    /// The name inside `child("x").port("p")`.
    PortRef {
        span: Span,
        child: String,
        name: String,
    },
    /// `child("x").result` (at `result`, no fields) and its fields.
    ChildResult {
        span: Span,
        child: String,
        fields: Vec<String>,
    },
    /// A robot built-in (`parameter`, `child`, `setResult`, `port`, …).
    Builtin { span: Span, name: &'static str },
    /// A local's declaration (`decl == span`) or use.
    Local {
        span: Span,
        name: String,
        decl: Span,
    },
    /// A global that is neither the robot's nor a local: a standard name, or one scripts set.
    Global { span: Span, name: String },
    /// The name inside `service("s")`.
    ServiceRef { span: Span, name: String },
    /// The name inside `service("s").operation("o")` or `.event("e")`.
    ServiceItemRef {
        span: Span,
        service: String,
        kind: Kind,
        name: String,
    },
    /// A member after an operation (`.status`, `.result.x`, `.error`, `.call`) or after an
    /// event's value (`.x.y`); `fields` from the first member to this one.
    ServiceItemField {
        span: Span,
        service: String,
        kind: Kind,
        name: String,
        fields: Vec<String>,
    },
}

/// A local of a script and where it can be seen, for completion.
#[derive(Clone, PartialEq, Eq, Debug)]
pub struct LocalInfo {
    pub name: String,
    pub decl: Span,
    /// From the end of its declaration to the end of its block.
    pub visible: Span,
    /// What it holds when known (`child("x")`, `parameter.a`), for hovers and completion.
    pub holds: Value,
}

/// What one walk found in a script.
#[derive(Clone, Debug, Default)]
pub struct ScriptFacts {
    pub uses: Vec<LuaUse>,
    pub locals: Vec<LocalInfo>,
    pub diagnostics: Vec<Diagnostic>,
    /// Globals read (not assigned) here; LF3108 is decided over the whole file.
    pub global_reads: Vec<(Span, String)>,
    /// Globals this script assigns (`count = 0`, `function f() … end`).
    pub global_writes: Vec<String>,
    /// Whether full_moon parsed the script without errors (checks only then).
    pub parsed: bool,
    /// The top-level fields each `setResult{…}`/`setVariable{…}` literal gives.
    pub given: Vec<(TypeDeclKind, String)>,
    /// Top-level literals lacking declared fields: LF3105 unless another script of the state
    /// gives them (a state often sets `result` in parts, one branch each).
    pub missing: Vec<Missing>,
}

#[derive(Clone, Debug)]
pub struct Missing {
    pub decl: TypeDeclKind,
    /// The table's `{`.
    pub span: Span,
    pub fields: Vec<String>,
}

impl Missing {
    /// LF3105 for the fields none of `given` (the state's literals) sets.
    pub fn diagnostic(&self, given: &[(TypeDeclKind, String)]) -> Option<Diagnostic> {
        let missing: Vec<&str> = self
            .fields
            .iter()
            .filter(|f| !given.iter().any(|(d, g)| *d == self.decl && g == *f))
            .map(String::as_str)
            .collect();
        missing_fields(decl_word(self.decl), &[], &missing, self.span)
    }
}

fn missing_fields(root: &str, path: &[String], missing: &[&str], span: Span) -> Option<Diagnostic> {
    if missing.is_empty() {
        return None;
    }
    let owner = path_text(root, path);
    let list = missing
        .iter()
        .map(|m| format!("`{m}`"))
        .collect::<Vec<_>>()
        .join(", ");
    let (noun, verb) = match missing.len() {
        1 => ("field", "is"),
        _ => ("fields", "are"),
    };
    Some(Diagnostic::new(
        Code::LF3105,
        span,
        format!("this table for `{owner}` lacks the {noun} {list}, which {verb} declared"),
    ))
}

/// Where a table literal goes: a state's own data (`setResult{…}`, `setVariable{…}`: its keys
/// are uses of the declared fields) or an operation's request (`call{…}`: checked against the
/// descriptor, no uses).
#[derive(Clone, Debug)]
enum Target {
    Decl(TypeDeclKind),
    /// The name messages give the request (`grasp.request`).
    Request(String),
}

impl Target {
    fn root(&self) -> &str {
        match self {
            Target::Decl(decl) => decl_word(*decl),
            Target::Request(root) => root,
        }
    }
}

/// What an expression is known to hold.
#[derive(Clone, PartialEq, Eq, Debug)]
pub enum Value {
    Unknown,
    /// `parameter` / `result` / `variable` followed by fields.
    Root(TypeDeclKind, Vec<String>),
    /// A robot function (`child`, `service`, `setResult`, …).
    Function(&'static str),
    Child(String),
    /// `child("x").port`, waiting for its argument.
    PortOf(String),
    ChildResult(String, Vec<String>),
    Service(String),
    /// `service("s").operation` / `.event`, waiting for its argument.
    ServiceItemOf(String, Kind),
    /// `service("s").operation("o")` or `service("s").event("e")`, followed by `fields`
    /// (`result`, `x` for `.result.x`; an event's fields).
    ServiceItem {
        service: String,
        kind: Kind,
        name: String,
        fields: Vec<String>,
    },
    /// A standard library (`string`) or a sandboxed one (`os`).
    Library(&'static str),
}

impl Value {
    /// How hovers name it (`child("x").result.f`); `None` when nothing is known.
    pub fn describe(&self) -> Option<String> {
        Some(match self {
            Value::Root(decl, fields) => path_text(decl_word(*decl), fields),
            Value::Child(x) => format!("child(\"{x}\")"),
            Value::ChildResult(x, fields) => path_text(&format!("child(\"{x}\").result"), fields),
            Value::Service(s) => format!("service(\"{s}\")"),
            Value::ServiceItem {
                service,
                kind,
                name,
                fields,
            } => path_text(
                &format!("service(\"{service}\").{}(\"{name}\")", kind.word()),
                fields,
            ),
            Value::Function(name) | Value::Library(name) => name.to_string(),
            Value::Unknown | Value::PortOf(_) | Value::ServiceItemOf(..) => return None,
        })
    }
}

fn decl_word(decl: TypeDeclKind) -> &'static str {
    match decl {
        TypeDeclKind::Parameter => "parameter",
        TypeDeclKind::Result => "result",
        TypeDeclKind::Variable => "variable",
    }
}

fn path_text(root: &str, fields: &[String]) -> String {
    let mut text = root.to_string();
    for field in fields {
        text.push('.');
        text.push_str(field);
    }
    text
}

struct Local {
    name: String,
    decl: Span,
    value: Value,
}

/// Facts of scripts analysed before, at base 0, by script text (with the scope they were
/// analysed in). An edit changes few scripts, but every model build walks all of them: the
/// language server rebuilds a file's model on each keystroke. Bounded like the Lua verdicts
/// (`ScriptCache`): cleared when the texts it holds pass [`FACTS_LIMIT`] bytes.
struct FactsCache {
    entries: HashMap<Box<str>, Vec<ScopedFacts>>,
    bytes: usize,
}

/// The facts of one script text in the scope (and with the services) they were found in.
type ScopedFacts = (Option<Arc<Scope>>, Option<Arc<Catalog>>, Arc<ScriptFacts>);

/// Whether two builds see the same services (the catalog of one bundle is one `Arc`).
fn same_services(a: Option<&Arc<Catalog>>, b: Option<&Arc<Catalog>>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some(a), Some(b)) => Arc::ptr_eq(a, b) || a == b,
        _ => false,
    }
}

const FACTS_LIMIT: usize = 32 << 20;

static FACTS: Mutex<Option<FactsCache>> = Mutex::new(None);

/// [`analyse_in`] at base 0, answered from the process's cache when the same text was
/// analysed in an equal scope with the same services before. Shared, not copied: the caller
/// moves what it keeps to the script's position ([`shift_diagnostic`], [`Missing::shifted`],
/// [`LocalInfo::shifted`]).
pub fn analyse_cached(
    content: &str,
    scope: Option<&Arc<Scope>>,
    services: Option<&Arc<Catalog>>,
) -> Arc<ScriptFacts> {
    let lock = || FACTS.lock().unwrap_or_else(|p| p.into_inner());
    let found = lock()
        .as_ref()
        .and_then(|cache| cache.entries.get(content))
        .and_then(|known| {
            known
                .iter()
                .find(|(s, c, _)| {
                    let same_scope = match (s, scope) {
                        (Some(known), Some(scope)) => {
                            Arc::ptr_eq(known, scope) || known.same_but_positions(scope)
                        }
                        (known, scope) => known.is_none() && scope.is_none(),
                    };
                    same_scope && same_services(c.as_ref(), services)
                })
                .map(|(_, _, facts)| facts.clone())
        });
    if let Some(facts) = found {
        return facts;
    }
    let facts = Arc::new(analyse_in(
        content,
        0,
        scope.map(Arc::as_ref),
        services.map(Arc::as_ref),
    ));
    let mut guard = lock();
    let cache = guard.get_or_insert_with(|| FactsCache {
        entries: HashMap::new(),
        bytes: 0,
    });
    cache.bytes += content.len();
    if cache.bytes > FACTS_LIMIT {
        cache.entries.clear();
        cache.bytes = content.len();
    }
    cache.entries.entry(content.into()).or_default().push((
        scope.cloned(),
        services.cloned(),
        facts.clone(),
    ));
    facts
}

fn shift(span: Span, base: u32) -> Span {
    Span::new(span.start + base, span.end + base)
}

/// A diagnostic of a script analysed at base 0, moved to the script's position `base`.
pub fn shift_diagnostic(diagnostic: &Diagnostic, base: u32) -> Diagnostic {
    let mut diagnostic = diagnostic.clone();
    diagnostic.span = shift(diagnostic.span, base);
    for related in &mut diagnostic.related {
        related.span = shift(related.span, base);
    }
    for fix in &mut diagnostic.fixes {
        for edit in &mut fix.edits {
            edit.span = shift(edit.span, base);
        }
    }
    diagnostic
}

impl Missing {
    /// Moved `base` bytes on (see [`analyse_cached`]).
    pub fn shifted(&self, base: u32) -> Missing {
        Missing {
            span: shift(self.span, base),
            ..self.clone()
        }
    }
}

impl LocalInfo {
    /// Moved `base` bytes on (see [`analyse_cached`]).
    pub fn shifted(&self, base: u32) -> LocalInfo {
        LocalInfo {
            decl: shift(self.decl, base),
            visible: shift(self.visible, base),
            ..self.clone()
        }
    }
}

/// Analyses the Lua text `content` that starts at byte `base` of the `.lf` file, in the scope
/// of its state (`None`: a state whose scope is not known, e.g. while the file is half-typed).
pub fn analyse(content: &str, base: u32, scope: Option<&Scope>) -> ScriptFacts {
    analyse_in(content, base, scope, None)
}

/// [`analyse`] with what the bundle knows of services: `call{…}` request literals are checked
/// against the operation's descriptor.
pub fn analyse_in(
    content: &str,
    base: u32,
    scope: Option<&Scope>,
    services: Option<&Catalog>,
) -> ScriptFacts {
    let parsed = full_moon::parse_fallible(&super::tokens::lexable(content), LuaVersion::lua53());
    let mut walker = Walker {
        text: content,
        base,
        scope,
        services,
        check: parsed.errors().is_empty(),
        facts: ScriptFacts {
            parsed: parsed.errors().is_empty(),
            ..ScriptFacts::default()
        },
        blocks: Vec::new(),
    };
    walker.block(parsed.ast().nodes(), content.len());
    // Kept by the process's cache and every model of the file: at their exact size.
    let mut facts = walker.facts;
    facts.uses = lf_syntax::sizing::exact(facts.uses);
    facts.locals = lf_syntax::sizing::exact(facts.locals);
    facts
}

struct Walker<'a> {
    text: &'a str,
    base: u32,
    scope: Option<&'a Scope>,
    services: Option<&'a Catalog>,
    check: bool,
    facts: ScriptFacts,
    /// The locals of each open block, innermost last.
    blocks: Vec<Vec<Local>>,
}

impl Walker<'_> {
    /// The `.lf` span of a token, `None` for tokens full_moon made up while recovering.
    fn span(&self, token: &TokenReference) -> Option<Span> {
        let start = token.token().start_position().bytes();
        let end = token.token().end_position().bytes();
        let written = self.text.get(start..end)?;
        (end > start && written == token.token().to_string())
            .then(|| Span::new(self.base + start as u32, self.base + end as u32))
    }

    /// The span of a quoted string's content, and its value (escapes are not followed: a name
    /// with an escape is not a name).
    fn string(&self, token: &TokenReference) -> Option<(Span, String)> {
        let TokenType::StringLiteral {
            literal,
            multi_line_depth: 0,
            ..
        } = token.token_type()
        else {
            return None;
        };
        let span = self.span(token)?;
        if literal.contains('\\') || span.len() < 2 {
            return None;
        }
        Some((crate::model::string_inner(span), literal.to_string()))
    }

    fn offset_of(&self, node: &impl Node, end: bool) -> Option<u32> {
        let position = match end {
            true => node.end_position()?,
            false => node.start_position()?,
        };
        Some(self.base + position.bytes() as u32)
    }

    fn warn(&mut self, diagnostic: Diagnostic) {
        if self.check {
            self.facts.diagnostics.push(diagnostic);
        }
    }

    fn lookup(&self, name: &str) -> Option<&Local> {
        self.blocks
            .iter()
            .rev()
            .flat_map(|block| block.iter().rev())
            .find(|local| local.name == name)
    }

    /// Declares a local visible from `from` to `to` (`.lf` offsets).
    fn declare(&mut self, token: &TokenReference, value: Value, from: u32, to: u32) {
        let Some(span) = self.span(token) else {
            return;
        };
        let name = token.token().to_string();
        self.facts.uses.push(LuaUse::Local {
            span,
            name: name.clone(),
            decl: span,
        });
        self.facts.locals.push(LocalInfo {
            name: name.clone(),
            decl: span,
            visible: Span::new(from.max(span.end), to.max(from)),
            holds: value.clone(),
        });
        if let Some(block) = self.blocks.last_mut() {
            block.push(Local {
                name,
                decl: span,
                value,
            });
        }
    }

    /// A block whose locals are visible up to byte `end` of the script.
    fn block(&mut self, block: &ast::Block, end: usize) {
        self.blocks.push(Vec::new());
        let to = self.base + end as u32;
        for stmt in block.stmts() {
            self.stmt(stmt, to);
        }
        if let Some(LastStmt::Return(ret)) = block.last_stmt() {
            for expr in ret.returns() {
                self.expr(expr);
            }
        }
        self.blocks.pop();
    }

    /// A nested block ending at `end_token` (`end`, `until`, `else` …).
    fn inner(&mut self, block: &ast::Block, end_token: &TokenReference) {
        let end = end_token.token().start_position().bytes();
        self.block(block, end);
    }

    fn stmt(&mut self, stmt: &Stmt, block_end: u32) {
        let after = self.offset_of(stmt, true).unwrap_or(block_end);
        match stmt {
            Stmt::LocalAssignment(local) => {
                let values: Vec<Value> = local.expressions().iter().map(|e| self.expr(e)).collect();
                for (i, name) in local.names().iter().enumerate() {
                    let value = values.get(i).cloned().unwrap_or(Value::Unknown);
                    self.declare(name, value, after, block_end);
                }
            }
            Stmt::Assignment(assignment) => {
                for expr in assignment.expressions() {
                    self.expr(expr);
                }
                for var in assignment.variables() {
                    self.assign(var);
                }
            }
            Stmt::FunctionCall(call) => {
                self.chain(call.prefix(), call.suffixes().collect());
            }
            Stmt::Do(block) => self.inner(block.block(), block.end_token()),
            Stmt::While(w) => {
                self.expr(w.condition());
                self.inner(w.block(), w.end_token());
            }
            Stmt::Repeat(r) => {
                // `until` sees the block's locals: walk it inside the block's scope.
                self.blocks.push(Vec::new());
                let end = self.base + r.until_token().token().start_position().bytes() as u32;
                for stmt in r.block().stmts() {
                    self.stmt(stmt, end);
                }
                self.expr(r.until());
                self.blocks.pop();
            }
            Stmt::If(i) => {
                self.expr(i.condition());
                let first_end = i
                    .else_if()
                    .and_then(|e| e.first().map(|e| e.else_if_token()))
                    .or(i.else_token())
                    .unwrap_or(i.end_token());
                self.inner(i.block(), first_end);
                if let Some(branches) = i.else_if() {
                    for (n, branch) in branches.iter().enumerate() {
                        self.expr(branch.condition());
                        let end = branches
                            .get(n + 1)
                            .map(|e| e.else_if_token())
                            .or(i.else_token())
                            .unwrap_or(i.end_token());
                        self.inner(branch.block(), end);
                    }
                }
                if let Some(block) = i.else_block() {
                    self.inner(block, i.end_token());
                }
            }
            Stmt::NumericFor(f) => {
                self.expr(f.start());
                self.expr(f.end());
                if let Some(step) = f.step() {
                    self.expr(step);
                }
                self.blocks.push(Vec::new());
                let from = self.base + f.do_token().token().end_position().bytes() as u32;
                let to = self.base + f.end_token().token().start_position().bytes() as u32;
                self.declare(f.index_variable(), Value::Unknown, from, to);
                self.inner(f.block(), f.end_token());
                self.blocks.pop();
            }
            Stmt::GenericFor(f) => {
                for expr in f.expressions() {
                    self.expr(expr);
                }
                self.blocks.push(Vec::new());
                let from = self.base + f.do_token().token().end_position().bytes() as u32;
                let to = self.base + f.end_token().token().start_position().bytes() as u32;
                for name in f.names() {
                    self.declare(name, Value::Unknown, from, to);
                }
                self.inner(f.block(), f.end_token());
                self.blocks.pop();
            }
            Stmt::FunctionDeclaration(declaration) => {
                let name = declaration.name();
                let mut names = name.names().iter();
                if let Some(first) = names.next() {
                    let single = name.names().len() == 1 && name.method_name().is_none();
                    self.name_use(first, single);
                }
                let method = name.method_name().is_some();
                self.function(declaration.body(), method);
            }
            Stmt::LocalFunction(local) => {
                // Visible inside its own body (recursion) and after it.
                let from = self.span(local.name()).map_or(after, |s| s.end);
                self.declare(local.name(), Value::Unknown, from, block_end);
                self.function(local.body(), false);
            }
            Stmt::Goto(_) | Stmt::Label(_) => {}
            _ => {}
        }
    }

    /// A function body: its parameters (and `self` for methods) are locals of its block.
    fn function(&mut self, body: &FunctionBody, method: bool) {
        self.blocks.push(Vec::new());
        let from = self
            .offset_of(body.parameters_parentheses().tokens().1, true)
            .unwrap_or(self.base);
        let to = self.base + body.end_token().token().start_position().bytes() as u32;
        if method {
            // `self` is declared by the `:` of `function t:m()`; it has no name to point at,
            // so it is in scope without an occurrence.
            let at = Span::new(from, from);
            if let Some(block) = self.blocks.last_mut() {
                block.push(Local {
                    name: "self".to_string(),
                    decl: at,
                    value: Value::Unknown,
                });
            }
        }
        for parameter in body.parameters() {
            if let Parameter::Name(token) = parameter {
                self.declare(token, Value::Unknown, from, to);
            }
        }
        self.inner(body.block(), body.end_token());
        self.blocks.pop();
    }

    /// The target of an assignment.
    fn assign(&mut self, var: &Var) {
        match var {
            Var::Name(token) => {
                let word = token.token().to_string();
                if self.lookup(&word).is_some() {
                    self.name(token);
                } else if word == "parameter" {
                    if let Some(span) = self.span(token) {
                        self.facts.uses.push(LuaUse::Builtin {
                            span,
                            name: "parameter",
                        });
                        self.warn(Diagnostic::new(
                            Code::LF3102,
                            span,
                            "`parameter` is read-only: assigning to it fails on the robot",
                        ));
                    }
                } else {
                    self.name_use(token, true);
                }
            }
            Var::Expression(expression) => {
                let suffixes: Vec<&Suffix> = expression.suffixes().collect();
                // A local holding `parameter.a` holds a copy (values cross into Lua as tables,
                // spec §7.6): only a chain starting at the name `parameter` writes into it.
                let direct = matches!(expression.prefix(), Prefix::Name(t) if t.token().to_string() == "parameter" && self.lookup("parameter").is_none());
                let value = self.chain(expression.prefix(), suffixes);
                if let (true, Value::Root(TypeDeclKind::Parameter, fields)) = (direct, value) {
                    if let Some(span) = self.span_of_node(var) {
                        let path = path_text("parameter", &fields);
                        self.warn(Diagnostic::new(
                            Code::LF3102,
                            span,
                            format!("`{path}` is read-only (part of `parameter`): assigning to it fails on the robot"),
                        ));
                    }
                }
            }
            _ => {}
        }
    }

    fn span_of_node(&self, node: &impl Node) -> Option<Span> {
        Some(Span::new(
            self.offset_of(node, false)?,
            self.offset_of(node, true)?,
        ))
    }

    /// A global written (`write`) or a name read where no local shadows it.
    fn name_use(&mut self, token: &TokenReference, write: bool) {
        let word = token.token().to_string();
        if self.lookup(&word).is_some() {
            self.name(token);
            return;
        }
        match write {
            true => {
                if let Some(span) = self.span(token) {
                    self.facts.uses.push(LuaUse::Global {
                        span,
                        name: word.clone(),
                    });
                }
                self.facts.global_writes.push(word);
            }
            false => {
                self.name(token);
            }
        }
    }

    /// A name read: a local, a robot name, a standard one, or a global.
    fn name(&mut self, token: &TokenReference) -> Value {
        let word = token.token().to_string();
        let span = self.span(token);
        if let Some(local) = self.lookup(&word) {
            let (decl, value) = (local.decl, local.value.clone());
            if let (Some(span), false) = (span, decl.is_empty()) {
                self.facts.uses.push(LuaUse::Local {
                    span,
                    name: word,
                    decl,
                });
            }
            return value;
        }
        let Some(span) = span else {
            return Value::Unknown;
        };
        if let Some(builtin) = crate::builtins::builtin(&word) {
            let name = builtin.name;
            if builtin.place != crate::builtins::Place::Member {
                self.facts.uses.push(LuaUse::Builtin { span, name });
                return match name {
                    "parameter" => Value::Root(TypeDeclKind::Parameter, Vec::new()),
                    "result" => Value::Root(TypeDeclKind::Result, Vec::new()),
                    "variable" => Value::Root(TypeDeclKind::Variable, Vec::new()),
                    "parent" => {
                        self.warn(Diagnostic::new(
                            Code::LF3111,
                            span,
                            "`parent` is reserved; its meaning is unknown and using it fails at run time",
                        ));
                        Value::Unknown
                    }
                    _ => Value::Function(name),
                };
            }
        }
        if let Some(std) = stdlib::SANDBOXED.iter().find(|s| **s == word) {
            self.facts.uses.push(LuaUse::Global {
                span,
                name: word.clone(),
            });
            return Value::Library(std);
        }
        if let Some(std) = stdlib::std_name(&word).filter(|_| stdlib::is_std_global(&word)) {
            self.facts.uses.push(LuaUse::Global { span, name: word });
            return Value::Library(std.name);
        }
        self.facts.uses.push(LuaUse::Global {
            span,
            name: word.clone(),
        });
        if self.check {
            self.facts.global_reads.push((span, word));
        }
        Value::Unknown
    }

    fn expr(&mut self, expr: &Expression) -> Value {
        match expr {
            Expression::BinaryOperator { lhs, rhs, .. } => {
                self.expr(lhs);
                self.expr(rhs);
                Value::Unknown
            }
            Expression::Parentheses { expression, .. } => self.expr(expression),
            Expression::UnaryOperator { expression, .. } => {
                self.expr(expression);
                Value::Unknown
            }
            Expression::Function(function) => {
                self.function(function.body(), false);
                Value::Unknown
            }
            Expression::FunctionCall(call) => self.chain(call.prefix(), call.suffixes().collect()),
            Expression::TableConstructor(table) => {
                self.table(table);
                Value::Unknown
            }
            Expression::Var(Var::Name(token)) => {
                let value = self.name(token);
                self.sandbox(&value, None, token);
                value
            }
            Expression::Var(Var::Expression(var)) => {
                self.chain(var.prefix(), var.suffixes().collect())
            }
            _ => Value::Unknown,
        }
    }

    fn table(&mut self, table: &ast::TableConstructor) {
        for field in table.fields() {
            match field {
                Field::ExpressionKey { key, value, .. } => {
                    self.expr(key);
                    self.expr(value);
                }
                Field::NameKey { value, .. } => {
                    self.expr(value);
                }
                Field::NoKey(value) => {
                    self.expr(value);
                }
                _ => {}
            }
        }
    }

    /// LF3110 for a sandboxed library, unless it is `os.time`/`os.clock` (`member`).
    fn sandbox(&mut self, value: &Value, member: Option<&str>, token: &TokenReference) {
        let Value::Library(name) = value else {
            return;
        };
        if !stdlib::is_sandboxed(name) {
            return;
        }
        if *name == "os" && member.is_some_and(|m| stdlib::OS_KEPT.contains(&m)) {
            return;
        }
        if let Some(span) = self.span(token) {
            let message = match *name {
                "os" => "`os` is not available on the robot (only `os.time` and `os.clock` are)"
                    .to_string(),
                _ => {
                    format!("`{name}` is not available on the robot: scripts cannot reach the host")
                }
            };
            self.warn(Diagnostic::new(Code::LF3110, span, message));
        }
    }

    /// `prefix` followed by `.name`, `[key]` and calls, left to right.
    fn chain(&mut self, prefix: &Prefix, suffixes: Vec<&Suffix>) -> Value {
        let mut value = match prefix {
            Prefix::Name(token) => {
                let value = self.name(token);
                let member = match suffixes.first() {
                    Some(Suffix::Index(Index::Dot { name, .. })) => Some(name.token().to_string()),
                    _ => None,
                };
                self.sandbox(&value, member.as_deref(), token);
                value
            }
            Prefix::Expression(expr) => self.expr(expr),
            _ => Value::Unknown,
        };
        for suffix in suffixes {
            value = match suffix {
                Suffix::Index(Index::Dot { name, .. }) => self.dot(value, name),
                Suffix::Index(Index::Brackets { expression, .. }) => {
                    self.bracket(value, expression)
                }
                Suffix::Call(Call::AnonymousCall(args)) => self.call(value, args),
                Suffix::Call(Call::MethodCall(method)) => {
                    self.args(method.args());
                    Value::Unknown
                }
                _ => Value::Unknown,
            };
        }
        value
    }

    /// `value.name`.
    fn dot(&mut self, value: Value, name: &TokenReference) -> Value {
        let word = name.token().to_string();
        let Some(span) = self.span(name) else {
            return Value::Unknown;
        };
        match value {
            Value::Root(decl, fields) => self.root_member(span, decl, fields, word),
            Value::ChildResult(child, mut fields) => {
                fields.push(word);
                let ty = self
                    .scope
                    .and_then(|s| s.child(&child))
                    .map(|c| c.result.clone());
                let root = format!("child(\"{child}\").result");
                self.check_field(span, &root, ty, &fields);
                self.facts.uses.push(LuaUse::ChildResult {
                    span,
                    child: child.clone(),
                    fields: fields.clone(),
                });
                Value::ChildResult(child, fields)
            }
            Value::Child(child) => match word.as_str() {
                "result" => {
                    self.facts.uses.push(LuaUse::ChildResult {
                        span,
                        child: child.clone(),
                        fields: Vec::new(),
                    });
                    Value::ChildResult(child, Vec::new())
                }
                "port" => {
                    self.facts.uses.push(LuaUse::Builtin { span, name: "port" });
                    Value::PortOf(child)
                }
                _ => Value::Unknown,
            },
            Value::Service(service) => {
                let kind = match word.as_str() {
                    "operation" => Kind::Operation,
                    "event" => Kind::Event,
                    _ => return Value::Unknown,
                };
                if let Some(name) = crate::model::builtin(&word) {
                    self.facts.uses.push(LuaUse::Builtin { span, name });
                }
                Value::ServiceItemOf(service, kind)
            }
            Value::ServiceItem {
                service,
                kind,
                name,
                mut fields,
            } => {
                if kind == Kind::Operation
                    && fields.is_empty()
                    && !OPERATION_FIELDS.contains(&word.as_str())
                {
                    let owner = format!("service(\"{service}\").operation(\"{name}\")");
                    let diagnostic = Diagnostic::new(
                        Code::LF3101,
                        span,
                        format!("`{owner}` has no field `{word}` (operations have `status`, `result`, `error` and `call`)"),
                    );
                    self.warn(suggest(diagnostic, &word, OPERATION_FIELDS, span));
                    return Value::Unknown;
                }
                fields.push(word);
                self.check_described_field(span, &service, kind, &name, &fields);
                self.facts.uses.push(LuaUse::ServiceItemField {
                    span,
                    service: service.clone(),
                    kind,
                    name: name.clone(),
                    fields: fields.clone(),
                });
                Value::ServiceItem {
                    service,
                    kind,
                    name,
                    fields,
                }
            }
            Value::Library(library) => {
                let member = format!("{library}.{word}");
                match stdlib::std_name(&member) {
                    Some(std) => {
                        self.facts.uses.push(LuaUse::Global { span, name: member });
                        Value::Library(std.name)
                    }
                    None => Value::Unknown,
                }
            }
            _ => Value::Unknown,
        }
    }

    /// The field `word` (at `span`) after `parameter.a…` / `result…` / `variable…`, written
    /// `.word` or `["word"]`: checked against the declared type and recorded as a use.
    fn root_member(
        &mut self,
        span: Span,
        decl: TypeDeclKind,
        mut fields: Vec<String>,
        word: String,
    ) -> Value {
        fields.push(word);
        self.check_field(span, decl_word(decl), self.root_ty(decl), &fields);
        self.facts.uses.push(LuaUse::Member {
            span,
            decl,
            fields: fields.clone(),
        });
        Value::Root(decl, fields)
    }

    /// `value[key]`: a string key names a field (`parameter["end"]`); other keys index arrays.
    fn bracket(&mut self, value: Value, key: &Expression) -> Value {
        if let Expression::String(token) = key {
            if let Some((span, word)) = self.string(token) {
                match value {
                    Value::Root(decl, fields) => return self.root_member(span, decl, fields, word),
                    _ => return Value::Unknown,
                }
            }
        }
        self.expr(key);
        match value {
            // An array item keeps the path: field paths go through arrays.
            Value::Root(decl, fields) => Value::Root(decl, fields),
            Value::ChildResult(child, fields) => Value::ChildResult(child, fields),
            held @ Value::ServiceItem { .. } => held,
            _ => Value::Unknown,
        }
    }

    fn root_ty(&self, decl: TypeDeclKind) -> Option<Ty> {
        let scope = self.scope?;
        Some(match decl {
            TypeDeclKind::Parameter => scope.parameter.clone(),
            TypeDeclKind::Result => scope.result.clone(),
            TypeDeclKind::Variable => scope.variable.clone(),
        })
    }

    /// LF3101 for a member after `.result`/`.error` of an operation, or after an event, that
    /// its descriptor's type lacks: only for a service a world binds (the app's unbound
    /// descriptors may describe another service's name).
    fn check_described_field(
        &mut self,
        span: Span,
        service: &str,
        kind: Kind,
        name: &str,
        fields: &[String],
    ) {
        let Some(catalog) = self.services.filter(|c| c.bound(service).is_some()) else {
            return;
        };
        let item = format!("service(\"{service}\").{}(\"{name}\")", kind.word());
        let (root, ty, rest) = match (kind, fields.split_first()) {
            (Kind::Event, _) => (item, catalog.event(service, name).map(|e| &e.ty), fields),
            (Kind::Operation, Some((first, rest))) if first == "result" || first == "error" => {
                let operation = catalog.operation(service, name);
                let ty = match first.as_str() {
                    "result" => operation.map(|o| &o.result),
                    _ => operation.map(|o| &o.error),
                };
                (format!("{item}.{first}"), ty, rest)
            }
            _ => return,
        };
        if rest.is_empty() {
            return;
        }
        let ty = ty.map(Ty::from_model);
        self.check_field(span, &root, ty, rest);
    }

    /// LF3101 when the last of `fields` is not a field of the struct the others lead to.
    fn check_field(&mut self, span: Span, root: &str, ty: Option<Ty>, fields: &[String]) {
        let Some(ty) = ty else {
            return;
        };
        let Some((last, init)) = fields.split_last() else {
            return;
        };
        let Some(mut parent) = ty.field_path(init) else {
            return;
        };
        while let Ty::Array { element, .. } = parent {
            parent = element;
        }
        let Ty::Struct(known) = parent else {
            return;
        };
        if known.iter().any(|(name, _)| name == last) {
            return;
        }
        let owner = path_text(root, init);
        let names: Vec<&str> = known.iter().map(|(name, _)| name.as_str()).collect();
        let message = match known.is_empty() {
            true => format!("`{owner}` has no fields, so `{last}` is nil"),
            false => format!("`{owner}` has no field `{last}`"),
        };
        let diagnostic = Diagnostic::new(Code::LF3101, span, message);
        let diagnostic = suggest(diagnostic, last, &names, span);
        self.warn(diagnostic);
    }

    fn args(&mut self, args: &FunctionArgs) -> Vec<Value> {
        match args {
            FunctionArgs::Parentheses { arguments, .. } => {
                arguments.iter().map(|a| self.expr(a)).collect()
            }
            FunctionArgs::TableConstructor(table) => {
                self.table(table);
                vec![Value::Unknown]
            }
            _ => vec![Value::Unknown],
        }
    }

    /// The first argument when it is a string literal: its content span and value.
    fn string_arg(&self, args: &FunctionArgs) -> Option<(Span, String)> {
        match args {
            FunctionArgs::Parentheses { arguments, .. } => match arguments.iter().next() {
                Some(Expression::String(token)) if arguments.len() == 1 => self.string(token),
                _ => None,
            },
            FunctionArgs::String(token) => self.string(token),
            _ => None,
        }
    }

    /// `value(args)`.
    fn call(&mut self, value: Value, args: &FunctionArgs) -> Value {
        match value {
            Value::Function("child") => {
                if let Some((span, name)) = self.string_arg(args) {
                    self.child_ref(span, &name);
                    return Value::Child(name);
                }
            }
            Value::Function("service") => {
                if let Some((span, name)) = self.string_arg(args) {
                    self.facts.uses.push(LuaUse::ServiceRef {
                        span,
                        name: name.clone(),
                    });
                    return Value::Service(name);
                }
            }
            Value::ServiceItemOf(service, kind) => {
                if let Some((span, name)) = self.string_arg(args) {
                    self.facts.uses.push(LuaUse::ServiceItemRef {
                        span,
                        service: service.clone(),
                        kind,
                        name: name.clone(),
                    });
                    let unknown = self.services.and_then(|c| {
                        crate::services::unknown_item(c, span, &service, kind, &name)
                    });
                    if let Some(diagnostic) = unknown {
                        self.warn(diagnostic);
                    }
                    return Value::ServiceItem {
                        service,
                        kind,
                        name,
                        fields: Vec::new(),
                    };
                }
            }
            Value::PortOf(child) => {
                if let Some((span, name)) = self.string_arg(args) {
                    self.port_ref(span, &child, &name);
                    return Value::Unknown;
                }
            }
            Value::Function(setter @ ("setResult" | "setVariable")) => {
                let decl = match setter {
                    "setResult" => TypeDeclKind::Result,
                    _ => TypeDeclKind::Variable,
                };
                if let Some(table) = single_table(args) {
                    let ty = self.root_ty(decl);
                    let target = Target::Decl(decl);
                    self.literal_table(table, ty.as_ref(), &target, &mut Vec::new());
                    return Value::Unknown;
                }
                if let (FunctionArgs::Parentheses { arguments, .. }, Some(ty)) =
                    (args, self.root_ty(decl))
                {
                    if let (1, Some(arg)) = (arguments.len(), arguments.iter().next()) {
                        self.literal_value(arg, &ty, &Target::Decl(decl), &mut Vec::new());
                        return Value::Unknown;
                    }
                }
            }
            Value::Function("printf") => {
                self.printf(args);
            }
            Value::ServiceItem {
                service,
                kind: Kind::Operation,
                name,
                fields,
            } if fields == ["call"] => {
                let request = self
                    .services
                    .and_then(|c| c.operation(&service, &name))
                    .map(|o| Ty::from_model(&o.request));
                if let (Some(table), Some(ty)) = (single_table(args), request) {
                    let target = Target::Request(format!("{name}.request"));
                    self.literal_table(table, Some(&ty), &target, &mut Vec::new());
                    return Value::Unknown;
                }
            }
            _ => {}
        }
        self.args(args);
        Value::Unknown
    }

    fn child_ref(&mut self, span: Span, name: &str) {
        self.facts.uses.push(LuaUse::ChildRef {
            span,
            name: name.to_string(),
        });
        let Some(scope) = self.scope else {
            return;
        };
        if scope.child(name).is_some() {
            return;
        }
        let names: Vec<&str> = scope.children.iter().map(|c| c.name.as_str()).collect();
        let state = &scope.state;
        let message = match names.is_empty() {
            true => format!("`{state}` has no children, so `child(\"{name}\")` is nil"),
            false => format!("`{state}` has no child `{name}`"),
        };
        let diagnostic = Diagnostic::new(Code::LF3103, span, message);
        let diagnostic = suggest(diagnostic, name, &names, span);
        self.warn(diagnostic);
    }

    fn port_ref(&mut self, span: Span, child: &str, name: &str) {
        self.facts.uses.push(LuaUse::PortRef {
            span,
            child: child.to_string(),
            name: name.to_string(),
        });
        let Some(ports) = self
            .scope
            .and_then(|s| s.child(child))
            .and_then(|c| c.ports.as_ref())
        else {
            return;
        };
        if ports.iter().any(|p| p == name) {
            return;
        }
        let names: Vec<&str> = ports.iter().map(String::as_str).collect();
        let diagnostic = Diagnostic::new(
            Code::LF3104,
            span,
            format!("child `{child}` has no port `{name}`"),
        );
        let diagnostic = suggest(diagnostic, name, &names, span);
        self.warn(diagnostic);
    }

    /// A table literal given where a value of `ty` goes (`setResult{…}`): its keys are uses of
    /// the fields; LF3105 (a field missing), LF3106 (unknown), LF3107 (a literal of the wrong
    /// kind).
    fn literal_table(
        &mut self,
        table: &ast::TableConstructor,
        ty: Option<&Ty>,
        target: &Target,
        path: &mut Vec<String>,
    ) {
        let struct_fields = match ty {
            Some(Ty::Struct(fields)) => Some(fields),
            _ => None,
        };
        let element = match ty {
            Some(Ty::Array { element, .. }) => Some(element.as_ref()),
            _ => None,
        };
        let mut given: Vec<String> = Vec::new();
        let mut positional = false;
        for field in table.fields() {
            let (key, value) = match field {
                Field::NameKey { key, value, .. } => match self.span(key) {
                    Some(span) => ((span, key.token().to_string()), value.as_ref()),
                    None => {
                        self.expr(value);
                        continue;
                    }
                },
                Field::ExpressionKey { key, value, .. } => match key.as_ref() {
                    Expression::String(token) => match self.string(token) {
                        Some(found) => (found, value.as_ref()),
                        None => {
                            positional = true;
                            self.expr(value);
                            continue;
                        }
                    },
                    other => {
                        positional = true;
                        self.expr(other);
                        self.expr(value);
                        continue;
                    }
                },
                Field::NoKey(value) => {
                    positional = true;
                    match element {
                        Some(element) => self.literal_value(value, element, target, path),
                        None => {
                            self.expr(value);
                        }
                    }
                    continue;
                }
                _ => continue,
            };
            let (span, name) = key;
            path.push(name.clone());
            given.push(name.clone());
            let field_ty = struct_fields
                .and_then(|fields| fields.iter().find(|(n, _)| *n == name).map(|(_, t)| t));
            if let (Target::Decl(decl), true) = (target, struct_fields.is_some() || ty.is_none()) {
                self.facts.uses.push(LuaUse::Member {
                    span,
                    decl: *decl,
                    fields: path.clone(),
                });
            }
            match (struct_fields, field_ty) {
                (Some(fields), None) => {
                    let names: Vec<&str> = fields.iter().map(|(n, _)| n.as_str()).collect();
                    let owner = path_text(target.root(), &path[..path.len() - 1]);
                    let diagnostic = Diagnostic::new(
                        Code::LF3106,
                        span,
                        format!("`{owner}` has no field `{name}`"),
                    );
                    let diagnostic = suggest(diagnostic, &name, &names, span);
                    self.warn(diagnostic);
                    self.expr(value);
                }
                (_, Some(field_ty)) => {
                    let field_ty = field_ty.clone();
                    self.literal_value(value, &field_ty, target, path);
                }
                _ => {
                    self.expr(value);
                }
            }
            path.pop();
        }
        if let (Some(fields), false) = (struct_fields, positional) {
            let missing: Vec<&str> = fields
                .iter()
                .map(|(n, _)| n.as_str())
                .filter(|n| !given.iter().any(|g| g == n))
                .collect();
            // A state's top-level literals are judged together (it may set its result in
            // parts); a request is one message.
            let top = match target {
                Target::Decl(decl) if path.is_empty() => Some(*decl),
                _ => None,
            };
            if let Some(decl) = top {
                self.facts
                    .given
                    .extend(given.iter().map(|g| (decl, g.clone())));
            }
            if let (false, Some(open)) = (missing.is_empty(), self.span(table.braces().tokens().0))
            {
                if let Some(decl) = top {
                    if self.check {
                        self.facts.missing.push(Missing {
                            decl,
                            span: open,
                            fields: missing.iter().map(|m| m.to_string()).collect(),
                        });
                    }
                } else if let Some(diagnostic) = missing_fields(target.root(), path, &missing, open)
                {
                    self.warn(diagnostic);
                }
            }
        }
    }

    /// A value given where `ty` goes: literals are compared with it, tables walked into.
    fn literal_value(
        &mut self,
        value: &Expression,
        ty: &Ty,
        target: &Target,
        path: &mut Vec<String>,
    ) {
        let kind = match value {
            Expression::TableConstructor(table) => {
                if matches!(ty, Ty::Struct(_) | Ty::Array { .. } | Ty::Unknown) {
                    self.literal_table(table, Some(ty), target, path);
                    return;
                }
                self.table(table);
                "a table"
            }
            Expression::Number(token) => {
                let text = token.token().to_string();
                let whole = !text.contains(['.', 'e', 'E']) || text.starts_with("0x");
                match ty {
                    Ty::Float => return,
                    Ty::Int if whole => return,
                    Ty::Int => "a fractional number",
                    _ => "a number",
                }
            }
            Expression::String(_) => match ty {
                Ty::String => return,
                _ => "a string",
            },
            Expression::Symbol(token) => match token.token_type() {
                TokenType::Symbol {
                    symbol: Symbol::True | Symbol::False,
                } => match ty {
                    Ty::Bool => return,
                    _ => "a boolean",
                },
                _ => return, // nil, `...`
            },
            other => {
                self.expr(other);
                return;
            }
        };
        if ty.is_unknown() || matches!(ty, Ty::Interface(_)) {
            return;
        }
        let Some(span) = self.span_of_node(value) else {
            return;
        };
        let owner = path_text(target.root(), path);
        self.warn(Diagnostic::new(
            Code::LF3107,
            span,
            format!("`{owner}` is `{}`, but this is {kind}", ty.display()),
        ));
    }

    /// LF3109: `printf("… %1 … %2", a, b)` — placeholders against the arguments after the
    /// format.
    fn printf(&mut self, args: &FunctionArgs) {
        let FunctionArgs::Parentheses { arguments, .. } = args else {
            return;
        };
        let mut items = arguments.iter();
        let Some(Expression::String(format)) = items.next() else {
            return;
        };
        let rest: Vec<&Expression> = items.collect();
        // A call or `...` last may give any number of values.
        let open_ended = rest.last().is_some_and(|last| {
            matches!(last, Expression::FunctionCall(_))
                || matches!(last, Expression::Symbol(t) if t.token().to_string() == "...")
        });
        let Some((_, text)) = self.string(format) else {
            return;
        };
        let highest = placeholders(&text).into_iter().max().unwrap_or(0);
        let given = rest.len();
        if (highest > given && !open_ended) || (given > highest && given > 0 && highest > 0) {
            let Some(span) = self.span(format) else {
                return;
            };
            let message = match highest > given {
                true => format!("the format uses `%{highest}` but {given} argument(s) follow it"),
                false => format!(
                    "{given} argument(s) follow the format, but it uses only `%1`…`%{highest}`"
                ),
            };
            self.warn(Diagnostic::new(Code::LF3109, span, message));
        }
    }
}

/// What an operation handle has (spec §7.7): `status`, `result`, `error`, and `call(req)`.
pub const OPERATION_FIELDS: &[&str] = &["status", "result", "error", "call"];

/// The `%N` placeholders of a printf format (`%%` is a literal `%`).
pub fn placeholders(format: &str) -> Vec<usize> {
    let mut found = Vec::new();
    let bytes = format.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            if bytes.get(i + 1) == Some(&b'%') {
                i += 2;
                continue;
            }
            let digits = bytes[i + 1..]
                .iter()
                .take_while(|b| b.is_ascii_digit())
                .count();
            if let Ok(n) = format[i + 1..i + 1 + digits].parse::<usize>() {
                found.push(n);
            }
            i += 1 + digits;
            continue;
        }
        i += 1;
    }
    found
}

/// `f{…}` or `f({…})`: the one table argument.
fn single_table(args: &FunctionArgs) -> Option<&ast::TableConstructor> {
    match args {
        FunctionArgs::TableConstructor(table) => Some(table),
        FunctionArgs::Parentheses { arguments, .. } if arguments.len() == 1 => {
            match arguments.iter().next() {
                Some(Expression::TableConstructor(table)) => Some(table),
                _ => None,
            }
        }
        _ => None,
    }
}

/// LF3108 for globals read in a file's scripts that none of them sets and nobody defines.
pub fn undefined_globals(reads: &[(Span, String)], writes: &[String]) -> Vec<Diagnostic> {
    let written: std::collections::BTreeSet<&str> = writes.iter().map(String::as_str).collect();
    let mut known: Vec<&str> = crate::builtins::BUILTINS
        .iter()
        .filter(|b| {
            b.place != crate::builtins::Place::Member && b.completes
                || b.place == crate::builtins::Place::Lua
        })
        .map(|b| b.name)
        .collect();
    known.extend(
        stdlib::STD
            .iter()
            .filter(|s| !s.name.contains('.'))
            .map(|s| s.name),
    );
    known.extend(written.iter().copied());
    // A misspelt `true`, `nil` or `return` reads as a global too.
    known.extend(crate::lua::LUA_KEYWORDS.iter().copied());
    reads
        .iter()
        .filter(|(_, name)| !written.contains(name.as_str()))
        .map(|(span, name)| {
            let diagnostic = Diagnostic::new(
                Code::LF3108,
                *span,
                format!("`{name}` is not defined: no script of this file sets it and Lua has no such global"),
            );
            suggest(diagnostic, name, &known, *span)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn placeholders_skip_percent_escapes() {
        assert_eq!(placeholders("a %1 %% %2 %10"), vec![1, 2, 10]);
        assert_eq!(placeholders("100%"), Vec::<usize>::new());
    }

    #[test]
    fn locals_follow_child_calls() {
        let text = "local g = child(\"x\")\nprint(g.result.f)";
        let facts = analyse(text, 10, None);
        assert!(facts.parsed);
        let result = facts.uses.iter().find_map(|u| match u {
            LuaUse::ChildResult {
                span,
                child,
                fields,
            } if !fields.is_empty() => Some((*span, child.clone(), fields.clone())),
            _ => None,
        });
        let (span, child, fields) = result.expect("child result use");
        assert_eq!(child, "x");
        assert_eq!(fields, vec!["f".to_string()]);
        assert_eq!(
            &text[(span.start - 10) as usize..(span.end - 10) as usize],
            "f"
        );
    }

    #[test]
    fn cached_facts_equal_fresh_ones_at_any_base() {
        let text = "local g = child(\"x\")\nprnt(g.result.f, parameter.zz)";
        let cached = analyse_cached(text, None, None);
        assert!(Arc::ptr_eq(&cached, &analyse_cached(text, None, None)));
        assert_eq!(analyse(text, 0, None).uses, cached.uses);
        for base in [0, 7, 1000] {
            let fresh = analyse(text, base, None);
            let locals: Vec<LocalInfo> = cached.locals.iter().map(|l| l.shifted(base)).collect();
            assert_eq!(fresh.locals, locals);
            let diagnostics: Vec<Diagnostic> = cached
                .diagnostics
                .iter()
                .map(|d| shift_diagnostic(d, base))
                .collect();
            assert_eq!(fresh.diagnostics, diagnostics);
            let reads: Vec<(Span, String)> = cached
                .global_reads
                .iter()
                .map(|(span, name)| (shift(*span, base), name.clone()))
                .collect();
            assert_eq!(fresh.global_reads, reads);
            assert!(!fresh.locals.is_empty() && !fresh.global_reads.is_empty());
        }
    }

    #[test]
    fn requests_are_checked_only_with_the_services_they_were_analysed_with() {
        use crate::services::{BoundService, Descriptors};
        let operation = crate::services::descriptor::parse_operation(
            std::path::Path::new("Grasp.op"),
            "Grasp",
            "{ float width; } request;\n{} result;\nstring error;\n",
        )
        .expect("descriptor");
        let catalog = Arc::new(Catalog {
            bound: vec![BoundService {
                name: "gripper".into(),
                descriptors: Descriptors {
                    operations: vec![operation],
                    events: Vec::new(),
                },
                world: "world.toml".into(),
            }],
            ..Catalog::default()
        });
        let text = "service(\"gripper\").operation(\"grasp\").call({ widht = 1 })";
        let without = analyse_cached(text, None, None);
        assert!(without.diagnostics.is_empty(), "{:?}", without.diagnostics);
        let with = analyse_cached(text, None, Some(&catalog));
        let codes: Vec<Code> = with.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, vec![Code::LF3106, Code::LF3105]);
        let again = analyse_cached(text, None, None);
        assert!(again.diagnostics.is_empty());
    }

    #[test]
    fn operation_handles_have_status_result_error_and_call() {
        let text = "local g = service(\"gripper\").operation(\"grasp\")\nprint(g.stauts, g.result.width, g.error)\ng.call()";
        let facts = analyse(text, 0, None);
        let found: Vec<(Code, &str)> = facts
            .diagnostics
            .iter()
            .map(|d| (d.code, &text[d.span.range()]))
            .collect();
        assert_eq!(found, vec![(Code::LF3101, "stauts")]);
        assert!(facts.diagnostics[0].fixes[0].title.contains("`status`"));
        let fields: Vec<Vec<String>> = facts
            .uses
            .iter()
            .filter_map(|u| match u {
                LuaUse::ServiceItemField { fields, .. } => Some(fields.clone()),
                _ => None,
            })
            .collect();
        let expected: Vec<Vec<String>> =
            [&["result"][..], &["result", "width"], &["error"], &["call"]]
                .iter()
                .map(|f| f.iter().map(|s| s.to_string()).collect())
                .collect();
        assert_eq!(fields, expected);
    }

    #[test]
    fn self_is_a_local_of_methods() {
        let facts = analyse("local t = {}\nfunction t:m() return self end", 0, None);
        assert!(facts.global_reads.is_empty(), "{:?}", facts.global_reads);
    }

    #[test]
    fn broken_scripts_give_uses_but_no_checks() {
        let facts = analyse("local a = parameter.\nprint(a", 0, None);
        assert!(!facts.parsed);
        assert!(facts.diagnostics.is_empty());
    }
}
