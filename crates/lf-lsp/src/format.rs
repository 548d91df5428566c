//! textDocument/formatting through the formatter of lf-syntax.

use crate::source::Source;
use lf_syntax::Encoding;
use tower_lsp_server::jsonrpc::{Error, Result};
use tower_lsp_server::ls_types::TextEdit;

pub fn edits(source: &Source, encoding: Encoding) -> Result<Option<Vec<TextEdit>>> {
    let _ = (source, encoding);
    Err(Error::method_not_found())
}
