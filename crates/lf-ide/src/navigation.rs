//! Go to definition, find references and document highlights at a byte offset.

use crate::resolve::Resolver;
use crate::source::Source;
use lf_syntax::Span;
use std::sync::Arc;

/// One use of a symbol: where, and whether it is the declaration.
#[derive(Clone)]
pub struct Use {
    pub file: Arc<Source>,
    pub span: Span,
    pub declaration: bool,
}

/// Where the name at `offset` is declared: a state, port or field declaration, or the
/// `resultType` field that `child("x").result.f` reads from a dynamic link's interface.
pub fn definition(
    resolver: &Resolver,
    source: &Arc<Source>,
    offset: u32,
) -> Option<(Arc<Source>, Span)> {
    match resolver.symbol_at(source, offset) {
        Some(symbol) => resolver.declaration(&symbol),
        None => {
            // An operation or event of a service: its RaceCom descriptor file.
            let occurrence = source.model().at(offset);
            if let Some(found) =
                occurrence.and_then(|o| crate::services::definition(resolver.snapshot, source, o))
            {
                return Some(found);
            }
            Some((
                source.clone(),
                resolver.interface_result_field(source, offset)?,
            ))
        }
    }
}

/// Every use of the symbol at `offset` in the workspace (the declaration when asked).
pub fn references(
    resolver: &Resolver,
    source: &Source,
    offset: u32,
    include_declaration: bool,
) -> Option<Vec<Use>> {
    let symbol = resolver.symbol_at(source, offset)?;
    let uses = resolver.uses(&symbol).into_iter();
    Some(
        uses.filter(|(_, _, declaration)| include_declaration || !declaration)
            .map(|(file, span, declaration)| Use {
                file,
                span,
                declaration,
            })
            .collect(),
    )
}

/// The uses of the symbol at `offset` in this file, its declaration included.
pub fn highlights(resolver: &Resolver, source: &Source, offset: u32) -> Option<Vec<Use>> {
    let all = references(resolver, source, offset, true)?;
    Some(
        all.into_iter()
            .filter(|u| u.file.key == source.key)
            .collect(),
    )
}
