//! Services inside scripts (issue 14): completion of service, operation and event names and of
//! the fields after them, hovers with the descriptor's types and file, go to the descriptor.
//! What is known comes from lf-check's model (`FileModel::services`: the bundle's RaceCom
//! descriptors and worlds); names are matched by lf-check's one rule (`same_name`).

use crate::completion::{item, struct_fields, CompletionItem, CompletionKind};
use crate::snapshot::Snapshot;
use crate::source::Source;
use lf_check::lua::sema::OPERATION_FIELDS;
use lf_check::model::{Occurrence, Role};
use lf_check::services::{value_ty, Catalog, Described, Kind};
use lf_check::Ty;
use lf_syntax::{Span, Token, TokenKind};
use std::path::Path;
use std::sync::Arc;

/// What the bundle of `source` knows of services: from its model, or (a text completion made
/// up, not analysed) from the snapshot's file of the same key, since it depends on the bundle,
/// not on the text.
pub(crate) fn catalog_of<'s>(snapshot: &'s Snapshot, source: &'s Source) -> Option<&'s Catalog> {
    crate::script::analysed_model(snapshot, source)
        .services()
        .or_else(|| snapshot.get(&source.key)?.model().services())
}

/// The service names inside `service("…")`: those the worlds name.
pub(crate) fn service_names(catalog: Option<&Catalog>) -> Vec<CompletionItem> {
    let Some(catalog) = catalog else {
        return Vec::new();
    };
    catalog
        .services()
        .into_iter()
        .map(|name| {
            let detail = match catalog.bound(name) {
                Some(_) => "service (RaceCom descriptors)",
                None => "service (named by a world)",
            };
            item(name, CompletionKind::Value, Some(detail.to_string()))
        })
        .collect()
}

/// The names inside `service("s").operation("…")` / `.event("…")`, with their types.
pub(crate) fn item_names(
    snapshot: &Snapshot,
    catalog: Option<&Catalog>,
    service: &str,
    kind: Kind,
) -> Vec<CompletionItem> {
    let Some(catalog) = catalog else {
        return Vec::new();
    };
    catalog
        .names(service, kind)
        .into_iter()
        .map(|(name, described)| {
            let detail = match described {
                Some(described) => format!(
                    "{} — {}",
                    signature(&described),
                    snapshot.relative_path(described.file())
                ),
                None => format!("{} named by a world", kind.word()),
            };
            let kind = match kind {
                Kind::Operation => CompletionKind::Method,
                Kind::Event => CompletionKind::Value,
            };
            item(&name, kind, Some(detail))
        })
        .collect()
}

/// The members after `service("s").operation("o")` / `.event("e")` followed by `fields`.
pub(crate) fn members(
    catalog: Option<&Catalog>,
    service: &str,
    kind: Kind,
    name: &str,
    fields: &[String],
) -> Vec<CompletionItem> {
    if kind == Kind::Operation && fields.is_empty() {
        return OPERATION_FIELDS
            .iter()
            .map(|field| {
                let member_kind = match *field {
                    "call" => CompletionKind::Method,
                    _ => CompletionKind::Field,
                };
                let ty =
                    catalog.and_then(|c| value_ty(c, service, kind, name, &[field.to_string()]));
                item(field, member_kind, Some(field_doc(field, ty.as_ref())))
            })
            .collect();
    }
    let Some(ty) = catalog.and_then(|c| value_ty(c, service, kind, name, fields)) else {
        return Vec::new();
    };
    struct_fields(&ty, &[])
}

/// Inside a string of a condition (LF tokens before the cursor, read back by `kind_at(n)` /
/// `text_at(n)`): `service("…")` → the services; `service("s").operation("…")` / `.event("…")`
/// → its operations or events. `None` elsewhere.
pub(crate) fn in_condition_string<'t>(
    snapshot: &Snapshot,
    source: &Source,
    kind_at: &dyn Fn(usize) -> Option<TokenKind>,
    text_at: &dyn Fn(usize) -> &'t str,
) -> Option<Vec<CompletionItem>> {
    if kind_at(0) != Some(TokenKind::LParen) {
        return None;
    }
    let catalog = catalog_of(snapshot, source);
    if text_at(1) == "service" && kind_at(2) != Some(TokenKind::Dot) {
        return Some(service_names(catalog));
    }
    let kind = match text_at(1) {
        "operation" => Kind::Operation,
        "event" => Kind::Event,
        _ => return None,
    };
    let chain = kind_at(2) == Some(TokenKind::Dot)
        && kind_at(3) == Some(TokenKind::RParen)
        && kind_at(4) == Some(TokenKind::String)
        && kind_at(5) == Some(TokenKind::LParen)
        && text_at(6) == "service";
    if !chain {
        return None;
    }
    let service = lf_syntax::lexer::string_value(text_at(4));
    Some(item_names(snapshot, catalog, &service, kind))
}

/// After `service("s").operation("o")` (or `.event("e")`) and `fields` in a condition, `.`
/// typed: `before[close]` is the `)` of `.operation("o")`. `None` when the chain is not one.
pub(crate) fn condition_members(
    snapshot: &Snapshot,
    source: &Source,
    before: &[&Token],
    close: usize,
    fields_back_to_front: &[String],
) -> Option<Vec<CompletionItem>> {
    let text = source.text.as_str();
    let at = |i: usize| before.get(close.checked_sub(i)?).copied();
    let kind = match at(3)?.span.text(text) {
        "operation" => Kind::Operation,
        "event" => Kind::Event,
        _ => return None,
    };
    let chain = at(4)?.kind == TokenKind::Dot
        && at(5)?.kind == TokenKind::RParen
        && at(6)?.kind == TokenKind::String
        && at(7)?.kind == TokenKind::LParen
        && at(8)?.span.text(text) == "service";
    if !chain {
        return None;
    }
    let name = lf_syntax::lexer::string_value(at(1)?.span.text(text));
    let service = lf_syntax::lexer::string_value(at(6)?.span.text(text));
    let fields: Vec<String> = fields_back_to_front.iter().rev().cloned().collect();
    let catalog = catalog_of(snapshot, source);
    Some(members(catalog, &service, kind, &name, &fields))
}

