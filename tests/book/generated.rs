//! The generated reference pages are what `lfc reference` writes today (the CLI from clap, the
//! diagnostics from the code table), every code has its heading on its group's page, and every
//! subcommand and flag of `lfc --help` is in the CLI reference.

use crate::pages;
use std::path::Path;
use std::process::Command;

fn lfc(args: &[&str]) -> String {
    let output = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(args)
        .env("NO_COLOR", "1")
        .output()
        .expect("lfc runs");
    assert!(output.status.success(), "lfc {args:?}: {output:?}");
    String::from_utf8(output.stdout).expect("UTF-8 help")
}

#[test]
fn the_generated_pages_are_current() {
    let dir = tempfile::tempdir().expect("a scratch folder");
    lfc(&["reference", dir.path().to_str().expect("a UTF-8 path")]);
    let mut stale = Vec::new();
    let mut count = 0;
    for page in ["reference/cli.md"]
        .map(String::from)
        .into_iter()
        .chain(lf_syntax::codes::GROUPS.iter().map(|g| g.page()))
    {
        count += 1;
        let fresh = std::fs::read_to_string(dir.path().join(&page)).expect("a written page");
        let committed = std::fs::read_to_string(pages::src().join(&page)).unwrap_or_default();
        if fresh != committed {
            stale.push(page);
        }
    }
    assert_eq!(count, 7);
    assert!(
        stale.is_empty(),
        "stale generated pages {stale:?}: run `cargo run -p lfc -- reference docs/book/src`"
    );
}

#[test]
fn every_code_has_its_heading_on_its_page() {
    for &code in lf_syntax::Code::ALL {
        let path = pages::src().join(code.group().page());
        let page = pages::Page {
            text: std::fs::read_to_string(&path).expect("a diagnostics page"),
            path: path.clone(),
        };
        let ids = pages::ids(&page);
        assert!(
            ids.contains(&code.anchor()),
            "{code}: no #{} in {}",
            code.anchor(),
            path.display()
        );
        let heading = format!("## {code}: {}", code.title());
        assert!(page.text.contains(&heading), "{code}: no `{heading}`");
    }
}

/// The subcommand names and `--flags` that `lfc [SUBCOMMAND…] --help` lists.
fn help_names(help: &str) -> (Vec<String>, Vec<String>) {
    let mut commands = Vec::new();
    let mut flags = Vec::new();
    let mut section = "";
    for line in help.lines() {
        if !line.starts_with(' ') {
            section = line;
            continue;
        }
        let first = line.split_whitespace().next().unwrap_or("");
        if section.starts_with("Commands:") && first != "help" {
            commands.push(first.to_string());
        }
        for word in line.split_whitespace().take(3) {
            if let Some(flag) = word.strip_prefix("--") {
                let flag = flag.trim_end_matches(',');
                let flag = flag.split(['=', '<', ' ']).next().unwrap_or("");
                if !flag.is_empty() && flag != "help" && flag != "version" {
                    flags.push(format!("--{flag}"));
                }
            }
        }
    }
    (commands, flags)
}

#[test]
fn every_subcommand_and_flag_is_in_the_cli_reference() {
    let reference = std::fs::read_to_string(Path::new(&pages::src()).join("reference/cli.md"))
        .expect("reference/cli.md");
    let mut missing = Vec::new();
    let mut queue: Vec<Vec<String>> = vec![Vec::new()];
    let mut seen = 0;
    while let Some(path) = queue.pop() {
        let mut args: Vec<&str> = path.iter().map(String::as_str).collect();
        args.push("--help");
        let (commands, flags) = help_names(&lfc(&args));
        let name = format!("lfc {}", path.join(" "));
        let name = name.trim_end();
        if !path.is_empty() && !reference.contains(&format!("`{name}`")) {
            missing.push(name.to_string());
        }
        let section = reference
            .split_once(&format!("`{name}`\n"))
            .map(|(_, after)| after)
            .unwrap_or("");
        for flag in flags {
            seen += 1;
            if !path.is_empty() && !section.contains(&flag) {
                missing.push(format!("{name} {flag}"));
            }
        }
        for command in commands {
            let mut next = path.clone();
            next.push(command);
            queue.push(next);
        }
    }
    assert!(seen > 30, "only {seen} flags seen");
    assert!(missing.is_empty(), "not in reference/cli.md: {missing:?}");
}
