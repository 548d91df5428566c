//! `lfc`: argument parsing and dispatch. Each subcommand lives in `commands/`; the work itself is
//! done by the library crates, and diagnostics are rendered by `render`.
//!
//! A library so that the end-to-end suites (`tests/` at the repository's top) can build the same
//! program as a binary of their own package: Cargo hands a test `CARGO_BIN_EXE_*` only for binaries
//! of the test's own package. `src/main.rs` is the `lfc` users install.

mod args;
mod commands;
mod coverage;
mod render;
mod source;

use clap::{CommandFactory, Parser, Subcommand};
use std::process::ExitCode;

// See Cargo.toml: the allocator is a measured hot spot of the language server and the checker.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "lfc",
    // Usage lines say `lfc` whatever the file is called (the test suites' copy, a renamed binary).
    bin_name = "lfc",
    version,
    about = "The Lingua Franka toolchain",
    propagate_version = true
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Parse files and report syntax diagnostics (or print the AST or tokens).
    Parse(commands::parse::Args),
    /// Check files, bundles and workspaces: names, links, types, Desk rules, Lua syntax.
    Check(commands::check::Args),
    /// Explain a diagnostic code, like `rustc --explain`.
    Explain(commands::explain::Args),
    /// Format files in the canonical style (`--check` to only list, `--diff` to show changes).
    Fmt(commands::fmt::Args),
    /// Compile one `.lf` file to the JSON the core installs.
    Compile(commands::compile::Args),
    /// Compile bundle folders and pack `<bundle>.bundle` files.
    Bundle(commands::bundle::Args),
    /// Turn a compiled `.json` or a `.bundle` back into `.lf` sources.
    Decompile(commands::decompile::Args),
    /// Check, build and push a workspace's bundles to a throwaway local core (default `examples`).
    Demo(commands::demo::Args),
    /// Run the language server on stdin/stdout.
    Lsp(commands::lsp::Args),
    /// Print a state-machine diagram (Mermaid, DOT, or a self-contained HTML page).
    Graph(commands::graph::Args),
    /// Install a bundle (a .bundle file or a bundle folder) on a core.
    Push(commands::push::Args),
    /// List, pull or remove the bundles installed on a core.
    Bundles(commands::bundles::Args),
    /// Run a local core (`lfc core serve`).
    Core(commands::core::Args),
    /// Run a state machine offline on a virtual clock, against a world file.
    Run(commands::run::Args),
    /// Run the tests in bundles' `tests/` folders (offline, on a virtual clock).
    Test(commands::test::Args),
    /// Search every world a world allows (failing operations, early and late replies, stubs'
    /// ports) for hangs, run-time errors and error ports without a cause.
    Explore(commands::explore::Args),
    /// Run the Debug Adapter Protocol server on stdin/stdout (debug machines on the virtual clock).
    Dap(commands::dap::Args),
    /// Write the book's generated reference pages (CLI, diagnostics) under a folder.
    #[command(hide = true)]
    Reference(commands::reference::Args),
}

/// The clap command tree, for generated documentation.
fn command() -> clap::Command {
    Cli::command()
}

/// What a command reports back: success, diagnostics with errors, or a usage / I/O failure.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Outcome {
    Clean,
    Errors,
    /// Another exit code (`lfc run`: 3 when `--max-time` passes).
    Code(u8),
}

/// The whole program: parse the arguments, run the subcommand, turn its outcome into the exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Parse(args) => commands::parse::run(args),
        Command::Check(args) => commands::check::run(args),
        Command::Explain(args) => commands::explain::run(args),
        Command::Fmt(args) => commands::fmt::run(args),
        Command::Compile(args) => commands::compile::run(args),
        Command::Bundle(args) => commands::bundle::run(args),
        Command::Decompile(args) => commands::decompile::run(args),
        Command::Demo(args) => commands::demo::run(args),
        Command::Lsp(args) => commands::lsp::run(args),
        Command::Graph(args) => commands::graph::run(args),
        Command::Push(args) => commands::push::run(args),
        Command::Bundles(args) => commands::bundles::run(args),
        Command::Core(args) => commands::core::run(args),
        Command::Run(args) => commands::run::run(args),
        Command::Test(args) => commands::test::run(args),
        Command::Explore(args) => commands::explore::run(args),
        Command::Dap(args) => commands::dap::run(args),
        Command::Reference(args) => commands::reference::run(args),
    };
    match result {
        Ok(Outcome::Clean) => ExitCode::SUCCESS,
        Ok(Outcome::Errors) => ExitCode::from(1),
        Ok(Outcome::Code(code)) => ExitCode::from(code),
        Err(error) => {
            eprintln!("lfc: error: {error:#}");
            ExitCode::from(2)
        }
    }
}
