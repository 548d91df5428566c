//! `.bundle` writing and reading against Franka's measure_beer bundles.

use lf_model::bundle::{self, BundleContents, BundleError, Limits};
use std::path::{Path, PathBuf};

fn corpus() -> PathBuf {
    lf_test_support::corpus_root()
}

fn files_under(root: &Path, dir: &Path, out: &mut Vec<(String, Vec<u8>)>) {
    let mut entries: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for path in entries {
        if path.is_dir() {
            files_under(root, &path, out);
        } else {
            let rel = path
                .strip_prefix(root)
                .unwrap()
                .to_str()
                .unwrap()
                .to_string();
            out.push((rel, std::fs::read(&path).unwrap()));
        }
    }
}

/// The extracted members of a measure_beer version, the manifest bytes as they are.
fn extracted(version: &str) -> (Vec<u8>, BundleContents) {
    let dir = corpus()
        .join("measure_beer")
        .join(version)
        .join("extracted");
    let manifest_bytes = std::fs::read(dir.join("manifest.json")).unwrap();
    let manifest = serde_json::from_slice(&manifest_bytes).unwrap();
    let mut state_machines = Vec::new();
    for entry in std::fs::read_dir(dir.join("statemachines")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        state_machines.push((name, std::fs::read(&path).unwrap()));
    }
    let mut resources = Vec::new();
    let res = dir.join("resources");
    files_under(&res, &res, &mut resources);
    (
        manifest_bytes,
        BundleContents {
            manifest,
            state_machines,
            resources,
        },
    )
}

fn sha256(bytes: &[u8]) -> String {
    use std::io::Write;
    use std::process::{Command, Stdio};
    let mut child = Command::new("sha256sum")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("sha256sum runs");
    child.stdin.take().unwrap().write_all(bytes).unwrap();
    let out = child.wait_with_output().unwrap();
    String::from_utf8(out.stdout)
        .unwrap()
        .split_whitespace()
        .next()
        .unwrap()
        .to_string()
}

/// The spec's figures for the original file (9216 bytes, sha256 `e251f94b…d2499653`) cannot be
/// reached from the corpus: it holds four of the original's eight members. The bytes below
/// were produced independently by a Python implementation of §6.3 using the system zlib
/// 1.2.13 (`zlib.compressobj(6, DEFLATED, -15, 8)`), and this writer matches them exactly.
const REBUILT_5_3_0_LEN: usize = 7168;
const REBUILT_5_3_0_SHA256: &str =
    "a791433c7a4dca5d5ed11d4dda2a2b1df21fa002701a2dd05d900c7ead596f0e";

#[test]
fn rebuilds_measure_beer_5_3_0_like_zlib() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let (manifest_bytes, contents) = extracted("5.3.0");
    assert_eq!(
        serde_json::to_vec(&contents.manifest).unwrap(),
        manifest_bytes
    );
    let bytes = bundle::write(&contents).unwrap();
    assert_eq!(bytes.len(), REBUILT_5_3_0_LEN);
    assert_eq!(sha256(&bytes), REBUILT_5_3_0_SHA256);
    assert_eq!(
        bundle::write(&contents).unwrap(),
        bytes,
        "same input, same bytes"
    );
}

#[test]
fn read_gives_back_what_write_packed() {
    if lf_test_support::missing_corpus() {
        return;
    }
    for version in ["5.2.0", "5.3.0"] {
        let (_, mut contents) = extracted(version);
        let bytes = bundle::write(&contents).unwrap();
        let read = bundle::read(&bytes, &Limits::default()).unwrap();
        contents.state_machines.sort();
        assert_eq!(read, contents);
        assert_eq!(read.name(), Some("measure_beer"));
        assert_eq!(bundle::write(&read).unwrap(), bytes);
        let root = lf_model::from_json(read.state_machine("fe_lib_weight__wait").unwrap()).unwrap();
        let interface = lf_model::Interface::of(&root);
        assert_eq!(interface.ports, ["success", "error"]);
    }
}

// ---------------------------------------------------------------------------------------------
// Hostile and broken archives, built by hand so that the tar crate's own checks do not interfere.

