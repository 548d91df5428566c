//! The optional config file: a `[push]` table with the core URL, token and CA certificate.
//!
//! ```toml
//! [push]
//! core = "https://robot.local"
//! token = "…"
//! ca-cert = "robot.pem"     # relative to the config file's folder
//! ```

use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read {path}: {reason}")]
    Read { path: String, reason: String },
    #[error("{path} is not a valid config file: {reason}")]
    Parse { path: String, reason: String },
}

#[derive(Clone, Default, Deserialize)]
pub struct ConfigFile {
    #[serde(default)]
    pub push: PushSection,
    /// Where the file was read from (not part of the file).
    #[serde(skip)]
    pub path: PathBuf,
}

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

impl std::fmt::Debug for ConfigFile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ConfigFile")
            .field("path", &self.path)
            .field("push", &self.push)
            .finish()
    }
}

impl ConfigFile {
    /// Parse config text; `path` is used for messages and relative paths.
    pub fn parse(text: &str, path: &Path) -> Result<ConfigFile, ConfigError> {
        let mut file: ConfigFile = toml::from_str(text).map_err(|error| ConfigError::Parse {
            path: path.display().to_string(),
            reason: error.message().to_owned(),
        })?;
        if let Some(ca_cert) = &file.push.ca_cert {
            if ca_cert.is_relative() {
                if let Some(folder) = path.parent() {
                    file.push.ca_cert = Some(folder.join(ca_cert));
                }
            }
        }
        if let Some(ride) = &file.push.ride {
            // A bare name is looked up on PATH; a path is relative to the file.
            if ride.is_relative() && ride.components().count() > 1 {
                if let Some(folder) = path.parent() {
                    file.push.ride = Some(folder.join(ride));
                }
            }
        }
        file.path = path.to_owned();
        Ok(file)
    }

    /// Read `path`; `Ok(None)` when it does not exist.
    pub fn load(path: &Path) -> Result<Option<ConfigFile>, ConfigError> {
        match std::fs::read_to_string(path) {
            Ok(text) => ConfigFile::parse(&text, path).map(Some),
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(error) => Err(ConfigError::Read {
                path: path.display().to_string(),
                reason: error.to_string(),
            }),
        }
    }

    /// The places searched, most specific first: `lfc.toml` in `start` and each of its ancestors,
    /// then `$XDG_CONFIG_HOME/lfc/config.toml` (or `~/.config/lfc/config.toml`).
    pub fn search_paths(start: &Path) -> Vec<PathBuf> {
        let mut paths: Vec<PathBuf> = start.ancestors().map(|dir| dir.join("lfc.toml")).collect();
        let config_home = std::env::var_os("XDG_CONFIG_HOME")
            .filter(|value| !value.is_empty())
            .map(PathBuf::from)
            .or_else(|| std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".config")));
        if let Some(config_home) = config_home {
            paths.push(config_home.join("lfc").join("config.toml"));
        }
        paths
    }

    /// The first config file found in [`ConfigFile::search_paths`].
    pub fn discover(start: &Path) -> Result<Option<ConfigFile>, ConfigError> {
        for path in ConfigFile::search_paths(start) {
            if let Some(file) = ConfigFile::load(&path)? {
                return Ok(Some(file));
            }
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_push_table_and_resolves_ca_cert() {
        let text =
            "[push]\ncore = \"https://robot\"\ntoken = \"s3cret\"\nca-cert = \"robot.pem\"\n";
        let file = ConfigFile::parse(text, Path::new("/home/u/proj/lfc.toml")).unwrap();
        assert_eq!(file.push.core.as_deref(), Some("https://robot"));
        assert_eq!(file.push.token.as_deref(), Some("s3cret"));
        assert_eq!(
            file.push.ca_cert.as_deref(),
            Some(Path::new("/home/u/proj/robot.pem"))
        );
        assert!(!format!("{file:?}").contains("s3cret"));
    }

    #[test]
    fn rejects_unknown_keys() {
        let error = ConfigFile::parse("[push]\ncroe = \"x\"\n", Path::new("lfc.toml"));
        assert!(matches!(error, Err(ConfigError::Parse { .. })));
    }

    #[test]
    fn empty_file_is_fine() {
        let file = ConfigFile::parse("", Path::new("lfc.toml")).unwrap();
        assert!(file.push.core.is_none());
    }
}
