//! The `.bundle` container of spec §6.3: an outer tar holding one member `content`, the gzip of
//! an inner tar with `manifest.json`, `statemachines/<Root>.json` and `resources/**`.
//!
//! [`write`] produces exactly the specified bytes (fixed headers, zlib level 6, no timestamps).
//! [`read`] accepts any valid tar and gzip but rejects hostile or broken archives: corrupt gzip,
//! truncated tar, absolute or `..` paths, links and special files, over-size members and too
//! many members, each with its own [`BundleError`] variant. It never touches the file system.

use flate2::read::GzDecoder;
use flate2::write::DeflateEncoder;
use flate2::{Compression, Crc};
use std::cell::Cell;
use std::io::{self, Read, Write};
use std::rc::Rc;
use tar::{EntryType, Header};

/// Bounds applied while reading a `.bundle`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// The largest member (the outer `content` as well as every inner file), in bytes.
    pub max_member_size: u64,
    /// The most members in the inner tar (directories included).
    pub max_members: usize,
    /// The largest unpacked inner tar, in bytes (guards against gzip bombs).
    pub max_unpacked_size: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_member_size: 32 * 1024 * 1024,
            max_members: 10_000,
            max_unpacked_size: 256 * 1024 * 1024,
        }
    }
}

/// The members of a bundle, without the container.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct BundleContents {
    /// The compiled `manifest.json` (§6.2); written compactly in its key order.
    pub manifest: serde_json::Value,
    /// `(root name, JSON bytes)` for every `statemachines/<root>.json`.
    pub state_machines: Vec<(String, Vec<u8>)>,
    /// `(path under resources/, bytes)`.
    pub resources: Vec<(String, Vec<u8>)>,
}

impl BundleContents {
    /// The manifest's `name`, if it has a string one.
    pub fn name(&self) -> Option<&str> {
        self.manifest
            .get("name")
            .and_then(serde_json::Value::as_str)
    }

    pub fn state_machine(&self, root: &str) -> Option<&[u8]> {
        self.state_machines
            .iter()
            .find(|(name, _)| name == root)
            .map(|(_, bytes)| bytes.as_slice())
    }
}

