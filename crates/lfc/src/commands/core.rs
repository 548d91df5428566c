//! `lfc core serve`: a local core on this machine (lf-core), loopback by default.

use crate::Outcome;
use anyhow::{bail, Context};
use lf_core::{Auth, CoreConfig, TlsFiles};
use std::io::Write;
use std::net::SocketAddr;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: CoreCommand,
}

#[derive(clap::Subcommand)]
enum CoreCommand {
    /// Run a local core that stores bundles and keeps them consistent.
    Serve(ServeArgs),
}

#[derive(clap::Args)]
struct ServeArgs {
    /// Address to listen on. Port 0 picks a free port (the address is printed).
    #[arg(long, default_value = lf_core::DEFAULT_LISTEN, value_name = "ADDR")]
    listen: SocketAddr,
    /// Folder of the store [default: $XDG_DATA_HOME/lfc/core, else ~/.local/share/lfc/core].
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Bearer token every client must send (prefer LFC_TOKEN: arguments show in `ps`).
    #[arg(long, env = "LFC_TOKEN", hide_env_values = true, value_name = "TOKEN")]
    token: Option<String>,
    /// Accept requests without a token (loopback addresses only).
    #[arg(long)]
    no_auth: bool,
    /// Largest accepted .bundle, in bytes.
    #[arg(long, default_value_t = lf_core::DEFAULT_MAX_BUNDLE_SIZE, value_name = "BYTES")]
    max_bundle_size: u64,
    /// Most members a bundle may hold.
    #[arg(long, default_value_t = lf_core::DEFAULT_MAX_MEMBERS, value_name = "N")]
    max_members: usize,
    /// Serve HTTPS with this PEM certificate chain (needs --tls-key).
    #[arg(long, requires = "tls_key", value_name = "FILE")]
    tls_cert: Option<PathBuf>,
    /// The PEM private key for --tls-cert.
    #[arg(long, requires = "tls_cert", value_name = "FILE")]
    tls_key: Option<PathBuf>,
    /// Do not log one line per request.
    #[arg(long, short)]
    quiet: bool,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    match args.command {
        CoreCommand::Serve(args) => serve(args),
    }
}

fn default_data_dir() -> anyhow::Result<PathBuf> {
    let data_home = std::env::var_os("XDG_DATA_HOME")
        .filter(|value| !value.is_empty())
        .map(PathBuf::from)
        .or_else(|| {
            std::env::var_os("HOME").map(|home| PathBuf::from(home).join(".local").join("share"))
        });
    match data_home {
        Some(folder) => Ok(folder.join("lfc").join("core")),
        None => bail!("no --data folder given and neither XDG_DATA_HOME nor HOME is set"),
    }
}

fn serve(args: ServeArgs) -> anyhow::Result<Outcome> {
    let auth = match (args.no_auth, args.token) {
        // --no-auth wins over a token from the environment.
        (true, _) => Auth::Disabled,
        (false, Some(token)) => Auth::Token(token),
        (false, None) => bail!(
            "the core needs a token: give --token TOKEN (or set LFC_TOKEN), or --no-auth for a \
             loopback-only core without one"
        ),
    };
    let data = match args.data {
        Some(data) => data,
        None => default_data_dir()?,
    };
    let mut config = CoreConfig::new(args.listen, data.clone(), auth.clone());
    config.max_bundle_size = args.max_bundle_size;
    config.max_members = args.max_members;
    config.log_requests = !args.quiet;
    if let (Some(cert), Some(key)) = (args.tls_cert, args.tls_key) {
        config.tls = Some(TlsFiles { cert, key });
    }
    lf_core::run(config, |ready| {
        let mut stderr = std::io::stderr().lock();
        let recovery = &ready.recovery;
        if recovery.removed_temporary + recovery.removed_orphans > 0 {
            let _ = writeln!(
                stderr,
                "lfc core: recovered from an interrupted write: removed {} temporary and {} \
                 unreferenced file(s)",
                recovery.removed_temporary, recovery.removed_orphans
            );
        }
        for name in &recovery.dropped_entries {
            let _ = writeln!(
                stderr,
                "lfc core: warning: the file of `{name}` is missing; it is no longer listed"
            );
        }
        let auth = if auth.enabled() {
            "token required"
        } else {
            "no authentication"
        };
        let _ = writeln!(
            stderr,
            "lfc core: listening on {} (data {}, {auth})",
            ready.url,
            data.display()
        );
        let _ = stderr.flush();
    })
    .context("lfc core serve")?;
    Ok(Outcome::Clean)
}
