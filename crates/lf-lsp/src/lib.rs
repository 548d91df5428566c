//! The Lingua Franka language server. It owns documents, versions, position encodings and the
//! conversions to LSP types; parsing and checking come from lf-syntax and lf-check. See
//! README.md for the map of modules.

pub mod analysis;
pub mod checker;
pub mod client;
pub mod convert;
pub mod format;
pub mod semantic;
mod server;
mod transport;
pub mod uri;
pub mod workspace;

pub use server::{DiagramParams, DiagramResult, Server};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("cannot start the async runtime: {0}")]
    Runtime(#[from] std::io::Error),
}

/// Serves LSP on stdin/stdout until the client sends `exit` (or closes stdin). Returns whether
/// the session ended cleanly: `shutdown` was received before `exit` (LSP: exit code 0, else 1).
pub fn serve_stdio() -> Result<bool, Error> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async {
        let (service, socket) = tower_lsp_server::LspService::build(Server::new)
            .custom_method("lfc/stateMachineDiagram", Server::state_machine_diagram)
            .finish();
        let (server_in, guard_in) = tokio::io::duplex(1 << 20);
        let (server_out, guard_out) = tokio::io::duplex(1 << 20);
        let (frames_tx, frames_rx) = tokio::sync::mpsc::channel(64);
        let (errors_tx, errors_rx) = tokio::sync::mpsc::channel(64);
        tokio::spawn(transport::guard_input(
            tokio::io::stdin(),
            guard_in,
            errors_tx,
        ));
        tokio::spawn(transport::frames_from_server(guard_out, frames_tx));
        let writer = tokio::spawn(transport::write_frames(
            tokio::io::stdout(),
            frames_rx,
            errors_rx,
        ));
        tower_lsp_server::Server::new(server_in, server_out, socket)
            .serve(service)
            .await;
        // The server's output end is closed now; let the last frames reach stdout.
        let _ = tokio::time::timeout(std::time::Duration::from_secs(2), writer).await;
    });
    // A pending read of stdin must not keep the process alive after `exit`.
    runtime.shutdown_background();
    Ok(server::shutdown_requested())
}