fn raw_header(name: &[u8], size: u64, typeflag: u8, link: &[u8]) -> Vec<u8> {
    let mut h = vec![0u8; 512];
    h[..name.len()].copy_from_slice(name);
    h[100..108].copy_from_slice(b"0000664\0");
    h[108..116].copy_from_slice(b"0000000\0");
    h[116..124].copy_from_slice(b"0000000\0");
    h[124..136].copy_from_slice(format!("{size:011o}\0").as_bytes());
    h[136..148].copy_from_slice(b"00000000000\0");
    h[156] = typeflag;
    h[157..157 + link.len()].copy_from_slice(link);
    h[257..263].copy_from_slice(b"ustar\0");
    h[263..265].copy_from_slice(b"00");
    h[148..156].fill(b' ');
    let sum: u32 = h.iter().map(|&b| u32::from(b)).sum();
    h[148..156].copy_from_slice(format!("{sum:06o}\0 ").as_bytes());
    h
}

fn raw_tar(members: &[(&[u8], &[u8], u8)]) -> Vec<u8> {
    let mut out = Vec::new();
    for (name, data, typeflag) in members {
        let link: &[u8] = if *typeflag == b'2' || *typeflag == b'1' {
            b"/etc/passwd"
        } else {
            b""
        };
        let size = if *typeflag == b'0' {
            data.len() as u64
        } else {
            0
        };
        out.extend(raw_header(name, size, *typeflag, link));
        if *typeflag == b'0' {
            out.extend_from_slice(data);
            out.resize(out.len().div_ceil(512) * 512, 0);
        }
    }
    out.extend([0u8; 1024]);
    out
}

fn gzip(data: &[u8]) -> Vec<u8> {
    use std::io::Write;
    let mut encoder = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    encoder.write_all(data).unwrap();
    encoder.finish().unwrap()
}

fn wrap(inner_tar: &[u8]) -> Vec<u8> {
    raw_tar(&[(b"content", &gzip(inner_tar), b'0')])
}

const MANIFEST: &[u8] = br#"{"dependencies":[],"version":"1.0","name":"b"}"#;

fn read(bytes: &[u8]) -> Result<BundleContents, BundleError> {
    bundle::read(bytes, &Limits::default())
}

#[test]
fn a_minimal_hand_made_archive_reads() {
    let inner = raw_tar(&[
        (b"./manifest.json", MANIFEST, b'0'),
        (b"statemachines/", b"", b'5'),
        (b"statemachines/a.json", b"{}", b'0'),
    ]);
    let contents = read(&wrap(&inner)).unwrap();
    assert_eq!(contents.name(), Some("b"));
    assert_eq!(
        contents.state_machines,
        vec![("a".to_string(), b"{}".to_vec())]
    );
}

#[test]
fn corrupt_gzip_is_rejected() {
    let inner = raw_tar(&[(b"manifest.json", MANIFEST, b'0')]);
    let mut gz = gzip(&inner);
    let middle = gz.len() / 2;
    gz[middle] ^= 0xff;
    gz[middle + 1] ^= 0x55;
    let error = read(&raw_tar(&[(b"content", &gz, b'0')])).unwrap_err();
    assert!(matches!(error, BundleError::Gzip(_)), "{error:?}");
    let error = read(&raw_tar(&[(b"content", b"not gzip at all", b'0')])).unwrap_err();
    assert!(matches!(error, BundleError::Gzip(_)), "{error:?}");
    let gz = gzip(&inner);
    let error = read(&raw_tar(&[(b"content", &gz[..gz.len() - 6], b'0')])).unwrap_err();
    assert!(
        matches!(error, BundleError::Gzip(_) | BundleError::TruncatedTar(_)),
        "{error:?}"
    );
}

