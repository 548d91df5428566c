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
use lf_syntax::Span;
use std::path::Path;
use std::sync::Arc;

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
    format!("[{}]({})", snapshot.relative_path(path), file_uri(path))
}

/// The `file:` URI of a path (bytes outside RFC 3986's unreserved set and `/` percent-encoded),
/// for files that are not documents of the snapshot (descriptors have no key of their own).
fn file_uri(path: &Path) -> String {
    let mut out = String::from("file://");
    for byte in path.to_string_lossy().bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                out.push(byte as char)
            }
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    out
}

/// The hover of a service, operation, event or field occurrence inside a script.
pub(crate) fn hover(
    snapshot: &Snapshot,
    source: &Source,
    occurrence: &Occurrence,
) -> Option<String> {
    let model = crate::script::analysed_model(snapshot, source);
    let catalog = model.services();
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
    let model = crate::script::analysed_model(snapshot, source);
    let described = model.services()?.described(service, kind, name)?;
    let path = described.file().to_path_buf();
    let key = file_uri(&path);
    let file = Source::from_text(key, Some(path), None, String::new());
    Some((Arc::new(file), Span::empty(0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn descriptor_uris_are_percent_encoded() {
        assert_eq!(
            file_uri(Path::new("/w/my app/services/msg/Grasp.op")),
            "file:///w/my%20app/services/msg/Grasp.op"
        );
    }
}
