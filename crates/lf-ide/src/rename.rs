//! Rename of states and ports across the workspace, with the checks that keep it safe: a valid
//! name, no clash with a sibling or another port, nothing defined outside the workspace.

use crate::resolve::{Resolver, Symbol};
use crate::source::Source;
use lf_check::model;
use lf_syntax::Span;
use std::sync::Arc;

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum RenameError {
    #[error(
        "nothing to rename here: only states, ports, type fields and Lua locals can be renamed"
    )]
    NotRenamable,
    #[error("`{0}` is defined outside the workspace and cannot be renamed here")]
    OutsideWorkspace(String),
    #[error("the root state is named like its file; rename the file `{0}.lf` instead")]
    Root(String),
    #[error("`{0}` is not a valid name: names start with a letter, then letters, digits or `_`")]
    InvalidName(String),
    #[error("`{0}` is a keyword and cannot name a state")]
    Keyword(String),
    #[error("`{parent}` already has a child `{name}`")]
    StateClash { parent: String, name: String },
    #[error("`{state}` already has a port `{name}`")]
    PortClash { state: String, name: String },
    #[error("`{owner}` already has a field `{name}`")]
    FieldClash { owner: String, name: String },
    #[error("`{0}` is a Lua keyword: scripts could not write `parameter.{0}`")]
    LuaKeyword(String),
}

/// Whether `name` is a keyword (`port`, `true`, `and` …) rather than an identifier, asked of the
/// lexer itself so that the two cannot disagree.
fn is_keyword(name: &str) -> bool {
    matches!(
        lf_syntax::lexer::lex(name).tokens.as_slice(),
        [token] if token.kind.is_word() && token.kind != lf_syntax::TokenKind::Ident
    )
}

/// The symbol under the cursor and the span of the name to edit there.
pub fn prepare(
    resolver: &Resolver,
    source: &Source,
    offset: u32,
) -> Result<(Symbol, Span), RenameError> {
    let occurrence = source.model().at(offset).ok_or(RenameError::NotRenamable)?;
    let symbol = resolver
        .symbol(source, occurrence)
        .ok_or(RenameError::NotRenamable)?;
    match &symbol {
        Symbol::External { machine, port } => Err(RenameError::OutsideWorkspace(
            port.clone().unwrap_or_else(|| machine.clone()),
        )),
        Symbol::Field { fields, .. } if fields.is_empty() => Err(RenameError::NotRenamable),
        Symbol::State { path, .. } if path.len() == 1 => Err(RenameError::Root(path[0].clone())),
        _ => Ok((symbol, occurrence.span)),
    }
}

pub type Edits = Vec<(Arc<Source>, Vec<Span>)>;

pub fn rename(
    resolver: &Resolver,
    source: &Source,
    offset: u32,
    new_name: &str,
) -> Result<Edits, RenameError> {
    let (symbol, _) = prepare(resolver, source, offset)?;
    if !lf_check::names::is_valid_name(new_name) {
        return Err(RenameError::InvalidName(new_name.to_string()));
    }
    match &symbol {
        Symbol::State { key, path } => {
            if is_keyword(new_name) {
                return Err(RenameError::Keyword(new_name.to_string()));
            }
            let owner = resolver.source(key).ok_or(RenameError::NotRenamable)?;
            let parent_path = &path[..path.len() - 1];
            let parent = model::state_at(&owner.parse().file, parent_path)
                .ok_or(RenameError::NotRenamable)?;
            if new_name != path[path.len() - 1]
                && parent.children().any(|c| c.name.text == new_name)
            {
                return Err(RenameError::StateClash {
                    parent: parent_path.join("."),
                    name: new_name.to_string(),
                });
            }
        }
        Symbol::Port { key, state, name } => {
            let owner = resolver.source(key).ok_or(RenameError::NotRenamable)?;
            let node =
                model::state_at(&owner.parse().file, state).ok_or(RenameError::NotRenamable)?;
            if new_name != name && node.ports().iter().any(|p| p.name.text == new_name) {
                return Err(RenameError::PortClash {
                    state: state.join("."),
                    name: new_name.to_string(),
                });
            }
        }
        Symbol::Field {
            key,
            state,
            decl,
            fields,
        } => {
            if is_keyword(new_name) || lf_check::lua::is_lua_keyword(new_name) {
                return Err(RenameError::LuaKeyword(new_name.to_string()));
            }
            let owner = resolver.source(key).ok_or(RenameError::NotRenamable)?;
            let node =
                model::state_at(&owner.parse().file, state).ok_or(RenameError::NotRenamable)?;
            let declared = node.type_decl(*decl).ok_or(RenameError::NotRenamable)?;
            let (last, init) = fields.split_last().ok_or(RenameError::NotRenamable)?;
            let siblings = match init.is_empty() {
                true => Some(&declared.ty),
                false => model::field_in(&declared.ty, init).map(|f| &f.ty),
            };
            let clash = siblings.is_some_and(|ty| struct_has(ty, new_name));
            if new_name != last && clash {
                let mut owner = vec![decl.keyword().to_string()];
                owner.extend(init.iter().cloned());
                return Err(RenameError::FieldClash {
                    owner: owner.join("."),
                    name: new_name.to_string(),
                });
            }
        }
        Symbol::Local { .. } => {
            if lf_check::lua::is_lua_keyword(new_name) {
                return Err(RenameError::Keyword(new_name.to_string()));
            }
        }
        _ => return Err(RenameError::NotRenamable),
    }
    Ok(resolver.references(&symbol))
}

/// Whether the struct `ty` leads to (through arrays) has a field `name`.
fn struct_has(ty: &lf_syntax::ast::Type, name: &str) -> bool {
    let mut ty = ty;
    while let lf_syntax::ast::TypeKind::Array { element, .. } = &ty.kind {
        ty = element;
    }
    match &ty.kind {
        lf_syntax::ast::TypeKind::Struct(fields) => fields.iter().any(|f| f.name.text == name),
        _ => false,
    }
}
