//! RaceCom descriptors, the one reader of them (the checker's workspace and lf-run's worlds use
//! it): a service's `msg/` folder holds one `<operation>.op` per operation
//! (`T request; T result; T error;`) and one `<event>.ev` per event (`T;`), written in Lingua
//! Franka's type syntax.
//!
//! The text is parsed by lf-syntax's type rule (`parse_type`, the one a `parameterType` uses)
//! and lowered by lf-model, so descriptors accept exactly the language's types; positions are
//! mapped back to the descriptor file.

use super::same_name;
use crate::fs::{normalize, EntryKind, FileAccess};
use lf_model::model::Type;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The types of one operation, from its `.op` file.
#[derive(Clone, PartialEq, Debug)]
pub struct Operation {
    /// The file stem, as written (`GetSocketPose`).
    pub name: String,
    pub request: Type,
    pub result: Type,
    pub error: Type,
    pub file: PathBuf,
}

/// The type of one event, from its `.ev` file.
#[derive(Clone, PartialEq, Debug)]
pub struct Event {
    pub name: String,
    pub ty: Type,
    pub file: PathBuf,
}

/// A descriptor that cannot be read.
#[derive(Clone, PartialEq, Debug)]
pub enum DescriptorError {
    /// A descriptor file is unreadable or malformed: `offset` is a byte of its `text`.
    File {
        file: PathBuf,
        text: Arc<str>,
        offset: usize,
        message: String,
    },
    /// A folder that cannot be read, or two files describing one name (`named` is the second
    /// file): about the folder as it was named.
    Folder {
        folder: PathBuf,
        named: Option<PathBuf>,
        message: String,
    },
}

/// The descriptors of one service (or of one app's `services/` folder): names compared with
/// [`same_name`], so `event("socket_info")` finds `SocketInfo.ev`.
#[derive(Clone, PartialEq, Debug, Default)]
pub struct Descriptors {
    pub operations: Vec<Operation>,
    pub events: Vec<Event>,
}

impl Descriptors {
    pub fn operation(&self, name: &str) -> Option<&Operation> {
        self.operations.iter().find(|o| same_name(&o.name, name))
    }

    pub fn event(&self, name: &str) -> Option<&Event> {
        self.events.iter().find(|e| same_name(&e.name, name))
    }

    pub fn is_empty(&self) -> bool {
        self.operations.is_empty() && self.events.is_empty()
    }

    /// Adds every `.op` and `.ev` file of `folder`, read through `access`. Returns the problems
    /// in file order; a file with a problem is left out, the others are added (lf-run's worlds
    /// stop at the first problem, the checker reports each).
    pub fn add_folder(&mut self, access: &dyn FileAccess, folder: &Path) -> Vec<DescriptorError> {
        let folder_error = |named: Option<PathBuf>, message: String| DescriptorError::Folder {
            folder: folder.to_path_buf(),
            named,
            message,
        };
        let entries = match access.read_dir(folder) {
            Ok(entries) => entries,
            Err(e) => {
                return vec![folder_error(
                    None,
                    format!(
                        "cannot read the descriptor folder `{}`: {e}",
                        folder.display()
                    ),
                )]
            }
        };
        let mut problems = Vec::new();
        for entry in entries {
            let is_operation = entry.name.ends_with(".op");
            if entry.kind != EntryKind::File || !(is_operation || entry.name.ends_with(".ev")) {
                continue;
            }
            let file = normalize(&folder.join(&entry.name));
            let name = entry.name[..entry.name.len() - 3].to_string();
            let text: Arc<str> = match access.read(&file).map(String::from_utf8) {
                Ok(Ok(text)) => text.into(),
                Ok(Err(_)) => {
                    problems.push(file_error(
                        &file,
                        "".into(),
                        0,
                        "the descriptor is not UTF-8 text".into(),
                    ));
                    continue;
                }
                Err(e) => {
                    let message = format!("cannot read the descriptor: {e}");
                    problems.push(file_error(&file, "".into(), 0, message));
                    continue;
                }
            };
            let earlier = if is_operation {
                match parse_operation(&file, &name, &text) {
                    Ok(operation) => {
                        let earlier = self.operation(&name).map(|o| o.file.clone());
                        if earlier.is_none() {
                            self.operations.push(operation);
                        }
                        earlier
                    }
                    Err(problem) => {
                        problems.push(problem);
                        continue;
                    }
                }
            } else {
                match parse_event(&file, &text) {
                    Ok(ty) => {
                        let earlier = self.event(&name).map(|e| e.file.clone());
                        if earlier.is_none() {
                            self.events.push(Event {
                                name: name.clone(),
                                ty,
                                file: file.clone(),
                            });
                        }
                        earlier
                    }
                    Err(problem) => {
                        problems.push(problem);
                        continue;
                    }
                }
            };
            if let Some(earlier) = earlier {
                problems.push(folder_error(
                    Some(file.clone()),
                    format!(
                        "`{name}` is described twice: `{}` and `{}`",
                        earlier.display(),
                        file.display()
                    ),
                ));
            }
        }
        problems
    }
}

fn file_error(file: &Path, text: Arc<str>, offset: usize, message: String) -> DescriptorError {
    DescriptorError::File {
        file: file.to_path_buf(),
        text,
        offset,
        message,
    }
}

