//! textDocument/formatting through the formatter of lf-syntax (the one `lfc fmt` uses): one
//! edit replacing the whole document, none when it is already formatted. A file with syntax
//! errors is refused with an error answer, as `lfc fmt` refuses it.

use crate::convert;
use lf_ide::source::Source;
use lf_syntax::{Encoding, Span};
use tower_lsp_server::jsonrpc::{Error, Result};
use tower_lsp_server::ls_types::TextEdit;

pub fn edits(source: &Source, encoding: Encoding) -> Result<Option<Vec<TextEdit>>> {
    match lf_syntax::format::format(&source.text) {
        Ok(formatted) if formatted == source.text => Ok(Some(Vec::new())),
        Ok(formatted) => {
            let whole = Span::new(0, source.text.len() as u32);
            Ok(Some(vec![TextEdit::new(
                convert::range(source, whole, encoding),
                formatted,
            )]))
        }
        Err(error) => Err(Error::invalid_params(error.to_string())),
    }
}
