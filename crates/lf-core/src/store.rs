//! The on-disk store and its consistency rules.
//!
//! Layout of the data folder:
//!
//! ```text
//! index.json                  the installed bundles (the only source of truth)
//! bundles/<name>-<id>.bundle  one file per installed bundle, never rewritten in place
//! tmp/                        files being written; emptied at start-up
//! ```
//!
//! Every file is written to `tmp/`, flushed with fsync and renamed into place, and the folder is
//! fsynced after the rename. An upload first lands its bundle file, then commits by replacing
//! `index.json`; only then is the previous file deleted. A crash at any point leaves either the
//! old or the new index, each pointing at complete files; start-up removes what no index names.

use crate::api::{ApiError, BundleInfo, Link};
use crate::validate::Candidate;
use axum::http::StatusCode;
use lf_model::manifest::Version;
use serde::{Deserialize, Serialize};
use serde_json::json;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

const INDEX: &str = "index.json";
const INDEX_FORMAT: u32 = 1;

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("cannot use the data folder {path}: {source}")]
    Io {
        path: String,
        #[source]
        source: std::io::Error,
    },
    #[error("{path} is damaged ({reason}); move it away to start with an empty core")]
    DamagedIndex { path: String, reason: String },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> StoreError + '_ {
    move |source| StoreError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// One installed bundle as the index records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Entry {
    pub name: String,
    pub version: String,
    pub dependencies: Vec<String>,
    pub statemachines: Vec<String>,
    pub links: Vec<Link>,
    pub installed_at: String,
    pub size: u64,
    /// File name under `bundles/`.
    pub file: String,
}

impl Entry {
    pub fn info(&self) -> BundleInfo {
        BundleInfo {
            name: self.name.clone(),
            version: self.version.clone(),
            dependencies: self.dependencies.clone(),
            statemachines: self.statemachines.clone(),
            installed_at: self.installed_at.clone(),
            size: self.size,
        }
    }
}

#[derive(Serialize, Deserialize)]
struct IndexFile {
    format: u32,
    bundles: Vec<Entry>,
}

/// What start-up repaired, for the server's log.
#[derive(Debug, Default)]
pub struct Recovery {
    pub removed_temporary: usize,
    pub removed_orphans: usize,
    pub dropped_entries: Vec<String>,
}

/// The result of a successful installation.
pub struct Installed {
    pub info: BundleInfo,
    pub replaced: Option<String>,
}

pub struct Store {
    root: PathBuf,
    bundles: BTreeMap<String, Entry>,
}

static UNIQUE: AtomicU64 = AtomicU64::new(0);

/// A name no other file of this or an earlier process has (time, process id, counter).
fn unique_id() -> String {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|duration| duration.as_nanos())
        .unwrap_or(0);
    let count = UNIQUE.fetch_add(1, Ordering::Relaxed);
    format!("{nanos:x}-{:x}-{count:x}", std::process::id())
}

/// fsync a folder so that a rename inside it is durable.
fn sync_dir(path: &Path) -> Result<(), StoreError> {
    File::open(path)
        .and_then(|dir| dir.sync_all())
        .map_err(io_error(path))
}

impl Store {
    /// Open (or create) the store in `root`, finishing or undoing whatever a crash interrupted.
    pub fn open(root: &Path) -> Result<(Store, Recovery), StoreError> {
        let bundles_dir = root.join("bundles");
        let tmp_dir = root.join("tmp");
        for dir in [root, &bundles_dir, &tmp_dir] {
            fs::create_dir_all(dir).map_err(io_error(dir))?;
        }
        let mut recovery = Recovery::default();

        // Anything in tmp/ is an interrupted write.
        for item in fs::read_dir(&tmp_dir).map_err(io_error(&tmp_dir))? {
            let item = item.map_err(io_error(&tmp_dir))?;
            let path = item.path();
            let removed = if path.is_dir() {
                fs::remove_dir_all(&path)
            } else {
                fs::remove_file(&path)
            };
            removed.map_err(io_error(&path))?;
            recovery.removed_temporary += 1;
        }

        let index_path = root.join(INDEX);
        let mut bundles = BTreeMap::new();
        match fs::read(&index_path) {
            Ok(bytes) => {
                let index: IndexFile =
                    serde_json::from_slice(&bytes).map_err(|error| StoreError::DamagedIndex {
                        path: index_path.display().to_string(),
                        reason: error.to_string(),
                    })?;
                if index.format != INDEX_FORMAT {
                    return Err(StoreError::DamagedIndex {
                        path: index_path.display().to_string(),
                        reason: format!("unknown format {}", index.format),
                    });
                }
                for entry in index.bundles {
                    bundles.insert(entry.name.clone(), entry);
                }
            }
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
            Err(error) => return Err(io_error(&index_path)(error)),
        }

        // Entries whose file is gone cannot be served; this only happens when someone deleted
        // files by hand, since the index is written after the file it names.
        let missing: Vec<String> = bundles
            .values()
            .filter(|entry| !bundles_dir.join(&entry.file).is_file())
            .map(|entry| entry.name.clone())
            .collect();
        for name in &missing {
            bundles.remove(name);
        }
        recovery.dropped_entries = missing;

        // Files no entry names: an upload that crashed before its index commit, or an old
        // version whose deletion was interrupted.
        let named: BTreeSet<&str> = bundles.values().map(|entry| entry.file.as_str()).collect();
        for item in fs::read_dir(&bundles_dir).map_err(io_error(&bundles_dir))? {
            let item = item.map_err(io_error(&bundles_dir))?;
            let file_name = item.file_name();
            if !named.contains(file_name.to_string_lossy().as_ref()) {
                let path = item.path();
                if path.is_dir() {
                    fs::remove_dir_all(&path).map_err(io_error(&path))?;
                } else {
                    fs::remove_file(&path).map_err(io_error(&path))?;
                }
                recovery.removed_orphans += 1;
            }
        }

        let store = Store {
            root: root.to_owned(),
            bundles,
        };
        if !recovery.dropped_entries.is_empty() {
            store.write_index(&store.bundles)?;
        }
        Ok((store, recovery))
    }

