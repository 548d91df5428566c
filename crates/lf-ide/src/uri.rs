//! File paths as `file:` URIs: the one encoding that the language server's document keys, the
//! editor features' links and the SARIF report use, so that a path gives the same URI
//! wherever it is named.
//!
//! `/` separates segments (Windows' `\` becomes `/`); bytes outside RFC 3986's unreserved set
//! (`A–Z a–z 0–9 - . _ ~`) are percent-encoded; a Windows drive keeps its colon
//! (`file:///C:/…`, RFC 8089).

use std::path::Path;

/// `file:///abs/my%20app/a.lf` for an absolute path.
pub fn file_uri(path: &Path) -> String {
    let text = path.to_string_lossy().replace('\\', "/");
    let drive = text.as_bytes().get(1) == Some(&b':') && text.as_bytes()[0].is_ascii_alphabetic();
    if drive {
        format!("file:///{}:{}", &text[..1], encode(&text[2..]))
    } else {
        format!("file://{}", encode(&text))
    }
}

/// An absolute path as [`file_uri`]; a relative one as a relative reference (SARIF resolves
/// it against `%SRCROOT%`).
pub fn uri_reference(path: &str) -> String {
    let text = path.replace('\\', "/");
    let absolute =
        text.starts_with('/') || (text.as_bytes().get(1) == Some(&b':') && text.len() > 2);
    if absolute {
        file_uri(Path::new(&text))
    } else {
        encode(&text)
    }
}

fn encode(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for byte in text.bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' | b'/' => {
                out.push(byte as char)
            }
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_become_percent_encoded_file_uris() {
        assert_eq!(
            file_uri(Path::new("/w/my app/services/msg/Grasp.op")),
            "file:///w/my%20app/services/msg/Grasp.op"
        );
        assert_eq!(file_uri(Path::new("/abs/a#b.lf")), "file:///abs/a%23b.lf");
        assert_eq!(file_uri(Path::new("/ä/ö.lf")), "file:///%C3%A4/%C3%B6.lf");
        assert_eq!(
            file_uri(Path::new(r"C:\work\a b.lf")),
            "file:///C:/work/a%20b.lf"
        );
        assert_eq!(uri_reference("src/a b.lf"), "src/a%20b.lf");
        assert_eq!(uri_reference("/abs/x.lf"), "file:///abs/x.lf");
    }
}
