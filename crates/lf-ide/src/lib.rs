//! Editor features over lf-check's analysis, independent of any protocol: hover, definition,
//! references, highlights, rename, completion, symbols, folding, highlighting classes, quick
//! fixes and diagrams, in plain Rust types (byte spans, Markdown strings). The language server
//! (lf-lsp) converts them to LSP; the CLI (`lfc graph`) prints diagrams. See README.md for the
//! map of modules.

pub mod actions;
pub mod completion;
pub mod diagram;
pub mod highlight;
pub mod hover;
pub mod markup;
pub mod navigation;
pub mod outline;
pub mod rename;
pub mod resolve;
pub mod script;
pub mod services;
pub mod signature;
pub mod snapshot;
pub mod source;
pub mod uri;

pub use snapshot::{LibraryMachine, Snapshot};
pub use source::Source;
