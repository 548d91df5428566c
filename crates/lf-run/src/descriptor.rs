//! RaceCom descriptors in runs: a world names a service's folders
//! (`[services.<name>] descriptors = […]`); requests, replies and event values are then checked
//! against their types.
//!
//! The descriptors are read by lf-check's one reader (`lf_check::services::descriptor`: the
//! language's own parser and lowering, names compared with `lf_check::services::same_name`,
//! so `event("socket_info")` is `SocketInfo.ev`); this module places its problems in the world
//! and checks values.

use crate::value::{fits, Misfit, Nil, Value};
use crate::world::{TomlText, WorldError};
use lf_check::services::DescriptorError;
use lf_model::model::Type;
use std::path::Path;

pub use lf_check::services::{Descriptors, Event, Operation};

/// Adds every `.op` and `.ev` file of `folder` to `descriptors`; the first problem is a world
/// error: at the descriptor's line and column, or, for the folder as a whole (unreadable, a
/// name described twice), where `located` puts it (the world's `descriptors` entry).
pub fn add_folder(
    descriptors: &mut Descriptors,
    folder: &Path,
    located: &dyn Fn(String) -> WorldError,
) -> Result<(), WorldError> {
    let problems = descriptors.add_folder(&lf_check::DiskFiles, folder);
    match problems.into_iter().next() {
        None => Ok(()),
        Some(DescriptorError::File {
            file,
            text,
            offset,
            message,
        }) => Err(WorldError {
            location: TomlText {
                file: &file,
                text: &text,
            }
            .location(offset),
            message,
        }),
        Some(DescriptorError::Folder { message, .. }) => Err(located(message)),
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
    fn values_are_checked_against_descriptor_types() {
        let op = lf_check::services::descriptor::parse_operation(
            Path::new("Get.op"),
            "Get",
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
}
