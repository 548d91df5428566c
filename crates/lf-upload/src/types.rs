//! The JSON bodies of successful answers (`docs/core-api.md`).

use serde::{Deserialize, Serialize};

/// One installed bundle as the core lists it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct BundleInfo {
    pub name: String,
    pub version: String,
    #[serde(default)]
    pub dependencies: Vec<String>,
    #[serde(default)]
    pub statemachines: Vec<String>,
    /// RFC 3339 UTC time of the installation.
    pub installed_at: String,
    /// Size of the `.bundle` in bytes.
    #[serde(default)]
    pub size: u64,
}

/// `GET /api/v1/health`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Health {
    pub status: String,
    pub api: String,
    #[serde(default)]
    pub server: String,
    #[serde(default)]
    pub auth: bool,
}

/// Answer to `PUT /api/v1/bundles/{name}`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PushReceipt {
    pub bundle: BundleInfo,
    /// The version that was replaced, if the bundle was installed before.
    #[serde(default)]
    pub replaced: Option<String>,
}

/// Answer to `DELETE /api/v1/bundles/{name}`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RemoveReceipt {
    pub removed: BundleInfo,
    /// Bundles that depended on the removed one (only non-empty with `force`).
    #[serde(default)]
    pub dependants: Vec<String>,
}
