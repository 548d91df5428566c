//! Checks an uploaded `.bundle` before anything is written: the container (lf-model's reader
//! rejects corrupt gzip/tar, escaping paths, links, over-size and too many members), the compiled
//! manifest, and every state machine (lf-model's strict JSON reader). Collects the links.

use crate::api::{ApiError, Link};
use axum::http::StatusCode;
use lf_model::bundle::{self, BundleError, Limits};
use lf_model::manifest::{self, Version};
use lf_model::model::{Body, Child, State};
use serde_json::json;

/// A bundle that passed every check that does not depend on what is installed.
#[derive(Debug, Clone)]
pub struct Candidate {
    pub name: String,
    pub version: Version,
    pub dependencies: Vec<String>,
    pub statemachines: Vec<String>,
    pub links: Vec<Link>,
}

/// Whether `name` may name a bundle: 1–128 of `[A-Za-z0-9_.-]`, starting with a letter, digit or
/// `_`. Keeps names safe as file-name parts and URL path segments.
pub fn valid_name(name: &str) -> bool {
    let mut bytes = name.bytes();
    let first_ok = bytes
        .next()
        .is_some_and(|byte| byte.is_ascii_alphanumeric() || byte == b'_');
    first_ok
        && name.len() <= 128
        && bytes.all(|byte| byte.is_ascii_alphanumeric() || matches!(byte, b'_' | b'.' | b'-'))
}

pub fn check(url_name: &str, bytes: &[u8], limits: &Limits) -> Result<Candidate, ApiError> {
    let contents = bundle::read(bytes, limits).map_err(container_error)?;

    let invalid = |message: String| ApiError::bad_request("invalid_bundle", message);
    // The same typed reader as the checker's (lf-model), plus the compiled form's `name`.
    let manifest =
        manifest::read_compiled(&contents.manifest).map_err(|error| invalid(error.to_string()))?;
    let name = manifest.name.unwrap_or_default();
    if name != url_name {
        return Err(ApiError::bad_request(
            "name_mismatch",
            format!("the bundle is named `{name}` but was uploaded as `{url_name}`"),
        )
        .with_details(json!({ "manifest": name, "url": url_name })));
    }
    let Some(version) = manifest.version else {
        return Err(invalid("manifest.json: `version` must be a string".into()));
    };
    let mut dependencies: Vec<String> = Vec::new();
    for dependency in manifest.dependencies {
        if !valid_name(&dependency) {
            return Err(invalid(
                "manifest.json: `dependencies` must be an array of bundle names".into(),
            ));
        }
        if !dependencies.contains(&dependency) {
            dependencies.push(dependency);
        }
    }

    let mut statemachines = Vec::new();
    let mut links = Vec::new();
    for (machine, json) in &contents.state_machines {
        let root = lf_model::read::from_json(json).map_err(|error| {
            ApiError::bad_request(
                "invalid_statemachine",
                format!("statemachines/{machine}.json is not a valid state machine: {error}"),
            )
            .with_details(json!({ "member": format!("statemachines/{machine}.json") }))
        })?;
        let mut targets = Vec::new();
        collect_body(&root.body, &mut targets);
        targets.sort();
        targets.dedup();
        links.extend(targets.into_iter().map(|link| Link {
            statemachine: machine.clone(),
            link,
        }));
        statemachines.push(machine.clone());
    }
    statemachines.sort();
    links.sort();

    Ok(Candidate {
        name,
        version,
        dependencies,
        statemachines,
        links,
    })
}

fn collect_body(body: &Body, targets: &mut Vec<String>) {
    match body {
        Body::Link(target) => targets.push(target.clone()),
        Body::State(state) => collect_state(state, targets),
    }
}

fn collect_state(state: &State, targets: &mut Vec<String>) {
    for child in state.children.values() {
        if let Child::Machine { body, .. } = child {
            collect_body(body, targets);
        }
    }
}

fn container_error(error: BundleError) -> ApiError {
    let message = format!("not a valid .bundle: {error}");
    match error {
        BundleError::MemberTooLarge { .. }
        | BundleError::TooManyMembers(_)
        | BundleError::TooLarge(_) => {
            ApiError::new(StatusCode::PAYLOAD_TOO_LARGE, "too_large", message)
        }
        _ => ApiError::bad_request("invalid_bundle", message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names() {
        for good in ["measure_beer", "fe_lib_robot", "a", "A1.2-x", "_x"] {
            assert!(valid_name(good), "{good}");
        }
        for bad in ["", "..", ".x", "-x", "a/b", "a b", "ä", &"x".repeat(129)] {
            assert!(!valid_name(bad), "{bad}");
        }
    }
}
