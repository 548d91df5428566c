//! The HTTP client against small test servers on loopback: retries on 503, no retries on 4xx,
//! malformed answers, and a server that stalls.

use axum::http::StatusCode;
use axum::response::IntoResponse;
use axum::routing::get;
use axum::Router;
use lf_upload::{CoreClient, HttpCore, HttpCoreOptions, NoProgress, RetryPolicy, UploadError};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Serve `app` on a free loopback port from a background thread (ends with the test process).
fn serve(app: Router) -> SocketAddr {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .enable_all()
            .build()
            .unwrap();
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
            tx.send(listener.local_addr().unwrap()).unwrap();
            axum::serve(listener, app).await.unwrap();
        });
    });
    rx.recv().unwrap()
}

fn client(addr: SocketAddr, attempts: u32) -> HttpCore {
    let options = HttpCoreOptions {
        retry: RetryPolicy {
            attempts,
            initial_backoff: Duration::from_millis(20),
            max_backoff: Duration::from_millis(100),
        },
        timeout: Duration::from_secs(5),
        ..HttpCoreOptions::default()
    };
    HttpCore::new(&format!("http://{addr}"), options).unwrap()
}

const HEALTH: &str = r#"{"status":"ok","api":"v1","server":"test","auth":false}"#;
const UNAVAILABLE: &str = r#"{"error":{"code":"busy","message":"try later","details":{}}}"#;

/// A server whose first `failures` answers are 503; counts every request.
fn flaky(failures: usize) -> (SocketAddr, Arc<AtomicUsize>) {
    let count = Arc::new(AtomicUsize::new(0));
    let seen = Arc::clone(&count);
    let handler = move || {
        let seen = Arc::clone(&seen);
        async move {
            if seen.fetch_add(1, Ordering::SeqCst) < failures {
                (StatusCode::SERVICE_UNAVAILABLE, UNAVAILABLE).into_response()
            } else {
                (
                    [(axum::http::header::CONTENT_TYPE, "application/json")],
                    HEALTH,
                )
                    .into_response()
            }
        }
    };
    let put_seen = Arc::clone(&count);
    let app = Router::new().route("/api/v1/health", get(handler)).route(
        "/api/v1/bundles/{name}",
        axum::routing::put(move |body: axum::body::Bytes| {
            let seen = Arc::clone(&put_seen);
            async move {
                if seen.fetch_add(1, Ordering::SeqCst) < failures {
                    return (StatusCode::SERVICE_UNAVAILABLE, UNAVAILABLE.to_owned()).into_response();
                }
                let answer = format!(
                    r#"{{"bundle":{{"name":"x","version":"1.0","installed_at":"now","size":{}}},"replaced":null}}"#,
                    body.len()
                );
                (StatusCode::CREATED, answer).into_response()
            }
        }),
    );
    (serve(app), count)
}

#[test]
fn retries_after_two_503_answers() {
    let (addr, count) = flaky(2);
    let health = client(addr, 4).health().unwrap();
    assert_eq!(health.api, "v1");
    assert_eq!(count.load(Ordering::SeqCst), 3);
}

#[test]
fn retries_an_upload_with_its_whole_body() {
    let (addr, count) = flaky(2);
    let body = vec![7u8; 100_000];
    let receipt = client(addr, 4).push("x", &body, &NoProgress).unwrap();
    assert_eq!(receipt.bundle.size, 100_000);
    assert_eq!(count.load(Ordering::SeqCst), 3);
}

#[test]
fn gives_up_after_the_last_attempt() {
    let (addr, count) = flaky(10);
    let error = client(addr, 3).health().unwrap_err();
    assert!(
        matches!(error, UploadError::Server { status: 503, .. }),
        "{error:?}"
    );
    assert_eq!(count.load(Ordering::SeqCst), 3);
    assert!(error.to_string().contains("try later"));
}

#[test]
fn does_not_retry_client_errors() {
    let count = Arc::new(AtomicUsize::new(0));
    let seen = Arc::clone(&count);
    let app = Router::new().route(
        "/api/v1/bundles",
        get(move || {
            seen.fetch_add(1, Ordering::SeqCst);
            async {
                (
                    StatusCode::FORBIDDEN,
                    r#"{"error":{"code":"forbidden","message":"the token is wrong","details":{}}}"#,
                )
            }
        }),
    );
    let error = client(serve(app), 4).list().unwrap_err();
    assert!(matches!(error, UploadError::Auth { status: 403, .. }));
    assert_eq!(count.load(Ordering::SeqCst), 1);
}

#[test]
fn malformed_answers_are_named() {
    let app = Router::new()
        .route("/api/v1/bundles", get(|| async { "<html>hello</html>" }))
        .route(
            "/api/v1/health",
            get(|| async { r#"{"status":"ok","api":"v7"}"# }),
        )
        .route(
            "/api/v1/bundles/{name}",
            get(|| async { (StatusCode::BAD_REQUEST, "plain text") }),
        );
    let client = client(serve(app), 1);
    let error = client.list().unwrap_err();
    assert!(
        matches!(error, UploadError::Malformed { status: 200, .. }),
        "{error:?}"
    );
    assert!(error.to_string().contains("malformed answer"), "{error}");
    assert!(error.to_string().contains("<html>"), "{error}");

    let error = client.health().unwrap_err();
    assert!(error.to_string().contains("v7"), "{error}");

    let error = client.pull("x").unwrap_err();
    assert!(
        matches!(error, UploadError::Malformed { status: 400, .. }),
        "{error:?}"
    );
}

#[test]
fn a_stalled_core_times_out() {
    let app = Router::new().route(
        "/api/v1/bundles",
        get(|| async {
            tokio::time::sleep(Duration::from_secs(30)).await;
            "late"
        }),
    );
    let addr = serve(app);
    let options = HttpCoreOptions {
        timeout: Duration::from_millis(300),
        retry: RetryPolicy {
            attempts: 2,
            initial_backoff: Duration::from_millis(10),
            max_backoff: Duration::from_millis(10),
        },
        ..HttpCoreOptions::default()
    };
    let started = Instant::now();
    let error = HttpCore::new(&format!("http://{addr}"), options)
        .unwrap()
        .list()
        .unwrap_err();
    assert!(matches!(error, UploadError::Timeout { .. }), "{error:?}");
    assert!(started.elapsed() < Duration::from_secs(5));
}

#[test]
fn the_token_is_sent_as_a_bearer_header() {
    let app = Router::new().route(
        "/api/v1/bundles",
        get(|headers: axum::http::HeaderMap| async move {
            let ok = headers
                .get("authorization")
                .and_then(|value| value.to_str().ok())
                == Some("Bearer s3cret");
            if ok {
                (StatusCode::OK, r#"{"bundles":[]}"#)
            } else {
                (
                    StatusCode::UNAUTHORIZED,
                    r#"{"error":{"code":"unauthorized","message":"no token","details":{}}}"#,
                )
            }
        }),
    );
    let addr = serve(app);
    let options = HttpCoreOptions {
        token: Some("s3cret".into()),
        ..HttpCoreOptions::default()
    };
    let core = HttpCore::new(&format!("http://{addr}"), options).unwrap();
    assert!(core.list().unwrap().is_empty());
    assert!(!core.describe().contains("s3cret"));
}
