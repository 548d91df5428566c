//! The `LanguageServer` implementation: document lifecycle, snapshots, and one handler per
//! request. Handlers take a snapshot under a short lock and run the work on a blocking thread.

use crate::analysis::{self, Change};
use crate::checker::Checker;
use crate::client::ClientSupport;
use crate::convert;
use crate::uri::uri_path;
use crate::workspace::{self, Workspace};
use lf_ide::resolve::Resolver;
use lf_ide::snapshot::Snapshot;
use lf_ide::source::Source;
use lf_syntax::{Encoding, Span};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};
use tower_lsp_server::jsonrpc::{Error, Result};
use tower_lsp_server::ls_types::*;
use tower_lsp_server::{Client, LanguageServer};

pub struct Server {
    client: Client,
    workspace: Arc<Mutex<Workspace>>,
    /// lf-check's analysis; locked only on blocking threads.
    checker: Arc<Mutex<Checker>>,
    epochs: Arc<Mutex<Epochs>>,
    /// What the client declared at `initialize`.
    client_support: OnceLock<ClientSupport>,
    /// The last semantic-tokens result per document, for deltas.
    semantic: Arc<crate::semantic::Cache>,
}

/// Orders the results of analyses that run concurrently: each analysis takes an epoch when it
/// is scheduled, and a file's diagnostics are published only if no later-scheduled analysis has
/// published for that file already (a slow start-up scan must not overwrite what a later
/// close or edit published).
#[derive(Default)]
struct Epochs {
    next: u64,
    published: HashMap<String, u64>,
}

impl Epochs {
    fn start(&mut self) -> u64 {
        self.next += 1;
        self.next
    }

    /// Whether results of `epoch` for `uri` may be published; records them as the newest.
    fn claim(&mut self, uri: &Uri, epoch: u64) -> bool {
        let newest = self.published.entry(uri.as_str().to_string()).or_insert(0);
        if *newest > epoch {
            return false;
        }
        *newest = epoch;
        true
    }
}

#[derive(Debug, Deserialize, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct DiagramParams {
    pub text_document: TextDocumentIdentifier,
    #[serde(default)]
    pub state: Option<String>,
    /// `"mermaid"` (default) or `"dot"`.
    #[serde(default)]
    pub format: Option<String>,
    /// What a coverage run reached, drawn over the diagram (the editor's last coverage run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<DiagramCoverage>,
}

/// A coverage overlay as the editor sends it: activations by dotted state path, and
/// `[state path, port, times taken]` triples.
#[derive(Debug, Default, Deserialize, Serialize)]
pub struct DiagramCoverage {
    #[serde(default)]
    pub states: std::collections::HashMap<String, u64>,
    #[serde(default)]
    pub ports: Vec<(String, String, u64)>,
}

impl DiagramCoverage {
    fn overlay(&self) -> lf_ide::diagram::Coverage {
        lf_ide::diagram::Coverage {
            states: self.states.clone(),
            ports: (self.ports.iter())
                .map(|(state, port, count)| ((state.clone(), port.clone()), *count))
                .collect(),
        }
    }
}

#[derive(Debug, Deserialize, Serialize)]
pub struct DiagramResult {
    pub mermaid: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dot: Option<String>,
}

static SHUTDOWN: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether the client sent `shutdown` (before `exit`).
pub fn shutdown_requested() -> bool {
    SHUTDOWN.load(std::sync::atomic::Ordering::SeqCst)
}

