//! A local Lingua Franka core: `lfc core serve`. It stores `.bundle` files on disk, atomically,
//! and keeps them consistent (version rule, links, dependencies). See README.md and
//! `docs/core-api.md`.

pub mod api;
mod auth;
mod server;
mod store;
mod time;
mod tls;
pub mod validate;

pub use auth::{constant_time_eq, Auth};
pub use server::{
    run, start, Background, CoreConfig, CoreError, Ready, TlsFiles, DEFAULT_LISTEN,
    DEFAULT_MAX_BUNDLE_SIZE, DEFAULT_MAX_MEMBERS,
};
pub use store::{Recovery, StoreError};
