//! Conversions between lf-syntax data (byte spans, diagnostics) and LSP types. Every position goes
//! through `lf_syntax::LineIndex` in the encoding negotiated at `initialize`.

use lf_ide::source::Source;
use lf_syntax::{Diagnostic, Encoding, LineCol, LineIndex, Severity, Span};
use tower_lsp_server::ls_types::{
    self as lsp, DiagnosticRelatedInformation, DiagnosticSeverity, NumberOrString, Position,
    PositionEncodingKind, Range,
};

/// Picks UTF-8 when the client offers it, otherwise the LSP default UTF-16.
pub fn negotiate(offered: Option<&[PositionEncodingKind]>) -> Encoding {
    match offered {
        Some(kinds) if kinds.contains(&PositionEncodingKind::UTF8) => Encoding::Utf8,
        _ => Encoding::Utf16,
    }
}

pub fn encoding_kind(encoding: Encoding) -> PositionEncodingKind {
    match encoding {
        Encoding::Utf8 => PositionEncodingKind::UTF8,
        _ => PositionEncodingKind::UTF16,
    }
}

pub fn position(source: &Source, offset: u32, encoding: Encoding) -> Position {
    let LineCol { line, column } = source.line_index.line_col(&source.text, offset, encoding);
    Position::new(line, column)
}

pub fn range(source: &Source, span: Span, encoding: Encoding) -> Range {
    Range::new(
        position(source, span.start, encoding),
        position(source, span.end, encoding),
    )
}

pub fn offset(source: &Source, position: Position, encoding: Encoding) -> u32 {
    source.line_index.offset(
        &source.text,
        LineCol {
            line: position.line,
            column: position.character,
        },
        encoding,
    )
}

/// Applies one `didChange` content change to `text`: a range replacement (positions clamped to
/// the text, an inverted range read as its reverse) or, without a range, the whole new text.
/// `lines`, when given, must index `text` as it is (the document's own index, which saves
/// indexing a large buffer again for each keystroke).
pub fn apply_change(
    text: &mut String,
    lines: Option<&LineIndex>,
    range: Option<Range>,
    new_text: &str,
    encoding: Encoding,
) {
    let Some(range) = range else {
        new_text.clone_into(text);
        return;
    };
    let built;
    let index = match lines {
        Some(lines) => lines,
        None => {
            built = LineIndex::new(text);
            &built
        }
    };
    let offset = |p: Position| {
        let at = LineCol {
            line: p.line,
            column: p.character,
        };
        index.offset(text, at, encoding) as usize
    };
    let (start, end) = (offset(range.start), offset(range.end));
    text.replace_range(start.min(end)..start.max(end), new_text);
}

pub fn span(source: &Source, range: Range, encoding: Encoding) -> Span {
    let start = offset(source, range.start, encoding);
    let end = offset(source, range.end, encoding);
    Span::new(start.min(end), start.max(end))
}

pub fn severity(severity: Severity) -> DiagnosticSeverity {
    match severity {
        Severity::Error => DiagnosticSeverity::ERROR,
        Severity::Warning => DiagnosticSeverity::WARNING,
        Severity::Hint => DiagnosticSeverity::HINT,
    }
}

/// One lf diagnostic as an LSP diagnostic of `source`. `related` resolves a related file name
/// (as lf-check reports it) to the source it names, when that file is known.
pub fn diagnostic(
    source: &Source,
    diagnostic: &Diagnostic,
    encoding: Encoding,
    related: &dyn Fn(&str) -> Option<std::sync::Arc<Source>>,
) -> lsp::Diagnostic {
    let mut message = diagnostic.message.clone();
    if let Some(help) = &diagnostic.help {
        message.push_str("\nhelp: ");
        message.push_str(help);
    }
    let related_information: Vec<DiagnosticRelatedInformation> = diagnostic
        .related
        .iter()
        .filter_map(|item| {
            let target = match &item.file {
                None => None,
                Some(file) => Some(related(file)?),
            };
            let target = target.as_deref().unwrap_or(source);
            Some(DiagnosticRelatedInformation {
                location: lsp::Location::new(
                    crate::uri::of(target),
                    range(target, item.span, encoding),
                ),
                message: item.label.clone(),
            })
        })
        .collect();
    lsp::Diagnostic {
        range: range(source, diagnostic.span, encoding),
        severity: Some(severity(diagnostic.severity)),
        code: Some(NumberOrString::String(diagnostic.code.as_str().to_string())),
        code_description: book_page(diagnostic.code),
        source: Some("lfc".to_string()),
        message,
        related_information: (!related_information.is_empty()).then_some(related_information),
        tags: None,
        data: None,
    }
}

