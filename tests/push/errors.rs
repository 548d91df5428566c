//! Clear messages and non-zero exits for every way a push can fail.

mod support;

use support::*;

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

#[test]
fn unreachable_core() {
    let home = tempfile::tempdir().unwrap();
    let url = format!("http://127.0.0.1:{}", free_port());
    let file = bundle_file(home.path(), "app", "1.0", &[], &[("app", &[])]);
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &url]));
    assert_eq!(result.code, 2);
    assert!(
        result
            .stderr
            .contains(&format!("cannot reach the core at {url}")),
        "{}",
        result.stderr
    );
    assert!(
        result.stderr.contains("lfc core serve"),
        "{}",
        result.stderr
    );
}

#[test]
fn version_conflict_names_both_versions() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let new = bundle_file(home.path(), "app", "2.1", &[], &[("app", &[])]);
    let old = bundle_file(home.path(), "app", "2.0.9", &[], &[("app", &[])]);
    assert_eq!(
        run(lfc(home.path())
            .arg("push")
            .arg(&new)
            .args(["--core", &core.url]))
        .code,
        0
    );
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&old)
        .args(["--core", &core.url]));
    assert_eq!(result.code, 2);
    assert!(
        result
            .stderr
            .contains("has `app` version 2.1 installed and refuses to replace it with the older version 2.0.9"),
        "{}",
        result.stderr
    );
}

#[test]
fn inconsistent_bundle_lists_unresolved_links_and_dependencies() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let file = bundle_file(
        home.path(),
        "app",
        "1.0",
        &["fe_lib_robot"],
        &[("app", &["move_velocity", "apply_force"])],
    );
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url]));
    assert_eq!(result.code, 2);
    assert!(result.stderr.contains("HTTP 422"), "{}", result.stderr);
    assert!(
        result.stderr.contains("`app` links to `apply_force`"),
        "{}",
        result.stderr
    );
    assert!(
        result.stderr.contains("`app` links to `move_velocity`"),
        "{}",
        result.stderr
    );
    assert!(result.stderr.contains("fe_lib_robot"), "{}", result.stderr);
}

#[test]
fn remove_of_a_needed_bundle_says_who_needs_it() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let lib = bundle_file(home.path(), "lib", "1.0", &[], &[("grip", &[])]);
    let app = bundle_file(home.path(), "app", "1.0", &["lib"], &[("app", &["grip"])]);
    for file in [&lib, &app] {
        assert_eq!(
            run(lfc(home.path())
                .arg("push")
                .arg(file)
                .args(["--core", &core.url]))
            .code,
            0
        );
    }
    let refused = run(lfc(home.path()).args(["bundles", "remove", "lib", "--core", &core.url]));
    assert_eq!(refused.code, 2);
    assert!(
        refused.stderr.contains("`lib` is needed by `app`"),
        "{}",
        refused.stderr
    );
    let forced =
        run(lfc(home.path()).args(["bundles", "remove", "lib", "--force", "--core", &core.url]));
    assert_eq!(forced.code, 0, "{}", forced.stderr);
    assert!(
        forced.stderr.contains("app still depend"),
        "{}",
        forced.stderr
    );
}

#[test]
fn missing_and_wrong_token() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(
        home.path(),
        &home.path().join("core"),
        &["--token", "server-secret"],
    );
    let file = bundle_file(home.path(), "app", "1.0", &[], &[("app", &[])]);

    let none = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url]));
    assert_eq!(none.code, 2);
    assert!(
        none.stderr.contains("no or wrong token (HTTP 401)"),
        "{}",
        none.stderr
    );

    let wrong = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url])
        .env("LFC_TOKEN", "client-guess"));
    assert_eq!(wrong.code, 2);
    assert!(
        wrong.stderr.contains("no or wrong token (HTTP 403)"),
        "{}",
        wrong.stderr
    );
    for output in [&none.stderr, &none.stdout, &wrong.stderr, &wrong.stdout] {
        assert!(!output.contains("client-guess") && !output.contains("server-secret"));
    }

    let right = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url])
        .env("LFC_TOKEN", "server-secret"));
    assert_eq!(right.code, 0, "{}", right.stderr);
    assert!(!core.log().contains("server-secret"), "{}", core.log());
    assert!(
        core.log().contains("PUT /api/v1/bundles/app -> 201"),
        "{}",
        core.log()
    );
}

#[test]
fn too_big_for_the_core() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(
        home.path(),
        &home.path().join("core"),
        &["--no-auth", "--max-bundle-size", "4096"],
    );
    let file = home.path().join("big.bundle");
    std::fs::write(
        &file,
        bundle_bytes("big", "1.0", &[], &[("big", &[])], 64 * 1024),
    )
    .unwrap();
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url]));
    assert_eq!(result.code, 2);
    assert!(
        result.stderr.contains("too big for the core (HTTP 413)"),
        "{}",
        result.stderr
    );
    assert!(result.stderr.contains("4096"), "{}", result.stderr);
}

#[test]
fn a_file_that_is_not_a_bundle_is_refused_before_any_request() {
    let home = tempfile::tempdir().unwrap();
    let file = home.path().join("notes.bundle");
    std::fs::write(&file, b"not a tar").unwrap();
    let url = format!("http://127.0.0.1:{}", free_port());
    let result = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &url]));
    assert_eq!(result.code, 2);
    assert!(
        result.stderr.contains("is not a valid .bundle"),
        "{}",
        result.stderr
    );
    assert!(!result.stderr.contains("cannot reach"), "{}", result.stderr);
}

#[test]
fn core_serve_refuses_unsafe_settings() {
    let home = tempfile::tempdir().unwrap();
    let no_choice = run(lfc(home.path()).args(["core", "serve", "--listen", "127.0.0.1:0"]));
    assert_eq!(no_choice.code, 2);
    assert!(
        no_choice.stderr.contains("needs a token"),
        "{}",
        no_choice.stderr
    );

    let open = run(lfc(home.path()).args(["core", "serve", "--listen", "0.0.0.0:0", "--no-auth"]));
    assert_eq!(open.code, 2);
    assert!(
        open.stderr.contains("only allowed on a loopback"),
        "{}",
        open.stderr
    );
}

#[test]
fn insecure_warns_loudly() {
    let home = tempfile::tempdir().unwrap();
    let core = CoreProcess::start(home.path(), &home.path().join("core"), &["--no-auth"]);
    let result = run(lfc(home.path()).args(["bundles", "list", "--insecure", "--core", &core.url]));
    assert_eq!(result.code, 0, "{}", result.stderr);
    assert!(
        result.stderr.contains("WARNING: --insecure"),
        "{}",
        result.stderr
    );
}
