//! What the client declared at `initialize` that changes the answers: the position encoding,
//! whether completion may insert snippets, whether hovers may be Markdown and whether code
//! actions may say which one is preferred.

use lf_syntax::Encoding;
use tower_lsp_server::ls_types::{ClientCapabilities, MarkupKind};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClientSupport {
    pub encoding: Encoding,
    /// `textDocument.completion.completionItem.snippetSupport`.
    pub snippets: bool,
    /// `markdown` in `textDocument.hover.contentFormat`.
    pub hover_markdown: bool,
    /// `textDocument.codeAction.isPreferredSupport` (Neovim 0.7 does not declare it).
    pub preferred_actions: bool,
}

impl Default for ClientSupport {
    /// What LSP assumes of a client that declares nothing.
    fn default() -> ClientSupport {
        ClientSupport {
            encoding: Encoding::Utf16,
            snippets: false,
            hover_markdown: false,
            preferred_actions: false,
        }
    }
}

impl ClientSupport {
    pub fn new(capabilities: &ClientCapabilities) -> ClientSupport {
        let offered = capabilities
            .general
            .as_ref()
            .and_then(|g| g.position_encodings.as_deref());
        let text = capabilities.text_document.as_ref();
        let snippets = text
            .and_then(|t| t.completion.as_ref())
            .and_then(|c| c.completion_item.as_ref())
            .and_then(|i| i.snippet_support)
            .unwrap_or(false);
        let hover_markdown = text
            .and_then(|t| t.hover.as_ref())
            .and_then(|h| h.content_format.as_ref())
            .is_some_and(|formats| formats.contains(&MarkupKind::Markdown));
        let preferred_actions = text
            .and_then(|t| t.code_action.as_ref())
            .and_then(|c| c.is_preferred_support)
            .unwrap_or(false);
        ClientSupport {
            encoding: crate::convert::negotiate(offered),
            snippets,
            hover_markdown,
            preferred_actions,
        }
    }
}
