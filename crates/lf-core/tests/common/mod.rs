//! Helpers for the lf-core tests: in-process cores on free loopback ports, valid bundles (from
//! lf-test-support, shared with lfc's tests), and hostile archives built by hand with tar + flate2.
#![allow(dead_code)]

use lf_core::{Auth, Background, CoreConfig};
use lf_upload::{HttpCore, HttpCoreOptions, RetryPolicy};
use serde_json::json;
use std::path::Path;
use std::time::Duration;

pub fn start(data: &Path, auth: Auth) -> Background {
    start_with(data, auth, |_| {})
}

pub fn start_with(data: &Path, auth: Auth, tweak: impl FnOnce(&mut CoreConfig)) -> Background {
    let mut config = CoreConfig::new("127.0.0.1:0".parse().unwrap(), data.to_owned(), auth);
    config.log_requests = false;
    tweak(&mut config);
    Background::start(config).expect("core starts")
}

pub fn client(core: &Background, token: Option<&str>) -> HttpCore {
    let options = HttpCoreOptions {
        token: token.map(str::to_owned),
        timeout: Duration::from_secs(30),
        retry: RetryPolicy {
            attempts: 1,
            ..RetryPolicy::default()
        },
        ..HttpCoreOptions::default()
    };
    HttpCore::new(core.url(), options).expect("client")
}

pub use lf_test_support::bundle;

/// A `.bundle` whose inner tar is built by `inner` (raw entries, any header).
pub fn raw_bundle(inner: impl FnOnce(&mut tar::Builder<Vec<u8>>)) -> Vec<u8> {
    let mut builder = tar::Builder::new(Vec::new());
    inner(&mut builder);
    let inner_tar = builder.into_inner().unwrap();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    std::io::Write::write_all(&mut gz, &inner_tar).unwrap();
    outer(&gz.finish().unwrap())
}

/// Wrap `content` bytes into the outer tar.
pub fn outer(content: &[u8]) -> Vec<u8> {
    let mut builder = tar::Builder::new(Vec::new());
    let mut header = tar::Header::new_ustar();
    header.set_size(content.len() as u64);
    header.set_mode(0o664);
    header.set_cksum();
    builder
        .append_data(&mut header, "content", content)
        .unwrap();
    builder.into_inner().unwrap()
}

/// Append a regular file with a raw name (bypassing the tar crate's path checks).
pub fn file(builder: &mut tar::Builder<Vec<u8>>, name: &str, data: &[u8]) {
    let mut header = tar::Header::new_ustar();
    raw_name(&mut header, name);
    header.set_size(data.len() as u64);
    header.set_mode(0o664);
    header.set_entry_type(tar::EntryType::Regular);
    header.set_cksum();
    builder.append(&header, data).unwrap();
}

pub fn link(builder: &mut tar::Builder<Vec<u8>>, name: &str, target: &str, kind: tar::EntryType) {
    let mut header = tar::Header::new_ustar();
    raw_name(&mut header, name);
    header.set_size(0);
    header.set_mode(0o777);
    header.set_entry_type(kind);
    header.set_link_name(target).unwrap();
    header.set_cksum();
    builder.append(&header, std::io::empty()).unwrap();
}

fn raw_name(header: &mut tar::Header, name: &str) {
    let field = &mut header.as_old_mut().name;
    field.fill(0);
    field[..name.len()].copy_from_slice(name.as_bytes());
}

pub fn manifest(name: &str) -> Vec<u8> {
    serde_json::to_vec(&json!({"dependencies": [], "version": "1.0", "name": name})).unwrap()
}

/// Every file under `data` (relative paths), to prove a rejection wrote nothing.
pub fn files(data: &Path) -> Vec<String> {
    let mut found = Vec::new();
    let mut stack = vec![data.to_owned()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                found.push(path.strip_prefix(data).unwrap().display().to_string());
            }
        }
    }
    found.sort();
    found
}
