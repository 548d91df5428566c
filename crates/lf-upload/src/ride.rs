//! The second transport: Franka's own `ride` CLI (closed source; its bundle-install protocol is not
//! public). Many users have it installed and logged in to their robot, so `lfc push --via ride`
//! builds and checks a bundle with lfc and hands the file to `ride bundle install <file>`.
//!
//! `ride`'s output format is not documented, so nothing here parses it: success is its exit
//! status, and its output is shown to the user as it is (on failure inside the error, with a
//! hint).

use crate::{BundleInfo, CoreClient, Health, Progress, PushReceipt, RemoveReceipt, UploadError};
use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// `ride` as a [`CoreClient`]: push and remove; list as ride's own text.
#[derive(Clone, Debug)]
pub struct RideCli {
    program: PathBuf,
}

impl RideCli {
    /// `program` is a path (with a `/`) or a name searched on `PATH`.
    pub fn new(program: impl Into<PathBuf>) -> RideCli {
        RideCli {
            program: program.into(),
        }
    }

    fn shown(&self) -> String {
        self.program.display().to_string()
    }

    /// Runs `ride ARGS…`; a start failure or a non-zero exit is an error holding ride's output.
    fn run(&self, args: &[OsString]) -> Result<Output, UploadError> {
        let command_line = std::iter::once(self.shown())
            .chain(args.iter().map(|a| a.to_string_lossy().into_owned()))
            .collect::<Vec<_>>()
            .join(" ");
        let output = Command::new(&self.program)
            .args(args)
            .stdin(Stdio::null())
            .output()
            .map_err(|error| UploadError::RideNotStarted {
                program: self.shown(),
                reason: if error.kind() == std::io::ErrorKind::NotFound {
                    "not found".to_owned()
                } else {
                    error.to_string()
                },
            })?;
        if output.status.success() {
            return Ok(output);
        }
        let text = combined(&output);
        Err(UploadError::RideFailed {
            hint: hint(&text).to_owned(),
            command: command_line,
            status: output.status.code().map_or_else(
                || "killed by a signal".to_owned(),
                |c| format!("exit status {c}"),
            ),
            output: text,
        })
    }

    /// `ride bundle list`: ride's own listing, as it printed it.
    pub fn list_text(&self) -> Result<String, UploadError> {
        let output = self.run(&["bundle".into(), "list".into()])?;
        Ok(String::from_utf8_lossy(&output.stdout).into_owned())
    }

    fn unsupported(&self, operation: &str) -> UploadError {
        UploadError::RideUnsupported {
            operation: operation.to_owned(),
        }
    }
}

/// stdout then stderr, trimmed, as one text.
fn combined(output: &Output) -> String {
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    [stdout.trim(), stderr.trim()]
        .into_iter()
        .filter(|part| !part.is_empty())
        .collect::<Vec<_>>()
        .join("\n")
}

/// What to tell the user after ride failed, from words in its output.
fn hint(output: &str) -> &'static str {
    let lower = output.to_lowercase();
    let login = [
        "log in",
        "login",
        "logged in",
        "unauthori",
        "authenticat",
        "token",
    ];
    if login.iter().any(|word| lower.contains(word)) {
        "log in to the robot with `ride login` first, then run lfc again"
    } else {
        "see ride's output above; `lfc push` without `--via ride` talks to an lfc core instead"
    }
}

/// A `.bundle` written to a private temporary folder for ride to read; removed on drop.
struct TempBundle {
    dir: PathBuf,
    file: PathBuf,
}

impl TempBundle {
    fn write(name: &str, bytes: &[u8]) -> Result<TempBundle, UploadError> {
        let dir = std::env::temp_dir().join(format!(
            "lfc-ride-{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        let file = dir.join(format!("{name}.bundle"));
        let temp = TempBundle { dir, file };
        std::fs::create_dir_all(&temp.dir)
            .and_then(|()| std::fs::write(&temp.file, bytes))
            .map_err(|error| {
                UploadError::Transfer(format!(
                    "cannot write the bundle for ride to {}: {error}",
                    temp.file.display()
                ))
            })?;
        Ok(temp)
    }

    fn path(&self) -> &Path {
        &self.file
    }
}

impl Drop for TempBundle {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn info(name: &str) -> BundleInfo {
    BundleInfo {
        name: name.to_owned(),
        version: String::new(),
        dependencies: Vec::new(),
        statemachines: Vec::new(),
        installed_at: String::new(),
        size: 0,
    }
}

impl CoreClient for RideCli {
    fn describe(&self) -> String {
        format!("the robot through `{}`", self.shown())
    }

    fn health(&self) -> Result<Health, UploadError> {
        Err(self.unsupported("health"))
    }

    /// `ride bundle install <file>`. The receipt carries the name only (ride reports no version).
    fn push(
        &self,
        name: &str,
        bundle: &[u8],
        _progress: &dyn Progress,
    ) -> Result<PushReceipt, UploadError> {
        let temp = TempBundle::write(name, bundle)?;
        self.run(&[
            "bundle".into(),
            "install".into(),
            temp.path().as_os_str().to_owned(),
        ])?;
        Ok(PushReceipt {
            bundle: info(name),
            replaced: None,
        })
    }

    /// ride's listing is text in a format lfc does not know: use [`RideCli::list_text`].
    fn list(&self) -> Result<Vec<BundleInfo>, UploadError> {
        Err(self.unsupported("a structured bundle list"))
    }

    fn pull(&self, _name: &str) -> Result<Vec<u8>, UploadError> {
        Err(self.unsupported("pull"))
    }

    /// `ride bundle remove <name>`; `force` has no ride equivalent that lfc knows of.
    fn remove(&self, name: &str, force: bool) -> Result<RemoveReceipt, UploadError> {
        if force {
            return Err(self.unsupported("remove --force"));
        }
        self.run(&["bundle".into(), "remove".into(), name.into()])?;
        Ok(RemoveReceipt {
            removed: info(name),
            dependants: Vec::new(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::hint;

    #[test]
    fn login_problems_get_the_login_hint() {
        assert!(hint("Error: You are not logged in.").contains("ride login"));
        assert!(hint("401 Unauthorized").contains("ride login"));
        assert!(!hint("disk full").contains("ride login"));
    }
}
