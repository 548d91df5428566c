//! The one reader of `lfc.toml`, the optional project file, for everything in it: the `[lints]`
//! table (severities; `--warn CODE`, `--deny CODE`, `--allow CODE` on the command line win) and
//! the `[push]` table (where `lfc push` and `lfc bundles` find the core).
//!
//! ```toml
//! [lints]
//! LF5009 = "allow"
//!
//! [push]
//! core = "https://robot.local"
//! token = "…"
//! ca-cert = "robot.pem"     # relative to the file's folder
//! ```
//!
//! The file is found in a start folder or one of its ancestors ([`ConfigFile::find`]; `lfc
//! push` then also tries `$XDG_CONFIG_HOME/lfc/config.toml`, [`ConfigFile::discover`]). TOML
//! errors fail every reader; each table is validated by the reader that uses it, so a bad
//! `[push]` table does not stop `lfc check`.

use crate::fs::{DiskFiles, EntryKind, FileAccess};
use lf_syntax::{Code, Diagnostic, Severity};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What a code is turned into.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Level {
    /// Dropped.
    Allow,
    Hint,
    Warn,
    Deny,
}

impl Level {
    /// `allow`, `hint`, `warn`/`warning`, `deny`/`error`.
    pub fn parse(text: &str) -> Option<Level> {
        Some(match text.trim().to_ascii_lowercase().as_str() {
            "allow" | "off" | "none" => Level::Allow,
            "hint" | "note" => Level::Hint,
            "warn" | "warning" => Level::Warn,
            "deny" | "error" => Level::Deny,
            _ => return None,
        })
    }

    fn severity(self) -> Option<Severity> {
        match self {
            Level::Allow => None,
            Level::Hint => Some(Severity::Hint),
            Level::Warn => Some(Severity::Warning),
            Level::Deny => Some(Severity::Error),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("unknown diagnostic code `{0}`")]
    UnknownCode(String),
    #[error("`{code}`: unknown level `{level}` (use allow, hint, warn or deny)")]
    UnknownLevel { code: String, level: String },
    /// Not valid TOML, or not the expected shape (the message says where).
    #[error("{0}")]
    Toml(String),
    #[error("cannot read it: {0}")]
    Read(String),
    /// The `[push]` table is not what `lfc push` understands.
    #[error("[push]: {0}")]
    Push(String),
}

/// The file name searched for in a folder and its ancestors.
pub const FILE_NAME: &str = "lfc.toml";

/// A read `lfc.toml` (or `$XDG_CONFIG_HOME/lfc/config.toml`): valid TOML, tables read on demand.
#[derive(Clone)]
pub struct ConfigFile {
    /// Where it was read from.
    pub path: PathBuf,
    table: toml::Table,
}

// The token must never reach output or logs, not even through `{:?}`.
impl std::fmt::Debug for ConfigFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConfigFile")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl ConfigFile {
    /// Parses `text`; `path` is where it came from (relative paths in it are relative to its
    /// folder).
    pub fn parse(text: &str, path: &Path) -> Result<ConfigFile, ConfigError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::Toml(located(text, &e)))?;
        Ok(ConfigFile {
            path: path.to_path_buf(),
            table,
        })
    }

    /// The first `lfc.toml` in `start` or one of its ancestors, read through `access` (so the
    /// language server sees unsaved buffers); `start` is made absolute against the current
    /// folder. An error carries the file's path.
    pub fn find(
        access: &dyn FileAccess,
        start: &Path,
    ) -> Result<Option<ConfigFile>, (PathBuf, ConfigError)> {
        let absolute = if start.is_absolute() {
            start.to_path_buf()
        } else {
            std::env::current_dir()
                .map(|cwd| crate::fs::normalize(&cwd.join(start)))
                .unwrap_or_else(|_| start.to_path_buf())
        };
        for dir in absolute.ancestors() {
            let candidate = dir.join(FILE_NAME);
            if access.kind(&candidate) != Some(EntryKind::File) {
                continue;
            }
            return ConfigFile::read(access, &candidate)
                .map(Some)
                .map_err(|error| (candidate, error));
        }
        Ok(None)
    }

    /// [`ConfigFile::find`] from `start` on the disk, then `$XDG_CONFIG_HOME/lfc/config.toml`
    /// (or `~/.config/lfc/config.toml`): where `lfc push` looks.
    pub fn discover(start: &Path) -> Result<Option<ConfigFile>, (PathBuf, ConfigError)> {
        if let Some(file) = ConfigFile::find(&DiskFiles, start)? {
            return Ok(Some(file));
        }
        let config_home = std::env::var_os("XDG_CONFIG_HOME")
            .filter(|value| !value.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".config")));
        let Some(config_home) = config_home else {
            return Ok(None);
        };
        let path = config_home.join("lfc").join("config.toml");
        if DiskFiles.kind(&path) != Some(EntryKind::File) {
            return Ok(None);
        }
        ConfigFile::read(&DiskFiles, &path)
            .map(Some)
            .map_err(|error| (path, error))
    }

    fn read(access: &dyn FileAccess, path: &Path) -> Result<ConfigFile, ConfigError> {
        let bytes = access
            .read(path)
            .map_err(|error| ConfigError::Read(error.to_string()))?;
        ConfigFile::parse(&String::from_utf8_lossy(&bytes), path)
    }

    /// The `[lints]` table: `LF5009 = "allow"`.
    pub fn lints(&self) -> Result<Severities, ConfigError> {
        let mut severities = Severities::default();
        let Some(lints) = self.table.get("lints") else {
            return Ok(severities);
        };
        let lints = lints
            .as_table()
            .ok_or_else(|| ConfigError::Toml("`lints` must be a table".into()))?;
        for (code, value) in lints {
            let level_text = value.as_str().ok_or_else(|| ConfigError::UnknownLevel {
                code: code.clone(),
                level: value.type_str().to_string(),
            })?;
            let level = Level::parse(level_text).ok_or_else(|| ConfigError::UnknownLevel {
                code: code.clone(),
                level: level_text.to_string(),
            })?;
            severities.set_named(code, level)?;
        }
        Ok(severities)
    }

    /// The `[push]` table (empty without one), its relative paths resolved against the file's
    /// folder.
    pub fn push(&self) -> Result<PushSection, ConfigError> {
        let Some(value) = self.table.get("push") else {
            return Ok(PushSection::default());
        };
        let mut push: PushSection = value
            .clone()
            .try_into()
            .map_err(|error: toml::de::Error| ConfigError::Push(error.message().to_string()))?;
        let folder = self.path.parent();
        if let (Some(ca_cert), Some(folder)) = (&push.ca_cert, folder) {
            if ca_cert.is_relative() {
                push.ca_cert = Some(folder.join(ca_cert));
            }
        }
        if let (Some(ride), Some(folder)) = (&push.ride, folder) {
            // A bare name is looked up on PATH; a path is relative to the file.
            if ride.is_relative() && ride.components().count() > 1 {
                push.ride = Some(folder.join(ride));
            }
        }
        Ok(push)
    }
}

