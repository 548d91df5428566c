//! RaceCom descriptors: a service's `msg/` folder holds one `<operation>.op` per operation
//! (`T request; T result; T error;`) and one `<event>.ev` per event (`T;`), written in Lingua
//! Franka's type syntax. The world names the folders (`[services.<name>] descriptors = […]`);
//! requests, replies and event values are then checked against these types.
//!
//! The text is parsed by lf-syntax's own parser and lowered by lf-model, as the `parameterType`
//! of a wrapper state, so descriptors accept exactly the language's types; positions are mapped
//! back to the descriptor file.

use crate::value::{fits, Misfit, Nil, Value};
use crate::world::{TomlText, WorldError};
use lf_model::model::{State, Type};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The types of one operation, from its `.op` file.
#[derive(Clone, Debug)]
pub struct OperationTypes {
    pub request: Type,
    pub result: Type,
    pub error: Type,
    pub file: PathBuf,
}

/// The type of one event, from its `.ev` file.
#[derive(Clone, Debug)]
pub struct EventType {
    pub ty: Type,
    pub file: PathBuf,
}

/// The descriptors of one service.
#[derive(Clone, Debug, Default)]
pub struct ServiceDescriptors {
    pub operations: BTreeMap<String, OperationTypes>,
    pub events: BTreeMap<String, EventType>,
}

/// The wrapper's first two lines: a descriptor's line `n` is the wrapped text's line `n + 2`,
/// its columns unchanged.
const OP_PREFIX: &str = "descriptor {\nparameterType {\n";
const OP_SUFFIX: &str = "\n}\n}\n";
const EV_PREFIX: &str = "descriptor {\nparameterType\n";
const EV_SUFFIX: &str = "\n}\n";

impl ServiceDescriptors {
    /// Adds every `.op` and `.ev` file of `folder`; `located` places folder-level errors (a
    /// missing folder, a name given twice) at the world entry that names the folder.
    pub fn add_folder(
        &mut self,
        folder: &Path,
        located: &dyn Fn(String) -> WorldError,
    ) -> Result<(), WorldError> {
        let entries = std::fs::read_dir(folder).map_err(|e| {
            located(format!(
                "cannot read the descriptor folder `{}`: {e}",
                folder.display()
            ))
        })?;
        let mut files: Vec<PathBuf> = entries
            .filter_map(|entry| entry.ok().map(|e| e.path()))
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("op" | "ev")))
            .collect();
        files.sort();
        for file in files {
            let Some(name) = file
                .file_stem()
                .and_then(|s| s.to_str())
                .map(str::to_string)
            else {
                return Err(located(format!(
                    "descriptor `{}` has no UTF-8 name",
                    file.display()
                )));
            };
            let text = std::fs::read_to_string(&file).map_err(|e| WorldError {
                location: TomlText {
                    file: &file,
                    text: "",
                }
                .location(0),
                message: format!("cannot read the descriptor: {e}"),
            })?;
            let is_operation = file.extension().and_then(|e| e.to_str()) == Some("op");
            let earlier = if is_operation {
                let types = parse_operation(&file, &text)?;
                self.operations.insert(name.clone(), types).map(|o| o.file)
            } else {
                let ty = parse_event(&file, &text)?;
                self.events
                    .insert(
                        name.clone(),
                        EventType {
                            ty,
                            file: file.clone(),
                        },
                    )
                    .map(|e| e.file)
            };
            if let Some(earlier) = earlier {
                return Err(located(format!(
                    "`{name}` is described twice: `{}` and `{}`",
                    earlier.display(),
                    file.display()
                )));
            }
        }
        Ok(())
    }
}

/// A `.op` file: a struct body with exactly `request`, `result` and `error`.
pub fn parse_operation(file: &Path, text: &str) -> Result<OperationTypes, WorldError> {
    let ty = parse_type(file, text, OP_PREFIX, OP_SUFFIX)?;
    let at_start = |message: String| WorldError {
        location: TomlText { file, text }.location(0),
        message,
    };
    let Type::Struct(fields) = ty else {
        return Err(at_start(
            "internal: an operation descriptor is a struct".into(),
        ));
    };
    for (name, _) in fields.iter() {
        if !["request", "result", "error"].contains(&name) {
            return Err(at_start(format!(
                "an operation descriptor declares `request`, `result` and `error`, not `{name}`"
            )));
        }
    }
    let field = |name: &str| {
        fields.get(name).cloned().ok_or_else(|| {
            at_start(format!(
                "the operation descriptor does not declare `{name}` (it needs `request`, `result` and `error`)"
            ))
        })
    };
    Ok(OperationTypes {
        request: field("request")?,
        result: field("result")?,
        error: field("error")?,
        file: file.to_path_buf(),
    })
}