/// A `.op` file is a struct's body: it is read as `{` + body + `}`, one byte ahead of the file.
const OP_PREFIX: &str = "{";
const OP_SUFFIX: &str = "}";

/// A `.op` file: a struct body with exactly `request`, `result` and `error`.
pub fn parse_operation(file: &Path, name: &str, text: &str) -> Result<Operation, DescriptorError> {
    let ty = parse_type(file, text, OP_PREFIX, OP_SUFFIX)?;
    let at_start = |message: String| file_error(file, text.into(), 0, message);
    let Type::Struct(fields) = ty else {
        return Err(at_start(
            "internal: an operation descriptor is a struct".into(),
        ));
    };
    for (field, _) in fields.iter() {
        if !["request", "result", "error"].contains(&field) {
            return Err(at_start(format!(
                "an operation descriptor declares `request`, `result` and `error`, not `{field}`"
            )));
        }
    }
    let field = |field: &str| {
        fields.get(field).cloned().ok_or_else(|| {
            at_start(format!(
                "the operation descriptor does not declare `{field}` (it needs `request`, `result` and `error`)"
            ))
        })
    };
    Ok(Operation {
        name: name.to_string(),
        request: field("request")?,
        result: field("result")?,
        error: field("error")?,
        file: file.to_path_buf(),
    })
}

/// A `.ev` file: one type and `;` (the `;` ends the text given to the parser, which takes a
/// `parameterType` without one).
pub fn parse_event(file: &Path, text: &str) -> Result<Type, DescriptorError> {
    let body = text.trim_end();
    let Some(ty) = body.strip_suffix(';') else {
        return Err(file_error(
            file,
            text.into(),
            body.len(),
            "descriptor: expected `;` after the event type".into(),
        ));
    };
    parse_type(file, ty, "", "").map_err(|problem| match problem {
        // Offsets into `ty` are offsets into the whole text (it is a prefix of it).
        DescriptorError::File {
            file,
            offset,
            message,
            ..
        } => DescriptorError::File {
            file,
            text: text.into(),
            offset,
            message,
        },
        other => other,
    })
}

/// Parses `prefix` + `text` + `suffix` as one type (lf-syntax's type fragment, lowered by
/// lf-model) and returns it; problems are placed in `text`.
fn parse_type(
    file: &Path,
    text: &str,
    prefix: &str,
    suffix: &str,
) -> Result<Type, DescriptorError> {
    let whole = format!("{prefix}{text}{suffix}");
    let error_at = |offset: u32, message: &str| {
        // Offsets in the added brackets clamp to the descriptor's start or end.
        let offset = (offset as usize)
            .saturating_sub(prefix.len())
            .min(text.len());
        file_error(file, text.into(), offset, format!("descriptor: {message}"))
    };
    let fragment = lf_syntax::parse_type(&whole);
    if let Some(d) = fragment.diagnostics.iter().find(|d| d.is_error()) {
        return Err(error_at(d.span.start, &d.message));
    }
    let Some(ty) = &fragment.node else {
        return Err(error_at(0, "cannot be read as a type"));
    };
    lf_model::lower_type(ty, &whole).map_err(|e| match e.diagnostics.first() {
        Some(d) => error_at(d.span.start, &d.message),
        None => error_at(0, "cannot be read as a type"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offset(error: &DescriptorError) -> usize {
        match error {
            DescriptorError::File { offset, .. } => *offset,
            other => panic!("a file error expected, got {other:?}"),
        }
    }

    fn message(error: &DescriptorError) -> &str {
        match error {
            DescriptorError::File { message, .. } | DescriptorError::Folder { message, .. } => {
                message
            }
        }
    }

    #[test]
    fn operation_descriptors_give_three_types() {
        let op = parse_operation(
            Path::new("Get.op"),
            "Get",
            "{} request;\n{\n  [16]float socket_pose;\n} result;\nstring error;\n",
        )
        .unwrap();
        assert!(op.request.is_empty_struct());
        assert!(matches!(&op.result, Type::Struct(f) if f.get("socket_pose").is_some()));
        assert!(matches!(op.error, Type::Base(_)));
    }

    #[test]
    fn malformed_descriptors_point_at_the_problem() {
        let text = "{} request;\n{ flot x; } result;\n";
        let error = parse_operation(Path::new("Bad.op"), "Bad", text).unwrap_err();
        assert_eq!(offset(&error), text.find("flot").unwrap(), "{error:?}");
        assert!(message(&error).contains("flot"), "{error:?}");
        let error = parse_event(Path::new("E.ev"), "{int n;}\n").unwrap_err();
        assert_eq!(offset(&error), 8, "{error:?}");
        assert!(parse_event(Path::new("E.ev"), "{int n;};\n").is_ok());
        let error = parse_operation(Path::new("Few.op"), "Few", "{} request;\n").unwrap_err();
        assert!(message(&error).contains("`result`"), "{error:?}");
    }

    #[test]
    fn names_differing_in_case_and_separators_are_one_name() {
        let descriptors = Descriptors {
            events: vec![Event {
                name: "SocketInfo".into(),
                ty: Type::empty(),
                file: PathBuf::from("SocketInfo.ev"),
            }],
            ..Descriptors::default()
        };
        assert!(descriptors.event("socket_info").is_some());
        assert!(descriptors.event("socket-info").is_some());
        assert!(descriptors.event("SocketInfo").is_some());
        assert!(descriptors.event("socket_infos").is_none());
    }
}
