//! Everything that can go wrong between the CLI and a core, each with a message a user can act on.
//! No variant ever holds the token.

use serde::Deserialize;
use std::fmt;

/// A link of an uploaded bundle that the core could not resolve.
#[derive(Clone, Debug, PartialEq, Eq, Deserialize)]
pub struct UnresolvedLink {
    /// The state machine (file stem) that holds the link.
    pub statemachine: String,
    /// The link target that is neither in the bundle nor installed.
    pub link: String,
}

impl fmt::Display for UnresolvedLink {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "`{}` links to `{}`", self.statemachine, self.link)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum UploadError {
    #[error("invalid core URL `{url}`: {reason}")]
    InvalidUrl { url: String, reason: String },

    #[error("cannot use the CA certificate {path}: {reason}")]
    CaCert { path: String, reason: String },

    #[error("cannot build the HTTP client: {0}")]
    Client(String),

    #[error("cannot reach the core at {url}: {reason} (is `lfc core serve` running there?)")]
    Unreachable { url: String, reason: String },

    #[error("the core at {url} did not answer in time: {reason}")]
    Timeout { url: String, reason: String },

    #[error(
        "TLS failure talking to {url}: {reason} (trust the core's certificate with \
         --ca-cert FILE, or use --insecure to skip verification)"
    )]
    Tls { url: String, reason: String },

    #[error(
        "the core refused the request: no or wrong token (HTTP {status}): {message}; give the \
         token with --token or LFC_TOKEN"
    )]
    Auth { status: u16, message: String },

    #[error(
        "the core has `{name}` version {installed} installed and refuses to replace it with the \
         older version {uploaded} (HTTP 409); raise the version in manifest.json, or remove the \
         installed bundle first"
    )]
    VersionConflict {
        name: String,
        installed: String,
        uploaded: String,
    },

    #[error(
        "`{name}` is needed by {}; nothing was removed (HTTP 409); use --force to remove it anyway",
        list(dependants)
    )]
    HasDependants {
        name: String,
        dependants: Vec<String>,
    },

    #[error("{}", inconsistent(links, dependencies, broken, message))]
    Inconsistent {
        message: String,
        links: Vec<UnresolvedLink>,
        dependencies: Vec<String>,
        /// Links of installed bundles that the upload would break, as `bundle/machine → target`.
        broken: Vec<String>,
    },

    #[error("the bundle is too big for the core (HTTP 413): {message}")]
    TooLarge { message: String },

    #[error("the core has no bundle `{name}` (HTTP 404)")]
    NotFound { name: String },

    #[error("the core rejected the request (HTTP {status}, {code}): {message}")]
    Rejected {
        status: u16,
        code: String,
        message: String,
    },

    #[error("the core failed (HTTP {status}, {code}): {message}")]
    Server {
        status: u16,
        code: String,
        message: String,
    },

    #[error("malformed answer from the core (HTTP {status}): {reason}")]
    Malformed { status: u16, reason: String },

    #[error("transfer failed: {0}")]
    Transfer(String),

    #[error(
        "cannot run ride (`{program}`): {reason}; install Franka's ride CLI, or give its location \
         with --ride PATH or `[push] ride = \"…\"` in lfc.toml"
    )]
    RideNotStarted { program: String, reason: String },

    #[error(
        "`{command}` failed ({status}); ride said:\n{}\nhint: {hint}",
        indent(output)
    )]
    RideFailed {
        command: String,
        status: String,
        output: String,
        hint: String,
    },

    #[error("{operation} is not available through ride; use an lfc core (without --via ride)")]
    RideUnsupported { operation: String },
}

fn indent(text: &str) -> String {
    if text.is_empty() {
        return "  (nothing)".to_owned();
    }
    text.lines()
        .map(|line| format!("  {line}"))
        .collect::<Vec<_>>()
        .join("\n")
}

impl UploadError {
    /// Whether retrying the same request may succeed (connection failures and 5xx).
    pub fn is_transient(&self) -> bool {
        matches!(
            self,
            UploadError::Unreachable { .. }
                | UploadError::Timeout { .. }
                | UploadError::Transfer(_)
                | UploadError::Server { .. }
        )
    }
}

