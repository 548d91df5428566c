//! `lfc push PATH…`: install bundles (files, or folders checked and built first) on a core, or
//! with `--via ride` on a robot through Franka's `ride` CLI. Also home of the connection flags
//! shared with `lfc bundles` and of their resolution: flag > environment (LFC_CORE, LFC_TOKEN) >
//! config file (`lfc.toml` in the current folder or above, then
//! `$XDG_CONFIG_HOME/lfc/config.toml`) > the local core `http://127.0.0.1:7878` (or `ride` on
//! PATH).

use crate::args::{Color, LibPath};
use crate::Outcome;
use anyhow::{bail, Context};
use lf_check::config::{ConfigFile, PushSection};
use lf_upload::{CoreClient, HttpCore, HttpCoreOptions, RideCli, TerminalProgress};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// How to reach the core.
#[derive(clap::Args, Clone)]
pub struct CoreArgs {
    /// The core's URL [default: http://127.0.0.1:7878].
    #[arg(long, env = "LFC_CORE", value_name = "URL")]
    pub core: Option<String>,
    /// Bearer token for the core (prefer LFC_TOKEN: arguments show in `ps`).
    #[arg(long, env = "LFC_TOKEN", hide_env_values = true, value_name = "TOKEN")]
    pub token: Option<String>,
    /// Trust this PEM certificate (e.g. a robot's self-signed one) instead of the system roots.
    #[arg(long, value_name = "FILE")]
    pub ca_cert: Option<PathBuf>,
    /// Do not verify the core's TLS certificate (dangerous; prints a warning).
    #[arg(long)]
    pub insecure: bool,
    /// Seconds a whole request may take.
    #[arg(long, default_value_t = 300, value_name = "SECONDS")]
    pub timeout: u64,
    /// `core`: an lfc core over HTTP; `ride`: the robot through Franka's `ride` CLI.
    #[arg(long, value_enum, default_value = "core")]
    pub via: Via,
    /// The `ride` program for `--via ride` [default: `[push] ride` in lfc.toml, else `ride` on
    /// PATH].
    #[arg(long, value_name = "PATH")]
    pub ride: Option<PathBuf>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug, clap::ValueEnum)]
pub enum Via {
    Core,
    Ride,
}

/// Where bundles go: an lfc core, or `ride`.
pub enum Transport {
    Core(HttpCore),
    Ride(RideCli),
}

impl Transport {
    pub fn client(&self) -> &dyn CoreClient {
        match self {
            Transport::Core(core) => core,
            Transport::Ride(ride) => ride,
        }
    }
}

impl CoreArgs {
    /// The transport `--via` asks for.
    pub fn transport(&self) -> anyhow::Result<Transport> {
        match self.via {
            Via::Core => Ok(Transport::Core(self.connect()?)),
            Via::Ride => {
                let section = config_section()?;
                let program = self
                    .ride
                    .clone()
                    .or(section.ride)
                    .unwrap_or_else(|| PathBuf::from("ride"));
                Ok(Transport::Ride(RideCli::new(program)))
            }
        }
    }

    /// Resolve flags, environment and config file into a client.
    pub fn connect(&self) -> anyhow::Result<HttpCore> {
        let section = config_section()?;
        let url = self
            .core
            .clone()
            .or(section.core)
            .unwrap_or_else(|| lf_upload::DEFAULT_CORE.to_owned());
        let insecure = self.insecure || section.insecure.unwrap_or(false);
        if insecure {
            eprintln!(
                "lfc: WARNING: --insecure: the core's TLS certificate is NOT verified. Anyone on \
                 the network path can pose as the core and read the token and the bundle. Use \
                 --ca-cert FILE instead."
            );
        }
        let options = HttpCoreOptions {
            token: self.token.clone().or(section.token),
            ca_cert: self.ca_cert.clone().or(section.ca_cert),
            insecure,
            timeout: Duration::from_secs(self.timeout.max(1)),
            ..HttpCoreOptions::default()
        };
        Ok(HttpCore::new(&url, options)?)
    }
}