#[derive(Debug, thiserror::Error, Clone, PartialEq, Eq)]
pub enum BundleError {
    #[error("`content` is not valid gzip data: {0}")]
    Gzip(String),
    #[error("the {0} tar archive is truncated")]
    TruncatedTar(&'static str),
    #[error("the {which} tar archive is malformed: {detail}")]
    Tar { which: &'static str, detail: String },
    #[error("member `{0}` has an absolute path")]
    AbsolutePath(String),
    #[error("member `{0}` points outside the bundle (`..`)")]
    ParentPath(String),
    #[error("member name `{0}` is not a usable relative path")]
    BadPath(String),
    #[error("member `{path}` is a {kind}; only regular files are allowed")]
    Link { path: String, kind: &'static str },
    #[error("member `{path}` is a {kind}; only regular files are allowed")]
    SpecialFile { path: String, kind: &'static str },
    #[error("member `{path}` is {size} bytes, over the limit of {limit} bytes")]
    MemberTooLarge { path: String, size: u64, limit: u64 },
    #[error("the archive has more than {0} members")]
    TooManyMembers(usize),
    #[error("the unpacked archive is larger than {0} bytes")]
    TooLarge(u64),
    #[error("the .bundle has no `content` member")]
    MissingContent,
    #[error("the bundle has no manifest.json")]
    MissingManifest,
    #[error("manifest.json is not usable: {0}")]
    InvalidManifest(String),
    #[error("unexpected member `{0}`: a bundle holds manifest.json, statemachines/*.json and resources/**")]
    UnexpectedMember(String),
    #[error("member `{0}` appears twice")]
    DuplicateMember(String),
    #[error("path `{0}` is longer than the 255 bytes a tar header can hold")]
    NameTooLong(String),
    #[error("cannot write the archive: {0}")]
    Io(String),
}

// ---------------------------------------------------------------------------------------------
// Writing.

/// Packs `contents` into the exact bytes of §6.3.
pub fn write(contents: &BundleContents) -> Result<Vec<u8>, BundleError> {
    let mut members: Vec<(String, &[u8])> = Vec::new();
    let manifest = serde_json::to_vec(&contents.manifest)
        .map_err(|error| BundleError::InvalidManifest(error.to_string()))?;
    if !contents.manifest.is_object() {
        return Err(BundleError::InvalidManifest(
            "it must hold a JSON object".to_string(),
        ));
    }
    members.push(("manifest.json".to_string(), &manifest));

    let mut machines: Vec<_> = contents.state_machines.iter().collect();
    machines.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    for pair in machines.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(BundleError::DuplicateMember(format!(
                "statemachines/{}.json",
                pair[0].0
            )));
        }
    }
    for (name, bytes) in machines {
        if name.is_empty() || name.contains('/') || normalize(name)? != *name {
            return Err(BundleError::BadPath(format!("statemachines/{name}.json")));
        }
        members.push((format!("statemachines/{name}.json"), bytes));
    }

    let mut resources: Vec<_> = contents.resources.iter().collect();
    resources.sort_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
    for pair in resources.windows(2) {
        if pair[0].0 == pair[1].0 {
            return Err(BundleError::DuplicateMember(format!(
                "resources/{}",
                pair[0].0
            )));
        }
    }
    for (path, bytes) in resources {
        if normalize(path)? != *path {
            return Err(BundleError::BadPath(format!("resources/{path}")));
        }
        members.push((format!("resources/{path}"), bytes));
    }

    let inner = write_tar(&members)?;
    let content = gzip(&inner)?;
    write_tar(&[("content".to_string(), &content)])
}

/// A tar of regular files with the fixed headers of §6.3 rule 2, ending in two zero blocks.
fn write_tar(members: &[(String, &[u8])]) -> Result<Vec<u8>, BundleError> {
    let mut builder = tar::Builder::new(Vec::new());
    for (path, data) in members {
        let header = header(path, data.len() as u64)?;
        builder
            .append(&header, *data)
            .map_err(|error| BundleError::Io(error.to_string()))?;
    }
    builder
        .into_inner()
        .map_err(|error| BundleError::Io(error.to_string()))
}

fn header(path: &str, size: u64) -> Result<Header, BundleError> {
    let mut header = Header::new_ustar();
    set_name(&mut header, path)?;
    header.set_mode(0o664);
    header.set_uid(0);
    header.set_gid(0);
    header.set_size(size);
    header.set_mtime(0);
    header.set_entry_type(EntryType::Regular);
    header
        .set_username("root")
        .map_err(|error| BundleError::Io(error.to_string()))?;
    header
        .set_groupname("root")
        .map_err(|error| BundleError::Io(error.to_string()))?;
    header
        .set_device_major(0)
        .map_err(|error| BundleError::Io(error.to_string()))?;
    header
        .set_device_minor(0)
        .map_err(|error| BundleError::Io(error.to_string()))?;
    // The checksum as 6 octal digits, NUL, space (the tar crate writes 7 digits and NUL).
    let bytes = header.as_mut_bytes();
    bytes[148..156].fill(b' ');
    let sum: u32 = bytes.iter().map(|&b| u32::from(b)).sum();
    let text = format!("{sum:06o}\0 ");
    bytes[148..156].copy_from_slice(text.as_bytes());
    Ok(header)
}

/// The ustar name and prefix fields: the name alone up to 100 bytes, else split at a `/`.
fn set_name(header: &mut Header, path: &str) -> Result<(), BundleError> {
    let bytes = path.as_bytes();
    let (prefix, name) = if bytes.len() <= 100 {
        (&[][..], bytes)
    } else {
        if bytes.len() > 255 {
            return Err(BundleError::NameTooLong(path.to_string()));
        }
        // The prefix is at most 155 bytes and the name at most 100, split at a slash.
        let split = bytes
            .iter()
            .enumerate()
            .filter(|&(i, &b)| b == b'/' && i <= 155 && bytes.len() - i - 1 <= 100 && i > 0)
            .map(|(i, _)| i)
            .next()
            .ok_or_else(|| BundleError::NameTooLong(path.to_string()))?;
        (&bytes[..split], &bytes[split + 1..])
    };
    let raw = header.as_mut_bytes();
    raw[0..100].fill(0);
    raw[0..name.len()].copy_from_slice(name);
    raw[345..500].fill(0);
    raw[345..345 + prefix.len()].copy_from_slice(prefix);
    Ok(())
}

/// gzip with the fixed header of §6.3 rule 3 and a zlib-compatible level-6 deflate stream.
fn gzip(data: &[u8]) -> Result<Vec<u8>, BundleError> {
    let mut out = vec![0x1f, 0x8b, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x03];
    let mut encoder = DeflateEncoder::new(out, Compression::new(6));
    encoder
        .write_all(data)
        .map_err(|error| BundleError::Io(error.to_string()))?;
    out = encoder
        .finish()
        .map_err(|error| BundleError::Io(error.to_string()))?;
    let mut crc = Crc::new();
    crc.update(data);
    out.extend_from_slice(&crc.sum().to_le_bytes());
    out.extend_from_slice(&(data.len() as u32).to_le_bytes());
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Reading.

/// Unpacks a `.bundle` in memory, checking every member.
pub fn read(bytes: &[u8], limits: &Limits) -> Result<BundleContents, BundleError> {
    let mut content = None;
    read_tar(
        bytes,
        "outer",
        limits,
        limits.max_member_size.saturating_add(4096),
        |path, data| {
            if path == "content" {
                if content.is_some() {
                    return Err(BundleError::DuplicateMember(path));
                }
                content = Some(data);
                Ok(())
            } else {
                Err(BundleError::UnexpectedMember(path))
            }
        },
    )?;
    let content = content.ok_or(BundleError::MissingContent)?;

    let mut manifest = None;
    let mut state_machines: Vec<(String, Vec<u8>)> = Vec::new();
    let mut resources: Vec<(String, Vec<u8>)> = Vec::new();
    let decoder = GzDecoder::new(content.as_slice());
    read_tar(
        decoder,
        "inner",
        limits,
        limits.max_unpacked_size,
        |path, data| {
            if path == "manifest.json" {
                if manifest.is_some() {
                    return Err(BundleError::DuplicateMember(path));
                }
                manifest = Some(data);
            } else if let Some(file) = path.strip_prefix("statemachines/") {
                let name = file
                    .strip_suffix(".json")
                    .filter(|name| !name.is_empty() && !name.contains('/'))
                    .ok_or_else(|| BundleError::UnexpectedMember(path.clone()))?;
                if state_machines.iter().any(|(n, _)| n == name) {
                    return Err(BundleError::DuplicateMember(path));
                }
                state_machines.push((name.to_string(), data));
            } else if let Some(file) = path.strip_prefix("resources/") {
                if resources.iter().any(|(p, _)| p == file) {
                    return Err(BundleError::DuplicateMember(path));
                }
                resources.push((file.to_string(), data));
            } else {
                return Err(BundleError::UnexpectedMember(path));
            }
            Ok(())
        },
    )?;
    let manifest = manifest.ok_or(BundleError::MissingManifest)?;
    let manifest: serde_json::Value = serde_json::from_slice(&manifest)
        .map_err(|error| BundleError::InvalidManifest(error.to_string()))?;
    if !manifest.is_object() {
        return Err(BundleError::InvalidManifest(
            "it must hold a JSON object".to_string(),
        ));
    }
    Ok(BundleContents {
        manifest,
        state_machines,
        resources,
    })
}

/// What the byte counter below saw, shared with the code that classifies errors.
#[derive(Default)]
struct Seen {
    bytes: Cell<u64>,
    eof: Cell<bool>,
    source_error: Cell<bool>,
    over_limit: Cell<bool>,
}

/// Counts the bytes read, notes end of input and errors of the source (gzip), and stops at a limit.
struct Counting<R> {
    inner: R,
    seen: Rc<Seen>,
    limit: u64,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.inner.read(buf) {
            Ok(0) => {
                self.seen.eof.set(!buf.is_empty());
                Ok(0)
            }
            Ok(n) => {
                let total = self.seen.bytes.get() + n as u64;
                self.seen.bytes.set(total);
                if total > self.limit {
                    self.seen.over_limit.set(true);
                    return Err(io::Error::other("size limit exceeded"));
                }
                Ok(n)
            }
            Err(error) => {
                self.seen.source_error.set(true);
                Err(error)
            }
        }
    }
}

fn read_tar<R: Read>(
    source: R,
    which: &'static str,
    limits: &Limits,
    total_limit: u64,
    mut member: impl FnMut(String, Vec<u8>) -> Result<(), BundleError>,
) -> Result<(), BundleError> {
    let seen = Rc::new(Seen::default());
    let reader = Counting {
        inner: source,
        seen: Rc::clone(&seen),
        limit: total_limit,
    };
    let classify = |error: io::Error| -> BundleError {
        if seen.over_limit.get() {
            BundleError::TooLarge(total_limit)
        } else if seen.source_error.get() {
            BundleError::Gzip(error.to_string())
        } else if seen.eof.get() {
            BundleError::TruncatedTar(which)
        } else {
            BundleError::Tar {
                which,
                detail: error.to_string(),
            }
        }
    };
    let mut archive = tar::Archive::new(reader);
    let result = read_entries(&mut archive, which, limits, &classify, &mut member);
    let result = result.and_then(|end| {
        // Without the end-of-archive zero block the input stopped at a header boundary.
        if seen.bytes.get() < end + 512 {
            return Err(BundleError::TruncatedTar(which));
        }
        Ok(())
    });
    // Drain the rest so that gzip's CRC and length are verified; a corrupt stream can decode
    // into garbage headers first, and then the gzip error is the one worth reporting.
    let drain = match &result {
        Ok(()) | Err(BundleError::Tar { .. }) | Err(BundleError::TruncatedTar(_)) => {
            let mut rest = archive.into_inner();
            io::copy(&mut rest, &mut io::sink()).map_err(classify)
        }
        Err(_) => Ok(0),
    };
    match (result, drain) {
        (_, Err(error @ BundleError::Gzip(_))) => Err(error),
        (Err(error), _) => Err(error),
        (Ok(()), drain) => drain.map(|_| ()),
    }
}

/// Reads every entry; returns the offset where the last entry's data ends.
fn read_entries<R: Read>(
    archive: &mut tar::Archive<R>,
    which: &'static str,
    limits: &Limits,
    classify: &dyn Fn(io::Error) -> BundleError,
    member: &mut dyn FnMut(String, Vec<u8>) -> Result<(), BundleError>,
) -> Result<u64, BundleError> {
    let entries = archive.entries().map_err(classify)?;
    let mut count = 0usize;
    let mut end = 0u64;
    for entry in entries {
        let mut entry = entry.map_err(classify)?;
        count += 1;
        if count > limits.max_members {
            return Err(BundleError::TooManyMembers(limits.max_members));
        }
        let size = entry.size();
        end = entry.raw_file_position() + size.div_ceil(512) * 512;
        let raw_path = entry.path_bytes().into_owned();
        let path = normalize_bytes(&raw_path)?;
        let entry_type = entry.header().entry_type();
        match entry_type {
            EntryType::Regular | EntryType::Continuous => {}
            EntryType::Directory | EntryType::XGlobalHeader => continue,
            EntryType::Symlink => {
                return Err(BundleError::Link {
                    path,
                    kind: "symbolic link",
                })
            }
            EntryType::Link => {
                return Err(BundleError::Link {
                    path,
                    kind: "hard link",
                })
            }
            other => {
                return Err(BundleError::SpecialFile {
                    path,
                    kind: special_kind(other),
                })
            }
        }
        if size > limits.max_member_size {
            return Err(BundleError::MemberTooLarge {
                path,
                size,
                limit: limits.max_member_size,
            });
        }
        let mut data = Vec::with_capacity(size.min(1 << 20) as usize);
        entry
            .by_ref()
            .take(size)
            .read_to_end(&mut data)
            .map_err(classify)?;
        if (data.len() as u64) < size {
            return Err(BundleError::TruncatedTar(which));
        }
        member(path, data)?;
    }
    Ok(end)
}

fn special_kind(entry_type: EntryType) -> &'static str {
    match entry_type {
        EntryType::Char => "character device",
        EntryType::Block => "block device",
        EntryType::Fifo => "FIFO",
        EntryType::GNUSparse => "sparse file",
        _ => "special entry",
    }
}

fn normalize_bytes(raw: &[u8]) -> Result<String, BundleError> {
    let text = std::str::from_utf8(raw)
        .map_err(|_| BundleError::BadPath(String::from_utf8_lossy(raw).into_owned()))?;
    normalize(text)
}

/// A member path as a clean relative path (`./a//b/` → `a/b`), rejecting escapes.
fn normalize(path: &str) -> Result<String, BundleError> {
    let drive =
        path.len() >= 2 && path.as_bytes()[0].is_ascii_alphabetic() && path.as_bytes()[1] == b':';
    if path.starts_with('/') || drive {
        return Err(BundleError::AbsolutePath(path.to_string()));
    }
    if path.contains('\\') || path.contains('\0') {
        return Err(BundleError::BadPath(path.to_string()));
    }
    let mut parts = Vec::new();
    for part in path.split('/') {
        match part {
            "" | "." => {}
            ".." => return Err(BundleError::ParentPath(path.to_string())),
            other => parts.push(other),
        }
    }
    if parts.is_empty() {
        return Err(BundleError::BadPath(path.to_string()));
    }
    Ok(parts.join("/"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_are_normalized_or_rejected() {
        assert_eq!(normalize("./a//b/").unwrap(), "a/b");
        assert!(matches!(
            normalize("/etc/passwd"),
            Err(BundleError::AbsolutePath(_))
        ));
        assert!(matches!(
            normalize("C:x"),
            Err(BundleError::AbsolutePath(_))
        ));
        assert!(matches!(
            normalize("../../x"),
            Err(BundleError::ParentPath(_))
        ));
        assert!(matches!(
            normalize("a/../b"),
            Err(BundleError::ParentPath(_))
        ));
        assert!(matches!(normalize("a\\b"), Err(BundleError::BadPath(_))));
        assert!(matches!(normalize("./"), Err(BundleError::BadPath(_))));
    }

    #[test]
    fn headers_follow_the_fixed_layout() {
        let header = header("manifest.json", 90).unwrap();
        let bytes = header.as_bytes();
        assert_eq!(&bytes[0..13], b"manifest.json");
        assert_eq!(&bytes[100..108], b"0000664\0");
        assert_eq!(&bytes[108..116], b"0000000\0");
        assert_eq!(&bytes[116..124], b"0000000\0");
        assert_eq!(&bytes[124..136], b"00000000132\0");
        assert_eq!(&bytes[136..148], b"00000000000\0");
        assert_eq!(bytes[154], 0);
        assert_eq!(bytes[155], b' ');
        assert_eq!(bytes[156], b'0');
        assert_eq!(&bytes[257..263], b"ustar\0");
        assert_eq!(&bytes[263..265], b"00");
        assert_eq!(&bytes[265..270], b"root\0");
        assert_eq!(&bytes[297..302], b"root\0");
        assert_eq!(&bytes[329..337], b"0000000\0");
        assert_eq!(&bytes[337..345], b"0000000\0");
        let mut copy = bytes.to_vec();
        copy[148..156].fill(b' ');
        let sum: u32 = copy.iter().map(|&b| u32::from(b)).sum();
        assert_eq!(&bytes[148..156], format!("{sum:06o}\0 ").as_bytes());
    }

    #[test]
    fn long_names_use_the_prefix() {
        let long = format!("resources/{}/{}", "d".repeat(120), "f".repeat(90));
        let header = header(&long, 0).unwrap();
        assert_eq!(header.path().unwrap().to_str().unwrap(), long);
        let too_long = format!("resources/{}", "x".repeat(300));
        assert!(matches!(
            self::header(&too_long, 0),
            Err(BundleError::NameTooLong(_))
        ));
    }
}
