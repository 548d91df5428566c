//! RaceCom services in the checker (issue 14): what a bundle's scripts know of
//! `service("s").operation("o")` and `.event("e")`, from the RaceCom descriptors (`.op`/`.ev`,
//! [`descriptor`]) and the worlds of the bundle's `tests/` folder ([`worlds`]).
//!
//! - A world that binds `[services.S] descriptors = [...]` makes S's operations and events
//!   known exactly: another name is LF3112.
//! - The descriptors of the bundle's app (Franka's layout: `<app>/services/msg/` beside
//!   `<app>/statemachines/bundles/<bundle>`) that no world binds give types by name to any
//!   service, without a check.
//! - The names a world gives (`[operations.S.O]`, `[events.S.E]`) feed completion.
//!
//! Names of operations and events are compared with [`same_name`] everywhere (here and in
//! lf-run): `event("socket_info")` is `SocketInfo.ev`.

pub mod descriptor;
mod worlds;

pub use descriptor::{DescriptorError, Descriptors, Event, Operation};
pub(crate) use worlds::load;

use crate::names::suggest;
use crate::ty::Ty;
use lf_syntax::ast::{self, ExprKind};
use lf_syntax::{Code, Diagnostic, Span};
use std::path::PathBuf;
use std::sync::Arc;

/// The one rule for operation and event names: equal after lowercasing and dropping `_` and
/// `-` (RaceCom's files are `GetSocketPose.op`, scripts write `getSocketPose` or
/// `socket_info`).
pub fn name_key(name: &str) -> String {
    name.chars()
        .filter(|c| *c != '_' && *c != '-')
        .flat_map(char::to_lowercase)
        .collect()
}

/// Whether two operation or event names denote the same one ([`name_key`]).
pub fn same_name(a: &str, b: &str) -> bool {
    name_key(a) == name_key(b)
}

/// Operation or event.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    Operation,
    Event,
}

impl Kind {
    pub fn word(self) -> &'static str {
        match self {
            Kind::Operation => "operation",
            Kind::Event => "event",
        }
    }
}

/// A service a world binds to descriptor folders.
#[derive(Clone, PartialEq, Debug)]
pub struct BoundService {
    pub name: String,
    pub descriptors: Descriptors,
    /// The world file that binds it.
    pub world: PathBuf,
}

/// An operation or event a world defines (`[operations.S.O]`, `[events.S.E]`).
#[derive(Clone, PartialEq, Debug)]
pub struct Named {
    pub service: String,
    pub kind: Kind,
    pub name: String,
    pub world: PathBuf,
}

/// A descriptor or world entry that cannot be read (LF3113), with the text its span points
/// into.
#[derive(Clone, PartialEq, Debug)]
pub struct Problem {
    pub path: PathBuf,
    pub text: Arc<str>,
    pub diagnostic: Diagnostic,
}

/// What one bundle's scripts know of services.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Catalog {
    pub bound: Vec<BoundService>,
    pub named: Vec<Named>,
    /// The app's descriptors that no world binds.
    pub unbound: Arc<Descriptors>,
    pub problems: Vec<Problem>,
}

/// An operation or event as a script names it: its descriptor when one is known.
#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Described<'a> {
    Operation(&'a Operation),
    Event(&'a Event),
}

impl Described<'_> {
    pub fn file(&self) -> &std::path::Path {
        match self {
            Described::Operation(o) => &o.file,
            Described::Event(e) => &e.file,
        }
    }

    pub fn name(&self) -> &str {
        match self {
            Described::Operation(o) => &o.name,
            Described::Event(e) => &e.name,
        }
    }
}

impl Catalog {
    /// The service `name` when a world binds it to descriptors.
    pub fn bound(&self, service: &str) -> Option<&BoundService> {
        self.bound.iter().find(|b| b.name == service)
    }

    /// The descriptors `service`'s names are looked up in: its own when bound, else the app's.
    fn descriptors(&self, service: &str) -> &Descriptors {
        match self.bound(service) {
            Some(bound) => &bound.descriptors,
            None => &self.unbound,
        }
    }

    pub fn operation(&self, service: &str, name: &str) -> Option<&Operation> {
        self.descriptors(service).operation(name)
    }

    pub fn event(&self, service: &str, name: &str) -> Option<&Event> {
        self.descriptors(service).event(name)
    }

