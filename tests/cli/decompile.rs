//! `lfc decompile` run as a real binary: JSON and `.bundle` back to sources, rebuilds, and
//! hostile archives rejected without writing anything outside the output folder.

mod support;
use support::{lfc, run_ok};

use std::path::{Path, PathBuf};
use std::process::Command;

fn scratch(name: &str) -> PathBuf {
    support::scratch("decompile-cli", name)
}

fn corpus() -> PathBuf {
    lf_test_support::corpus_root()
}

/// Every path under `dir`, relative, sorted.
fn tree(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(current) = stack.pop() {
        for entry in std::fs::read_dir(&current).unwrap() {
            let path = entry.unwrap().path();
            out.push(path.strip_prefix(dir).unwrap().display().to_string());
            if path.is_dir() && !path.is_symlink() {
                stack.push(path);
            }
        }
    }
    out.sort();
    out
}

/// The measure_beer 5.3.0 `.bundle` rebuilt from the corpus members.
fn measure_beer_bundle() -> Vec<u8> {
    let dir = corpus().join("measure_beer/5.3.0/extracted");
    let manifest =
        serde_json::from_slice(&std::fs::read(dir.join("manifest.json")).unwrap()).unwrap();
    let mut state_machines = Vec::new();
    for entry in std::fs::read_dir(dir.join("statemachines")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_str().unwrap().to_string();
        state_machines.push((name, std::fs::read(&path).unwrap()));
    }
    let resources = lf_model::folder::resources(&dir.join("resources")).unwrap();
    lf_model::bundle::write(&lf_model::bundle::BundleContents {
        manifest,
        state_machines,
        resources,
    })
    .unwrap()
}

#[test]
fn json_decompiles_to_source_that_compiles_back() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let dir = scratch("json");
    for version in ["5.2.0", "5.3.0"] {
        let statemachines = corpus()
            .join("measure_beer")
            .join(version)
            .join("extracted/statemachines");
        for name in ["measure_beer", "fe_lib_weight__wait"] {
            let json_path = statemachines.join(format!("{name}.json"));
            let output = run_ok(lfc().arg("decompile").arg(&json_path));
            let source = dir.join(format!("{name}.lf"));
            std::fs::write(&source, &output.stdout).unwrap();
            let compiled = run_ok(lfc().arg("compile").arg(&source));
            let original: serde_json::Value =
                serde_json::from_slice(&std::fs::read(&json_path).unwrap()).unwrap();
            let again: serde_json::Value = serde_json::from_slice(&compiled.stdout).unwrap();
            assert_eq!(again, original, "{version} {name}");
        }
    }
    let out = dir.join("out");
    run_ok(
        lfc()
            .arg("decompile")
            .arg(corpus().join("measure_beer/5.3.0/extracted/statemachines/measure_beer.json"))
            .arg("-o")
            .arg(&out),
    );
    assert_eq!(tree(&out), ["measure_beer.lf"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bundle_decompiles_to_a_source_bundle_and_rebuilds_to_the_same_bytes() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let dir = scratch("bundle");
    let franka = dir.join("franka.bundle");
    std::fs::write(&franka, measure_beer_bundle()).unwrap();
    run_ok(lfc().arg("decompile").arg(&franka));
    let folder = dir.join("measure_beer");
    assert_eq!(
        tree(&folder),
        [
            "manifest.json",
            "resources",
            "resources/logo.svg",
            "sources",
            "sources/fe_lib_weight__wait.lf",
            "sources/measure_beer.lf"
        ]
    );
    // Rebuilt: the same manifest and resources, equal JSON values.
    run_ok(lfc().arg("bundle").arg(&folder));
    let rebuilt = std::fs::read(dir.join("measure_beer.bundle")).unwrap();
    let limits = lf_model::bundle::Limits::default();
    let original = lf_model::bundle::read(&std::fs::read(&franka).unwrap(), &limits).unwrap();
    let again = lf_model::bundle::read(&rebuilt, &limits).unwrap();
    assert_eq!(again.manifest, original.manifest);
    assert_eq!(again.resources, original.resources);
    for (name, bytes) in &original.state_machines {
        let a: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        let b: serde_json::Value =
            serde_json::from_slice(again.state_machine(name).unwrap()).unwrap();
        assert_eq!(a, b, "{name}");
    }
    // An lfc-built bundle decompiled and rebuilt gives the same bytes.
    let second = dir.join("rebuild/measure_beer");
    run_ok(
        lfc()
            .arg("decompile")
            .arg(dir.join("measure_beer.bundle"))
            .arg("-o")
            .arg(&second),
    );
    let second_bundle = dir.join("second.bundle");
    run_ok(
        lfc()
            .arg("bundle")
            .arg(&second)
            .arg("-o")
            .arg(&second_bundle),
    );
    assert_eq!(std::fs::read(&second_bundle).unwrap(), rebuilt);
    // Refuses to decompile into a folder that is not empty.
    let output = lfc().arg("decompile").arg(&franka).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr).contains("not empty"));
    std::fs::remove_dir_all(&dir).unwrap();
}

// Hostile archives, built by hand.

