//! Checks DAP messages against the protocol's published JSON schema (vendored in
//! `crates/lf-dap/tests/schema`): each message against the definition of its `command` or
//! `event` (`jsonschema`, draft 4: types, required fields, enums), and, because the schema
//! leaves objects open, a walk that refuses any field the schema does not declare — so a
//! misnamed field (`threadID` for `threadId`) fails too.

use serde_json::{json, Value};
use std::collections::{BTreeSet, HashMap};
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};

/// The vendored schema document.
pub fn document() -> &'static Value {
    static DOCUMENT: OnceLock<Value> = OnceLock::new();
    DOCUMENT.get_or_init(|| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../crates/lf-dap/tests/schema/debugAdapterProtocol.json");
        let text =
            std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    })
}

/// The definitions checked so far in this process (for coverage assertions).
pub fn checked() -> BTreeSet<String> {
    checked_set().lock().map(|s| s.clone()).unwrap_or_default()
}

fn checked_set() -> &'static Mutex<BTreeSet<String>> {
    static CHECKED: OnceLock<Mutex<BTreeSet<String>>> = OnceLock::new();
    CHECKED.get_or_init(Default::default)
}

/// The schema definition a message is an instance of: `StackTraceRequest`,
/// `StackTraceResponse` (`ErrorResponse` when it failed), `StoppedEvent`, … A command the
/// protocol does not define falls back to the base `Request`/`Response`.
pub fn definition_of(message: &Value) -> String {
    let capitalised = |name: &str| {
        let mut chars = name.chars();
        chars
            .next()
            .map(|c| c.to_uppercase().collect::<String>() + chars.as_str())
            .unwrap_or_default()
    };
    let (name, suffix) = match message["type"].as_str() {
        Some("request") => (message["command"].as_str(), "Request"),
        Some("response") if message["success"] == false => {
            return "ErrorResponse".to_string();
        }
        Some("response") => (message["command"].as_str(), "Response"),
        Some("event") => (message["event"].as_str(), "Event"),
        _ => return "ProtocolMessage".to_string(),
    };
    let specific = format!("{}{suffix}", capitalised(name.unwrap_or("")));
    if document()["definitions"].get(&specific).is_some() {
        specific
    } else {
        suffix.to_string()
    }
}

fn validator(definition: &str) -> Arc<jsonschema::Validator> {
    static VALIDATORS: OnceLock<Mutex<HashMap<String, Arc<jsonschema::Validator>>>> =
        OnceLock::new();
    let validators = VALIDATORS.get_or_init(Default::default);
    let mut validators = validators.lock().expect("validators");
    validators
        .entry(definition.to_string())
        .or_insert_with(|| {
            let mut schema = document().clone();
            schema["$ref"] = json!(format!("#/definitions/{definition}"));
            Arc::new(jsonschema::draft4::new(&schema).expect("the DAP schema compiles"))
        })
        .clone()
}

/// Everything wrong with `message` by the schema (empty: it conforms).
pub fn problems(message: &Value) -> Vec<String> {
    let definition = definition_of(message);
    if let Ok(mut set) = checked_set().lock() {
        set.insert(definition.clone());
    }
    let mut out: Vec<String> = validator(&definition)
        .iter_errors(message)
        .map(|e| format!("{definition}: {e} (at `{}`)", e.instance_path()))
        .collect();
    let root = document();
    let schema = &root["definitions"][&definition];
    let mut unknown = Vec::new();
    unknown_fields(root, message, &[schema], "", &mut unknown);
    out.extend(
        unknown
            .into_iter()
            .map(|field| format!("{definition}: `{field}` is not a field the protocol defines")),
    );
    out
}

/// Panics, naming the message, when it does not conform.
pub fn assert_conforms(message: &Value) {
    let problems = problems(message);
    assert!(
        problems.is_empty(),
        "not a valid DAP message:\n{}\n{message:#}",
        problems.join("\n")
    );
}

/// `schema` with `$ref`s resolved and `allOf`s flattened into its parts.
fn flatten<'a>(root: &'a Value, schema: &'a Value, out: &mut Vec<&'a Value>) {
    if let Some(reference) = schema.get("$ref").and_then(Value::as_str) {
        let name = reference.trim_start_matches("#/definitions/");
        if let Some(definition) = root["definitions"].get(name) {
            flatten(root, definition, out);
        }
        return;
    }
    out.push(schema);
    for part in schema
        .get("allOf")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
    {
        flatten(root, part, out);
    }
}

/// Collects the fields of `value` that none of `schemas` declares. An object is open (any
/// field goes) when no part declares properties, a part allows additional properties, or the
/// protocol says its attributes are implementation specific (`launch`'s arguments).
fn unknown_fields(
    root: &Value,
    value: &Value,
    schemas: &[&Value],
    at: &str,
    out: &mut Vec<String>,
) {
    let mut parts = Vec::new();
    for schema in schemas {
        flatten(root, schema, &mut parts);
    }
    match value {
        Value::Object(fields) => {
            let declares = parts.iter().any(|p| p.get("properties").is_some());
            let open = !declares
                || parts.iter().any(|p| {
                    p.get("additionalProperties")
                        .is_some_and(|a| *a != Value::Bool(false))
                        || p["description"]
                            .as_str()
                            .is_some_and(|d| d.contains("implementation specific"))
                });
            for (name, field) in fields {
                let path = format!("{at}.{name}");
                let declared: Vec<&Value> = parts
                    .iter()
                    .filter_map(|p| p.get("properties")?.get(name))
                    .collect();
                if declared.is_empty() {
                    if !open {
                        out.push(path);
                    }
                } else {
                    unknown_fields(root, field, &declared, &path, out);
                }
            }
        }
        Value::Array(items) => {
            let declared: Vec<&Value> = parts.iter().filter_map(|p| p.get("items")).collect();
            if !declared.is_empty() {
                for (i, item) in items.iter().enumerate() {
                    unknown_fields(root, item, &declared, &format!("{at}[{i}]"), out);
                }
            }
        }
        _ => {}
    }
}