/// The `[push]` table: how to reach the core.
#[derive(Clone, Default, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct PushSection {
    pub core: Option<String>,
    pub token: Option<String>,
    pub ca_cert: Option<PathBuf>,
    pub insecure: Option<bool>,
    /// The `ride` program for `--via ride`: a name searched on PATH, or a path (relative to the
    /// file's folder).
    pub ride: Option<PathBuf>,
}

// The token must never reach output or logs, not even through `{:?}`.
impl std::fmt::Debug for PushSection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PushSection")
            .field("core", &self.core)
            .field("token", &self.token.as_ref().map(|_| "<redacted>"))
            .field("ca_cert", &self.ca_cert)
            .field("insecure", &self.insecure)
            .field("ride", &self.ride)
            .finish()
    }
}

/// Per-code severity overrides. Later settings replace earlier ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Severities {
    levels: BTreeMap<Code, Level>,
}

impl Severities {
    pub fn set(&mut self, code: Code, level: Level) {
        self.levels.insert(code, level);
    }

    /// Sets a code given as text (`LF5009`, case-insensitive).
    pub fn set_named(&mut self, code: &str, level: Level) -> Result<(), ConfigError> {
        let parsed = Code::parse(code).ok_or_else(|| ConfigError::UnknownCode(code.to_string()))?;
        self.set(parsed, level);
        Ok(())
    }

    pub fn level(&self, code: Code) -> Option<Level> {
        self.levels.get(&code).copied()
    }

    /// `other`'s settings on top of these.
    pub fn extend(&mut self, other: &Severities) {
        for (code, level) in &other.levels {
            self.levels.insert(*code, *level);
        }
    }

    /// Reads the `[lints]` table of `lfc.toml` text.
    pub fn from_toml(text: &str) -> Result<Severities, ConfigError> {
        ConfigFile::parse(text, Path::new(FILE_NAME))?.lints()
    }

