//! One module per subcommand.

pub mod explain;
pub mod graph;
pub mod lsp;
pub mod parse;