/// The book's page of a code, for the editor's link on the code.
fn book_page(code: lf_syntax::Code) -> Option<lsp::CodeDescription> {
    let href = code.book_url().parse().ok()?;
    Some(lsp::CodeDescription { href })
}

/// `diagnostics` as a client takes them: without code links unless it declared
/// `codeDescriptionSupport` (LSP 3.16; Neovim does not).
pub fn code_links(mut diagnostics: Vec<lsp::Diagnostic>, supported: bool) -> Vec<lsp::Diagnostic> {
    if !supported {
        for diagnostic in &mut diagnostics {
            diagnostic.code_description = None;
        }
    }
    diagnostics
}

/// A completion in LSP terms. Snippets are sent only to clients that declared
/// `snippetSupport`; others get the snippet's plain text. `detail` is plain text in LSP (a
/// built-in's Markdown loses its marks); the documentation is Markdown only for clients that
/// read it there (`markdown`).
pub fn completion(
    item: lf_ide::completion::CompletionItem,
    snippets: bool,
    markdown: bool,
) -> lsp::CompletionItem {
    use lf_ide::completion::CompletionKind as K;
    let kind = match item.kind {
        K::Keyword => lsp::CompletionItemKind::KEYWORD,
        K::Value => lsp::CompletionItemKind::VALUE,
        K::Property => lsp::CompletionItemKind::PROPERTY,
        K::Function => lsp::CompletionItemKind::FUNCTION,
        K::Type => lsp::CompletionItemKind::TYPE_PARAMETER,
        K::State => lsp::CompletionItemKind::CLASS,
        K::Machine => lsp::CompletionItemKind::MODULE,
        K::Method => lsp::CompletionItemKind::METHOD,
        K::Field => lsp::CompletionItemKind::FIELD,
    };
    let (insert_text, insert_text_format) = match (item.snippet(), &item.insert) {
        (Some(snippet), _) if snippets => (
            Some(snippet.to_string()),
            Some(lsp::InsertTextFormat::SNIPPET),
        ),
        (_, Some(_)) => (item.plain_insert(), None),
        (_, None) => (None, None),
    };
    lsp::CompletionItem {
        label: item.label,
        kind: Some(kind),
        detail: item.detail.map(|detail| lf_ide::markup::plain(&detail)),
        documentation: item
            .documentation
            .map(|doc| lsp::Documentation::MarkupContent(markup(doc, markdown))),
        insert_text,
        insert_text_format,
        ..lsp::CompletionItem::default()
    }
}

/// Signature help in LSP terms, as the client declared it can read it: documentation as
/// Markdown or plain text, parameters as UTF-16 offsets into the label or as their text,
/// the active parameter on the signature or only on the whole answer.
pub fn signature_help(
    help: lf_ide::signature::SignatureHelp,
    support: crate::client::SignatureSupport,
) -> lsp::SignatureHelp {
    let utf16 = |byte: usize| {
        help.label
            .get(..byte)
            .map_or(0, |before| before.encode_utf16().count() as u32)
    };
    let parameters = help
        .parameters
        .iter()
        .map(|range| lsp::ParameterInformation {
            label: match support.label_offsets {
                true => lsp::ParameterLabel::LabelOffsets([utf16(range.start), utf16(range.end)]),
                false => lsp::ParameterLabel::Simple(
                    help.label.get(range.clone()).unwrap_or("").to_string(),
                ),
            },
            documentation: None,
        })
        .collect();
    let active = help.active_parameter;
    lsp::SignatureHelp {
        signatures: vec![lsp::SignatureInformation {
            label: help.label.clone(),
            documentation: Some(lsp::Documentation::MarkupContent(markup(
                help.documentation,
                support.markdown,
            ))),
            parameters: Some(parameters),
            active_parameter: support.active_parameter.then_some(active),
        }],
        active_signature: Some(0),
        active_parameter: Some(active),
    }
}

