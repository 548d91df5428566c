//! `lfc fmt` end to end: exit code + stdout + stderr of the real binary, and the files after.

mod support;

use support::run;
use std::path::{Path, PathBuf};

const MESSY: &str = "m{port done result~=nil -- why\n}\n";
const TIDY: &str = "t {\n  port done true\n}\n";
const BROKEN: &str = "b {\n  port done\n}\n";

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lfc-fmt-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(dir.join("sub/m.lf"), MESSY).unwrap();
    std::fs::write(dir.join("t.lf"), TIDY).unwrap();
    std::fs::write(dir.join("b.lf"), BROKEN).unwrap();
    dir
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

#[test]
fn check_lists_and_changes_nothing() {
    let dir = workdir("check");
    insta::assert_snapshot!("check", run(&dir, &["fmt", "--check", "sub", "t.lf"]));
    assert_eq!(read(&dir, "sub/m.lf"), MESSY);
    insta::assert_snapshot!("diff", run(&dir, &["fmt", "--diff", "sub/m.lf"]));
    assert_eq!(read(&dir, "sub/m.lf"), MESSY);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn formats_in_place_and_refuses_errors() {
    let dir = workdir("write");
    insta::assert_snapshot!("write", run(&dir, &["fmt"]));
    assert_eq!(
        read(&dir, "sub/m.lf"),
        "m {\n  port done result ~= nil -- why\n}\n"
    );
    assert_eq!(read(&dir, "t.lf"), TIDY);
    assert_eq!(
        read(&dir, "b.lf"),
        BROKEN,
        "files with errors are left alone"
    );
    // No temp files are left behind.
    let leftovers: Vec<_> = std::fs::read_dir(dir.join("sub"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("tmp"))
        .collect();
    assert!(leftovers.is_empty());
    // A second run changes nothing.
    let again = run(&dir, &["fmt", "--check", "sub", "t.lf"]);
    assert!(again.starts_with("exit: 0"), "{again}");
    let missing = run(&dir, &["fmt", "nope.lf"]);
    assert!(missing.starts_with("exit: 2"), "{missing}");
    let _ = std::fs::remove_dir_all(&dir);
}
