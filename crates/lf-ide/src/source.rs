//! One file as the editor features see it: an open buffer (with its editor version) or a
//! workspace file read from disk. Its parse is computed once, lazily, off the async runtime.
//! A file is named by an opaque `key` (the language server uses the document's URI) and, when
//! it is a file on disk, its `path`.

use lf_check::model::{FileModel, ResolvedLinks};
use lf_check::LinkTarget;
use lf_syntax::{LineIndex, Parse};
use std::{
    path::PathBuf,
    sync::{Arc, OnceLock},
};

pub struct Source {
    /// What the editor calls the document (its URI); unique among the files of a snapshot.
    pub key: String,
    /// The file's path, if it is a file (an `untitled:` buffer is not).
    pub path: Option<PathBuf>,
    /// The editor's version for open documents; `None` for files read from disk.
    pub version: Option<i32>,
    /// The text (lossy for a file that is not UTF-8, whose parse reports LF0001).
    pub text: String,
    /// Shared with lf-check's copy of an open buffer, which would otherwise index it again.
    pub line_index: Arc<LineIndex>,
    invalid_utf8: Option<Vec<u8>>,
    parse: OnceLock<Arc<Parse>>,
    /// lf-check's semantic model of this text, once analysed (links resolved, types known).
    analysed: OnceLock<Arc<FileModel>>,
    /// The same model built before the analysis: names resolve inside the file, link targets
    /// as the earlier text's analysis resolved them ([`Source::inherit`]), else not at all.
    local: OnceLock<FileModel>,
    earlier: ResolvedLinks,
    /// lf-check's diagnostics for this text, once analysed (code actions read their fixes).
    checked: OnceLock<Vec<lf_syntax::Diagnostic>>,
}

impl Source {
    pub fn from_text(
        key: String,
        path: Option<PathBuf>,
        version: Option<i32>,
        text: String,
    ) -> Source {
        let line_index = Arc::new(LineIndex::new(&text));
        Source {
            key,
            path,
            version,
            text,
            line_index,
            invalid_utf8: None,
            parse: OnceLock::new(),
            analysed: OnceLock::new(),
            local: OnceLock::new(),
            earlier: ResolvedLinks::default(),
            checked: OnceLock::new(),
        }
    }

    /// Takes the link resolutions of `earlier` (this document's previous text), so that a
    /// request right after an edit, before lf-check has analysed the new text, still knows
    /// the linked machines' ports and types.
    pub fn inherit(&mut self, earlier: &Source) {
        if let Some(model) = earlier.analysed.get() {
            self.earlier = model.resolved_links();
        } else {
            self.earlier = earlier.earlier.clone();
        }
    }

    /// A file read from disk; bytes that are not UTF-8 keep their LF0001 diagnostic.
    pub fn from_bytes(key: String, path: PathBuf, bytes: Vec<u8>) -> Source {
        match String::from_utf8(bytes) {
            Ok(text) => Source::from_text(key, Some(path), None, text),
            Err(error) => {
                let bytes = error.into_bytes();
                let text = String::from_utf8_lossy(&bytes).into_owned();
                let mut source = Source::from_text(key, Some(path), None, text);
                source.invalid_utf8 = Some(bytes);
                source
            }
        }
    }

    pub fn parse(&self) -> &Parse {
        self.shared_parse()
    }

    /// The parse, shareable (the checker analyses this very parse instead of parsing again).
    pub fn shared_parse(&self) -> &Arc<Parse> {
        self.parse.get_or_init(|| {
            Arc::new(match &self.invalid_utf8 {
                Some(bytes) => lf_syntax::parse_bytes(bytes),
                None => lf_syntax::parse(&self.text),
            })
        })
    }

    /// The semantic model of this text: lf-check's once the file is analysed, else one built
    /// from the text alone (computed once).
    pub fn model(&self) -> &FileModel {
        if let Some(model) = self.analysed.get() {
            return model;
        }
        self.local.get_or_init(|| {
            let earlier = &self.earlier;
            FileModel::build(
                &self.parse().file,
                &self.text,
                earlier,
                earlier.links.clone(),
            )
        })
    }

    /// Takes lf-check's parse, model and diagnostics of this same text, so the text is parsed
    /// and resolved once for diagnostics and navigation alike.
    pub fn adopt_analysis(&self, text: &str, parse: Arc<Parse>, analysis: &lf_check::FileAnalysis) {
        if text == self.text && self.invalid_utf8.is_none() {
            let _ = self.parse.set(parse);
            if let Some(model) = &analysis.model {
                let _ = self.analysed.set(model.clone());
            }
            let _ = self.checked.set(analysis.diagnostics.clone());
        }
    }

    /// lf-check's diagnostics of this text if it has been analysed, else the syntax ones.
    pub fn diagnostics(&self) -> Vec<lf_syntax::Diagnostic> {
        match self.checked.get() {
            Some(diagnostics) => diagnostics.clone(),
            None => self.parse().diagnostics.clone(),
        }
    }

    /// How lf-check resolved the static link target `name` in this file, once analysed.
    pub fn link_target(&self, name: &str) -> Option<&LinkTarget> {
        self.model().link(name)
    }

    /// The file name without `.lf`, which the root must match (LF1001).
    pub fn stem(&self) -> Option<String> {
        let name = match &self.path {
            Some(path) => path.file_name()?.to_string_lossy().into_owned(),
            None => self.key.rsplit('/').next()?.to_string(),
        };
        Some(name.strip_suffix(".lf").unwrap_or(&name).to_string())
    }

    /// The name of the state machine this file defines (its root), if it parsed that far.
    pub fn machine_name(&self) -> Option<&str> {
        self.parse()
            .file
            .root
            .as_ref()
            .map(|root| root.name.text.as_str())
    }

    pub fn is_open(&self) -> bool {
        self.version.is_some()
    }
}
