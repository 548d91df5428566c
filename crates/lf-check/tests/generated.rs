//! `lf_gen::clean_state_machine` and `lf_gen::clean_workspace` must check without a single
//! diagnostic (hints included): the language-server benchmark relies on it to measure what a
//! finished app costs, not a file full of errors.

use lf_check::{check_paths, Options, Report};
use std::path::PathBuf;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let dir = std::env::temp_dir().join(format!("lf-check-gen-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn total(report: &Report) -> usize {
    report.documents.iter().map(|d| d.diagnostics.len()).sum()
}

/// The first few diagnostics as `path:offset CODE message` lines, for failure messages.
fn first_few(report: &Report) -> String {
    let mut out = String::new();
    for document in &report.documents {
        for d in document.diagnostics.iter().take(10) {
            out.push_str(&format!(
                "{}:{} {} {}\n",
                document.path.display(),
                d.span.start,
                d.code,
                d.message
            ));
        }
    }
    out
}

/// Writes `text` as `<root>.lf` into a fresh folder and checks that folder.
fn check_machine(label: &str, root: &str, text: &str) -> Report {
    let dir = TempDir::new(label);
    std::fs::write(dir.0.join(format!("{root}.lf")), text).expect("write");
    let report = check_paths(std::slice::from_ref(&dir.0), Options::default()).expect("check");
    assert_eq!(
        report.files, 1,
        "{label}: the generated file was not checked"
    );
    report
}

fn assert_clean_machine(bytes: usize, seed: u64) {
    let root = format!("app_{seed}");
    let text = lf_gen::clean_state_machine(&root, bytes, seed);
    assert_eq!(
        text,
        lf_gen::clean_state_machine(&root, bytes, seed),
        "{bytes} B, seed {seed}: not deterministic"
    );
    let miss = text.len().abs_diff(bytes);
    assert!(
        miss * 10 <= bytes,
        "{bytes} B, seed {seed}: got {} bytes, more than 10% off",
        text.len()
    );
    let report = check_machine(&format!("{bytes}-{seed}"), &root, &text);
    assert_eq!(
        total(&report),
        0,
        "{bytes} B, seed {seed}: diagnostics in clean output:\n{}",
        first_few(&report)
    );
}

#[test]
fn small_clean_machines_have_no_diagnostics() {
    for seed in 0..12 {
        assert_clean_machine(2_000, seed);
    }
    for seed in 0..4 {
        assert_clean_machine(8_000 + seed as usize * 3_000, seed);
    }
}

#[test]
fn medium_clean_machines_have_no_diagnostics() {
    for seed in [1, 2, 3] {
        assert_clean_machine(50_000, seed);
    }
    for seed in [1, 7] {
        assert_clean_machine(200_000, seed);
    }
}

#[test]
fn large_clean_machine_has_no_diagnostics() {
    assert_clean_machine(2_000_000, 42);
}

#[test]
fn different_seeds_give_different_machines() {
    assert_ne!(
        lf_gen::clean_state_machine("app", 20_000, 1),
        lf_gen::clean_state_machine("app", 20_000, 2)
    );
}

/// The harness itself must see problems: the syntactic generator's output is full of them.
#[test]
fn unclean_output_is_reported() {
    let text = lf_gen::state_machine("noisy", 20_000, 1);
    let report = check_machine("noisy", "noisy", &text);
    assert!(total(&report) > 10, "{}", first_few(&report));
}

#[test]
fn clean_workspace_has_no_diagnostics() {
    let dir = TempDir::new("workspace");
    lf_gen::clean_workspace(&dir.0, 3, 4, 6_000, 9).expect("generate");
    let report = check_paths(std::slice::from_ref(&dir.0), Options::default()).expect("check");
    assert_eq!(report.files, 12);
    assert_eq!(report.bundles, 3);
    assert_eq!(total(&report), 0, "{}", first_few(&report));
    // It links across files and bundles, so the resolution is actually exercised.
    let text = std::fs::read_to_string(dir.0.join("bundle_2/sources/machine_2_3.lf"))
        .expect("generated file");
    assert!(text.contains(" <- machine_"), "no links in:\n{text}");
    let manifest = std::fs::read_to_string(dir.0.join("bundle_2/manifest.json")).expect("manifest");
    assert!(manifest.contains("bundle_"), "{manifest}");
}

/// A one-shot check that keeps no ASTs (`drop_syntax`, what `lfc check` runs) reports exactly
/// what a check that keeps them reports: every document, diagnostic, span, fix and related
/// location, on a noisy workspace (links across bundles, ~every rule firing), the reference
/// corpus, and a file that is not UTF-8 (whose parse is kept: its lossy text parses otherwise).
#[test]
fn dropping_the_syntax_changes_no_diagnostic() {
    let dir = TempDir::new("drop-syntax");
    lf_gen::workspace(&dir.0.join("noisy"), 3, 5, 6_000, 11).expect("generate");
    let sources = dir.0.join("noisy/bundle_0/sources");
    std::fs::write(sources.join("latin1.lf"), b"caf\xe9 { port done true }\n").expect("write");
    // Franka's corpus too, when it is there (`lf_test_support::missing_corpus` says so once).
    let mut paths = vec![dir.0.join("noisy")];
    if !lf_test_support::missing_corpus() {
        paths.push(lf_test_support::corpus("the_reference_platform"));
    }
    let check = |drop_syntax| {
        let options = Options {
            drop_tokens: true,
            drop_syntax,
            ..Options::default()
        };
        check_paths(&paths, options).expect("check")
    };
    let (kept, dropped) = (check(false), check(true));
    assert!(total(&kept) > 100, "{}", first_few(&kept));
    assert!(
        kept.documents
            .iter()
            .flat_map(|d| &d.diagnostics)
            .any(|d| d.code == lf_syntax::Code::LF0001),
        "the non-UTF-8 file is reported"
    );
    assert_eq!((kept.files, kept.bundles), (dropped.files, dropped.bundles));
    assert_eq!(kept.checked, dropped.checked);
    assert_eq!(kept.documents.len(), dropped.documents.len());
    for (a, b) in kept.documents.iter().zip(&dropped.documents) {
        assert_eq!(a.path, b.path);
        assert_eq!(a.text, b.text);
        assert_eq!(a.diagnostics, b.diagnostics, "{}", a.path.display());
    }
}
