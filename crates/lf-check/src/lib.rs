//! Analysis of Lingua Franka workspaces, shared by `lfc check` and the language server.
//! See README.md for the map of modules.
//!
//! ```text
//! paths ──Workspace::load──▶ Workspace ──Analysis::new──▶ Analysis ──check──▶ Report
//!                                                          │ file(id) → FileAnalysis (cached)
//!                                                          └ update(path) → stale FileIds
//! ```
//!
//! Division of the checks: `names` owns every LF1xxx (including `child("x")`, `.port("p")` and
//! unknown names, LF1010/LF1011/LF1014/LF1015); `links` owns LF5009–LF5012; `lf_model::manifest` and
//! `workspace` own the other LF5xxx; `types` owns LF2xxx, `desk` LF4xxx, `lua` LF3xxx.

pub mod analysis;
pub mod builtins;
pub mod bundle;
pub mod config;
pub mod desk;
pub mod fs;
pub mod interface;
pub mod library;
pub mod links;
pub mod lua;
pub mod model;
pub mod names;
pub mod parallel;
pub mod services;
pub mod ty;
pub mod types;
pub mod workspace;

/// The one typed `manifest.json` reader (LF5002–LF5008, LF5017) lives in lf-model, shared with
/// the bundler and the core.
pub use lf_model::manifest;

pub use analysis::{Analysis, Document, FileAnalysis, LinkInfo, LinkTarget, Report};
pub use config::{ConfigError, Level, Severities};
pub use fs::{DiskFiles, FileAccess, Overlay, Parsed};
pub use interface::{MachineInterface, Machines, Origin};
pub use library::Library;
pub use ty::Ty;
pub use workspace::{
    Bundle, BundleId, BundleKind, DependencyFound, FileId, LoadError, Options, SourceFile,
    Workspace,
};

use std::{path::PathBuf, sync::Arc};

/// Loads `paths` from disk as one workspace and checks it: what `lfc check` does.
pub fn check_paths(paths: &[PathBuf], options: Options) -> Result<Report, LoadError> {
    let workspace = Workspace::load(Arc::new(DiskFiles), paths, options)?;
    Ok(Analysis::new(workspace).into_report())
}
