//! The HTTP server (axum on tokio): routes, body limits, logging, plain and TLS listeners.

use crate::api::ApiError;
use crate::auth::Auth;
use crate::store::{not_found, Recovery, Store, StoreError};
use crate::validate;
use axum::body::Body;
use axum::extract::{Path, RawQuery, Request, State};
use axum::http::{header, HeaderMap, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use http_body_util::BodyExt;
use lf_model::bundle::Limits;
use serde_json::json;
use std::future::Future;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

/// The default `--listen` address: loopback only.
pub const DEFAULT_LISTEN: &str = "127.0.0.1:7878";
/// The default upload limit (64 MiB).
pub const DEFAULT_MAX_BUNDLE_SIZE: u64 = 64 * 1024 * 1024;
/// The default limit of members in a bundle's inner tar.
pub const DEFAULT_MAX_MEMBERS: usize = 10_000;

/// A certificate chain and private key (PEM files) to serve HTTPS.
#[derive(Clone, Debug)]
pub struct TlsFiles {
    pub cert: PathBuf,
    pub key: PathBuf,
}

#[derive(Clone, Debug)]
pub struct CoreConfig {
    pub listen: SocketAddr,
    pub data: PathBuf,
    pub auth: Auth,
    pub max_bundle_size: u64,
    pub max_members: usize,
    pub tls: Option<TlsFiles>,
    /// Log one line per request to stderr.
    pub log_requests: bool,
}

impl CoreConfig {
    pub fn new(listen: SocketAddr, data: PathBuf, auth: Auth) -> Self {
        CoreConfig {
            listen,
            data,
            auth,
            max_bundle_size: DEFAULT_MAX_BUNDLE_SIZE,
            max_members: DEFAULT_MAX_MEMBERS,
            tls: None,
            log_requests: true,
        }
    }

    /// Refuse settings that would expose an open core.
    pub fn validate(&self) -> Result<(), CoreError> {
        match &self.auth {
            Auth::Disabled if !self.listen.ip().is_loopback() => {
                Err(CoreError::NoAuthOffLoopback(self.listen))
            }
            Auth::Token(token) if token.trim().is_empty() => Err(CoreError::EmptyToken),
            _ => Ok(()),
        }
    }

    fn limits(&self) -> Limits {
        Limits {
            max_member_size: self.max_bundle_size,
            max_members: self.max_members,
            max_unpacked_size: self
                .max_bundle_size
                .saturating_mul(4)
                .max(256 * 1024 * 1024),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum CoreError {
    #[error(
        "--no-auth is only allowed on a loopback address, not {0}; give a token with --token \
         (or LFC_TOKEN)"
    )]
    NoAuthOffLoopback(SocketAddr),
    #[error("the token is empty")]
    EmptyToken,
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        addr: SocketAddr,
        #[source]
        source: std::io::Error,
    },
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("TLS setup failed: {0}")]
    Tls(String),
    #[error("the server failed: {0}")]
    Io(#[from] std::io::Error),
}

/// What a started core tells its caller.
#[derive(Debug)]
pub struct Ready {
    pub addr: SocketAddr,
    pub url: String,
    pub recovery: Recovery,
}

struct AppState {
    store: Mutex<Store>,
    auth: Auth,
    limits: Limits,
    max_bundle_size: u64,
    log_requests: bool,
}

impl AppState {
    fn store(&self) -> MutexGuard<'_, Store> {
        // The in-memory index only changes after a successful disk commit, so a panic while
        // holding the lock cannot leave it half-updated.
        self.store
            .lock()
            .unwrap_or_else(|poisoned| poisoned.into_inner())
    }
}

/// Open the store and bind the listener; the returned future serves until `shutdown` resolves.
pub async fn start(
    config: CoreConfig,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> Result<(Ready, impl Future<Output = Result<(), CoreError>>), CoreError> {
    config.validate()?;
    let (store, recovery) = Store::open(&config.data)?;
    let acceptor = match &config.tls {
        Some(files) => Some(crate::tls::acceptor(files)?),
        None => None,
    };
    let listener = tokio::net::TcpListener::bind(config.listen)
        .await
        .map_err(|source| CoreError::Bind {
            addr: config.listen,
            source,
        })?;
    let addr = listener.local_addr()?;
    let scheme = if acceptor.is_some() { "https" } else { "http" };
    let ready = Ready {
        addr,
        url: format!("{scheme}://{addr}"),
        recovery,
    };
    let state = Arc::new(AppState {
        store: Mutex::new(store),
        auth: config.auth.clone(),
        limits: config.limits(),
        max_bundle_size: config.max_bundle_size,
        log_requests: config.log_requests,
    });
    let app = router(state);
    let serving = async move {
        match acceptor {
            Some(acceptor) => crate::tls::serve(listener, acceptor, app, shutdown).await,
            None => axum::serve(listener, app)
                .with_graceful_shutdown(shutdown)
                .await
                .map_err(CoreError::Io),
        }
    };
    Ok((ready, serving))
}

/// Run a core on a new tokio runtime until Ctrl-C or SIGTERM; `on_ready` runs once it listens.
pub fn run(config: CoreConfig, on_ready: impl FnOnce(&Ready)) -> Result<(), CoreError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    runtime.block_on(async move {
        let (ready, serving) = start(config, shutdown_signal()).await?;
        on_ready(&ready);
        serving.await
    })
}