    pub fn list(&self) -> Vec<BundleInfo> {
        self.bundles.values().map(Entry::info).collect()
    }

    pub fn get(&self, name: &str) -> Option<&Entry> {
        self.bundles.get(name)
    }

    pub fn read_bundle(&self, entry: &Entry) -> Result<Vec<u8>, StoreError> {
        let path = self.root.join("bundles").join(&entry.file);
        fs::read(&path).map_err(io_error(&path))
    }

    /// Check the consistency rules for `candidate` against what is installed.
    pub fn check(&self, candidate: &Candidate) -> Result<(), ApiError> {
        if let Some(installed) = self.bundles.get(&candidate.name) {
            // An installed version that does not parse (a hand-edited index) blocks nothing.
            let older = Version::parse(&installed.version)
                .is_some_and(|installed| candidate.version < installed);
            if older {
                return Err(ApiError::new(
                    StatusCode::CONFLICT,
                    "version_conflict",
                    format!(
                        "`{}` {} is installed; an older version ({}) cannot replace it",
                        candidate.name, installed.version, candidate.version
                    ),
                )
                .with_details(json!({
                    "name": candidate.name,
                    "installed": installed.version,
                    "uploaded": candidate.version.as_str(),
                })));
            }
        }

        let missing_dependencies: Vec<&String> = candidate
            .dependencies
            .iter()
            .filter(|dependency| {
                **dependency != candidate.name && !self.bundles.contains_key(dependency.as_str())
            })
            .collect();

        // The machines available to the candidate: its own and those of every other bundle
        // (the version it replaces does not count).
        let available: BTreeSet<&str> = self
            .bundles
            .values()
            .filter(|entry| entry.name != candidate.name)
            .flat_map(|entry| entry.statemachines.iter().map(String::as_str))
            .chain(candidate.statemachines.iter().map(String::as_str))
            .collect();
        let unresolved: Vec<&Link> = candidate
            .links
            .iter()
            .filter(|link| !available.contains(link.link.as_str()))
            .collect();

        // Installed bundles that link into the version being replaced must still resolve.
        let broken = self.broken_by(&candidate.name, &candidate.statemachines);

        if missing_dependencies.is_empty() && unresolved.is_empty() && broken.is_empty() {
            return Ok(());
        }
        let mut parts = Vec::new();
        if !unresolved.is_empty() {
            parts.push(format!("{} unresolved link(s)", unresolved.len()));
        }
        if !missing_dependencies.is_empty() {
            parts.push(format!(
                "dependencies not installed: {}",
                missing_dependencies
                    .iter()
                    .map(|name| name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
        }
        if !broken.is_empty() {
            parts.push(format!(
                "it would break {} link(s) of installed bundles",
                broken.len()
            ));
        }
        Err(ApiError::new(
            StatusCode::UNPROCESSABLE_ENTITY,
            "inconsistent_bundle",
            format!("`{}` is inconsistent: {}", candidate.name, parts.join("; ")),
        )
        .with_details(json!({
            "links": unresolved,
            "dependencies": missing_dependencies,
            "broken_links": broken,
        })))
    }

    /// Links of installed bundles other than `name` that would no longer resolve if `name`
    /// offered only `statemachines` (none, for a removal).
    fn broken_by(&self, name: &str, statemachines: &[String]) -> Vec<serde_json::Value> {
        let available: BTreeSet<&str> = self
            .bundles
            .values()
            .filter(|entry| entry.name != name)
            .flat_map(|entry| entry.statemachines.iter().map(String::as_str))
            .chain(statemachines.iter().map(String::as_str))
            .collect();
        let mut broken = Vec::new();
        for entry in self.bundles.values().filter(|entry| entry.name != name) {
            for link in &entry.links {
                if !available.contains(link.link.as_str()) {
                    broken.push(json!({
                        "bundle": entry.name,
                        "statemachine": link.statemachine,
                        "link": link.link,
                    }));
                }
            }
        }
        broken
    }

    /// Bundles that declare `name` as a dependency or link to machines only it offers.
    pub fn dependants(&self, name: &str) -> Vec<String> {
        let mut dependants: BTreeSet<String> = self
            .bundles
            .values()
            .filter(|entry| entry.name != name && entry.dependencies.iter().any(|d| d == name))
            .map(|entry| entry.name.clone())
            .collect();
        for broken in self.broken_by(name, &[]) {
            if let Some(bundle) = broken.get("bundle").and_then(|b| b.as_str()) {
                dependants.insert(bundle.to_owned());
            }
        }
        dependants.into_iter().collect()
    }

    /// Check the rules, then write `bytes` and commit the index. Nothing changes on failure.
    pub fn install(&mut self, candidate: &Candidate, bytes: &[u8]) -> Result<Installed, ApiError> {
        self.check(candidate)?;
        let file = format!("{}-{}.bundle", candidate.name, unique_id());
        let bundles_dir = self.root.join("bundles");
        let target = bundles_dir.join(&file);
        self.write_atomically(&target, bytes)
            .map_err(|error| ApiError::internal(error.to_string()))?;

        let entry = Entry {
            name: candidate.name.clone(),
            version: candidate.version.to_string(),
            dependencies: candidate.dependencies.clone(),
            statemachines: candidate.statemachines.clone(),
            links: candidate.links.clone(),
            installed_at: crate::time::now_rfc3339(),
            size: bytes.len() as u64,
            file,
        };
        let mut next = self.bundles.clone();
        let previous = next.insert(entry.name.clone(), entry.clone());
        if let Err(error) = self.write_index(&next) {
            let _ = fs::remove_file(&target);
            return Err(ApiError::internal(error.to_string()));
        }
        self.bundles = next;
        if let Some(previous) = &previous {
            // Best effort: a leftover file is removed at the next start-up.
            let _ = fs::remove_file(bundles_dir.join(&previous.file));
        }
        Ok(Installed {
            info: entry.info(),
            replaced: previous.map(|previous| previous.version),
        })
    }

    /// Remove `name`; refused with 409 when others depend on it unless `force`.
    pub fn remove(
        &mut self,
        name: &str,
        force: bool,
    ) -> Result<(BundleInfo, Vec<String>), ApiError> {
        let Some(entry) = self.bundles.get(name).cloned() else {
            return Err(not_found(name));
        };
        let dependants = self.dependants(name);
        if !dependants.is_empty() && !force {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                "has_dependants",
                format!(
                    "`{name}` is needed by {}; add ?force=true to remove it anyway",
                    dependants.join(", ")
                ),
            )
            .with_details(json!({ "dependants": dependants })));
        }
        let mut next = self.bundles.clone();
        next.remove(name);
        self.write_index(&next)
            .map_err(|error| ApiError::internal(error.to_string()))?;
        self.bundles = next;
        let _ = fs::remove_file(self.root.join("bundles").join(&entry.file));
        Ok((entry.info(), dependants))
    }

    fn write_index(&self, bundles: &BTreeMap<String, Entry>) -> Result<(), StoreError> {
        let index = IndexFile {
            format: INDEX_FORMAT,
            bundles: bundles.values().cloned().collect(),
        };
        let mut bytes = serde_json::to_vec_pretty(&index).unwrap_or_default();
        bytes.push(b'\n');
        self.write_atomically(&self.root.join(INDEX), &bytes)
    }

    /// temp file in `tmp/` → write → fsync → rename to `target` → fsync the target's folder.
    fn write_atomically(&self, target: &Path, bytes: &[u8]) -> Result<(), StoreError> {
        let temporary = self.root.join("tmp").join(format!("{}.part", unique_id()));
        let result = (|| {
            let mut file = File::create(&temporary).map_err(io_error(&temporary))?;
            file.write_all(bytes).map_err(io_error(&temporary))?;
            file.sync_all().map_err(io_error(&temporary))?;
            drop(file);
            fs::rename(&temporary, target).map_err(io_error(target))?;
            sync_dir(target.parent().unwrap_or(&self.root))
        })();
        if result.is_err() {
            let _ = fs::remove_file(&temporary);
        }
        result
    }
}

pub fn not_found(name: &str) -> ApiError {
    ApiError::new(
        StatusCode::NOT_FOUND,
        "not_found",
        format!("no bundle `{name}` is installed"),
    )
    .with_details(json!({ "name": name }))
}
