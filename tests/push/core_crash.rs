//! `kill -9` of a real `lfc core serve` in the middle of uploads leaves a consistent store.

mod support;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::time::Duration;
use support::*;

fn files_under(dir: &Path) -> Vec<String> {
    let mut found: Vec<String> = std::fs::read_dir(dir)
        .map(|items| {
            items
                .filter_map(Result::ok)
                .map(|item| item.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}

fn list_json(home: &Path, url: &str) -> serde_json::Value {
    let listed = run(lfc(home).args(["bundles", "list", "--format", "json", "--core", url]));
    assert_eq!(listed.code, 0, "{}", listed.stderr);
    serde_json::from_str(&listed.stdout).unwrap()
}

fn pull(home: &Path, url: &str, name: &str) -> Vec<u8> {
    let out = home.join(format!("{name}.pulled"));
    let pulled = run(lfc(home)
        .args(["bundles", "pull", name, "-o"])
        .arg(&out)
        .args(["--core", url]));
    assert_eq!(pulled.code, 0, "{}", pulled.stderr);
    std::fs::read(out).unwrap()
}

/// Start a PUT by hand and send `part` of the body slowly, without finishing it.
fn start_slow_upload(
    addr: std::net::SocketAddr,
    name: &str,
    body: &[u8],
    part: usize,
) -> TcpStream {
    let mut stream = TcpStream::connect(addr).unwrap();
    write!(
        stream,
        "PUT /api/v1/bundles/{name} HTTP/1.1\r\nHost: {addr}\r\nContent-Type: application/octet-stream\r\nContent-Length: {}\r\n\r\n",
        body.len()
    )
    .unwrap();
    for chunk in body[..part].chunks(256) {
        stream.write_all(chunk).unwrap();
        std::thread::sleep(Duration::from_millis(5));
    }
    stream
}

#[test]
fn killed_mid_upload_keeps_the_previous_version() {
    let home = tempfile::tempdir().unwrap();
    let data = home.path().join("core");
    let v1 = bundle_file(home.path(), "app", "1.0", &[], &[("app", &[])]);
    let v1_bytes = std::fs::read(&v1).unwrap();
    let v2_bytes = bundle_bytes("app", "2.0", &[], &[("app", &[])], 20_000);

    let mut core = CoreProcess::start(home.path(), &data, &["--no-auth"]);
    let pushed = run(lfc(home.path())
        .arg("push")
        .arg(&v1)
        .args(["--core", &core.url]));
    assert_eq!(pushed.code, 0, "{}", pushed.stderr);

    // Half of v2 arrives slowly, then the core dies with SIGKILL.
    let _stream = start_slow_upload(core.addr, "app", &v2_bytes, v2_bytes.len() / 2);
    core.kill();

    let core = CoreProcess::start(home.path(), &data, &["--no-auth"]);
    let listed = list_json(home.path(), &core.url);
    assert_eq!(listed.as_array().unwrap().len(), 1, "{listed}");
    assert_eq!(listed[0]["version"], "1.0");
    assert_eq!(pull(home.path(), &core.url, "app"), v1_bytes);
    assert!(files_under(&data.join("tmp")).is_empty());
    assert_eq!(files_under(&data.join("bundles")).len(), 1);

    // The store still works: v2 goes in whole.
    let v2 = home.path().join("app-2.0.bundle");
    std::fs::write(&v2, &v2_bytes).unwrap();
    let pushed = run(lfc(home.path())
        .arg("push")
        .arg(&v2)
        .args(["--core", &core.url]));
    assert_eq!(pushed.code, 0, "{}", pushed.stderr);
    assert_eq!(pull(home.path(), &core.url, "app"), v2_bytes);
}

#[test]
fn killed_during_a_burst_of_uploads_leaves_only_complete_bundles() {
    let home = tempfile::tempdir().unwrap();
    let data = home.path().join("core");
    let mut core = CoreProcess::start(home.path(), &data, &["--no-auth", "--quiet"]);
    let bodies: Vec<(String, Vec<u8>)> = (0..12)
        .map(|index| {
            let name = format!("b{index:02}");
            let machine = format!("m{index:02}");
            let bytes = bundle_bytes(&name, "1.0", &[], &[(&machine, &[])], 4_000);
            (name, bytes)
        })
        .collect();
    // Whole uploads racing the kill: some land, some are cut anywhere in between. Each sender
    // reports the uploads the core confirmed (2xx), which must survive the kill.
    let (confirmed_tx, confirmed) = std::sync::mpsc::channel::<String>();
    let senders: Vec<_> = bodies
        .iter()
        .cloned()
        .map(|(name, body)| {
            let addr = core.addr;
            let confirmed_tx = confirmed_tx.clone();
            std::thread::spawn(move || {
                let Ok(mut stream) = TcpStream::connect(addr) else {
                    return;
                };
                let head = format!(
                    "PUT /api/v1/bundles/{name} HTTP/1.1\r\nHost: {addr}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
                    body.len()
                );
                if stream.write_all(head.as_bytes()).is_err() || stream.write_all(&body).is_err() {
                    return;
                }
                let mut answer = Vec::new();
                let _ = stream.read_to_end(&mut answer);
                if answer.starts_with(b"HTTP/1.1 20") {
                    let _ = confirmed_tx.send(name);
                }
            })
        })
        .collect();
    drop(confirmed_tx);
    // Kill only once at least one upload has landed, so that there is something to check.
    let first = confirmed
        .recv_timeout(Duration::from_secs(30))
        .expect("no upload was confirmed within 30 s");
    core.kill();
    for sender in senders {
        let _ = sender.join();
    }
    let mut landed: Vec<String> = std::iter::once(first).chain(confirmed.try_iter()).collect();
    landed.sort();

    let core = CoreProcess::start(home.path(), &data, &["--no-auth", "--quiet"]);
    let listed = list_json(home.path(), &core.url);
    let listed = listed.as_array().unwrap();
    // Every listed bundle is complete and byte-identical to what was sent.
    for entry in listed {
        let name = entry["name"].as_str().unwrap();
        let sent = &bodies.iter().find(|(n, _)| n == name).unwrap().1;
        assert_eq!(&pull(home.path(), &core.url, name), sent, "{name}");
    }
    // Every confirmed upload is there after the restart.
    let names: Vec<&str> = listed.iter().filter_map(|e| e["name"].as_str()).collect();
    for name in &landed {
        assert!(
            names.contains(&name.as_str()),
            "{name} confirmed but lost: {names:?}"
        );
    }
    assert!(files_under(&data.join("tmp")).is_empty());
    assert_eq!(files_under(&data.join("bundles")).len(), listed.len());
}
