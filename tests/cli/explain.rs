//! `lfc explain`: every code's examples still give (the failing twin) and do not give (the
//! `_ok` twin) their code when checked as `lfc check` checks them (LF5016: as `lfc compile`
//! lowers them); docs/codes.md is what `lfc explain --markdown` generates; transcripts of the
//! terminal page piped and coloured, the list and a wrong code.

mod support;

use lf_check::Options;
use lf_syntax::Code;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../crates/lf-check/tests/fixtures");
const REPO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/..");

fn lf_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("fixture folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "lf"))
        .collect();
    files.sort();
    files
}

/// The codes `lfc check` reports for a fixture case (`group/case`), as its group's own test
/// checks it: a folder as a workspace (with `library/` on the library path when it has one),
/// a type fixture with the machines of `types/lib/`, others alone; `compile/` cases are also
/// lowered as `lfc compile` does.
fn codes_of(case: &str) -> BTreeSet<Code> {
    let group = case.split('/').next().unwrap_or("");
    let base = Path::new(FIXTURES).join(case);
    let (paths, lib_path) = if base.join("workspace").is_dir() {
        (vec![base.join("workspace")], vec![base.join("library")])
    } else if base.is_dir() {
        (vec![base], Vec::new())
    } else {
        let file = base.with_extension("lf");
        assert!(file.is_file(), "no fixture {}", file.display());
        let mut paths = vec![file];
        if group == "types" {
            paths.extend(lf_files(&Path::new(FIXTURES).join("types/lib")));
        }
        (paths, Vec::new())
    };
    let options = Options {
        lib_path,
        ..Options::default()
    };
    let report = lf_check::check_paths(&paths, options).expect("fixture loads");
    let mut codes: BTreeSet<Code> = report
        .documents
        .iter()
        .flat_map(|d| d.diagnostics.iter().map(|d| d.code))
        .collect();
    if group == "compile" {
        // The report lists only files with diagnostics; a compile fixture checks clean.
        for path in paths
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "lf"))
        {
            let text = std::fs::read_to_string(path).expect("fixture text");
            let parse = lf_syntax::parse(&text);
            if let Err(error) = lf_model::lower(&parse.file, &text) {
                codes.extend(error.diagnostics.iter().map(|d| d.code));
            }
        }
    }
    codes
}

#[test]
fn every_example_gives_its_code_and_its_twin_does_not() {
    let mut failures = Vec::new();
    for &code in Code::ALL {
        let example = code.explanation().example;
        if !codes_of(example).contains(&code) {
            failures.push(format!("{code}: `{example}` does not give it"));
        }
        let twin = format!("{example}_ok");
        if codes_of(&twin).contains(&code) {
            failures.push(format!("{code}: `{twin}` gives it"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_explanation_says_what_why_and_how() {
    for &code in Code::ALL {
        let prose = code.explanation();
        for (part, text) in [
            ("meaning", prose.meaning),
            ("why", prose.why),
            ("fix", prose.fix),
        ] {
            assert!(
                text.len() >= 20 && text.ends_with(['.', ')']),
                "{code} {part}: {text:?}"
            );
        }
    }
}

fn lfc(args: &[&str], env: &[(&str, &str)]) -> std::process::Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"));
    command.args(args).env_remove("NO_COLOR");
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("run lfc")
}

#[test]
fn docs_codes_md_is_generated_from_the_table() {
    let output = lfc(&["explain", "--markdown"], &[]);
    assert!(output.status.success());
    let generated = String::from_utf8(output.stdout).expect("UTF-8");
    let committed =
        std::fs::read_to_string(Path::new(REPO).join("docs/codes.md")).unwrap_or_default();
    // Not an assert_eq!: a diff of the whole file would drown the instruction.
    assert!(
        generated == committed,
        "docs/codes.md is stale: run `cargo run -p lfc -- explain --markdown > docs/codes.md`"
    );
    for &code in Code::ALL {
        assert!(
            generated.contains(&format!("\n### {code}\n")),
            "{code} missing"
        );
    }
}

#[test]
fn explain_pages_end_with_a_newline_and_colour_only_when_asked() {
    for &code in Code::ALL {
        let output = lfc(&["explain", code.as_str()], &[]);
        assert!(output.status.success(), "{code}");
        let text = String::from_utf8_lossy(&output.stdout);
        assert!(
            text.ends_with('\n') && !text.ends_with("\n\n"),
            "{code}: {text:?}"
        );
        // Piped (not a terminal): no escape sequences.
        assert!(!text.contains('\x1b'), "{code} is coloured when piped");
        for part in [
            "What it means",
            "Why it matters on the robot",
            "How to fix it",
            "Fails (",
            "Passes (",
        ] {
            assert!(text.contains(part), "{code} lacks {part}");
        }
    }
    let coloured = lfc(&["explain", "--color", "always", "LF1006"], &[]);
    assert!(String::from_utf8_lossy(&coloured.stdout).contains("\x1b[1;31mLF1006\x1b[0m"));
    // `--color auto` (the default) is plain when NO_COLOR is set, even if asked on a terminal.
    let plain = lfc(&["explain", "LF1006"], &[("NO_COLOR", "1")]);
    assert!(!String::from_utf8_lossy(&plain.stdout).contains('\x1b'));
}

#[test]
fn transcripts() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, args) in [
        ("explain_lf1006", &["explain", "LF1006"][..]),
        ("explain_lf5009_folder_example", &["explain", "lf5009"][..]),
        ("explain_lf0023_long_line_cut", &["explain", "LF0023"][..]),
        ("explain_list", &["explain"][..]),
        ("explain_unknown_code", &["explain", "LF9999"][..]),
    ] {
        insta::assert_snapshot!(name, support::run(dir, args));
    }
    insta::assert_snapshot!(
        "explain_lf1006_coloured",
        support::run(dir, &["explain", "--color", "always", "LF1006"]).replace('\x1b', "<ESC>")
    );
}