fn raw_header(name: &[u8], size: u64, typeflag: u8) -> Vec<u8> {
    let mut h = vec![0u8; 512];
    h[..name.len()].copy_from_slice(name);
    h[100..108].copy_from_slice(b"0000664\0");
    h[108..116].copy_from_slice(b"0000000\0");
    h[116..124].copy_from_slice(b"0000000\0");
    h[124..136].copy_from_slice(format!("{size:011o}\0").as_bytes());
    h[136..148].copy_from_slice(b"00000000000\0");
    h[156] = typeflag;
    if typeflag == b'2' {
        h[157..168].copy_from_slice(b"/etc/passwd");
    }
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
        let size = if *typeflag == b'0' {
            data.len() as u64
        } else {
            0
        };
        out.extend(raw_header(name, size, *typeflag));
        if *typeflag == b'0' {
            out.extend_from_slice(data);
            out.resize(out.len().div_ceil(512) * 512, 0);
        }
    }
    out.extend([0u8; 1024]);
    out
}

/// gzip through the system `gzip` (any valid encoder will do for these tests).
fn gzip(data: &[u8]) -> Vec<u8> {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new("gzip")
        .arg("-c")
        .arg("-1")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let data = data.to_vec();
    let writer = std::thread::spawn(move || stdin.write_all(&data).unwrap());
    let output = child.wait_with_output().unwrap();
    writer.join().unwrap();
    output.stdout
}

const MANIFEST: &[u8] = br#"{"dependencies":[],"version":"1.0","name":"evil"}"#;

fn hostile(inner: &[(&[u8], &[u8], u8)]) -> Vec<u8> {
    raw_tar(&[(b"content", &gzip(&raw_tar(inner)), b'0')])
}

/// Decompiles `bytes` into `<scratch>/work/out` and checks that nothing at all was written.
fn rejected(name: &str, bytes: &[u8], expect: &str) {
    let dir = scratch(name);
    let work = dir.join("work");
    std::fs::create_dir_all(&work).unwrap();
    let file = work.join("evil.bundle");
    std::fs::write(&file, bytes).unwrap();
    let before = tree(&dir);
    let output = lfc()
        .arg("decompile")
        .arg(&file)
        .arg("-o")
        .arg(work.join("out"))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(2), "{name}: {stderr}");
    assert!(stderr.contains(expect), "{name}: {stderr}");
    assert_eq!(tree(&dir), before, "{name}: nothing written");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn hostile_and_broken_archives_are_rejected_without_writing() {
    let inner = raw_tar(&[(b"manifest.json", MANIFEST, b'0')]);
    let mut corrupt = gzip(&inner);
    let middle = corrupt.len() / 2;
    corrupt[middle] ^= 0xff;
    rejected("gzip", &raw_tar(&[(b"content", &corrupt, b'0')]), "gzip");
    let long = raw_tar(&[
        (b"manifest.json", MANIFEST, b'0'),
        (b"resources/a", &[1u8; 3000], b'0'),
    ]);
    rejected(
        "truncated",
        &raw_tar(&[(b"content", &gzip(&long[..2000]), b'0')]),
        "truncated",
    );
    rejected(
        "dotdot",
        &hostile(&[
            (b"manifest.json", MANIFEST, b'0'),
            (b"../../x", b"boom", b'0'),
        ]),
        "outside the bundle",
    );
    rejected(
        "absolute",
        &hostile(&[
            (b"manifest.json", MANIFEST, b'0'),
            (b"/tmp/x", b"boom", b'0'),
        ]),
        "absolute path",
    );
    rejected(
        "symlink",
        &hostile(&[
            (b"manifest.json", MANIFEST, b'0'),
            (b"resources/link", b"", b'2'),
        ]),
        "symbolic link",
    );
    let big = vec![0u8; 100 * 1000 * 1000];
    rejected(
        "big",
        &hostile(&[
            (b"manifest.json", MANIFEST, b'0'),
            (b"resources/big", &big, b'0'),
        ]),
        "over the limit",
    );
    rejected(
        "garbage",
        b"this is not a tar file at all",
        "not a usable .bundle",
    );
}

#[test]
fn broken_json_is_reported_with_its_place() {
    let dir = scratch("broken-json");
    let syntax = dir.join("a.json");
    std::fs::write(&syntax, "{\n  \"parameter\": ,\n}").unwrap();
    let output = lfc().arg("decompile").arg(&syntax).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("line 2, column"), "{stderr}");
    let schema = dir.join("b.json");
    std::fs::write(
        &schema,
        r#"{"parameter":null,"state":{"entry":null,"variableType":{"structType":{}},"children":{},"exit":null,"connections":[],"actions":[],"ports":[{"condition":null,"priority":-1,"name":"p"}],"resultType":{"structType":{}},"parameterType":{"structType":{}},"first":null},"clientData":{}}"#,
    )
    .unwrap();
    let output = lfc().arg("decompile").arg(&schema).output().unwrap();
    assert_eq!(output.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(stderr.contains("state.ports[0].priority"), "{stderr}");
    assert!(output.stdout.is_empty());
    std::fs::remove_dir_all(&dir).unwrap();
}
