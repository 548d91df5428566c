//! The core's behaviour through the real HTTP client: round trip, version rule, links,
//! dependencies, removal, auth, persistence and concurrency.

mod common;

use common::*;
use lf_core::Auth;
use lf_upload::{CoreClient, NoProgress, UploadError};

#[test]
fn push_list_pull_remove_round_trip() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Disabled);
    let client = client(&core, None);
    assert!(!client.health().unwrap().auth);

    let bytes = bundle("app", "1.0", &[], &[("app", &[]), ("helper", &[])]);
    let receipt = client.push("app", &bytes, &NoProgress).unwrap();
    assert_eq!(receipt.bundle.name, "app");
    assert_eq!(receipt.bundle.version, "1.0");
    assert_eq!(receipt.replaced, None);
    assert_eq!(receipt.bundle.size, bytes.len() as u64);

    let listed = client.list().unwrap();
    assert_eq!(listed.len(), 1);
    assert_eq!(listed[0].statemachines, ["app", "helper"]);
    assert!(
        listed[0].installed_at.ends_with('Z'),
        "{}",
        listed[0].installed_at
    );

    assert_eq!(client.pull("app").unwrap(), bytes);

    let removed = client.remove("app", false).unwrap();
    assert_eq!(removed.removed.version, "1.0");
    assert!(client.list().unwrap().is_empty());
    assert!(matches!(
        client.pull("app"),
        Err(UploadError::NotFound { .. })
    ));
    assert!(matches!(
        client.remove("app", false),
        Err(UploadError::NotFound { .. })
    ));
    // Only the index is left; the bundle file is gone.
    assert_eq!(files(data.path()), ["index.json"]);
}

#[test]
fn version_rule_same_or_newer_replaces_older_is_409() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Disabled);
    let client = client(&core, None);
    let push = |version: &str| {
        client.push(
            "app",
            &bundle("app", version, &[], &[("app", &[])]),
            &NoProgress,
        )
    };
    push("1.2").unwrap();
    // Numeric, not lexical: 1.10 is newer than 1.2.
    assert_eq!(push("1.10").unwrap().replaced.as_deref(), Some("1.2"));
    // The same version replaces.
    assert_eq!(push("1.10.0").unwrap().replaced.as_deref(), Some("1.10"));
    match push("1.9") {
        Err(UploadError::VersionConflict {
            installed,
            uploaded,
            ..
        }) => {
            assert_eq!(installed, "1.10.0");
            assert_eq!(uploaded, "1.9");
        }
        other => panic!("expected a version conflict, got {other:?}"),
    }
    let listed = client.list().unwrap();
    assert_eq!(listed[0].version, "1.10.0");
    assert_eq!(files(data.path()).len(), 2, "{:?}", files(data.path()));
}

#[test]
fn links_must_resolve_against_installed_bundles_and_itself() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Disabled);
    let client = client(&core, None);

    // Links inside the bundle itself resolve.
    let own = bundle("own", "1.0", &[], &[("a", &["b"]), ("b", &[])]);
    client.push("own", &own, &NoProgress).unwrap();

    let app = bundle("app", "1.0", &[], &[("app", &["move", "grip", "a"])]);
    match client.push("app", &app, &NoProgress) {
        Err(UploadError::Inconsistent { links, .. }) => {
            let targets: Vec<&str> = links.iter().map(|link| link.link.as_str()).collect();
            assert_eq!(targets, ["grip", "move"]);
            assert!(links.iter().all(|link| link.statemachine == "app"));
        }
        other => panic!("expected 422, got {other:?}"),
    }
    let error = client
        .push("app", &app, &NoProgress)
        .unwrap_err()
        .to_string();
    assert!(error.contains("`app` links to `grip`"), "{error}");

    let lib = bundle("lib", "1.0", &[], &[("move", &[]), ("grip", &[])]);
    client.push("lib", &lib, &NoProgress).unwrap();
    client.push("app", &app, &NoProgress).unwrap();

    // A new version of lib without `grip` would break app.
    let lib2 = bundle("lib", "2.0", &[], &[("move", &[])]);
    match client.push("lib", &lib2, &NoProgress) {
        Err(UploadError::Inconsistent {
            message, broken, ..
        }) => {
            assert!(message.contains("break"), "{message}");
            assert_eq!(broken, ["`app` (bundle `app`) links to `grip`"]);
        }
        other => panic!("expected 422, got {other:?}"),
    }

    // Removing lib is refused: app links into it.
    match client.remove("lib", false) {
        Err(UploadError::HasDependants { dependants, .. }) => assert_eq!(dependants, ["app"]),
        other => panic!("expected 409, got {other:?}"),
    }
    assert_eq!(client.list().unwrap().len(), 3);
    let removed = client.remove("lib", true).unwrap();
    assert_eq!(removed.dependants, ["app"]);
}

#[test]
fn dependencies_must_be_installed() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Disabled);
    let client = client(&core, None);
    let app = bundle("app", "1.0", &["lib", "tools"], &[("app", &[])]);
    match client.push("app", &app, &NoProgress) {
        Err(UploadError::Inconsistent { dependencies, .. }) => {
            assert_eq!(dependencies, ["lib", "tools"])
        }
        other => panic!("expected 422, got {other:?}"),
    }
    assert!(client.list().unwrap().is_empty());
    client
        .push(
            "lib",
            &bundle("lib", "1.0", &[], &[("l", &[])]),
            &NoProgress,
        )
        .unwrap();
    client
        .push(
            "tools",
            &bundle("tools", "1.0", &[], &[("t", &[])]),
            &NoProgress,
        )
        .unwrap();
    client.push("app", &app, &NoProgress).unwrap();
    match client.remove("tools", false) {
        Err(UploadError::HasDependants { dependants, .. }) => assert_eq!(dependants, ["app"]),
        other => panic!("expected 409, got {other:?}"),
    }
    // A bundle listing itself is not a missing dependency.
    client
        .push(
            "selfish",
            &bundle("selfish", "1.0", &["selfish"], &[("s", &[])]),
            &NoProgress,
        )
        .unwrap();
}

