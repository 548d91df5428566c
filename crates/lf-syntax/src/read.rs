//! Reading source files within what a [`Span`](crate::Span) can address.
//!
//! Spans are `u32` byte offsets, so a file must be at most 4 GiB − 1 byte long. The length is
//! checked from the file's metadata before a byte is read, so a huge file costs no memory.

use std::io::{self, Read};
use std::path::Path;

/// The longest source file lfc accepts, in bytes (the largest offset a span can hold).
pub const MAX_FILE_LEN: u64 = u32::MAX as u64;

/// The error for a file longer than [`MAX_FILE_LEN`] (kind [`io::ErrorKind::FileTooLarge`]).
pub fn too_large(len: u64) -> io::Error {
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!(
            "the file is {len} bytes long; lfc reads source files up to 4 GiB \
             ({MAX_FILE_LEN} bytes)"
        ),
    )
}

/// Reads a source file, refusing one over [`MAX_FILE_LEN`] before reading it.
pub fn read_file(path: &Path) -> io::Result<Vec<u8>> {
    let file = std::fs::File::open(path)?;
    let len = file.metadata()?.len();
    if len > MAX_FILE_LEN {
        return Err(too_large(len));
    }
    read_limited(file, len as usize)
}

/// Reads a stream (stdin, a pipe) up to [`MAX_FILE_LEN`] bytes; a longer one is an error.
pub fn read_stream(reader: impl Read) -> io::Result<Vec<u8>> {
    read_limited(reader, 0)
}

fn read_limited(reader: impl Read, expected: usize) -> io::Result<Vec<u8>> {
    let mut bytes = Vec::with_capacity(expected);
    // One byte more than allowed tells a file that is too long (or grew) from one that fits.
    reader.take(MAX_FILE_LEN + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > MAX_FILE_LEN {
        return Err(too_large(bytes.len() as u64));
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sparse_file_over_4_gib_is_refused_from_its_length() {
        let dir = std::env::temp_dir().join(format!("lf-syntax-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("huge.lf");
        // Sparse: no 4 GiB are written or allocated, only the length is set.
        let file = std::fs::File::create(&path).unwrap();
        file.set_len(MAX_FILE_LEN + 1).unwrap();
        drop(file);
        let error = read_file(&path).unwrap_err();
        assert_eq!(error.kind(), io::ErrorKind::FileTooLarge);
        assert!(
            error.to_string().contains("4294967296 bytes long"),
            "{error}"
        );

        std::fs::write(&path, "a {}\n").unwrap();
        assert_eq!(read_file(&path).unwrap(), b"a {}\n");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn streams_are_read_whole() {
        assert_eq!(read_stream(&b"a {}"[..]).unwrap(), b"a {}");
    }
}
