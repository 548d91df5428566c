//! The chumsky grammar of spec §3. Rules are built once per parse around a [`Cx`] (the source and
//! the byte span of every token) and boxed at rule boundaries.
//!
//! Conventions that keep messages precise:
//! - Look-aheads are `custom` parsers that peek before consuming, so a failed look-ahead never
//!   records an error further right than the rule it guards.
//! - Tokens that merely *may* follow (operators, `->`, `where`) are matched silently so that a
//!   finished expression does not pollute the next rule's "expected …" list.
//! - After a committing token (an operator, `->`, `:`, `(`) the rest recovers in place: the error
//!   is emitted and an error node stands in, so one mistake costs one diagnostic.
//! - Elements that fail are skipped up to the next element start or `}` (spec §3.1 table).

use super::{
    error::{Label, PError},
    Cx,
};
use crate::{ast::*, lexer, Code, Diagnostic, Span, TokenKind as K};
use chumsky::{input::InputRef, prelude::*};

type In<'s> = &'s [K];
type Ex = extra::Err<PError>;
type B<'s, O> = Boxed<'s, 's, In<'s>, O, Ex>;
/// What a start rule (file, expression, type) gives the parser's driver.
pub(crate) type Start<'s, T> = B<'s, Option<T>>;
type Inp<'s, 'p> = InputRef<'s, 'p, In<'s>, Ex>;

mod elements;
mod expressions;
mod file;
mod fragment;
mod names;
mod support;
mod types;

use elements::*;
use expressions::*;
pub(crate) use file::file;
pub(crate) use fragment::{expression_fragment, type_fragment};
use names::*;
use support::*;
use types::*;