    /// The descriptor of `service`'s operation or event `name`, if known.
    pub fn described(&self, service: &str, kind: Kind, name: &str) -> Option<Described<'_>> {
        match kind {
            Kind::Operation => self.operation(service, name).map(Described::Operation),
            Kind::Event => self.event(service, name).map(Described::Event),
        }
    }

    /// Every service name the worlds give, sorted.
    pub fn services(&self) -> Vec<&str> {
        let mut names: Vec<&str> = self.bound.iter().map(|b| b.name.as_str()).collect();
        names.extend(self.named.iter().map(|n| n.service.as_str()));
        names.sort_unstable();
        names.dedup();
        names
    }

    /// The operation or event names known for `service`, sorted, with their descriptors: a
    /// bound service's descriptors only; for another, the worlds' names and the app's
    /// descriptors.
    pub fn names(&self, service: &str, kind: Kind) -> Vec<(String, Option<Described<'_>>)> {
        let descriptors = self.descriptors(service);
        let mut out: Vec<(String, Option<Described<'_>>)> = match kind {
            Kind::Operation => descriptors
                .operations
                .iter()
                .map(|o| (o.name.clone(), Some(Described::Operation(o))))
                .collect(),
            Kind::Event => descriptors
                .events
                .iter()
                .map(|e| (e.name.clone(), Some(Described::Event(e))))
                .collect(),
        };
        if self.bound(service).is_none() {
            for named in &self.named {
                if named.service == service
                    && named.kind == kind
                    && !out.iter().any(|(n, _)| same_name(n, &named.name))
                {
                    out.push((named.name.clone(), None));
                }
            }
        }
        out.sort_by(|a, b| a.0.cmp(&b.0));
        out
    }
}

/// The static type of `service("s").operation("o")` followed by `fields` (`status`: a string;
/// `result…`/`error…`: the descriptor's types) or of an event's value followed by `fields`;
/// `None` when no descriptor is known (or for the handle itself and `call`).
pub fn value_ty(
    catalog: &Catalog,
    service: &str,
    kind: Kind,
    name: &str,
    fields: &[String],
) -> Option<Ty> {
    match kind {
        Kind::Operation => {
            let (first, rest) = fields.split_first()?;
            let operation = catalog.operation(service, name);
            let whole = match first.as_str() {
                "status" if rest.is_empty() => return Some(Ty::String),
                "result" => &operation?.result,
                "error" => &operation?.error,
                _ => return None,
            };
            Ty::from_model(whole).field_path(rest).cloned()
        }
        Kind::Event => {
            let event = catalog.event(service, name)?;
            Ty::from_model(&event.ty).field_path(fields).cloned()
        }
    }
}

/// LF3112 when `service` is bound to descriptors and none describes the operation or event
/// `name` (`span`: the name inside its quotes); "did you mean" among the described names.
pub fn unknown_item(
    catalog: &Catalog,
    span: Span,
    service: &str,
    kind: Kind,
    name: &str,
) -> Option<Diagnostic> {
    catalog.bound(service)?;
    if catalog.described(service, kind, name).is_some() {
        return None;
    }
    let known = catalog.names(service, kind);
    let names: Vec<&str> = known.iter().map(|(n, _)| n.as_str()).collect();
    let given = match names.is_empty() {
        true => format!("no {}s", kind.word()),
        false => names
            .iter()
            .map(|n| format!("`{n}`"))
            .collect::<Vec<_>>()
            .join(", "),
    };
    let diagnostic = Diagnostic::new(
        Code::LF3112,
        span,
        format!(
            "service `{service}` has no {} `{name}` (its descriptors give {given})",
            kind.word()
        ),
    );
    Some(suggest(diagnostic, name, &names, span))
}

/// `service("s")` in an LF expression → `s`.
pub fn service_call(expr: &ast::Expr) -> Option<&str> {
    expr.string_call("service")
}

/// `service("s").operation("o")` / `.event("e")` in an LF expression → (s, kind, o).
pub fn item_call(expr: &ast::Expr) -> Option<(&str, Kind, &str)> {
    [("operation", Kind::Operation), ("event", Kind::Event)]
        .into_iter()
        .find_map(|(method, kind)| {
            let (object, item) = expr.method_string_call(method)?;
            Some((service_call(object)?, kind, item))
        })
}

/// `service("s").operation("o").status`, `….event("e").a[1].b` in an LF expression → (s, kind,
/// o, the members after it).
pub fn item_chain(expr: &ast::Expr) -> Option<(&str, Kind, &str, Vec<String>)> {
    match &expr.kind {
        ExprKind::Member { object, name } => {
            let (service, kind, item, mut fields) = match item_call(object) {
                Some((service, kind, item)) => (service, kind, item, Vec::new()),
                None => item_chain(object)?,
            };
            fields.push(name.text.clone());
            Some((service, kind, item, fields))
        }
        ExprKind::Index { object, .. } => item_chain(object),
        ExprKind::Paren(inner) => item_chain(inner),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_rule_for_names() {
        assert_eq!(name_key("Get_Socket-Pose"), "getsocketpose");
        assert!(same_name("getSocketPose", "GetSocketPose"));
        assert!(same_name("socket_info", "SocketInfo"));
        assert!(!same_name("socket_info", "SocketInfos"));
    }
}
