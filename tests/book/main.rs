//! The book (`docs/book/`) tested like code: every page is read, and
//! - every `lf` block is checked by `lfc check` (clean, or exactly the codes its info string
//!   names: `lf,codes=LF1006`), every `toml,world` / `toml,test` block by lf-run's readers;
//! - every `console` block is a transcript: its `$ lfc …` lines run against a fresh copy of the
//!   tutorial's files (`docs/book/tutorial/`) and their output is compared with what it shows;
//! - every internal link and `#anchor` resolves, every page is in `SUMMARY.md`;
//! - the generated reference pages (CLI, diagnostics) are what `lfc reference` writes, every
//!   code has its heading and every subcommand and flag is in the CLI reference;
//! - `mdbook build` produces the HTML, which headless Chromium renders without script errors.

mod blocks;
mod generated;
mod html;
mod links;
mod pages;
mod transcripts;