#[test]
fn auth_required_and_wrong_token() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Token("right-token".into()));
    let bytes = bundle("app", "1.0", &[], &[("app", &[])]);

    // Health needs no token and says that auth is on.
    assert!(client(&core, None).health().unwrap().auth);

    match client(&core, None).list() {
        Err(UploadError::Auth { status: 401, .. }) => {}
        other => panic!("expected 401, got {other:?}"),
    }
    let wrong = client(&core, Some("wrong-token"));
    match wrong.push("app", &bytes, &NoProgress) {
        Err(error @ UploadError::Auth { status: 403, .. }) => {
            let text = error.to_string();
            assert!(text.contains("no or wrong token"), "{text}");
            assert!(!text.contains("wrong-token") && !text.contains("right-token"));
        }
        other => panic!("expected 403, got {other:?}"),
    }
    assert!(files(data.path()).is_empty(), "{:?}", files(data.path()));

    let right = client(&core, Some("right-token"));
    right.push("app", &bytes, &NoProgress).unwrap();
    assert_eq!(right.list().unwrap().len(), 1);
}

#[test]
fn no_auth_is_refused_off_loopback() {
    let data = tempfile::tempdir().unwrap();
    let config = lf_core::CoreConfig::new(
        "0.0.0.0:0".parse().unwrap(),
        data.path().to_owned(),
        Auth::Disabled,
    );
    match lf_core::Background::start(config) {
        Err(error @ lf_core::CoreError::NoAuthOffLoopback(_)) => {
            assert!(error.to_string().contains("loopback"))
        }
        Err(other) => panic!("unexpected error {other}"),
        Ok(_) => panic!("an open core off loopback must not start"),
    }
}

#[test]
fn index_survives_a_restart() {
    let data = tempfile::tempdir().unwrap();
    let bytes = bundle("app", "1.0", &[], &[("app", &[])]);
    {
        let core = start(data.path(), Auth::Disabled);
        client(&core, None)
            .push("app", &bytes, &NoProgress)
            .unwrap();
    }
    let core = start(data.path(), Auth::Disabled);
    let client = client(&core, None);
    assert_eq!(client.list().unwrap()[0].version, "1.0");
    assert_eq!(client.pull("app").unwrap(), bytes);
}

#[test]
fn start_up_removes_interrupted_writes() {
    let data = tempfile::tempdir().unwrap();
    let bytes = bundle("app", "1.0", &[], &[("app", &[])]);
    {
        let core = start(data.path(), Auth::Disabled);
        client(&core, None)
            .push("app", &bytes, &NoProgress)
            .unwrap();
    }
    // What a crash can leave: a temporary file and a bundle file the index never named.
    std::fs::write(data.path().join("tmp/123.part"), b"half").unwrap();
    std::fs::write(data.path().join("bundles/app-zzz.bundle"), b"half").unwrap();
    let core = start(data.path(), Auth::Disabled);
    assert_eq!(core.ready.recovery.removed_temporary, 1);
    assert_eq!(core.ready.recovery.removed_orphans, 1);
    let client = client(&core, None);
    assert_eq!(client.pull("app").unwrap(), bytes);
    assert_eq!(files(data.path()).len(), 2, "{:?}", files(data.path()));
}

#[test]
fn a_damaged_index_stops_the_core_instead_of_wiping_it() {
    let data = tempfile::tempdir().unwrap();
    std::fs::write(data.path().join("index.json"), b"{not json").unwrap();
    let mut config = lf_core::CoreConfig::new(
        "127.0.0.1:0".parse().unwrap(),
        data.path().to_owned(),
        Auth::Disabled,
    );
    config.log_requests = false;
    match lf_core::Background::start(config) {
        Err(error) => assert!(error.to_string().contains("damaged"), "{error}"),
        Ok(_) => panic!("must not start on a damaged index"),
    }
    assert_eq!(
        std::fs::read(data.path().join("index.json")).unwrap(),
        b"{not json"
    );
}

#[test]
fn twenty_concurrent_pushes_all_land() {
    let data = tempfile::tempdir().unwrap();
    let core = start(data.path(), Auth::Disabled);
    let url = core.url().to_owned();
    let handles: Vec<_> = (0..20)
        .map(|index| {
            let url = url.clone();
            std::thread::spawn(move || {
                let name = format!("bundle_{index:02}");
                let machine = format!("machine_{index:02}");
                let bytes = bundle(&name, "1.0", &[], &[(&machine, &[])]);
                let client =
                    lf_upload::HttpCore::new(&url, lf_upload::HttpCoreOptions::default()).unwrap();
                client.push(&name, &bytes, &NoProgress).map(|_| ())
            })
        })
        .collect();
    for handle in handles {
        handle.join().unwrap().unwrap();
    }
    let listed = client(&core, None).list().unwrap();
    assert_eq!(listed.len(), 20);
    let names: Vec<String> = listed.into_iter().map(|bundle| bundle.name).collect();
    let expected: Vec<String> = (0..20).map(|index| format!("bundle_{index:02}")).collect();
    assert_eq!(names, expected);
    drop(core);
    // And the index on disk says the same after a restart.
    let core = start(data.path(), Auth::Disabled);
    assert_eq!(client(&core, None).list().unwrap().len(), 20);
}
