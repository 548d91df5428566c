//! `lfc dap`: a Debug Adapter Protocol server that debugs Lingua Franka machines on lf-run's
//! deterministic virtual clock — breakpoints in `.lf` files and inside Lua scripts, the active
//! states as the stack, stepping forwards and backwards. See README.md for the design.
//!
//! ```text
//! stdin ─reader thread─▶ protocol::Request ─server─▶ Session (lf-run Runner + debug notes)
//!                                              ◀── responses, events (protocol::Writer) ─▶ stdout
//! ```

pub mod breakpoints;
pub mod eval;
pub mod launch;
pub mod lines;
pub mod protocol;
pub mod server;
pub mod session;
pub mod types;
pub mod view;

pub use launch::{LaunchArgs, Launched, Loader};
pub use server::serve;
pub use session::Session;
