//! The library path (spec §4.4 (3)): folders scanned, in order, for `*.bundle` files, bundle
//! folders (`statemachines/*.json` or `sources/*.lf`) and loose `*.json` machines. Only the
//! interfaces are kept. A file that cannot be read is LF5014, never a failure.

use crate::{
    fs::{normalize, EntryKind, FileAccess},
    interface::{MachineInterface, Origin},
    ty::Ty,
};
use lf_syntax::{ast, Code, Diagnostic, Span};
use std::{
    collections::{BTreeSet, HashMap},
    path::{Path, PathBuf},
};

/// A machine found on the library path.
#[derive(Clone, Debug)]
pub struct LibraryMachine {
    pub interface: MachineInterface,
    /// For a root link, the machine it links (its interface is that machine's).
    pub link: Option<String>,
}

/// Everything found on the library path.
#[derive(Clone, Debug, Default)]
pub struct Library {
    /// The folders, in search order.
    pub folders: Vec<PathBuf>,
    machines: Vec<LibraryMachine>,
    by_name: HashMap<String, Vec<usize>>,
    /// Names of the bundles found (`.bundle` files and bundle folders).
    pub bundles: BTreeSet<String>,
    /// LF5014 for each unreadable library file, with the file it is about.
    pub problems: Vec<(PathBuf, Diagnostic)>,
}

/// The folders of an `LFC_LIB_PATH` value (`:`-separated, empty parts skipped).
pub fn paths_from_env(value: &str) -> Vec<PathBuf> {
    value
        .split(':')
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .collect()
}

impl Library {
    pub fn scan(access: &dyn FileAccess, folders: &[PathBuf]) -> Library {
        let mut library = Library {
            folders: folders.iter().map(|f| normalize(f)).collect(),
            ..Library::default()
        };
        for folder in library.folders.clone() {
            library.scan_folder(access, &folder);
        }
        library
    }

    pub fn is_empty(&self) -> bool {
        self.folders.is_empty()
    }

    /// The interface of `name` with root links followed (ports and types of the final machine,
    /// origin of the named one). `None` when not on the library path.
    pub fn interface(&self, name: &str) -> Option<MachineInterface> {
        let first = self.machines.get(*self.by_name.get(name)?.first()?)?;
        let mut machine = first;
        let mut hops = 0;
        while let Some(next) = &machine.link {
            hops += 1;
            match self.by_name.get(next).and_then(|v| v.first()) {
                Some(&index) if hops < 32 => machine = &self.machines[index],
                _ => {
                    return Some(MachineInterface {
                        ports: Vec::new(),
                        parameter: Ty::Unknown,
                        result: Ty::Unknown,
                        ..first.interface.clone()
                    })
                }
            }
        }
        Some(MachineInterface {
            ports: machine.interface.ports.clone(),
            parameter: machine.interface.parameter.clone(),
            result: machine.interface.result.clone(),
            ..first.interface.clone()
        })
    }

    /// Whether a machine named `name` is on the library path.
    pub fn contains(&self, name: &str) -> bool {
        self.by_name.contains_key(name)
    }

    pub fn machines(&self) -> &[LibraryMachine] {
        &self.machines
    }

    fn add(&mut self, machine: LibraryMachine) {
        self.by_name
            .entry(machine.interface.name.clone())
            .or_default()
            .push(self.machines.len());
        self.machines.push(machine);
    }

    fn problem(&mut self, path: &Path, detail: impl std::fmt::Display) {
        let diagnostic = Diagnostic::new(
            Code::LF5014,
            Span::empty(0),
            format!("library `{}` cannot be read: {detail}", path.display()),
        );
        self.problems.push((path.to_path_buf(), diagnostic));
    }

    fn scan_folder(&mut self, access: &dyn FileAccess, folder: &Path) {
        let entries = match access.read_dir(folder) {
            Ok(entries) => entries,
            Err(error) => {
                self.problem(folder, error);
                return;
            }
        };
        // A library path entry that is itself a bundle folder counts as one.
        if is_library_bundle_dir(access, folder) {
            self.scan_bundle_dir(access, folder);
            return;
        }
        for entry in &entries {
            let path = normalize(&folder.join(&entry.name));
            if entry.name.starts_with('.') {
                continue;
            }
            match entry.kind {
                EntryKind::File if entry.name.ends_with(".bundle") => {
                    self.scan_bundle_file(access, &path)
                }
                EntryKind::File if entry.name.ends_with(".json") => {
                    self.scan_json(access, &path, None)
                }
                EntryKind::Dir if is_library_bundle_dir(access, &path) => {
                    self.scan_bundle_dir(access, &path)
                }
                _ => {}
            }
        }
    }