async fn shutdown_signal() {
    let ctrl_c = async {
        let _ = tokio::signal::ctrl_c().await;
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut signal) => {
                signal.recv().await;
            }
            Err(_) => std::future::pending::<()>().await,
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        _ = ctrl_c => {},
        _ = terminate => {},
    }
}

/// A core running on its own thread (for tests and embedding); stopped when dropped.
pub struct Background {
    pub ready: Ready,
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    thread: Option<std::thread::JoinHandle<Result<(), CoreError>>>,
}

impl Background {
    pub fn start(config: CoreConfig) -> Result<Background, CoreError> {
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let thread = std::thread::spawn(move || {
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .worker_threads(2)
                .enable_all()
                .build()?;
            runtime.block_on(async move {
                let started = start(config, async {
                    let _ = stopped.await;
                })
                .await;
                match started {
                    Ok((ready, serving)) => {
                        let _ = ready_tx.send(Ok(ready));
                        serving.await
                    }
                    Err(error) => {
                        let _ = ready_tx.send(Err(error));
                        Ok(())
                    }
                }
            })
        });
        match ready_rx.recv() {
            Ok(Ok(ready)) => Ok(Background {
                ready,
                stop: Some(stop),
                thread: Some(thread),
            }),
            Ok(Err(error)) => Err(error),
            Err(_) => match thread.join() {
                Ok(Err(error)) => Err(error),
                _ => Err(CoreError::Io(std::io::Error::other(
                    "the core thread stopped",
                ))),
            },
        }
    }

    pub fn url(&self) -> &str {
        &self.ready.url
    }
}