/// What an operation handle's member is (spec §7.7), with its type when known.
fn field_doc(field: &str, ty: Option<&Ty>) -> String {
    let what = match field {
        "status" => "`nil` until the world replies, then \"success\" or \"error\"",
        "result" => "the reply's value after \"success\", else `nil`",
        "error" => "the reply's value after \"error\", else `nil`",
        _ => "`call(request)` starts the operation (it returns at once)",
    };
    match ty {
        Some(ty) => format!("{} — {what}", ty.display()),
        None => what.to_string(),
    }
}

/// `request T · result T · error T` of an operation, `T` of an event.
fn signature(described: &Described) -> String {
    match described {
        Described::Operation(o) => format!(
            "request {} · result {} · error {}",
            Ty::from_model(&o.request).display_short(),
            Ty::from_model(&o.result).display_short(),
            Ty::from_model(&o.error).display_short()
        ),
        Described::Event(e) => Ty::from_model(&e.ty).display_short(),
    }
}

/// A Markdown link to a descriptor file, labelled with its workspace-relative path.
fn file_link(snapshot: &Snapshot, path: &Path) -> String {
    format!(
        "[{}]({})",
        snapshot.relative_path(path),
        crate::uri::file_uri(path)
    )
}

/// The `file:` URI of a path (bytes outside RFC 3986's unreserved set and `/` percent-encoded),
/// for files that are not documents of the snapshot (descriptors have no key of their own).
/// The hover of a service, operation, event or field occurrence inside a script.
pub(crate) fn hover(
    snapshot: &Snapshot,
    source: &Source,
    occurrence: &Occurrence,
) -> Option<String> {
    let catalog = catalog_of(snapshot, source);
    Some(match &occurrence.role {
        Role::Service { name } => {
            let mut text = format!("```lua\nservice(\"{name}\")\n```\nan external service node");
            if let Some(bound) = catalog.and_then(|c| c.bound(name)) {
                text.push_str(&format!(
                    "; its operations and events are described by the RaceCom descriptors that {} binds",
                    file_link(snapshot, &bound.world)
                ));
            }
            text
        }
        Role::ServiceItem {
            service,
            kind,
            name,
        } => {
            let mut text = format!(
                "```lua\nservice(\"{service}\").{}(\"{name}\")\n```\n",
                kind.word()
            );
            match catalog.and_then(|c| c.described(service, *kind, name)) {
                Some(described) => {
                    text.push_str(&describe(&described));
                    text.push_str(&format!(
                        "\n\ndescribed by {}",
                        file_link(snapshot, described.file())
                    ));
                }
                None => text.push_str(&format!(
                    "no RaceCom descriptor describes this {}",
                    kind.word()
                )),
            }
            text
        }
        Role::ServiceField {
            service,
            kind,
            name,
            fields,
        } => {
            let path = format!(
                "service(\"{service}\").{}(\"{name}\").{}",
                kind.word(),
                fields.join(".")
            );
            let ty = catalog.and_then(|c| value_ty(c, service, *kind, name, fields));
            let mut text = match &ty {
                Some(ty) => format!("```lf\n{}\n```\n`{path}`", ty.display()),
                None => format!("`{path}`"),
            };
            if *kind == Kind::Operation && fields.len() == 1 {
                text.push_str(&format!(" — {}", field_doc(&fields[0], None)));
            }
            if let Some(described) = catalog.and_then(|c| c.described(service, *kind, name)) {
                text.push_str(&format!(
                    "\n\nfrom {}",
                    file_link(snapshot, described.file())
                ));
            }
            text
        }
        _ => return None,
    })
}

/// The types of an operation or event as a hover shows them.
fn describe(described: &Described) -> String {
    match described {
        Described::Operation(o) => format!(
            "```lf\n{} request;\n{} result;\n{} error;\n```",
            Ty::from_model(&o.request).display(),
            Ty::from_model(&o.result).display(),
            Ty::from_model(&o.error).display()
        ),
        Described::Event(e) => format!("```lf\n{};\n```", Ty::from_model(&e.ty).display()),
    }
}

/// The descriptor file an operation, event or field occurrence names (its start): a source
/// of its own, outside the snapshot's `.lf` files.
pub(crate) fn definition(
    snapshot: &Snapshot,
    source: &Source,
    occurrence: &Occurrence,
) -> Option<(Arc<Source>, Span)> {
    let (service, kind, name) = match &occurrence.role {
        Role::ServiceItem {
            service,
            kind,
            name,
        }
        | Role::ServiceField {
            service,
            kind,
            name,
            ..
        } => (service, *kind, name),
        _ => return None,
    };
    let described = catalog_of(snapshot, source)?.described(service, kind, name)?;
    let path = described.file().to_path_buf();
    let key = crate::uri::file_uri(&path);
    let file = Source::from_text(key, Some(path), None, String::new());
    Some((Arc::new(file), Span::empty(0)))
}
