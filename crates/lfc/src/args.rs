//! Arguments that several commands take, declared once and flattened into each command's own
//! (`#[command(flatten)]`), so that their names, help and defaults cannot drift apart.

use crate::render::ColorChoice;
use std::ops::Deref;
use std::path::PathBuf;

/// `--lib-path DIR`, repeatable.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct LibPath {
    /// A library folder searched for linked state machines (repeatable; `LFC_LIB_PATH`,
    /// `:`-separated, follows)
    #[arg(long = "lib-path", value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
}

impl LibPath {
    /// The folders given, then `LFC_LIB_PATH`'s.
    pub fn resolved(&self) -> Vec<PathBuf> {
        lf_check::Options::from_env(self.dirs.clone()).lib_path
    }
}

impl Deref for LibPath {
    type Target = [PathBuf];
    fn deref(&self) -> &[PathBuf] {
        &self.dirs
    }
}

/// `--color auto|always|never`.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct Color {
    /// When to colour the output (`auto`: on a terminal, unless `NO_COLOR` is set)
    #[arg(long, value_enum, default_value = "auto")]
    pub color: ColorChoice,
}

impl Deref for Color {
    type Target = ColorChoice;
    fn deref(&self) -> &ColorChoice {
        &self.color
    }
}

/// `--deny-warnings`.
#[derive(clap::Args, Clone, Copy, Debug)]
pub struct DenyWarnings {
    /// Treat warnings as errors: exit 1, and write nothing where the command writes a file
    #[arg(long)]
    pub deny_warnings: bool,
}