/// A hover's Markdown as the client reads it: Markdown if it declared so, else plain text.
pub fn markup(markdown: String, markdown_ok: bool) -> lsp::MarkupContent {
    if markdown_ok {
        lsp::MarkupContent {
            kind: lsp::MarkupKind::Markdown,
            value: markdown,
        }
    } else {
        lsp::MarkupContent {
            kind: lsp::MarkupKind::PlainText,
            value: lf_ide::markup::plain(&markdown),
        }
    }
}

fn symbol_kind(kind: lf_ide::outline::SymbolKind) -> lsp::SymbolKind {
    use lf_ide::outline::SymbolKind as K;
    match kind {
        K::Machine => lsp::SymbolKind::MODULE,
        K::State => lsp::SymbolKind::CLASS,
        K::Link => lsp::SymbolKind::INTERFACE,
        K::Barrier => lsp::SymbolKind::EVENT,
        K::Port => lsp::SymbolKind::PROPERTY,
        K::TypeDecl => lsp::SymbolKind::STRUCT,
        K::Field => lsp::SymbolKind::FIELD,
    }
}

#[allow(deprecated)] // `deprecated` is a required field of the LSP struct
pub fn document_symbol(
    source: &Source,
    symbol: lf_ide::outline::DocumentSymbol,
    encoding: Encoding,
) -> lsp::DocumentSymbol {
    let children: Vec<lsp::DocumentSymbol> = symbol
        .children
        .into_iter()
        .map(|child| document_symbol(source, child, encoding))
        .collect();
    lsp::DocumentSymbol {
        name: symbol.name,
        detail: symbol.detail,
        kind: symbol_kind(symbol.kind),
        tags: None,
        deprecated: None,
        range: range(source, symbol.span, encoding),
        selection_range: range(source, symbol.selection, encoding),
        children: (!children.is_empty()).then_some(children),
    }
}

pub fn workspace_symbol(
    symbol: lf_ide::outline::WorkspaceSymbol,
    encoding: Encoding,
) -> lsp::WorkspaceSymbol {
    lsp::WorkspaceSymbol {
        name: symbol.name,
        kind: symbol_kind(symbol.kind),
        tags: None,
        container_name: symbol.container,
        location: lsp::OneOf::Left(lsp::Location::new(
            crate::uri::of(&symbol.file),
            range(&symbol.file, symbol.span, encoding),
        )),
        data: None,
    }
}

pub fn folding_range(fold: lf_ide::outline::Fold) -> lsp::FoldingRange {
    lsp::FoldingRange {
        start_line: fold.start_line,
        start_character: None,
        end_line: fold.end_line,
        end_character: None,
        kind: fold.kind.map(|kind| match kind {
            lf_ide::outline::FoldKind::Region => lsp::FoldingRangeKind::Region,
            lf_ide::outline::FoldKind::Comment => lsp::FoldingRangeKind::Comment,
        }),
        collapsed_text: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn range(start: (u32, u32), end: (u32, u32)) -> Option<Range> {
        Some(Range::new(
            Position::new(start.0, start.1),
            Position::new(end.0, end.1),
        ))
    }

    #[test]
    fn a_change_reads_positions_with_the_given_index_or_its_own() {
        let text = "a {\n  ü port p true\n}\n";
        for encoding in [Encoding::Utf8, Encoding::Utf16, Encoding::Scalar] {
            let index = LineIndex::new(text);
            let (mut given, mut own) = (text.to_string(), text.to_string());
            let at = range((1, 4), (1, 8));
            apply_change(&mut given, Some(&index), at, "exit", encoding);
            apply_change(&mut own, None, at, "exit", encoding);
            assert_eq!(given, own, "{encoding:?}");
        }
        let mut text = text.to_string();
        apply_change(
            &mut text,
            None,
            range((1, 4), (1, 8)),
            "exit",
            Encoding::Utf16,
        );
        assert_eq!(text, "a {\n  ü exit p true\n}\n");
        // A second change reads the text the first one left (the caller passes no index).
        apply_change(
            &mut text,
            None,
            range((0, 0), (0, 0)),
            "--> ",
            Encoding::Utf16,
        );
        apply_change(
            &mut text,
            None,
            range((2, 1), (2, 1)),
            " // end",
            Encoding::Utf16,
        );
        assert_eq!(text, "--> a {\n  ü exit p true\n} // end\n");
    }
}
