//! Severity configuration: `--warn CODE`, `--deny CODE`, `--allow CODE` and the same in the
//! `[lints]` table of an optional `lfc.toml` at the workspace root. Command-line flags win.

use lf_syntax::{Code, Diagnostic, Severity};
use std::collections::BTreeMap;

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

    /// Reads the `[lints]` table of an `lfc.toml`: `LF5009 = "allow"`.
    pub fn from_toml(text: &str) -> Result<Severities, ConfigError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ConfigError::Toml(located(text, &e)))?;
        let mut severities = Severities::default();
        let Some(lints) = table.get("lints") else {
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
}