    /// Applies the overrides: changes severities and drops allowed codes.
    pub fn apply(&self, diagnostics: &mut Vec<Diagnostic>) {
        if self.levels.is_empty() {
            return;
        }
        diagnostics.retain_mut(|d| match self.level(d.code) {
            None => true,
            Some(level) => match level.severity() {
                None => false,
                Some(severity) => {
                    d.severity = severity;
                    true
                }
            },
        });
    }
}

/// A TOML error as `line L, column C: message` (1-based, scalars), when it has a position.
fn located(text: &str, error: &toml::de::Error) -> String {
    let message = error.message().trim_end();
    let Some(span) = error.span() else {
        return message.to_string();
    };
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    format!("line {line}, column {column}: {message}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use lf_syntax::Span;

    #[test]
    fn toml_lints_change_severities() {
        let severities =
            Severities::from_toml("[lints]\nLF5009 = \"allow\"\nlf1012 = \"deny\"\n").unwrap();
        let mut diagnostics = vec![
            Diagnostic::new(Code::LF5009, Span::new(0, 1), "x"),
            Diagnostic::new(Code::LF1012, Span::new(0, 1), "y"),
            Diagnostic::new(Code::LF1015, Span::new(0, 1), "z"),
        ];
        severities.apply(&mut diagnostics);
        assert_eq!(diagnostics.len(), 2);
        assert_eq!(diagnostics[0].severity, Severity::Error);
        assert_eq!(diagnostics[1].severity, Severity::Warning);
    }

    #[test]
    fn bad_settings_are_errors() {
        assert!(matches!(
            Severities::from_toml("[lints]\nLF9999 = \"allow\""),
            Err(ConfigError::UnknownCode(_))
        ));
        assert!(matches!(
            Severities::from_toml("[lints]\nLF5009 = \"loud\""),
            Err(ConfigError::UnknownLevel { .. })
        ));
        match Severities::from_toml("# levels\n[lints") {
            Err(ConfigError::Toml(message)) => {
                assert!(message.starts_with("line 2, column "), "{message}")
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn push_table_resolves_paths_against_the_file() {
        let text = "[push]\ncore = \"https://robot\"\ntoken = \"s3cret\"\nca-cert = \"robot.pem\"\nride = \"bin/ride\"\n";
        let file = ConfigFile::parse(text, Path::new("/home/u/proj/lfc.toml")).unwrap();
        let push = file.push().unwrap();
        assert_eq!(push.core.as_deref(), Some("https://robot"));
        assert_eq!(push.token.as_deref(), Some("s3cret"));
        assert_eq!(
            push.ca_cert.as_deref(),
            Some(Path::new("/home/u/proj/robot.pem"))
        );
        assert_eq!(
            push.ride.as_deref(),
            Some(Path::new("/home/u/proj/bin/ride"))
        );
        assert!(!format!("{push:?} {file:?}").contains("s3cret"));
    }

    #[test]
    fn each_table_is_checked_by_its_reader() {
        let file = ConfigFile::parse(
            "[lints]\nLF5009 = \"allow\"\n[push]\ncroe = \"x\"\n",
            Path::new("lfc.toml"),
        )
        .unwrap();
        assert!(matches!(file.push(), Err(ConfigError::Push(m)) if m.contains("croe")));
        assert_eq!(
            file.lints().unwrap().level(Code::LF5009),
            Some(Level::Allow)
        );
        let empty = ConfigFile::parse("", Path::new("lfc.toml")).unwrap();
        assert!(empty.push().unwrap().core.is_none());
        assert_eq!(empty.lints().unwrap(), Severities::default());
    }

    #[test]
    fn found_in_an_ancestor_folder() {
        let root = std::env::temp_dir().join(format!("lf-check-config-{}", std::process::id()));
        let deep = root.join("a").join("b");
        std::fs::create_dir_all(&deep).unwrap();
        std::fs::write(root.join(FILE_NAME), "[lints]\nLF5009 = \"deny\"\n").unwrap();
        let found = ConfigFile::find(&DiskFiles, &deep).unwrap().unwrap();
        std::fs::write(root.join(FILE_NAME), "[lints").unwrap();
        let broken = ConfigFile::find(&DiskFiles, &deep);
        std::fs::remove_dir_all(&root).unwrap();
        assert_eq!(found.path, root.join(FILE_NAME));
        assert_eq!(
            found.lints().unwrap().level(Code::LF5009),
            Some(Level::Deny)
        );
        assert!(
            matches!(broken, Err((path, ConfigError::Toml(_))) if path == root.join(FILE_NAME))
        );
    }
}
