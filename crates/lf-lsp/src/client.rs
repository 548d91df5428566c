//! What the client declared at `initialize` that changes the answers: the position encoding,
//! whether completion may insert snippets, where Markdown may be sent (hovers, completion and
//! signature documentation), how signature parameters may be given, and whether code actions
//! may say which one is preferred, and whether a diagnostic's code may link to its page.

use lf_syntax::Encoding;
use tower_lsp_server::ls_types::{ClientCapabilities, MarkupKind};

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SignatureSupport {
    /// `markdown` in `documentationFormat`.
    pub markdown: bool,
    /// `parameterInformation.labelOffsetSupport`: parameters as offsets into the label.
    pub label_offsets: bool,
    /// `activeParameterSupport`: `activeParameter` on each signature.
    pub active_parameter: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ClientSupport {
    pub encoding: Encoding,
    /// `textDocument.completion.completionItem.snippetSupport`.
    pub snippets: bool,
    /// `markdown` in `textDocument.hover.contentFormat`.
    pub hover_markdown: bool,
    /// `markdown` in `textDocument.completion.completionItem.documentationFormat`.
    pub completion_markdown: bool,
    /// What `textDocument.signatureHelp.signatureInformation` declares.
    pub signature: SignatureSupport,
    /// `textDocument.codeAction.isPreferredSupport` (Neovim 0.7 does not declare it).
    pub preferred_actions: bool,
    /// `textDocument.publishDiagnostics.codeDescriptionSupport`: a diagnostic's code may link
    /// to its page of the book.
    pub code_links: bool,
}

impl Default for ClientSupport {
    /// What LSP assumes of a client that declares nothing.
    fn default() -> ClientSupport {
        ClientSupport {
            encoding: Encoding::Utf16,
            snippets: false,
            hover_markdown: false,
            completion_markdown: false,
            signature: SignatureSupport::default(),
            preferred_actions: false,
            code_links: false,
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
        let hover_markdown = markdown(
            text.and_then(|t| t.hover.as_ref())
                .and_then(|h| h.content_format.as_ref()),
        );
        let completion_markdown = markdown(
            text.and_then(|t| t.completion.as_ref())
                .and_then(|c| c.completion_item.as_ref())
                .and_then(|i| i.documentation_format.as_ref()),
        );
        let signature = text
            .and_then(|t| t.signature_help.as_ref())
            .and_then(|s| s.signature_information.as_ref())
            .map(|info| SignatureSupport {
                markdown: markdown(info.documentation_format.as_ref()),
                label_offsets: info
                    .parameter_information
                    .as_ref()
                    .and_then(|p| p.label_offset_support)
                    .unwrap_or(false),
                active_parameter: info.active_parameter_support.unwrap_or(false),
            })
            .unwrap_or_default();
        let preferred_actions = text
            .and_then(|t| t.code_action.as_ref())
            .and_then(|c| c.is_preferred_support)
            .unwrap_or(false);
        let code_links = text
            .and_then(|t| t.publish_diagnostics.as_ref())
            .and_then(|p| p.code_description_support)
            .unwrap_or(false);
        ClientSupport {
            encoding: crate::convert::negotiate(offered),
            code_links,
            snippets,
            hover_markdown,
            completion_markdown,
            signature,
            preferred_actions,
        }
    }
}

/// Whether a declared list of formats holds Markdown (absent: plain text only).
fn markdown(formats: Option<&Vec<MarkupKind>>) -> bool {
    formats.is_some_and(|formats| formats.contains(&MarkupKind::Markdown))
}