impl Drop for Background {
    fn drop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn router(state: Arc<AppState>) -> Router {
    let protected = Router::new()
        .route("/api/v1/bundles", get(list_bundles))
        .route(
            "/api/v1/bundles/{name}",
            get(get_bundle).put(put_bundle).delete(delete_bundle),
        )
        .route_layer(middleware::from_fn_with_state(
            Arc::clone(&state),
            require_auth,
        ));
    Router::new()
        .route("/api/v1/health", get(health))
        .merge(protected)
        .fallback(|| async {
            ApiError::new(StatusCode::NOT_FOUND, "not_found", "no such endpoint")
        })
        .method_not_allowed_fallback(|| async {
            ApiError::new(
                StatusCode::METHOD_NOT_ALLOWED,
                "method_not_allowed",
                "this endpoint does not support that method",
            )
        })
        .layer(middleware::from_fn_with_state(
            Arc::clone(&state),
            log_request,
        ))
        .with_state(state)
}

/// One line per request: method, path, status. Never headers, so never the token.
async fn log_request(State(state): State<Arc<AppState>>, request: Request, next: Next) -> Response {
    let method = request.method().clone();
    let path = request.uri().path().to_owned();
    let response = next.run(request).await;
    if state.log_requests {
        eprintln!(
            "lfc core: {method} {path} -> {}",
            response.status().as_u16()
        );
    }
    response
}

async fn require_auth(
    State(state): State<Arc<AppState>>,
    request: Request,
    next: Next,
) -> Response {
    match state.auth.check(request.headers()) {
        Ok(()) => next.run(request).await,
        Err(error) => error.into_response(),
    }
}

async fn health(State(state): State<Arc<AppState>>) -> Response {
    Json(json!({
        "status": "ok",
        "api": "v1",
        "server": concat!("lfc-core ", env!("CARGO_PKG_VERSION")),
        "auth": state.auth.enabled(),
        "max_bundle_size": state.max_bundle_size,
    }))
    .into_response()
}

async fn list_bundles(State(state): State<Arc<AppState>>) -> Response {
    let bundles = state.store().list();
    Json(json!({ "bundles": bundles })).into_response()
}

fn bundle_name(
    path: Result<Path<String>, axum::extract::rejection::PathRejection>,
) -> Result<String, ApiError> {
    let Path(name) = path.map_err(|rejection| {
        ApiError::bad_request(
            "invalid_name",
            format!("bad bundle name in the path: {rejection}"),
        )
    })?;
    if !validate::valid_name(&name) {
        return Err(ApiError::bad_request(
            "invalid_name",
            format!(
                "`{name}` is not a bundle name (1-128 of A-Z a-z 0-9 _ . -, not starting with . or -)"
            ),
        ));
    }
    Ok(name)
}

async fn get_bundle(
    State(state): State<Arc<AppState>>,
    path: Result<Path<String>, axum::extract::rejection::PathRejection>,
) -> Result<Response, ApiError> {
    let name = bundle_name(path)?;
    let state = Arc::clone(&state);
    let (version, bytes) = blocking(move || {
        let store = state.store();
        let entry = store.get(&name).cloned().ok_or_else(|| not_found(&name))?;
        let bytes = store
            .read_bundle(&entry)
            .map_err(|error| ApiError::internal(error.to_string()))?;
        Ok((entry.version, bytes))
    })
    .await?;
    let mut response =
        ([(header::CONTENT_TYPE, "application/octet-stream")], bytes).into_response();
    if let Ok(value) = version.parse() {
        response.headers_mut().insert("x-lfc-bundle-version", value);
    }
    Ok(response)
}

async fn put_bundle(
    State(state): State<Arc<AppState>>,
    path: Result<Path<String>, axum::extract::rejection::PathRejection>,
    headers: HeaderMap,
    body: Body,
) -> Result<Response, ApiError> {
    let name = bundle_name(path)?;
    let bytes = read_limited(body, &headers, state.max_bundle_size).await?;
    let state = Arc::clone(&state);
    let installed = blocking(move || {
        let candidate = validate::check(&name, &bytes, &state.limits)?;
        state.store().install(&candidate, &bytes)
    })
    .await?;
    let status = if installed.replaced.is_some() {
        StatusCode::OK
    } else {
        StatusCode::CREATED
    };
    Ok((
        status,
        Json(json!({ "bundle": installed.info, "replaced": installed.replaced })),
    )
        .into_response())
}

async fn delete_bundle(
    State(state): State<Arc<AppState>>,
    path: Result<Path<String>, axum::extract::rejection::PathRejection>,
    RawQuery(query): RawQuery,
) -> Result<Response, ApiError> {
    let name = bundle_name(path)?;
    let force = query
        .as_deref()
        .unwrap_or_default()
        .split('&')
        .any(|pair| matches!(pair, "force=true" | "force=1" | "force"));
    let state = Arc::clone(&state);
    let (removed, dependants) = blocking(move || state.store().remove(&name, force)).await?;
    Ok(Json(json!({ "removed": removed, "dependants": dependants })).into_response())
}

/// Run store work off the async threads.
async fn blocking<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(work)
        .await
        .map_err(|error| ApiError::internal(format!("the request handler failed: {error}")))?
}

/// The whole body, or 413 beyond `limit`. A declared oversize body is drained (up to a bound)
/// before answering so that the client reads the 413 instead of a reset connection.
async fn read_limited(body: Body, headers: &HeaderMap, limit: u64) -> Result<Vec<u8>, ApiError> {
    let too_large = || {
        ApiError::new(
            StatusCode::PAYLOAD_TOO_LARGE,
            "too_large",
            format!("the bundle is larger than this core's limit of {limit} bytes"),
        )
        .with_details(json!({ "limit": limit }))
    };
    let declared = headers
        .get(header::CONTENT_LENGTH)
        .and_then(|value| value.to_str().ok())
        .and_then(|value| value.parse::<u64>().ok());
    let mut body = body;
    if declared.is_some_and(|length| length > limit) {
        let drain_bound = limit.saturating_add(16 * 1024 * 1024);
        let mut drained = 0u64;
        let drain = async {
            // Stop when the client pauses: it may be waiting for this answer.
            while let Ok(Some(Ok(frame))) =
                tokio::time::timeout(Duration::from_secs(1), body.frame()).await
            {
                if let Some(data) = frame.data_ref() {
                    drained += data.len() as u64;
                    if drained > drain_bound {
                        break;
                    }
                }
            }
        };
        let _ = tokio::time::timeout(Duration::from_secs(30), drain).await;
        return Err(too_large());
    }
    let mut bytes = Vec::with_capacity(declared.unwrap_or(0).min(limit) as usize);
    while let Some(frame) = body.frame().await {
        let frame = frame.map_err(|error| {
            ApiError::bad_request(
                "incomplete_body",
                format!("the upload did not complete: {error}"),
            )
        })?;
        if let Some(data) = frame.data_ref() {
            if bytes.len() as u64 + data.len() as u64 > limit {
                return Err(too_large());
            }
            bytes.extend_from_slice(data);
        }
    }
    if let Some(length) = declared {
        if bytes.len() as u64 != length {
            return Err(ApiError::bad_request(
                "incomplete_body",
                "the upload ended before its declared length",
            ));
        }
    }
    Ok(bytes)
}
