//! The Lingua Franka language server. It owns documents, versions, position encodings and the
//! conversions to LSP types; parsing and checking come from lf-syntax and lf-check. See
//! README.md for the map of modules.

pub mod actions;
pub mod analysis;
pub mod completion;
pub mod convert;
pub mod diagram;
pub mod format;
pub mod hover;
pub mod index;
pub mod outline;
pub mod rename;
pub mod resolve;
pub mod semantic;
mod server;
pub mod source;
pub mod workspace;

pub use server::{DiagramParams, DiagramResult, Server};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot start the async runtime: {0}")]
    Runtime(#[from] std::io::Error),
}

/// Serves LSP on stdin/stdout until the client sends `exit` (or closes stdin).
pub fn serve_stdio() -> Result<(), Error> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async {
        let (service, socket) = tower_lsp_server::LspService::build(Server::new)
            .custom_method("lfc/stateMachineDiagram", Server::state_machine_diagram)
            .finish();
        tower_lsp_server::Server::new(tokio::io::stdin(), tokio::io::stdout(), socket)
            .serve(service)
            .await;
    });
    Ok(())
}