/// The `[push]` table of the config file found from the current folder (empty without one),
/// read by lf-check's one `lfc.toml` reader.
fn config_section() -> anyhow::Result<PushSection> {
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    let invalid = |path: &Path, error| anyhow::anyhow!("{}: {error}", path.display());
    match ConfigFile::discover(&cwd) {
        Ok(Some(file)) => file.push().map_err(|error| invalid(&file.path, error)),
        Ok(None) => Ok(PushSection::default()),
        Err((path, error)) => Err(invalid(&path, error)),
    }
}

#[derive(clap::Args)]
pub struct Args {
    /// `.bundle` files and/or bundle folders, pushed in the order given. Folders are checked
    /// together (so links between them resolve) and built first; nothing is pushed when one has
    /// errors.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
    #[command(flatten)]
    lib_path: LibPath,
    #[command(flatten)]
    color: Color,
    #[command(flatten)]
    core: CoreArgs,
}

pub fn run(args: Args) -> anyhow::Result<Outcome> {
    let color = args.color.for_stderr();
    // Everything is read, checked and built before the first request.
    let Some(bundles) = bundles(&args.paths, &args.lib_path, color)? else {
        eprintln!("lfc: nothing pushed: a bundle has errors");
        return Ok(Outcome::Errors);
    };
    let transport = args.core.transport()?;
    let core = transport.client();
    for (name, bytes) in &bundles {
        let progress = TerminalProgress::new(&format!("pushing {name}"));
        let receipt = core
            .push(name, bytes, &progress)
            .with_context(|| format!("pushing `{name}` to {}", core.describe()))?;
        let bundle = &receipt.bundle;
        if matches!(transport, Transport::Ride(_)) {
            eprintln!("installed {name} on {}", core.describe());
            continue;
        }
        match &receipt.replaced {
            Some(previous) => eprintln!(
                "pushed {} {} to {} (replaced {previous})",
                bundle.name,
                bundle.version,
                core.describe()
            ),
            None => eprintln!(
                "pushed {} {} to {}",
                bundle.name,
                bundle.version,
                core.describe()
            ),
        }
    }
    Ok(Outcome::Clean)
}

/// A bundle name and its `.bundle` bytes.
type NamedBundle = (String, Vec<u8>);

/// The name and `.bundle` bytes of every path, in order; `None` when a folder has errors
/// (its diagnostics are printed).
pub(crate) fn bundles(
    paths: &[PathBuf],
    lib_path: &[PathBuf],
    color: bool,
) -> anyhow::Result<Option<Vec<NamedBundle>>> {
    let folders: Vec<PathBuf> = paths.iter().filter(|path| path.is_dir()).cloned().collect();
    // The same build as `lfc bundle`; warnings do not block a push.
    let mut built = if folders.is_empty() {
        Vec::new()
    } else {
        match super::bundle::build(&folders, lib_path, false, color)? {
            Some(built) => built,
            None => return Ok(None),
        }
    }
    .into_iter();
    let mut bundles = Vec::new();
    for path in paths {
        if path.is_dir() {
            // `build` returns one bundle per folder, in the order given.
            let packed = built
                .next()
                .with_context(|| format!("internal: `{}` was not built", path.display()))?;
            bundles.push((packed.name, packed.bytes));
        } else {
            bundles.push(bundle_file(path)?);
        }
    }
    Ok(Some(bundles))
}

/// Bounds for reading a `.bundle` on the client: generous, since the core applies its own limits
/// and answers 413 with them.
pub(crate) fn client_limits() -> lf_model::bundle::Limits {
    lf_model::bundle::Limits {
        max_member_size: 4 << 30,
        max_members: 1_000_000,
        max_unpacked_size: 16 << 30,
    }
}

/// A `.bundle` file's name (from its manifest) and bytes, checked with lf-model's reader.
fn bundle_file(path: &Path) -> anyhow::Result<NamedBundle> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let contents = lf_model::bundle::read(&bytes, &client_limits())
        .with_context(|| format!("{} is not a valid .bundle", path.display()))?;
    let Some(name) = contents.name() else {
        bail!(
            "{}: manifest.json has no `name`; build the bundle with `lfc bundle`",
            path.display()
        );
    };
    Ok((name.to_owned(), bytes))
}
