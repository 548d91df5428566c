//! Editor features computed from the Lingua Franka AST, independent of any protocol: the
//! language server (lf-lsp) and the CLI (`lfc graph`) both call them. See README.md for the map
//! of modules.

pub mod diagram;
