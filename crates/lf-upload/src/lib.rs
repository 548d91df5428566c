//! Client side of the lfc core protocol (`docs/core-api.md`).
//!
//! The CLI talks to a core only through the [`CoreClient`] trait: [`HttpCore`] for an lfc core,
//! [`RideCli`] for a robot reached through Franka's own `ride` CLI.

mod error;
mod http;
mod pinned;
mod progress;
mod ride;
mod types;

pub use error::{UnresolvedLink, UploadError};
pub use http::{HttpCore, HttpCoreOptions, RetryPolicy, DEFAULT_CORE};
pub use progress::{NoProgress, Progress, TerminalProgress};
pub use ride::RideCli;
pub use types::{BundleInfo, Health, PushReceipt, RemoveReceipt};

/// Everything the CLI can ask of a core. Every method either completes on the core or returns an
/// error that says why; nothing is left half-done on the client side.
pub trait CoreClient {
    /// A human-readable address of the core (never contains the token).
    fn describe(&self) -> String;
    /// `GET /api/v1/health`.
    fn health(&self) -> Result<Health, UploadError>;
    /// Install (or replace) the bundle `name` with the `.bundle` bytes.
    fn push(
        &self,
        name: &str,
        bundle: &[u8],
        progress: &dyn Progress,
    ) -> Result<PushReceipt, UploadError>;
    /// Every installed bundle, sorted by name.
    fn list(&self) -> Result<Vec<BundleInfo>, UploadError>;
    /// The installed `.bundle` bytes of `name`.
    fn pull(&self, name: &str) -> Result<Vec<u8>, UploadError>;
    /// Remove `name`; with `force`, even when other bundles depend on it.
    fn remove(&self, name: &str, force: bool) -> Result<RemoveReceipt, UploadError>;
}
