//! Hostile uploads: each is rejected with a 4xx and a clear message, and nothing is written.

mod common;

use common::*;
use lf_core::Auth;
use lf_upload::{CoreClient, NoProgress, UploadError};
use std::io::{Read, Write};

/// Push `bytes` as `name` and return the error; asserts the data folder is untouched.
fn reject(bytes: &[u8], name: &str) -> UploadError {
    reject_with(bytes, name, |_| {})
}

fn reject_with(
    bytes: &[u8],
    name: &str,
    tweak: impl FnOnce(&mut lf_core::CoreConfig),
) -> UploadError {
    let data = tempfile::tempdir().unwrap();
    let core = start_with(data.path(), Auth::Disabled, tweak);
    let client = client(&core, None);
    let error = client
        .push(name, bytes, &NoProgress)
        .expect_err("hostile upload must be rejected");
    assert!(client.list().unwrap().is_empty());
    assert!(
        files(data.path()).is_empty(),
        "nothing may be written: {:?}",
        files(data.path())
    );
    error
}

fn rejected_400(error: &UploadError, needle: &str) {
    match error {
        UploadError::Rejected {
            status: 400,
            message,
            ..
        } => assert!(message.contains(needle), "{message} lacks {needle}"),
        other => panic!("expected 400, got {other:?}"),
    }
}

#[test]
fn corrupt_gzip() {
    let error = reject(&outer(b"\x1f\x8b\x08\x00garbage that is not deflate"), "x");
    rejected_400(&error, "gzip");
}

#[test]
fn not_a_tar_at_all() {
    let error = reject(b"hello, I am not a bundle", "x");
    assert!(
        matches!(error, UploadError::Rejected { status: 400, .. }),
        "{error:?}"
    );
}

#[test]
fn truncated_tar() {
    let good = bundle("x", "1.0", &[], &[("x", &[])]);
    let error = reject(&good[..good.len() / 2], "x");
    rejected_400(&error, "truncated");
}

#[test]
fn absolute_member_path() {
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        file(tar, "/etc/passwd", b"root");
    });
    rejected_400(&reject(&bytes, "x"), "absolute");
}

#[test]
fn parent_member_path() {
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        file(tar, "resources/../../evil", b"x");
    });
    rejected_400(&reject(&bytes, "x"), "..");
}

#[test]
fn symlink_member() {
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        link(
            tar,
            "resources/passwd",
            "/etc/passwd",
            tar::EntryType::Symlink,
        );
    });
    rejected_400(&reject(&bytes, "x"), "only regular files");
}

#[test]
fn hard_link_member() {
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        link(tar, "resources/m", "manifest.json", tar::EntryType::Link);
    });
    rejected_400(&reject(&bytes, "x"), "only regular files");
}

#[test]
fn over_the_size_limit() {
    // Incompressible resource so the .bundle itself is big.
    let mut noise = vec![0u8; 300 * 1024];
    let mut state = 0x2545_f491_u32;
    for byte in &mut noise {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        *byte = state as u8;
    }
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        file(tar, "resources/noise.bin", &noise);
    });
    let error = reject_with(&bytes, "x", |config| config.max_bundle_size = 64 * 1024);
    match &error {
        UploadError::TooLarge { message } => assert!(message.contains("65536"), "{message}"),
        other => panic!("expected 413, got {other:?}"),
    }
    assert!(error.to_string().contains("too big"));
}

#[test]
fn too_many_members() {
    let bytes = raw_bundle(|tar| {
        file(tar, "manifest.json", &manifest("x"));
        for index in 0..40 {
            file(tar, &format!("resources/{index}.txt"), b"x");
        }
    });
    let error = reject_with(&bytes, "x", |config| config.max_members = 20);
    match &error {
        UploadError::TooLarge { message } => assert!(message.contains("members"), "{message}"),
        other => panic!("expected 413, got {other:?}"),
    }
}

#[test]
fn json_that_is_not_a_state_machine() {
    for json in [
        &b"{\"hello\": 1}"[..],
        b"[1, 2",
        b"{\"parameter\": {\"struct\": {}}}",
    ] {
        let bytes = raw_bundle(|tar| {
            file(tar, "manifest.json", &manifest("x"));
            file(tar, "statemachines/x.json", json);
        });
        rejected_400(&reject(&bytes, "x"), "not a valid state machine");
    }
}

#[test]
fn manifest_problems() {
    let cases: [(&[u8], &str); 4] = [
        (br#"{"version":"1.0"}"#, "no `name`"),
        (br#"{"name":"x","version":"1.0-beta"}"#, "dotted numbers"),
        (br#"{"name":"x","version":1}"#, "must be a string"),
        (
            br#"{"name":"x","version":"1","dependencies":"lib"}"#,
            "dependencies",
        ),
    ];
    for (manifest, needle) in cases {
        let bytes = raw_bundle(|tar| file(tar, "manifest.json", manifest));
        rejected_400(&reject(&bytes, "x"), needle);
    }
}

#[test]
fn name_must_match_the_url() {
    let bytes = bundle("real", "1.0", &[], &[("real", &[])]);
    match reject(&bytes, "other") {
        UploadError::Rejected {
            status: 400, code, ..
        } => assert_eq!(code, "name_mismatch"),
        other => panic!("expected 400, got {other:?}"),
    }
}

/// A raw HTTP/1.1 exchange, for answers the client would not produce.
fn raw(addr: std::net::SocketAddr, request: &str) -> (u16, serde_json::Value) {
    let mut stream = std::net::TcpStream::connect(addr).unwrap();
    stream.write_all(request.as_bytes()).unwrap();
    let mut answer = String::new();
    stream.read_to_string(&mut answer).unwrap();
    let status = answer[9..12].parse().unwrap();
    let body = answer.split("\r\n\r\n").nth(1).unwrap_or_default();
    (status, serde_json::from_str(body).unwrap_or_default())
}

#[test]
fn every_error_has_the_one_body_shape() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Token("t".into()));
    let addr = core.ready.addr;
    let cases = [
        ("GET /nowhere HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 404, "not_found"),
        ("GET /api/v1/bundles HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n", 401, "unauthorized"),
        (
            "GET /api/v1/bundles/..%2Fetc HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer t\r\nConnection: close\r\n\r\n",
            400,
            "invalid_name",
        ),
        (
            "POST /api/v1/health HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
            405,
            "method_not_allowed",
        ),
        (
            "PUT /api/v1/bundles/x HTTP/1.1\r\nHost: x\r\nAuthorization: Bearer t\r\nContent-Length: 999999999\r\nConnection: close\r\n\r\n",
            413,
            "too_large",
        ),
    ];
    for (request, status, code) in cases {
        let (got_status, body) = raw(addr, request);
        assert_eq!(got_status, status, "{request}");
        assert_eq!(body["error"]["code"], code, "{body}");
        assert!(body["error"]["message"].is_string());
        assert!(body["error"]["details"].is_object());
    }
    assert!(files(data.path()).is_empty());
}
