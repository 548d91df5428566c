//! `lfc graph --format html` in a real browser: headless Chromium opens the page from disk, with
//! no network (the page's CSP forbids every fetch), and the SVG that mermaid draws must name every
//! state of `examples/pick_and_place` and its root's ports. Chromium is Debian's `chromium`
//! (`.ci/run` installs it); without it the test says so and passes, except under CI=true.

use std::{
    path::{Path, PathBuf},
    process::Command,
};

const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../examples/pick_and_place/sources/pick_and_place.lf"
);

fn chromium() -> Option<PathBuf> {
    if let Some(path) = std::env::var_os("LFC_CHROMIUM") {
        return Some(PathBuf::from(path));
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .flat_map(|dir| ["chromium", "chromium-browser"].map(|name| dir.join(name)))
        .find(|candidate| candidate.is_file())
}

/// Chromium, or `None` after one line saying the test is skipped; under CI a missing Chromium
/// fails (`.ci/run` installs it).
fn required_chromium() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        assert!(
            std::env::var_os("CI").is_none(),
            "CI needs chromium (.ci/run installs it)"
        );
        eprintln!("SKIPPED: no chromium on PATH (set LFC_CHROMIUM or apt-get install chromium)");
    }
    found
}

/// The inside of the SVG mermaid drew into the page's diagram element.
fn drawn_svg(dom: &str) -> &str {
    dom.split_once("<div id=\"diagram\"")
        .and_then(|(_, rest)| rest.split_once("<svg"))
        .and_then(|(_, rest)| rest.split_once("</svg>"))
        .map(|(inside, _)| inside)
        .expect("mermaid drew an SVG into the page")
}

/// The page's DOM after its scripts ran (virtual time lets mermaid finish first), in a window
/// of `size` ("width,height").
fn rendered_dom(browser: &Path, page: &Path, profile: &Path, size: &str) -> String {
    let output = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--virtual-time-budget=20000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("--window-size={size}"))
        .arg("--dump-dom")
        .arg(format!("file://{}", page.display()))
        .output()
        .expect("run chromium");
    assert!(
        output.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("a UTF-8 DOM")
}

/// Every state name of the machine, root first.
fn state_names(state: &lf_syntax::ast::State, out: &mut Vec<String>) {
    out.push(state.name.text.clone());
    for child in state.children() {
        state_names(child, out);
    }
}

/// The text between tags, trimmed, without empty pieces.
fn texts(markup: &str) -> Vec<String> {
    markup
        .split('<')
        .filter_map(|piece| piece.split_once('>').map(|(_, text)| text.trim()))
        .filter(|text| !text.is_empty())
        .map(|text| {
            text.replace("&lt;", "<")
                .replace("&gt;", ">")
                .replace("&amp;", "&")
        })
        .collect()
}

#[test]
fn the_html_page_draws_every_state_in_chromium() {
    let Some(browser) = required_chromium() else {
        return;
    };
    let work = tempfile::tempdir().expect("a temporary folder");
    let page = work.path().join("pick_and_place.html");
    let status = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["graph", EXAMPLE, "--format", "html", "-o"])
        .arg(&page)
        .status()
        .expect("run lfc graph");
    assert!(status.success());
    let html = std::fs::read_to_string(&page).expect("the page was written");
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(
        !html.contains("src=\"http"),
        "the page loads nothing from a network"
    );

    let dom = rendered_dom(&browser, &page, &work.path().join("profile"), "1200,1000");
    let error = dom
        .split_once("<div id=\"error\"")
        .and_then(|(_, rest)| rest.split_once("</div>"))
        .map(|(inside, _)| inside.split_once('>').map_or("", |(_, text)| text))
        .expect("the error element");
    assert_eq!(error, "", "the page shows no error");
    let svg = drawn_svg(&dom);
    let labels = texts(svg);

    let source = std::fs::read_to_string(EXAMPLE).expect("the example");
    let parse = lf_syntax::parse(&source);
    let mut names = Vec::new();
    state_names(parse.file.root.as_ref().expect("a root"), &mut names);
    assert_eq!(names.len(), 6, "{names:?}");
    for name in &names {
        let link = format!("{name} ←");
        assert!(
            labels.iter().any(|l| l == name || l.starts_with(&link)),
            "no label for state `{name}` in the SVG: {labels:?}"
        );
    }
    // The root's ports, and the edge of `place`'s `error` port, which nothing connects.
    for text in ["Success", "Error", "error", "dropped"] {
        assert!(
            labels.iter().any(|l| l == text),
            "no `{text}` in the SVG: {labels:?}"
        );
    }
}

/// The coverage overlay's page (`--coverage`, from a run without the test that drops the part)
/// draws in Chromium with its counts and the port never taken.
#[test]
fn the_coverage_overlay_page_draws_in_chromium() {
    let Some(browser) = required_chromium() else {
        return;
    };
    let work = tempfile::tempdir().expect("a temporary folder");
    let json = work.path().join("coverage.json");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let status = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .current_dir(&root)
        .args(["test", "examples", "--coverage=json", "--coverage-out"])
        .arg(&json)
        .args(["--skip", "a part dropped on the way ends in Error"])
        .status()
        .expect("run lfc test");
    assert!(status.success());
    let page = work.path().join("covered.html");
    let status = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .current_dir(&root)
        .args(["graph", EXAMPLE, "--format", "html", "--coverage"])
        .arg(&json)
        .arg("-o")
        .arg(&page)
        .status()
        .expect("run lfc graph");
    assert!(status.success());
    let dom = rendered_dom(&browser, &page, &work.path().join("profile"), "1200,1000");
    let svg = drawn_svg(&dom);
    let labels = texts(svg);
    for text in ["watch_grip (3×)", "dropped (never)", "success (5×)"] {
        assert!(
            labels.iter().any(|l| l == text),
            "no `{text}` in the SVG: {labels:?}"
        );
    }
    // The overlay's classes reached the drawn states.
    assert!(svg.contains("covered"), "no covered state in the SVG");
}

/// The scale of the diagram's transform (`translate(…) scale(S)`), as the viewer set it.
fn diagram_scale(dom: &str) -> f64 {
    let style = dom
        .split_once("<div id=\"diagram\" style=\"")
        .and_then(|(_, rest)| rest.split_once('"'))
        .map(|(style, _)| style)
        .expect("the viewer styled the diagram");
    style
        .split_once("scale(")
        .and_then(|(_, rest)| rest.split_once(')'))
        .and_then(|(scale, _)| scale.parse().ok())
        .unwrap_or_else(|| panic!("no scale in `{style}`"))
}

#[test]
fn the_page_fits_the_diagram_to_the_window() {
    let Some(browser) = required_chromium() else {
        return;
    };
    let work = tempfile::tempdir().expect("a temporary folder");
    let page = work.path().join("pick_and_place.html");
    let status = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["graph", EXAMPLE, "--format", "html", "--output"])
        .arg(&page)
        .status()
        .expect("run lfc graph");
    assert!(status.success());
    // The diagram is ~800 px tall: a short window shrinks it, a tall one keeps it near 1:1.
    let small = diagram_scale(&rendered_dom(
        &browser,
        &page,
        &work.path().join("a"),
        "500,400",
    ));
    let large = diagram_scale(&rendered_dom(
        &browser,
        &page,
        &work.path().join("b"),
        "1400,2000",
    ));
    assert!(
        small < 0.5,
        "a 500×400 window shows the whole diagram: scale {small}"
    );
    assert!(
        large >= 1.0,
        "a tall window does not shrink it: scale {large}"
    );
}
