//! Finding machines as `lfc check` finds them (spec §4.4): through lf-check's analysis of the
//! workspace (the bundle's sources, other bundles, the library path), or, for a compiled file
//! given alone, its own machines and then the library path.

use crate::program::{Loaded, Machines};
use crate::source::SourceMap;
use lf_check::{Analysis, BundleId, Library, Origin};
use lf_model::Root;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Machines of a checked workspace, looked up from one bundle.
pub struct WorkspaceMachines<'a> {
    pub analysis: &'a Analysis,
    pub bundle: BundleId,
    pub stubs: BTreeSet<String>,
}

impl Machines for WorkspaceMachines<'_> {
    fn load(&self, name: &str) -> Result<Option<Loaded>, String> {
        let Some(interface) = self.analysis.lookup(self.bundle, name) else {
            return Ok(None);
        };
        load_origin(&interface.origin, name, Some(self.analysis)).map(Some)
    }

    fn is_stubbed(&self, name: &str) -> bool {
        self.stubs.contains(name)
    }
}

/// Machines of compiled files (a `.json` or a `.bundle`), then the library path.
pub struct CompiledMachines {
    pub own: Vec<(String, Root, PathBuf)>,
    pub library: Library,
    pub stubs: BTreeSet<String>,
}

impl CompiledMachines {
    /// Reads `path` (`.json` or `.bundle`) and scans `lib_path`.
    pub fn open(path: &Path, lib_path: &[PathBuf]) -> Result<CompiledMachines, String> {
        let bytes =
            std::fs::read(path).map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
        let own = if path.extension().is_some_and(|e| e == "bundle") {
            let contents = lf_model::bundle::read(&bytes, &lf_model::bundle::Limits::default())
                .map_err(|e| format!("`{}`: {e}", path.display()))?;
            let mut own = Vec::new();
            for (name, json) in &contents.state_machines {
                let root = lf_model::from_json(json)
                    .map_err(|e| format!("`{}` statemachines/{name}.json: {e}", path.display()))?;
                own.push((name.clone(), root, path.to_path_buf()));
            }
            own
        } else {
            let root =
                lf_model::from_json(&bytes).map_err(|e| format!("`{}`: {e}", path.display()))?;
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("machine")
                .to_string();
            vec![(name, root, path.to_path_buf())]
        };
        let library = Library::scan(&lf_check::DiskFiles, lib_path);
        Ok(CompiledMachines {
            own,
            library,
            stubs: BTreeSet::new(),
        })
    }
}

impl Machines for CompiledMachines {
    fn load(&self, name: &str) -> Result<Option<Loaded>, String> {
        if let Some((_, root, file)) = self.own.iter().find(|(n, _, _)| n == name) {
            return Ok(Some(Loaded {
                root: root.clone(),
                file: Some(file.clone()),
                source: None,
            }));
        }
        match self.library.interface(name) {
            Some(interface) => load_origin(&interface.origin, name, None).map(Some),
            None => Ok(None),
        }
    }

    fn is_stubbed(&self, name: &str) -> bool {
        self.stubs.contains(name)
    }
}

/// Loads machine `name` from where lf-check found it.
pub fn load_origin(
    origin: &Origin,
    name: &str,
    analysis: Option<&Analysis>,
) -> Result<Loaded, String> {
    match origin {
        Origin::Source { path, .. } => {
            let Some(analysis) = analysis else {
                return lower_file(path, name);
            };
            let workspace = analysis.workspace();
            let Some(file) = workspace.file_id(path).and_then(|id| workspace.file(id)) else {
                return lower_file(path, name);
            };
            let parse = file.syntax();
            let (root, spans) =
                lf_model::lower_with_spans(&parse.file, &file.text).map_err(|e| {
                    let first = e
                        .diagnostics
                        .first()
                        .map(|d| d.message.clone())
                        .unwrap_or_default();
                    format!("`{}` cannot be compiled: {first}", path.display())
                })?;
            let source = SourceMap::new(
                path.clone(),
                file.text.clone(),
                file.line_index.clone(),
                &spans,
            );
            Ok(Loaded {
                root,
                file: Some(path.clone()),
                source: Some(Arc::new(source)),
            })
        }
        Origin::Library { path, .. } => {
            if path.extension().is_some_and(|e| e == "lf") {
                return lower_file(path, name);
            }
            let bytes = std::fs::read(path)
                .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
            let json = if path.extension().is_some_and(|e| e == "bundle") {
                let contents = lf_model::bundle::read(&bytes, &lf_model::bundle::Limits::default())
                    .map_err(|e| format!("`{}`: {e}", path.display()))?;
                contents
                    .state_machines
                    .into_iter()
                    .find(|(n, _)| n == name)
                    .map(|(_, json)| json)
                    .ok_or_else(|| format!("`{}` holds no machine `{name}`", path.display()))?
            } else {
                bytes
            };
            let root =
                lf_model::from_json(&json).map_err(|e| format!("`{}`: {e}", path.display()))?;
            Ok(Loaded {
                root,
                file: Some(path.clone()),
                source: None,
            })
        }
    }
}

/// A library `.lf` file: parsed and lowered here (lf-check keeps only its interface).
fn lower_file(path: &Path, name: &str) -> Result<Loaded, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read `{}`: {e}", path.display()))?;
    let parse = lf_syntax::parse(&text);
    if parse
        .diagnostics
        .iter()
        .any(|d| d.severity == lf_syntax::Severity::Error)
    {
        return Err(format!(
            "`{}` (machine `{name}`) has syntax errors",
            path.display()
        ));
    }
    let (root, spans) = lf_model::lower_with_spans(&parse.file, &text)
        .map_err(|_| format!("`{}` (machine `{name}`) cannot be compiled", path.display()))?;
    let text: Arc<str> = Arc::from(text);
    let index = Arc::new(lf_syntax::line_index::LineIndex::new(&text));
    let source = SourceMap::new(path.to_path_buf(), text, index, &spans);
    Ok(Loaded {
        root,
        file: Some(path.to_path_buf()),
        source: Some(Arc::new(source)),
    })
}
