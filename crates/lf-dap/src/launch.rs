//! The `launch` request's arguments and what loading them gives. Loading itself (checking
//! `.lf` sources, opening compiled machines, the world) is the embedding program's job
//! ([`Loader`]): `lfc dap` loads exactly as `lfc run` does.

use lf_run::{Program, Value, World};
use serde::Deserialize;
use std::path::PathBuf;

/// `launch` arguments (the attributes of a `launch.json` configuration of type `lf`).
#[derive(Deserialize, Debug, Clone, Default)]
#[serde(rename_all = "camelCase")]
pub struct LaunchArgs {
    /// A `.lf` file, a bundle folder, a compiled `.json` or a `.bundle`.
    pub program: Option<PathBuf>,
    /// A machine name in the workspace (`cwd`, else the server's folder): Franka's attribute.
    pub state_machine: Option<String>,
    /// The machine to run from `program` when it holds several.
    pub machine: Option<String>,
    pub cwd: Option<PathBuf>,
    /// The root's parameter: a JSON object, or a path to a JSON file.
    pub parameter: Option<serde_json::Value>,
    pub world: Option<PathBuf>,
    #[serde(default)]
    pub lib_path: LibPath,
    #[serde(default)]
    pub stop_on_entry: bool,
    /// Virtual seconds after which a run without a root port ends (default 600).
    pub max_time: Option<f64>,
    #[serde(default)]
    pub no_debug: bool,
    /// An `lfc test` file: the session runs its test's machine with its parameter, world and
    /// `max_time`, as `lfc test` runs it (`program`, when given, names the sources).
    pub test: Option<PathBuf>,
    /// Which `[[test]]` of `test` (needed when the file holds several).
    pub test_name: Option<String>,
}

/// `libPath`: one folder or a list.
#[derive(Deserialize, Debug, Clone, Default)]
#[serde(untagged)]
pub enum LibPath {
    #[default]
    None,
    One(PathBuf),
    Many(Vec<PathBuf>),
}

impl LibPath {
    pub fn folders(&self) -> Vec<PathBuf> {
        match self {
            LibPath::None => Vec::new(),
            LibPath::One(p) => vec![p.clone()],
            LibPath::Many(v) => v.clone(),
        }
    }
}

/// A program ready to debug.
pub struct Launched {
    pub program: Program,
    pub world: World,
    pub parameter: Value,
    /// The virtual time limit the program comes with (a test's `max_time`), unless the launch's
    /// `maxTime` says otherwise.
    pub max_time_ms: Option<u64>,
}

/// Loads what a launch names; an error is the text shown to the user (diagnostics included).
pub trait Loader {
    fn load(&self, args: &LaunchArgs) -> Result<Launched, String>;
}

impl LaunchArgs {
    /// Paths relative to `cwd` (when given) resolved against it.
    pub fn resolved(mut self) -> LaunchArgs {
        if let Some(cwd) = self.cwd.clone() {
            let join = |p: &mut PathBuf| {
                if p.is_relative() {
                    *p = cwd.join(&*p);
                }
            };
            if let Some(p) = self.program.as_mut() {
                join(p);
            }
            if let Some(p) = self.world.as_mut() {
                join(p);
            }
            if let Some(p) = self.test.as_mut() {
                join(p);
            }
            self.lib_path = LibPath::Many(
                self.lib_path
                    .folders()
                    .into_iter()
                    .map(|mut p| {
                        join(&mut p);
                        p
                    })
                    .collect(),
            );
            if let Some(serde_json::Value::String(file)) = &self.parameter {
                let mut p = PathBuf::from(file);
                join(&mut p);
                self.parameter = Some(serde_json::Value::String(p.display().to_string()));
            }
        }
        self
    }

    /// The parameter as a value: an inline object, or the JSON file a string names.
    pub fn parameter_value(&self) -> Result<Value, String> {
        match &self.parameter {
            None | Some(serde_json::Value::Null) => Ok(Value::Nil),
            Some(serde_json::Value::String(file)) => {
                let text = std::fs::read_to_string(file)
                    .map_err(|e| format!("cannot read the parameter file `{file}`: {e}"))?;
                let json: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
                    format!(
                        "`{file}`:{}:{}: the parameter file is not JSON: {e}",
                        e.line(),
                        e.column()
                    )
                })?;
                Ok(Value::from_json(&json))
            }
            Some(json) => Ok(Value::from_json(json)),
        }
    }
}