    fn scan_bundle_file(&mut self, access: &dyn FileAccess, path: &Path) {
        let bytes = match access.read(path) {
            Ok(bytes) => bytes,
            Err(error) => return self.problem(path, error),
        };
        let contents = match lf_model::bundle::read(&bytes, &lf_model::bundle::Limits::default()) {
            Ok(contents) => contents,
            Err(error) => return self.problem(path, error),
        };
        let bundle = contents.name().map(str::to_string).or_else(|| {
            path.file_stem()
                .and_then(|s| s.to_str())
                .map(str::to_string)
        });
        if let Some(name) = &bundle {
            self.bundles.insert(name.clone());
        }
        for (root, json) in &contents.state_machines {
            let member = path.join("statemachines").join(format!("{root}.json"));
            match machine_from_json(json, root, path, bundle.clone()) {
                Ok(machine) => self.add(machine),
                Err(detail) => self.problem(&member, detail),
            }
        }
    }

    fn scan_bundle_dir(&mut self, access: &dyn FileAccess, dir: &Path) {
        let name = bundle_dir_name(access, dir);
        self.bundles.insert(name.clone());
        let compiled = dir.join("statemachines");
        if let Ok(entries) = access.read_dir(&compiled) {
            for entry in entries {
                if entry.kind == EntryKind::File && entry.name.ends_with(".json") {
                    self.scan_json(access, &normalize(&compiled.join(&entry.name)), Some(&name));
                }
            }
        }
        let sources = dir.join("sources");
        if let Ok(entries) = access.read_dir(&sources) {
            for entry in entries {
                if entry.kind != EntryKind::File || !entry.name.ends_with(".lf") {
                    continue;
                }
                let path = normalize(&sources.join(&entry.name));
                let stem = entry.name.trim_end_matches(".lf");
                if self.by_name.contains_key(stem) {
                    continue; // compiled JSON of the same bundle comes first
                }
                match access.read(&path) {
                    Ok(bytes) => {
                        let parse = lf_syntax::parse_bytes(&bytes);
                        match &parse.file.root {
                            Some(root) => {
                                self.add(machine_from_ast(root, stem, &path, Some(&name)))
                            }
                            None => self.problem(&path, "the file holds no state machine"),
                        }
                    }
                    Err(error) => self.problem(&path, error),
                }
            }
        }
    }

    fn scan_json(&mut self, access: &dyn FileAccess, path: &Path, bundle: Option<&str>) {
        let bytes = match access.read(path) {
            Ok(bytes) => bytes,
            Err(error) => return self.problem(path, error),
        };
        let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("");
        match machine_from_json(&bytes, stem, path, bundle.map(str::to_string)) {
            Ok(machine) => self.add(machine),
            Err(detail) => self.problem(path, detail),
        }
    }
}

fn is_library_bundle_dir(access: &dyn FileAccess, dir: &Path) -> bool {
    access.kind(&dir.join("statemachines")) == Some(EntryKind::Dir)
        || access.kind(&dir.join("sources")) == Some(EntryKind::Dir)
}

/// A library bundle folder's name: its manifest's `name`, else the folder name.
fn bundle_dir_name(access: &dyn FileAccess, dir: &Path) -> String {
    let from_manifest = access
        .read(&dir.join("manifest.json"))
        .ok()
        .and_then(|bytes| {
            let text = String::from_utf8_lossy(&bytes);
            crate::manifest::parse(&text, "").0.name
        });
    from_manifest.unwrap_or_else(|| {
        dir.file_name()
            .and_then(|n| n.to_str())
            .unwrap_or("")
            .to_string()
    })
}

fn machine_from_json(
    bytes: &[u8],
    name: &str,
    path: &Path,
    bundle: Option<String>,
) -> Result<LibraryMachine, lf_model::ReadError> {
    let root = lf_model::read::from_json(bytes)?;
    let interface = lf_model::Interface::of(&root);
    Ok(LibraryMachine {
        interface: MachineInterface {
            name: name.to_string(),
            ports: interface.ports,
            parameter: Ty::from_model(&interface.parameter_type),
            result: Ty::from_model(&interface.result_type),
            origin: Origin::Library {
                path: path.to_path_buf(),
                bundle,
            },
        },
        link: interface.link,
    })
}

fn machine_from_ast(
    root: &ast::State,
    name: &str,
    path: &Path,
    bundle: Option<&str>,
) -> LibraryMachine {
    let origin = Origin::Library {
        path: path.to_path_buf(),
        bundle: bundle.map(str::to_string),
    };
    let (interface, link) = crate::links::local_interface(root, name, origin);
    LibraryMachine { interface, link }
}
