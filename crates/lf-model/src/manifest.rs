//! The compiled `manifest.json` of spec §6.2.

use serde_json::{Map, Value};

/// Why a source manifest cannot be compiled (the checker reports these as LF5002–LF5007).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ManifestError {
    #[error("manifest.json is not valid JSON: {0}")]
    Json(String),
    #[error("manifest.json must hold an object")]
    NotAnObject,
    #[error("`version` must be a string")]
    Version,
    #[error("`dependencies` must be an array of strings")]
    Dependencies,
}

/// `{"dependencies": […], "version": "…", "name": "<folder>"}`: dependencies copied (`[]` if
/// absent), version copied, name the bundle folder's; other keys dropped.
pub fn compile(source: &[u8], folder_name: &str) -> Result<Value, ManifestError> {
    let value: Value =
        serde_json::from_slice(source).map_err(|error| ManifestError::Json(error.to_string()))?;
    let object = value.as_object().ok_or(ManifestError::NotAnObject)?;
    let version = object
        .get("version")
        .and_then(Value::as_str)
        .ok_or(ManifestError::Version)?;
    let dependencies = match object.get("dependencies") {
        None => Vec::new(),
        Some(Value::Array(items)) => items
            .iter()
            .map(|item| item.as_str().map(|s| Value::String(s.to_string())))
            .collect::<Option<Vec<_>>>()
            .ok_or(ManifestError::Dependencies)?,
        Some(_) => return Err(ManifestError::Dependencies),
    };
    let mut out = Map::new();
    out.insert("dependencies".to_string(), Value::Array(dependencies));
    out.insert("version".to_string(), Value::String(version.to_string()));
    out.insert("name".to_string(), Value::String(folder_name.to_string()));
    Ok(Value::Object(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn official_source_manifest() {
        let compiled = compile(br#"{"version":"1.0"}"#, "ride_tutorial").unwrap();
        assert_eq!(
            serde_json::to_string(&compiled).unwrap(),
            r#"{"dependencies":[],"version":"1.0","name":"ride_tutorial"}"#
        );
    }

    #[test]
    fn measure_beer_key_order_and_dropped_keys() {
        let source = br#"{"name":"x","version":"1.1","deps":1,"dependencies":["fe_lib_components","fe_lib_robot"]}"#;
        let compiled = compile(source, "measure_beer").unwrap();
        assert_eq!(
            serde_json::to_string(&compiled).unwrap(),
            r#"{"dependencies":["fe_lib_components","fe_lib_robot"],"version":"1.1","name":"measure_beer"}"#
        );
    }

    #[test]
    fn bad_manifests() {
        assert!(matches!(compile(b"{", "b"), Err(ManifestError::Json(_))));
        assert_eq!(compile(b"[]", "b"), Err(ManifestError::NotAnObject));
        assert_eq!(
            compile(br#"{"version":1}"#, "b"),
            Err(ManifestError::Version)
        );
        assert_eq!(
            compile(br#"{"version":"1","dependencies":"x"}"#, "b"),
            Err(ManifestError::Dependencies)
        );
    }
}