fn list(items: &[String]) -> String {
    items
        .iter()
        .map(|item| format!("`{item}`"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn inconsistent(
    links: &[UnresolvedLink],
    dependencies: &[String],
    broken: &[String],
    message: &str,
) -> String {
    let mut text = format!("the core refused an inconsistent bundle (HTTP 422): {message}");
    if !links.is_empty() {
        text.push_str("\nunresolved links:");
        for link in links {
            text.push_str(&format!("\n  {link}"));
        }
    }
    if !dependencies.is_empty() {
        text.push_str("\ndependencies not installed on the core:");
        for dependency in dependencies {
            text.push_str(&format!("\n  {dependency}"));
        }
    }
    if !broken.is_empty() {
        text.push_str("\nlinks of installed bundles it would break:");
        for link in broken {
            text.push_str(&format!("\n  {link}"));
        }
    }
    text
}

/// The one error body shape: `{"error": {"code", "message", "details"}}`.
#[derive(Debug, Deserialize)]
pub(crate) struct ErrorBody {
    pub error: ErrorObject,
}

#[derive(Debug, Deserialize)]
pub(crate) struct ErrorObject {
    pub code: String,
    pub message: String,
    #[serde(default)]
    pub details: serde_json::Value,
}

/// Turn a non-success status and its body into the matching error.
pub(crate) fn from_status(status: u16, body: &[u8], name: Option<&str>) -> UploadError {
    let parsed: Option<ErrorObject> = serde_json::from_slice::<ErrorBody>(body)
        .ok()
        .map(|body| body.error);
    let Some(error) = parsed else {
        // 413 is often produced by a proxy in front of the core, with an HTML body.
        if status == 413 {
            return UploadError::TooLarge {
                message: "the request body exceeds the core's limit".into(),
            };
        }
        return UploadError::Malformed {
            status,
            reason: format!(
                "expected an error body {{\"error\": …}}, got {}",
                snippet(body)
            ),
        };
    };
    let details = &error.details;
    let text = |key: &str| details.get(key).and_then(|v| v.as_str()).map(str::to_owned);
    let strings = |key: &str| -> Vec<String> {
        details
            .get(key)
            .and_then(|v| v.as_array())
            .map(|items| {
                items
                    .iter()
                    .filter_map(|item| item.as_str().map(str::to_owned))
                    .collect()
            })
            .unwrap_or_default()
    };
    match status {
        401 | 403 => UploadError::Auth {
            status,
            message: error.message,
        },
        404 => UploadError::NotFound {
            name: name.unwrap_or("?").to_owned(),
        },
        409 if error.code == "version_conflict" => UploadError::VersionConflict {
            name: text("name").unwrap_or_else(|| name.unwrap_or("?").to_owned()),
            installed: text("installed").unwrap_or_else(|| "?".into()),
            uploaded: text("uploaded").unwrap_or_else(|| "?".into()),
        },
        409 if error.code == "has_dependants" => UploadError::HasDependants {
            name: name.unwrap_or("?").to_owned(),
            dependants: strings("dependants"),
        },
        413 => UploadError::TooLarge {
            message: error.message,
        },
        422 => UploadError::Inconsistent {
            message: error.message,
            links: details
                .get("links")
                .and_then(|v| serde_json::from_value(v.clone()).ok())
                .unwrap_or_default(),
            dependencies: strings("dependencies"),
            broken: details
                .get("broken_links")
                .and_then(|v| v.as_array())
                .map(|items| {
                    items
                        .iter()
                        .map(|item| {
                            let field = |key: &str| item.get(key).and_then(|v| v.as_str());
                            format!(
                                "`{}` (bundle `{}`) links to `{}`",
                                field("statemachine").unwrap_or("?"),
                                field("bundle").unwrap_or("?"),
                                field("link").unwrap_or("?")
                            )
                        })
                        .collect()
                })
                .unwrap_or_default(),
        },
        500..=599 => UploadError::Server {
            status,
            code: error.code,
            message: error.message,
        },
        _ => UploadError::Rejected {
            status,
            code: error.code,
            message: error.message,
        },
    }
}

/// A short, printable excerpt of a body for error messages.
pub(crate) fn snippet(body: &[u8]) -> String {
    if body.is_empty() {
        return "an empty body".into();
    }
    let text = String::from_utf8_lossy(&body[..body.len().min(120)]);
    let text: String = text.chars().filter(|c| !c.is_control()).collect();
    if body.len() > 120 {
        format!("`{text}…`")
    } else {
        format!("`{text}`")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conflict_names_both_versions() {
        let body = br#"{"error":{"code":"version_conflict","message":"older",
            "details":{"name":"app","installed":"2.0","uploaded":"1.5"}}}"#;
        let error = from_status(409, body, Some("app"));
        let text = error.to_string();
        assert!(text.contains("2.0") && text.contains("1.5"), "{text}");
    }

    #[test]
    fn unprocessable_lists_links() {
        let body = br#"{"error":{"code":"unresolved_links","message":"2 links do not resolve",
            "details":{"links":[{"statemachine":"a","link":"b"},{"statemachine":"a","link":"c"}],
            "dependencies":["lib"]}}}"#;
        let text = from_status(422, body, Some("x")).to_string();
        assert!(text.contains("`a` links to `b`"), "{text}");
        assert!(text.contains("`a` links to `c`"), "{text}");
        assert!(text.contains("lib"), "{text}");
    }

    #[test]
    fn non_json_error_is_malformed() {
        let error = from_status(400, b"<html>oops</html>", None);
        assert!(matches!(error, UploadError::Malformed { status: 400, .. }));
        assert!(!error.is_transient());
    }

    #[test]
    fn server_errors_are_transient() {
        let body = br#"{"error":{"code":"internal","message":"disk full"}}"#;
        assert!(from_status(503, body, None).is_transient());
    }
}
