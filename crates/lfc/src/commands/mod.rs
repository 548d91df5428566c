//! One module per subcommand.

pub mod bundle;
pub mod bundles;
pub mod check;
pub mod compile;
pub mod core;
pub mod dap;
pub mod decompile;
pub mod demo;
pub mod explain;
pub mod explore;
pub mod fmt;
pub mod graph;
pub mod lsp;
pub mod parse;
pub mod push;
pub mod reference;
pub mod run;
pub mod test;