fn lock<T>(mutex: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    // Updates under these locks are single inserts or whole-value replacements, so a lock
    // poisoned by a panic elsewhere still holds consistent data.
    mutex
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Buffers larger than this publish syntax diagnostics before the (slower) workspace analysis;
/// the full set (syntax included) follows and replaces them.
const LARGE_FILE: usize = 128 * 1024;

/// How long an edited file must stay unchanged after its diagnostics before the rest of its
/// model is built in the background (about one keystroke apart when typing fast).
const WARM_AFTER: std::time::Duration = std::time::Duration::from_millis(50);

/// What a diagnostics run reacts to.
enum Trigger {
    Buffer(Uri),
    Closed(PathBuf),
    Disk(PathBuf),
}

fn unknown_document(uri: &Uri) -> Error {
    Error::invalid_params(format!("unknown document `{}`", uri.as_str()))
}

impl Server {
    pub fn new(client: Client) -> Server {
        Server {
            client,
            workspace: Arc::new(Mutex::new(Workspace::default())),
            checker: Arc::new(Mutex::new(Checker::new(Vec::new(), Vec::new()))),
            epochs: Arc::new(Mutex::new(Epochs::default())),
            client_support: OnceLock::new(),
            semantic: Arc::new(crate::semantic::Cache::default()),
        }
    }

    fn support(&self) -> ClientSupport {
        self.client_support.get().copied().unwrap_or_default()
    }

    fn encoding(&self) -> Encoding {
        self.support().encoding
    }

    /// Rescans the workspace folders if disk may have changed, off the runtime.
    async fn refresh(workspace: &Arc<Mutex<Workspace>>) {
        let input = {
            let guard = lock(workspace);
            if !guard.dirty {
                return;
            }
            guard.scan_input()
        };
        if let Ok(output) = tokio::task::spawn_blocking(move || workspace::scan(input)).await {
            lock(workspace).apply_scan(output);
        }
    }

    async fn snapshot(&self) -> Snapshot {
        Self::refresh(&self.workspace).await;
        lock(&self.workspace).snapshot()
    }

    /// Runs `work` on a blocking thread with a snapshot and the document `uri`.
    async fn with_document<T, F>(&self, uri: &Uri, work: F) -> Result<T>
    where
        T: Send + 'static,
        F: FnOnce(&Snapshot, &Arc<Source>, Encoding) -> T + Send + 'static,
    {
        let snapshot = self.snapshot().await;
        let Some(source) = snapshot.get(uri.as_str()).cloned() else {
            return Err(unknown_document(uri));
        };
        let encoding = self.encoding();
        tokio::task::spawn_blocking(move || {
            let answer = work(&snapshot, &source, encoding);
            // Possibly the last references to an edited file's earlier text: freed after the
            // answer, not before it.
            lf_check::parallel::drop_later((snapshot, source));
            answer
        })
        .await
        .map_err(|error| {
            let mut e = Error::internal_error();
            e.message = format!("analysis failed: {error}").into();
            e
        })
    }

    /// Like [`Server::with_document`], for requests at a position: `work` gets a resolver over
    /// the snapshot, the document and the byte offset of `position`.
    async fn at_position<T, F>(&self, uri: &Uri, position: Position, work: F) -> Result<T>
    where
        T: Send + 'static,
        F: FnOnce(&Resolver, &Arc<Source>, u32, Encoding) -> T + Send + 'static,
    {
        self.with_document(uri, move |snapshot, source, encoding| {
            let offset = convert::offset(source, position, encoding);
            work(&Resolver::new(snapshot), source, offset, encoding)
        })
        .await
    }

    /// Publishes diagnostics for the trigger's file and the files it affects, each with the
    /// version it was computed for; results for a superseded version are dropped.
    fn schedule_diagnostics(&self, trigger: Trigger) {
        let workspace = self.workspace.clone();
        let checker = self.checker.clone();
        let epochs = self.epochs.clone();
        let epoch = lock(&self.epochs).start();
        let client = self.client.clone();
        let encoding = self.encoding();
        let code_links = self.support().code_links;
        tokio::spawn(async move {
            Self::refresh(&workspace).await;
            let snapshot = lock(&workspace).snapshot();
            let state = workspace.clone();
            // A large buffer gets its syntax diagnostics at once; the workspace analysis follows.
            if let Trigger::Buffer(uri) = &trigger {
                if let Some(source) = snapshot
                    .get(uri.as_str())
                    .filter(|s| s.text.len() > LARGE_FILE)
                    .cloned()
                {
                    let early = tokio::task::spawn_blocking(move || {
                        analysis::syntax_only(&source, encoding)
                    })
                    .await;
                    if let Ok(item) = early {
                        if lock(&workspace).is_current(&item.uri, item.version)
                            && lock(&epochs).claim(&item.uri, epoch)
                        {
                            client
                                .publish_diagnostics(
                                    item.uri,
                                    convert::code_links(item.diagnostics, code_links),
                                    item.version,
                                )
                                .await;
                        }
                    }
                }
            }
            // Weak: while the warm-up below waits, a newer text must be able to free this one.
            let edited = match &trigger {
                Trigger::Buffer(uri) => snapshot.get(uri.as_str()).map(Arc::downgrade),
                _ => None,
            };
            let Ok(published) = tokio::task::spawn_blocking(move || {
                let mut checker = lock(&checker);
                let published = match &trigger {
                    Trigger::Buffer(uri) => {
                        let Some(source) = snapshot.get(uri.as_str()) else {
                            return Vec::new();
                        };
                        // A newer edit is already queued behind this one: let it do the work.
                        if !lock(&state).is_current(uri, source.version) {
                            return Vec::new();
                        }
                        analysis::changed(&mut checker, &snapshot, Change::Buffer(source), encoding)
                    }
                    Trigger::Closed(path) => {
                        analysis::changed(&mut checker, &snapshot, Change::Closed(path), encoding)
                    }
                    Trigger::Disk(path) => {
                        analysis::changed(&mut checker, &snapshot, Change::Disk(path), encoding)
                    }
                };
                lock(&state).library = Arc::new(checker.library());
                // The snapshot may hold the last reference to an earlier text: its parse and
                // model are freed off the path of this publication.
                lf_check::parallel::drop_later(snapshot);
                published
            })
            .await
            else {
                return;
            };
            for item in published {
                let current = lock(&workspace).is_current(&item.uri, item.version);
                if current && lock(&epochs).claim(&item.uri, epoch) {
                    client
                        .publish_diagnostics(
                            item.uri,
                            convert::code_links(item.diagnostics, code_links),
                            item.version,
                        )
                        .await;
                }
            }
            // The analysis defers the occurrences, which requests (highlighting, hover) read:
            // build the edited file's once its diagnostics are out and typing pauses, not in
            // its next request. While edits come in a burst, building them for a text that is
            // already stale would only slow the next edit's analysis down.
            if edited.is_some() {
                tokio::time::sleep(WARM_AFTER).await;
            }
            let Some(source) = edited.as_ref().and_then(std::sync::Weak::upgrade) else {
                return;
            };
            if !lock(&workspace).is_current(&crate::uri::of(&source), source.version) {
                // A newer text replaced it: freeing a large file's parse and model here would
                // hold up the runtime's one thread.
                lf_check::parallel::drop_later(source);
                return;
            }
            let _ = tokio::task::spawn_blocking(move || source.model().occurrences().len()).await;
        });
    }

    fn mark_dirty(&self) {
        lock(&self.workspace).dirty = true;
    }
}

fn text_edits(source: &Source, edits: &[(Span, String)], encoding: Encoding) -> Vec<TextEdit> {
    edits
        .iter()
        .map(|(span, text)| TextEdit::new(convert::range(source, *span, encoding), text.clone()))
        .collect()
}

impl LanguageServer for Server {
    async fn initialize(&self, params: InitializeParams) -> Result<InitializeResult> {
        let support = ClientSupport::new(&params.capabilities);
        let encoding = support.encoding;
        let _ = self.client_support.set(support);
        let mut roots = Vec::new();
        if let Some(folders) = &params.workspace_folders {
            roots.extend(folders.iter().filter_map(|f| uri_path(&f.uri)));
        }
        #[allow(deprecated)]
        if roots.is_empty() {
            if let Some(path) = params.root_uri.as_ref().and_then(uri_path) {
                roots.push(path);
            }
        }
        let lib_path: Vec<PathBuf> = params
            .initialization_options
            .as_ref()
            .and_then(|o| o.get("libPath"))
            .and_then(|v| v.as_array())
            .map(|list| {
                list.iter()
                    .filter_map(|v| v.as_str())
                    .map(PathBuf::from)
                    .collect()
            })
            .unwrap_or_default();
        let options = lf_check::Options::from_env(lib_path);
        *lock(&self.checker) = Checker::new(roots.clone(), options.lib_path);
        {
            let mut workspace = lock(&self.workspace);
            workspace.roots = roots;
            workspace.dirty = true;
        }
        Ok(InitializeResult {
            server_info: Some(ServerInfo {
                name: "lfc".to_string(),
                version: Some(env!("CARGO_PKG_VERSION").to_string()),
            }),
            capabilities: ServerCapabilities {
                position_encoding: Some(convert::encoding_kind(encoding)),
                text_document_sync: Some(TextDocumentSyncCapability::Options(
                    TextDocumentSyncOptions {
                        open_close: Some(true),
                        change: Some(TextDocumentSyncKind::INCREMENTAL),
                        save: Some(TextDocumentSyncSaveOptions::Supported(true)),
                        ..TextDocumentSyncOptions::default()
                    },
                )),
                hover_provider: Some(HoverProviderCapability::Simple(true)),
                completion_provider: Some(CompletionOptions {
                    trigger_characters: Some(
                        ["\"", ".", ">", "-", " ", "{", ";", ":"]
                            .iter()
                            .map(|s| s.to_string())
                            .collect(),
                    ),
                    ..CompletionOptions::default()
                }),
                signature_help_provider: Some(SignatureHelpOptions {
                    trigger_characters: Some(vec!["(".to_string(), ",".to_string()]),
                    retrigger_characters: Some(vec![",".to_string()]),
                    work_done_progress_options: WorkDoneProgressOptions::default(),
                }),
                definition_provider: Some(OneOf::Left(true)),
                references_provider: Some(OneOf::Left(true)),
                document_highlight_provider: Some(OneOf::Left(true)),
                document_symbol_provider: Some(OneOf::Left(true)),
                workspace_symbol_provider: Some(OneOf::Left(true)),
                code_action_provider: Some(CodeActionProviderCapability::Options(
                    CodeActionOptions {
                        code_action_kinds: Some(vec![CodeActionKind::QUICKFIX]),
                        ..CodeActionOptions::default()
                    },
                )),
                document_formatting_provider: Some(OneOf::Left(true)),
                rename_provider: Some(OneOf::Right(RenameOptions {
                    prepare_provider: Some(true),
                    work_done_progress_options: WorkDoneProgressOptions::default(),
                })),
                folding_range_provider: Some(FoldingRangeProviderCapability::Simple(true)),
                semantic_tokens_provider: Some(
                    SemanticTokensServerCapabilities::SemanticTokensOptions(
                        SemanticTokensOptions {
                            legend: crate::semantic::legend(),
                            full: Some(SemanticTokensFullOptions::Delta { delta: Some(true) }),
                            range: Some(true),
                            ..SemanticTokensOptions::default()
                        },
                    ),
                ),
                ..ServerCapabilities::default()
            },
            ..InitializeResult::default()
        })
    }

    async fn initialized(&self, _: InitializedParams) {
        // Publish the workspace files' diagnostics (files with errors such as invalid UTF-8
        // included) once, in the background.
        let workspace = self.workspace.clone();
        let checker = self.checker.clone();
        let epochs = self.epochs.clone();
        let epoch = lock(&self.epochs).start();
        let client = self.client.clone();
        let encoding = self.encoding();
        let code_links = self.support().code_links;
        tokio::spawn(async move {
            Self::refresh(&workspace).await;
            let snapshot = lock(&workspace).snapshot();
            let state = workspace.clone();
            let Ok(published) = tokio::task::spawn_blocking(move || {
                let mut checker = lock(&checker);
                let published = analysis::initial(&mut checker, &snapshot, encoding);
                lock(&state).library = Arc::new(checker.library());
                published
            })
            .await
            else {
                return;
            };
            for item in published {
                if lock(&workspace).document(&item.uri).is_none()
                    && lock(&epochs).claim(&item.uri, epoch)
                {
                    client
                        .publish_diagnostics(
                            item.uri,
                            convert::code_links(item.diagnostics, code_links),
                            None,
                        )
                        .await;
                }
            }
        });
    }

    async fn shutdown(&self) -> Result<()> {
        SHUTDOWN.store(true, std::sync::atomic::Ordering::SeqCst);
        Ok(())
    }

    async fn did_open(&self, params: DidOpenTextDocumentParams) {
        let document = params.text_document;
        lock(&self.workspace).open(document.uri.clone(), document.version, document.text);
        self.schedule_diagnostics(Trigger::Buffer(document.uri));
    }

    async fn did_change(&self, params: DidChangeTextDocumentParams) {
        // Applied before any `.await`, so later requests see this text.
        let uri = params.text_document.uri;
        let too_large = {
            let mut workspace = lock(&self.workspace);
            let (mut text, mut lines) = match workspace.document(&uri) {
                Some(source) => (source.text.clone(), Some(source.line_index.clone())),
                None => (String::new(), None),
            };
            for change in params.content_changes {
                let (range, encoding) = (change.range, self.encoding());
                convert::apply_change(&mut text, lines.as_deref(), range, &change.text, encoding);
                // The document's index fits the text before the first change only.
                lines = None;
            }
            // Each message is at most 256 MiB, but edits can grow a buffer past what a span
            // addresses (4 GiB); such a buffer is left at its last text rather than lexed.
            let too_large = text.len() as u64 > lf_syntax::MAX_FILE_LEN;
            if !too_large {
                workspace.open(uri.clone(), params.text_document.version, text);
            }
            too_large
        };
        if too_large {
            let message = format!(
                "lfc: {} is over 4 GiB; its edits are not analysed",
                uri.as_str()
            );
            self.client
                .show_message(tower_lsp_server::ls_types::MessageType::ERROR, message)
                .await;
            return;
        }
        self.schedule_diagnostics(Trigger::Buffer(uri));
    }

    async fn did_save(&self, params: DidSaveTextDocumentParams) {
        let uri = params.text_document.uri;
        if let Some(text) = params.text {
            let mut workspace = lock(&self.workspace);
            let version = workspace
                .document(&uri)
                .and_then(|s| s.version)
                .unwrap_or(0);
            workspace.open(uri.clone(), version, text);
        }
        self.mark_dirty();
        self.schedule_diagnostics(Trigger::Buffer(uri));
    }

    async fn did_close(&self, params: DidCloseTextDocumentParams) {
        let uri = params.text_document.uri;
        lock(&self.workspace).close(&uri);
        match uri_path(&uri) {
            // The checker reads disk again: diagnostics of the file on disk, or none if it is
            // gone.
            Some(path) => self.schedule_diagnostics(Trigger::Closed(path)),
            None => self.client.publish_diagnostics(uri, Vec::new(), None).await,
        }
    }

    async fn did_change_watched_files(&self, params: DidChangeWatchedFilesParams) {
        self.mark_dirty();
        for change in params.changes {
            if let Some(path) = uri_path(&change.uri) {
                self.schedule_diagnostics(Trigger::Disk(path));
            }
        }
    }

    async fn hover(&self, params: HoverParams) -> Result<Option<Hover>> {
        let at = params.text_document_position_params;
        let markdown_ok = self.support().hover_markdown;
        self.at_position(
            &at.text_document.uri,
            at.position,
            move |resolver, source, offset, encoding| {
                lf_ide::hover::hover(resolver, source, offset).map(|hover| Hover {
                    contents: HoverContents::Markup(convert::markup(hover.markdown, markdown_ok)),
                    range: Some(convert::range(source, hover.span, encoding)),
                })
            },
        )
        .await
    }

    async fn goto_definition(
        &self,
        params: GotoDefinitionParams,
    ) -> Result<Option<GotoDefinitionResponse>> {
        let at = params.text_document_position_params;
        self.at_position(
            &at.text_document.uri,
            at.position,
            |resolver, source, offset, encoding| {
                let (target, span) = lf_ide::navigation::definition(resolver, source, offset)?;
                Some(GotoDefinitionResponse::Scalar(Location::new(
                    crate::uri::of(&target),
                    convert::range(&target, span, encoding),
                )))
            },
        )
        .await
    }

    async fn references(&self, params: ReferenceParams) -> Result<Option<Vec<Location>>> {
        let at = params.text_document_position;
        let include_declaration = params.context.include_declaration;
        self.at_position(
            &at.text_document.uri,
            at.position,
            move |resolver, source, offset, encoding| {
                let uses =
                    lf_ide::navigation::references(resolver, source, offset, include_declaration)?;
                Some(
                    uses.into_iter()
                        .map(|u| {
                            Location::new(
                                crate::uri::of(&u.file),
                                convert::range(&u.file, u.span, encoding),
                            )
                        })
                        .collect(),
                )
            },
        )
        .await
    }

    async fn document_highlight(
        &self,
        params: DocumentHighlightParams,
    ) -> Result<Option<Vec<DocumentHighlight>>> {
        let at = params.text_document_position_params;
        self.at_position(
            &at.text_document.uri,
            at.position,
            |resolver, source, offset, encoding| {
                let here = lf_ide::navigation::highlights(resolver, source, offset)?;
                Some(
                    here.into_iter()
                        .map(|u| DocumentHighlight {
                            range: convert::range(&u.file, u.span, encoding),
                            kind: Some(match u.declaration {
                                true => DocumentHighlightKind::WRITE,
                                false => DocumentHighlightKind::READ,
                            }),
                        })
                        .collect(),
                )
            },
        )
        .await
    }

    async fn prepare_rename(
        &self,
        params: TextDocumentPositionParams,
    ) -> Result<Option<PrepareRenameResponse>> {
        let uri = params.text_document.uri;
        self.at_position(
            &uri,
            params.position,
            |resolver, source, offset, encoding| match lf_ide::rename::prepare(
                resolver, source, offset,
            ) {
                Ok((symbol, span)) => Ok(Some(PrepareRenameResponse::RangeWithPlaceholder {
                    range: convert::range(source, span, encoding),
                    placeholder: symbol.name().to_string(),
                })),
                Err(error) => Err(Error::invalid_params(error.to_string())),
            },
        )
        .await?
    }

    async fn rename(&self, params: RenameParams) -> Result<Option<WorkspaceEdit>> {
        let at = params.text_document_position;
        let new_name = params.new_name;
        self.at_position(
            &at.text_document.uri,
            at.position,
            move |resolver, source, offset, encoding| {
                let edits = lf_ide::rename::rename(resolver, source, offset, &new_name)
                    .map_err(|error| Error::invalid_params(error.to_string()))?;
                let mut changes: HashMap<Uri, Vec<TextEdit>> = HashMap::new();
                for (file, spans) in edits {
                    let list: Vec<(Span, String)> =
                        spans.into_iter().map(|s| (s, new_name.clone())).collect();
                    changes.insert(crate::uri::of(&file), text_edits(&file, &list, encoding));
                }
                Ok(Some(WorkspaceEdit::new(changes)))
            },
        )
        .await?
    }

    async fn completion(&self, params: CompletionParams) -> Result<Option<CompletionResponse>> {
        let at = params.text_document_position;
        let support = self.support();
        self.at_position(
            &at.text_document.uri,
            at.position,
            move |resolver, source, offset, _| {
                let items = lf_ide::completion::complete(resolver.snapshot, source, offset);
                let items = items.into_iter().map(|item| {
                    convert::completion(item, support.snippets, support.completion_markdown)
                });
                Some(CompletionResponse::Array(items.collect()))
            },
        )
        .await
    }

    async fn signature_help(&self, params: SignatureHelpParams) -> Result<Option<SignatureHelp>> {
        let at = params.text_document_position_params;
        let support = self.support().signature;
        self.at_position(
            &at.text_document.uri,
            at.position,
            move |resolver, source, offset, _| {
                lf_ide::signature::signature_help(resolver.snapshot, source, offset)
                    .map(|help| convert::signature_help(help, support))
            },
        )
        .await
    }

    async fn document_symbol(
        &self,
        params: DocumentSymbolParams,
    ) -> Result<Option<DocumentSymbolResponse>> {
        self.with_document(&params.text_document.uri, |_, source, encoding| {
            let symbols = lf_ide::outline::document_symbols(source).into_iter();
            Some(DocumentSymbolResponse::Nested(
                symbols
                    .map(|symbol| convert::document_symbol(source, symbol, encoding))
                    .collect(),
            ))
        })
        .await
    }

    async fn symbol(
        &self,
        params: WorkspaceSymbolParams,
    ) -> Result<Option<WorkspaceSymbolResponse>> {
        let snapshot = self.snapshot().await;
        let encoding = self.encoding();
        let query = params.query;
        tokio::task::spawn_blocking(move || {
            let symbols = lf_ide::outline::workspace_symbols(&snapshot, &query).into_iter();
            Some(WorkspaceSymbolResponse::Nested(
                symbols
                    .map(|symbol| convert::workspace_symbol(symbol, encoding))
                    .collect(),
            ))
        })
        .await
        .map_err(|_| Error::internal_error())
    }

    async fn folding_range(&self, params: FoldingRangeParams) -> Result<Option<Vec<FoldingRange>>> {
        self.with_document(&params.text_document.uri, |_, source, _| {
            let folds = lf_ide::outline::folding_ranges(source).into_iter();
            Some(folds.map(convert::folding_range).collect())
        })
        .await
    }

    async fn semantic_tokens_full(
        &self,
        params: SemanticTokensParams,
    ) -> Result<Option<SemanticTokensResult>> {
        let cache = self.semantic.clone();
        self.with_document(&params.text_document.uri, move |_, source, encoding| {
            let data = crate::semantic::tokens(source, encoding);
            let result_id = cache.store(source.key.as_str(), data.clone());
            Some(SemanticTokensResult::Tokens(SemanticTokens {
                result_id: Some(result_id),
                data,
            }))
        })
        .await
    }

    async fn semantic_tokens_full_delta(
        &self,
        params: SemanticTokensDeltaParams,
    ) -> Result<Option<SemanticTokensFullDeltaResult>> {
        let cache = self.semantic.clone();
        let previous_id = params.previous_result_id;
        self.with_document(&params.text_document.uri, move |_, source, encoding| {
            let uri = source.key.as_str();
            let data = crate::semantic::tokens(source, encoding);
            let previous = cache.previous(uri, &previous_id);
            let edits = previous.map(|old| crate::semantic::delta(&old, &data));
            let result_id = Some(cache.store(uri, data.clone()));
            // An unknown (or superseded) previous id gets the full tokens.
            Some(match edits {
                Some(edits) => SemanticTokensFullDeltaResult::TokensDelta(SemanticTokensDelta {
                    result_id,
                    edits,
                }),
                None => SemanticTokensFullDeltaResult::Tokens(SemanticTokens { result_id, data }),
            })
        })
        .await
    }

    async fn semantic_tokens_range(
        &self,
        params: SemanticTokensRangeParams,
    ) -> Result<Option<SemanticTokensRangeResult>> {
        let range = params.range;
        self.with_document(&params.text_document.uri, move |_, source, encoding| {
            let data = crate::semantic::tokens(source, encoding);
            Some(SemanticTokensRangeResult::Tokens(SemanticTokens {
                result_id: None,
                data: crate::semantic::in_range(&data, range),
            }))
        })
        .await
    }

    async fn formatting(&self, params: DocumentFormattingParams) -> Result<Option<Vec<TextEdit>>> {
        self.with_document(&params.text_document.uri, |_, source, encoding| {
            crate::format::edits(source, encoding)
        })
        .await?
    }

    async fn code_action(&self, params: CodeActionParams) -> Result<Option<CodeActionResponse>> {
        let uri = params.text_document.uri.clone();
        let preferred_support = self.support().preferred_actions;
        self.with_document(&uri, move |_, source, encoding| {
            let range = convert::span(source, params.range, encoding);
            let fixes = lf_ide::actions::fixes(source, range);
            let actions: Vec<CodeActionOrCommand> = fixes
                .into_iter()
                .map(|fix| {
                    let diagnostics: Vec<Diagnostic> = params
                        .context
                        .diagnostics
                        .iter()
                        .filter(|d| {
                            fix.code.is_some_and(|code| {
                                d.code == Some(NumberOrString::String(code.as_str().to_string()))
                            })
                        })
                        .cloned()
                        .collect();
                    let mut changes = HashMap::new();
                    changes.insert(
                        crate::uri::of(source),
                        text_edits(source, &fix.edits, encoding),
                    );
                    CodeActionOrCommand::CodeAction(CodeAction {
                        title: fix.title,
                        kind: Some(CodeActionKind::QUICKFIX),
                        diagnostics: (!diagnostics.is_empty()).then_some(diagnostics),
                        edit: Some(WorkspaceEdit::new(changes)),
                        is_preferred: preferred_support.then_some(fix.preferred),
                        ..CodeAction::default()
                    })
                })
                .collect();
            Some(actions)
        })
        .await
    }
}

impl Server {
    /// `lfc/stateMachineDiagram`: Mermaid (and on request DOT) text of a document's machine;
    /// links show their machine's ports as the file's model resolved them (workspace or library);
    /// with `coverage`, what a coverage run reached is drawn over it.
    pub async fn state_machine_diagram(&self, params: DiagramParams) -> Result<DiagramResult> {
        let uri = params.text_document.uri.clone();
        self.with_document(&uri, move |_, source, _| {
            let file = &source.parse().file;
            let state = params.state.as_deref();
            let links = lf_ide::diagram::ModelLinks(source.model());
            let coverage = params.coverage.as_ref().map(DiagramCoverage::overlay);
            let render = |format| {
                lf_ide::diagram::render_covered(file, state, format, &links, coverage.as_ref())
                    .map_err(|e| Error::invalid_params(e.to_string()))
            };
            let mermaid = render(lf_ide::diagram::Format::Mermaid)?;
            let dot = match params.format.as_deref() {
                Some("dot") => Some(render(lf_ide::diagram::Format::Dot)?),
                _ => None,
            };
            Ok(DiagramResult { mermaid, dot })
        })
        .await?
    }
}
