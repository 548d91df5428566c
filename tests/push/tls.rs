//! `--ca-cert` against a core serving HTTPS with a self-signed certificate made here with rcgen;
//! without it the push fails with a clear TLS message.

mod support;

use support::*;

#[test]
fn ca_cert_trusts_a_self_signed_core() {
    let home = tempfile::tempdir().unwrap();
    let certified =
        rcgen::generate_simple_self_signed(vec!["127.0.0.1".to_owned(), "localhost".to_owned()])
            .unwrap();
    let cert = home.path().join("robot.pem");
    let key = home.path().join("robot.key");
    std::fs::write(&cert, certified.cert.pem()).unwrap();
    std::fs::write(&key, certified.signing_key.serialize_pem()).unwrap();

    let core = CoreProcess::start(
        home.path(),
        &home.path().join("core"),
        &[
            "--token",
            "t0ken",
            "--tls-cert",
            cert.to_str().unwrap(),
            "--tls-key",
            key.to_str().unwrap(),
        ],
    );
    assert!(core.url.starts_with("https://127.0.0.1:"), "{}", core.url);
    let file = bundle_file(home.path(), "app", "1.0", &[], &[("app", &[])]);

    let untrusted = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url])
        .env("LFC_TOKEN", "t0ken"));
    assert_eq!(untrusted.code, 2);
    assert!(
        untrusted.stderr.contains("TLS failure"),
        "{}",
        untrusted.stderr
    );
    assert!(
        untrusted.stderr.contains("--ca-cert"),
        "{}",
        untrusted.stderr
    );
    assert!(!untrusted.stderr.contains("t0ken"));

    let trusted = run(lfc(home.path())
        .arg("push")
        .arg(&file)
        .args(["--core", &core.url, "--ca-cert"])
        .arg(&cert)
        .env("LFC_TOKEN", "t0ken"));
    assert_eq!(trusted.code, 0, "{}", trusted.stderr);

    let insecure = run(lfc(home.path())
        .args(["bundles", "list", "--insecure", "--core", &core.url])
        .env("LFC_TOKEN", "t0ken"));
    assert_eq!(insecure.code, 0, "{}", insecure.stderr);
    assert!(insecure.stdout.contains("app"), "{}", insecure.stdout);
    assert!(insecure.stderr.contains("WARNING"), "{}", insecure.stderr);

    let bad_ca = home.path().join("empty.pem");
    std::fs::write(&bad_ca, "").unwrap();
    let unusable = run(lfc(home.path())
        .args(["bundles", "list", "--core", &core.url, "--ca-cert"])
        .arg(&bad_ca));
    assert_eq!(unusable.code, 2);
    assert!(
        unusable.stderr.contains("cannot use the CA certificate"),
        "{}",
        unusable.stderr
    );
}

/// Robots often have a self-signed certificate marked as a CA (what `openssl req -x509` makes),
/// which WebPKI refuses as a server certificate; `--ca-cert` pins it instead.
#[test]
fn ca_cert_pins_a_self_signed_ca_certificate() {
    let home = tempfile::tempdir().unwrap();
    let key_pair = rcgen::KeyPair::generate().unwrap();
    let mut params = rcgen::CertificateParams::new(vec!["robot.local".to_owned()]).unwrap();
    params.is_ca = rcgen::IsCa::Ca(rcgen::BasicConstraints::Unconstrained);
    let certificate = params.self_signed(&key_pair).unwrap();
    let cert = home.path().join("robot.pem");
    let key = home.path().join("robot.key");
    std::fs::write(&cert, certificate.pem()).unwrap();
    std::fs::write(&key, key_pair.serialize_pem()).unwrap();
    let core = CoreProcess::start(
        home.path(),
        &home.path().join("core"),
        &[
            "--no-auth",
            "--tls-cert",
            cert.to_str().unwrap(),
            "--tls-key",
            key.to_str().unwrap(),
        ],
    );
    let listed = run(lfc(home.path())
        .args(["bundles", "list", "--core", &core.url, "--ca-cert"])
        .arg(&cert));
    assert_eq!(listed.code, 0, "{}", listed.stderr);

    // A different certificate is still refused.
    let other = rcgen::generate_simple_self_signed(vec!["127.0.0.1".to_owned()]).unwrap();
    let other_pem = home.path().join("other.pem");
    std::fs::write(&other_pem, other.cert.pem()).unwrap();
    let refused = run(lfc(home.path())
        .args(["bundles", "list", "--core", &core.url, "--ca-cert"])
        .arg(&other_pem));
    assert_eq!(refused.code, 2);
    assert!(refused.stderr.contains("TLS failure"), "{}", refused.stderr);
}
