//! `mdbook build` turns the book into HTML offline, with its search index, and headless
//! Chromium renders a page of it without script errors. mdbook is installed by `.ci/run`
//! (`cargo install --locked mdbook`); without it, or without Chromium, the test says so and
//! passes, except under CI=true.

use crate::pages::BOOK;
use std::path::PathBuf;
use std::process::Command;

fn tool(variable: &str, names: &[&str]) -> Option<PathBuf> {
    if let Some(path) = std::env::var_os(variable) {
        return Some(PathBuf::from(path));
    }
    let mut dirs: Vec<PathBuf> = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).collect())
        .unwrap_or_default();
    if let Some(home) = std::env::var_os("HOME") {
        dirs.push(PathBuf::from(home).join(".cargo/bin"));
    }
    dirs.iter()
        .flat_map(|dir| names.iter().map(move |name| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

fn required(what: &str) {
    assert!(
        std::env::var_os("CI").is_none(),
        "{what} is not installed (.ci/run installs it)"
    );
    eprintln!("skipped: {what} is not installed");
}

#[test]
fn the_book_builds_and_renders_in_chromium() {
    let Some(mdbook) = tool("LFC_MDBOOK", &["mdbook"]) else {
        return required("mdbook");
    };
    let out = tempfile::tempdir().expect("a scratch folder");
    let build = Command::new(&mdbook)
        .args(["build", BOOK, "--dest-dir"])
        .arg(out.path())
        .output()
        .expect("run mdbook");
    let log = String::from_utf8_lossy(&build.stderr);
    assert!(build.status.success(), "mdbook build failed:\n{log}");
    assert!(
        !log.contains("WARN") && !log.contains("ERROR"),
        "mdbook warned:\n{log}"
    );
    let page = out.path().join("tutorial.html");
    assert!(page.is_file(), "no tutorial.html");
    assert!(
        std::fs::read_dir(out.path())
            .expect("the built book")
            .filter_map(Result::ok)
            .any(|e| e.file_name().to_string_lossy().starts_with("searchindex")),
        "no search index"
    );

    let Some(browser) = tool("LFC_CHROMIUM", &["chromium", "chromium-browser"]) else {
        return required("chromium");
    };
    let profile = tempfile::tempdir().expect("a browser profile");
    let output = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--enable-logging=stderr",
            "--virtual-time-budget=5000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    let dom = String::from_utf8_lossy(&output.stdout);
    let console = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "chromium failed:\n{console}");
    let errors: Vec<&str> = console
        .lines()
        .filter(|l| l.contains("Uncaught") || (l.contains("CONSOLE") && l.contains("rror")))
        .collect();
    assert!(errors.is_empty(), "script errors:\n{}", errors.join("\n"));
    // The page's own text and the sidebar that mdBook's script fills in.
    assert!(dom.contains("Tutorial"), "no page text in the DOM");
    assert!(
        dom.contains("chapter-item"),
        "the table of contents did not render"
    );
}