#[test]
fn truncated_tars_are_rejected() {
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/x", &[7u8; 2000], b'0'),
    ]);
    // Cut inside the data of the second member.
    let error = read(&wrap(&inner[..1500])).unwrap_err();
    assert_eq!(error, BundleError::TruncatedTar("inner"));
    // Cut at a header boundary: no end-of-archive block.
    let error = read(&wrap(&inner[..1024])).unwrap_err();
    assert_eq!(error, BundleError::TruncatedTar("inner"));
    // Cut inside a header.
    let error = read(&wrap(&inner[..1100])).unwrap_err();
    assert_eq!(error, BundleError::TruncatedTar("inner"));
    // The outer archive cut short.
    let whole = wrap(&inner);
    let error = read(&whole[..whole.len() - 1400]).unwrap_err();
    assert!(
        matches!(error, BundleError::TruncatedTar("outer")),
        "{error:?}"
    );
}

#[test]
fn escaping_paths_are_rejected() {
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"../../x", b"boom", b'0'),
    ]);
    assert_eq!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::ParentPath("../../x".into())
    );
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/../../x", b"b", b'0'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::ParentPath(_)
    ));
    let inner = raw_tar(&[(b"/etc/cron.d/x", b"boom", b'0')]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::AbsolutePath(_)
    ));
    let outer = raw_tar(&[(b"../content", b"x", b'0')]);
    assert!(matches!(
        read(&outer).unwrap_err(),
        BundleError::ParentPath(_)
    ));
}

#[test]
fn links_and_devices_are_rejected() {
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/evil", b"", b'2'),
    ]);
    let error = read(&wrap(&inner)).unwrap_err();
    assert_eq!(
        error,
        BundleError::Link {
            path: "resources/evil".into(),
            kind: "symbolic link"
        }
    );
    assert!(error.to_string().contains("symbolic link"));
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/hard", b"", b'1'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::Link {
            kind: "hard link",
            ..
        }
    ));
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/dev", b"", b'3'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::SpecialFile { .. }
    ));
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/fifo", b"", b'6'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::SpecialFile { .. }
    ));
}

#[test]
fn a_100_mb_member_is_rejected() {
    let big = vec![0u8; 100 * 1000 * 1000];
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/big.bin", &big, b'0'),
    ]);
    drop(big);
    let error = read(&wrap(&inner)).unwrap_err();
    assert!(
        matches!(&error, BundleError::MemberTooLarge { path, size: 100_000_000, .. } if path == "resources/big.bin"),
        "{error:?}"
    );
}

#[test]
fn member_count_and_unpacked_size_are_bounded() {
    let names: Vec<Vec<u8>> = (0..20)
        .map(|i| format!("resources/{i}").into_bytes())
        .collect();
    let mut members: Vec<(&[u8], &[u8], u8)> = vec![(b"manifest.json", MANIFEST, b'0')];
    for name in &names {
        members.push((name, b"x", b'0'));
    }
    let bytes = wrap(&raw_tar(&members));
    let limits = Limits {
        max_members: 10,
        ..Limits::default()
    };
    assert_eq!(
        bundle::read(&bytes, &limits).unwrap_err(),
        BundleError::TooManyMembers(10)
    );
    let limits = Limits {
        max_unpacked_size: 4096,
        ..Limits::default()
    };
    assert_eq!(
        bundle::read(&bytes, &limits).unwrap_err(),
        BundleError::TooLarge(4096)
    );
    assert!(bundle::read(&bytes, &Limits::default()).is_ok());
}

#[test]
fn missing_manifest_content_and_strangers_are_rejected() {
    let inner = raw_tar(&[(b"statemachines/a.json", b"{}", b'0')]);
    assert_eq!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::MissingManifest
    );
    let outer = raw_tar(&[]);
    assert_eq!(read(&outer).unwrap_err(), BundleError::MissingContent);
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"sources/a.lf", b"a {}", b'0'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::UnexpectedMember(_)
    ));
    let inner = raw_tar(&[(b"manifest.json", b"[1]", b'0')]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::InvalidManifest(_)
    ));
    let inner = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"manifest.json", MANIFEST, b'0'),
    ]);
    assert!(matches!(
        read(&wrap(&inner)).unwrap_err(),
        BundleError::DuplicateMember(_)
    ));
    assert!(matches!(
        read(b"garbage").unwrap_err(),
        BundleError::TruncatedTar("outer") | BundleError::Tar { .. }
    ));
}