/// A `.ev` file: one type and `;` (the `;` ends the text given to the parser, which takes a
/// `parameterType` without one).
pub fn parse_event(file: &Path, text: &str) -> Result<Type, WorldError> {
    let body = text.trim_end();
    let Some(ty) = body.strip_suffix(';') else {
        return Err(WorldError {
            location: TomlText { file, text }.location(body.len()),
            message: "descriptor: expected `;` after the event type".into(),
        });
    };
    parse_type(file, ty, EV_PREFIX, EV_SUFFIX)
}

/// Parses `text` wrapped in `prefix`/`suffix` as a state and returns its `parameterType`.
fn parse_type(file: &Path, text: &str, prefix: &str, suffix: &str) -> Result<Type, WorldError> {
    let wrapped = format!("{prefix}{text}{suffix}");
    let error_at = |offset: u32, message: &str| {
        // Offsets in the wrapper's own text clamp to the descriptor's start or end.
        let offset = (offset as usize)
            .saturating_sub(prefix.len())
            .min(text.len());
        WorldError {
            location: TomlText { file, text }.location(offset),
            message: format!("descriptor: {message}"),
        }
    };
    let parse = lf_syntax::parse(&wrapped);
    if let Some(d) = parse.diagnostics.iter().find(|d| d.is_error()) {
        return Err(error_at(d.span.start, &d.message));
    }
    let root = lf_model::lower(&parse.file, &wrapped).map_err(|e| match e.diagnostics.first() {
        Some(d) => error_at(d.span.start, &d.message),
        None => error_at(0, "cannot be read as a type"),
    })?;
    // Text that closes the wrapper early (`} } other { …`) gives more than a bare type.
    let bare = |state: &State| {
        *state
            == State {
                parameter_type: state.parameter_type.clone(),
                ..State::default()
            }
    };
    match root.state() {
        Some(state) if bare(state) => Ok(state.parameter_type.clone()),
        _ => Err(error_at(0, "holds more than one type")),
    }
}

/// Checks `value` against a descriptor type: every declared part must be present (RaceCom
/// sends complete messages), but a missing value for `{}` (`call()` without a request) is fine.
pub fn check(value: &Value, ty: &Type) -> Result<(), Misfit> {
    if value.is_nil() && matches!(ty, Type::Struct(fields) if fields.is_empty()) {
        return Ok(());
    }
    fits(value, ty, Nil::Rejected)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operation_descriptors_give_three_types() {
        let op = parse_operation(
            Path::new("Get.op"),
            "{} request;\n{\n  [16]float socket_pose;\n} result;\nstring error;\n",
        )
        .unwrap();
        assert!(check(&Value::Nil, &op.request).is_ok());
        let pose = Value::Struct(vec![(
            "socket_pose".into(),
            Value::Array(vec![Value::Number(0.0); 15]),
        )]);
        let misfit = check(&pose, &op.result).unwrap_err();
        assert_eq!(misfit.path, ".socket_pose");
        assert!(check(&Value::String("x".into()), &op.error).is_ok());
    }

    #[test]
    fn malformed_descriptors_name_line_and_column() {
        let error =
            parse_operation(Path::new("Bad.op"), "{} request;\n{ flot x; } result;\n").unwrap_err();
        assert_eq!(
            (error.location.line, error.location.column),
            (2, 3),
            "{error}"
        );
        assert!(error.message.contains("flot"), "{error}");
        let error = parse_event(Path::new("E.ev"), "{int n;}\n").unwrap_err();
        assert_eq!(
            (error.location.line, error.location.column),
            (1, 9),
            "{error}"
        );
        assert!(parse_event(Path::new("E.ev"), "{int n;};\n").is_ok());
        let error = parse_operation(Path::new("Few.op"), "{} request;\n").unwrap_err();
        assert!(error.message.contains("`result`"), "{error}");
    }
}
