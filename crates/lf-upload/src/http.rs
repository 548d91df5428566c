//! [`HttpCore`]: the HTTP + JSON transport (`docs/core-api.md`) on reqwest with rustls.
//!
//! Timeouts for connecting and for a whole request, retries with exponential backoff on
//! connection failures and 5xx answers (every request of the protocol is idempotent: PUT replaces,
//! DELETE of an absent bundle is a 404), and a token that is sent as a sensitive header and never
//! formatted anywhere.

use crate::error::{from_status, snippet, UploadError};
use crate::progress::{NoProgress, Progress};
use crate::types::{BundleInfo, Health, PushReceipt, RemoveReceipt};
use crate::CoreClient;
use reqwest::blocking::{Body, Client};
use reqwest::header::{HeaderValue, AUTHORIZATION, CONTENT_TYPE};
use reqwest::{Method, Url};
use serde::de::DeserializeOwned;
use std::io::Read;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{mpsc, Arc};
use std::time::Duration;

/// The local core that `lfc core serve` starts by default.
pub const DEFAULT_CORE: &str = "http://127.0.0.1:7878";

/// How often and how patiently to retry transient failures.
#[derive(Clone, Debug)]
pub struct RetryPolicy {
    /// Total number of attempts (1 = no retry).
    pub attempts: u32,
    /// Wait before the second attempt; doubled for each further one.
    pub initial_backoff: Duration,
    /// Upper bound of one wait.
    pub max_backoff: Duration,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        RetryPolicy {
            attempts: 4,
            initial_backoff: Duration::from_millis(250),
            max_backoff: Duration::from_secs(4),
        }
    }
}

impl RetryPolicy {
    /// The wait after failed attempt number `attempt` (1-based).
    pub fn backoff(&self, attempt: u32) -> Duration {
        let factor = 1u32
            .checked_shl(attempt.saturating_sub(1))
            .unwrap_or(u32::MAX);
        self.initial_backoff
            .checked_mul(factor)
            .unwrap_or(self.max_backoff)
            .min(self.max_backoff)
    }
}

/// Options of [`HttpCore`]. The token is redacted from `Debug`.
#[derive(Clone)]
pub struct HttpCoreOptions {
    pub token: Option<String>,
    /// PEM file with the certificate(s) to trust instead of the system roots.
    pub ca_cert: Option<PathBuf>,
    /// Accept any certificate and host name (the CLI warns loudly).
    pub insecure: bool,
    pub connect_timeout: Duration,
    /// Bound of one whole request, body included.
    pub timeout: Duration,
    pub retry: RetryPolicy,
}

impl Default for HttpCoreOptions {
    fn default() -> Self {
        HttpCoreOptions {
            token: None,
            ca_cert: None,
            insecure: false,
            connect_timeout: Duration::from_secs(5),
            timeout: Duration::from_secs(300),
            retry: RetryPolicy::default(),
        }
    }
}

impl std::fmt::Debug for HttpCoreOptions {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HttpCoreOptions")
            .field("token", &self.token.as_ref().map(|_| "<redacted>"))
            .field("ca_cert", &self.ca_cert)
            .field("insecure", &self.insecure)
            .field("connect_timeout", &self.connect_timeout)
            .field("timeout", &self.timeout)
            .field("retry", &self.retry)
            .finish()
    }
}

/// A core reached over HTTP(S).
pub struct HttpCore {
    base: Url,
    client: Client,
    authorization: Option<HeaderValue>,
    retry: RetryPolicy,
}

impl std::fmt::Debug for HttpCore {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HttpCore")
            .field("base", &self.base.as_str())
            .field(
                "authorization",
                &self.authorization.as_ref().map(|_| "<redacted>"),
            )
            .finish()
    }
}

/// Outcome of one HTTP exchange that reached the core.
struct Answer {
    status: u16,
    body: Vec<u8>,
}

impl HttpCore {
    pub fn new(url: &str, options: HttpCoreOptions) -> Result<HttpCore, UploadError> {
        let invalid = |reason: &str| UploadError::InvalidUrl {
            url: url.to_owned(),
            reason: reason.to_owned(),
        };
        let base = Url::parse(url).map_err(|error| invalid(&error.to_string()))?;
        if base.scheme() != "http" && base.scheme() != "https" {
            return Err(invalid("the scheme must be http or https"));
        }
        if !base.username().is_empty() || base.password().is_some() {
            return Err(invalid(
                "credentials in the URL are not supported; use --token or LFC_TOKEN",
            ));
        }
        if base.host_str().is_none() || base.cannot_be_a_base() {
            return Err(invalid("the URL has no host"));
        }
        if base.query().is_some() || base.fragment().is_some() {
            return Err(invalid("the URL must not have a query or fragment"));
        }

        // One process-wide crypto provider: ring. Installing twice is harmless. rustls marks the
        // ring provider deprecated for lacking post-quantum key exchange; it is kept because it
        // builds without cmake and a local core or robot needs no post-quantum suites.
        #[allow(deprecated)]
        let _ = rustls::crypto::ring::default_provider().install_default();

        let mut builder = Client::builder()
            .user_agent(concat!("lfc/", env!("CARGO_PKG_VERSION")))
            .connect_timeout(options.connect_timeout)
            .timeout(options.timeout)
            .redirect(reqwest::redirect::Policy::none());
        if is_loopback(&base) {
            // A proxy from the environment must not intercept the local core.
            builder = builder.no_proxy();
        }
        if let (Some(path), false) = (&options.ca_cert, options.insecure) {
            let ca_error = |reason: String| UploadError::CaCert {
                path: path.display().to_string(),
                reason,
            };
            let pem = std::fs::read(path).map_err(|error| ca_error(error.to_string()))?;
            let config = crate::pinned::client_config(&pem).map_err(ca_error)?;
            builder = builder.tls_backend_preconfigured(config);
        }
        if options.insecure {
            builder = builder
                .tls_danger_accept_invalid_certs(true)
                .tls_danger_accept_invalid_hostnames(true);
        }
        let client = builder
            .build()
            .map_err(|error| UploadError::Client(error_chain(&error)))?;

        let authorization = match &options.token {
            None => None,
            Some(token) => {
                let mut value =
                    HeaderValue::from_str(&format!("Bearer {token}")).map_err(|_| {
                        UploadError::Client(
                            "the token holds characters that an HTTP header cannot carry".into(),
                        )
                    })?;
                value.set_sensitive(true);
                Some(value)
            }
        };
        Ok(HttpCore {
            base,
            client,
            authorization,
            retry: options.retry,
        })
    }

    /// `…/api/v1/<segments>` with each segment percent-encoded.
    fn url(&self, segments: &[&str]) -> Url {
        let mut url = self.base.clone();
        if let Ok(mut path) = url.path_segments_mut() {
            path.pop_if_empty().extend(["api", "v1"]).extend(segments);
        }
        url
    }

    /// Send one request, retrying transient failures; any HTTP answer below 500 is returned.
    fn exchange(
        &self,
        method: Method,
        url: Url,
        body: Option<Arc<Vec<u8>>>,
        progress: &dyn Progress,
    ) -> Result<Answer, UploadError> {
        let mut attempt = 1;
        loop {
            let result = self.attempt(method.clone(), url.clone(), body.clone(), progress);
            let retry = match &result {
                Ok(answer) => answer.status >= 500,
                Err(error) => error.is_transient(),
            };
            if !retry || attempt >= self.retry.attempts {
                return result;
            }
            std::thread::sleep(self.retry.backoff(attempt));
            attempt += 1;
        }
    }

    fn attempt(
        &self,
        method: Method,
        url: Url,
        body: Option<Arc<Vec<u8>>>,
        progress: &dyn Progress,
    ) -> Result<Answer, UploadError> {
        let mut request = self.client.request(method, url);
        if let Some(authorization) = &self.authorization {
            request = request.header(AUTHORIZATION, authorization.clone());
        }
        let Some(bytes) = body else {
            return self.finish(request.send());
        };
        let total = bytes.len() as u64;
        let sent = Arc::new(AtomicU64::new(0));
        let reader = CountingReader {
            bytes,
            position: 0,
            sent: Arc::clone(&sent),
        };
        let request = request
            .header(CONTENT_TYPE, "application/octet-stream")
            .body(Body::sized(reader, total));
        progress.start(total);
        // The request runs on a scoped thread while this one feeds the progress bar.
        let (done, wait) = mpsc::channel();
        let result = std::thread::scope(|scope| {
            scope.spawn(move || {
                let _ = done.send(self.finish(request.send()));
            });
            loop {
                match wait.recv_timeout(Duration::from_millis(100)) {
                    Ok(result) => {
                        progress.advance(sent.load(Ordering::Relaxed));
                        return result;
                    }
                    Err(mpsc::RecvTimeoutError::Timeout) => {
                        progress.advance(sent.load(Ordering::Relaxed));
                    }
                    Err(mpsc::RecvTimeoutError::Disconnected) => {
                        return Err(UploadError::Transfer("the upload thread stopped".into()));
                    }
                }
            }
        });
        match result {
            Err(UploadError::Transfer(reason)) => Err(self.diagnose(reason)),
            other => other,
        }
    }

    /// reqwest's blocking client reports a streamed body's failure ("receiver is gone") instead
    /// of the connection's; a bodiless probe finds the real cause (refused, TLS, timeout).
    fn diagnose(&self, reason: String) -> UploadError {
        match self.client.get(self.url(&["health"])).send() {
            Err(error) => match self.transport_error(&error) {
                UploadError::Transfer(_) => UploadError::Transfer(reason),
                cause => cause,
            },
            Ok(_) => UploadError::Transfer(reason),
        }
    }

    fn finish(
        &self,
        sent: Result<reqwest::blocking::Response, reqwest::Error>,
    ) -> Result<Answer, UploadError> {
        let response = sent.map_err(|error| self.transport_error(&error))?;
        let status = response.status().as_u16();
        let body = response
            .bytes()
            .map_err(|error| self.transport_error(&error))?;
        Ok(Answer {
            status,
            body: body.to_vec(),
        })
    }

    fn transport_error(&self, error: &reqwest::Error) -> UploadError {
        let url = self.describe();
        let reason = error_chain(error);
        if is_tls(error) {
            UploadError::Tls { url, reason }
        } else if error.is_timeout() {
            UploadError::Timeout { url, reason }
        } else if error.is_connect() {
            UploadError::Unreachable { url, reason }
        } else if self.base.scheme() == "http" && reason.contains("invalid HTTP version") {
            UploadError::Transfer(format!(
                "{reason} (the core may speak HTTPS: try an https:// URL)"
            ))
        } else {
            UploadError::Transfer(reason)
        }
    }

    fn json<T: DeserializeOwned>(answer: &Answer, what: &str) -> Result<T, UploadError> {
        serde_json::from_slice(&answer.body).map_err(|error| UploadError::Malformed {
            status: answer.status,
            reason: format!("expected {what}: {error}; got {}", snippet(&answer.body)),
        })
    }

    fn expect_success(answer: &Answer, name: Option<&str>) -> Result<(), UploadError> {
        if (200..300).contains(&answer.status) {
            Ok(())
        } else {
            Err(from_status(answer.status, &answer.body, name))
        }
    }
}

impl CoreClient for HttpCore {
    fn describe(&self) -> String {
        let mut shown = self.base.clone();
        shown.set_path(self.base.path().trim_end_matches('/'));
        shown.as_str().trim_end_matches('/').to_owned()
    }

    fn health(&self) -> Result<Health, UploadError> {
        let answer = self.exchange(Method::GET, self.url(&["health"]), None, &NoProgress)?;
        HttpCore::expect_success(&answer, None)?;
        let health: Health = HttpCore::json(&answer, "a health object")?;
        if health.api != "v1" {
            return Err(UploadError::Malformed {
                status: answer.status,
                reason: format!("the core speaks API `{}`, lfc speaks `v1`", health.api),
            });
        }
        Ok(health)
    }

    fn push(
        &self,
        name: &str,
        bundle: &[u8],
        progress: &dyn Progress,
    ) -> Result<PushReceipt, UploadError> {
        let bytes = Arc::new(bundle.to_vec());
        let result = self.exchange(
            Method::PUT,
            self.url(&["bundles", name]),
            Some(bytes),
            progress,
        );
        progress.finish();
        let answer = result?;
        HttpCore::expect_success(&answer, Some(name))?;
        HttpCore::json(&answer, "a push receipt {\"bundle\": …}")
    }

    fn list(&self) -> Result<Vec<BundleInfo>, UploadError> {
        #[derive(serde::Deserialize)]
        struct Listing {
            bundles: Vec<BundleInfo>,
        }
        let answer = self.exchange(Method::GET, self.url(&["bundles"]), None, &NoProgress)?;
        HttpCore::expect_success(&answer, None)?;
        let listing: Listing = HttpCore::json(&answer, "a bundle list {\"bundles\": […]}")?;
        Ok(listing.bundles)
    }

    fn pull(&self, name: &str) -> Result<Vec<u8>, UploadError> {
        let url = self.url(&["bundles", name]);
        let answer = self.exchange(Method::GET, url, None, &NoProgress)?;
        HttpCore::expect_success(&answer, Some(name))?;
        if answer.body.is_empty() {
            return Err(UploadError::Malformed {
                status: answer.status,
                reason: "expected the .bundle bytes, got an empty body".into(),
            });
        }
        Ok(answer.body)
    }

    fn remove(&self, name: &str, force: bool) -> Result<RemoveReceipt, UploadError> {
        let mut url = self.url(&["bundles", name]);
        if force {
            url.set_query(Some("force=true"));
        }
        let answer = self.exchange(Method::DELETE, url, None, &NoProgress)?;
        HttpCore::expect_success(&answer, Some(name))?;
        HttpCore::json(&answer, "a removal receipt {\"removed\": …}")
    }
}

/// The upload body: the shared bundle bytes, counting what reqwest has read.
struct CountingReader {
    bytes: Arc<Vec<u8>>,
    position: usize,
    sent: Arc<AtomicU64>,
}

impl Read for CountingReader {
    fn read(&mut self, buffer: &mut [u8]) -> std::io::Result<usize> {
        let rest = self.bytes.get(self.position..).unwrap_or_default();
        let count = rest.len().min(buffer.len());
        buffer[..count].copy_from_slice(&rest[..count]);
        self.position += count;
        self.sent.store(self.position as u64, Ordering::Relaxed);
        Ok(count)
    }
}

fn is_loopback(url: &Url) -> bool {
    let host = url.host_str().unwrap_or_default();
    let host = host.trim_start_matches('[').trim_end_matches(']');
    host.eq_ignore_ascii_case("localhost")
        || host
            .parse::<std::net::IpAddr>()
            .is_ok_and(|ip| ip.is_loopback())
}

/// Whether a TLS problem is somewhere in the error's source chain.
fn is_tls(error: &reqwest::Error) -> bool {
    let mut source: Option<&(dyn std::error::Error + 'static)> = Some(error);
    while let Some(current) = source {
        if current.downcast_ref::<rustls::Error>().is_some() {
            return true;
        }
        if let Some(io) = current.downcast_ref::<std::io::Error>() {
            if io
                .get_ref()
                .is_some_and(|inner| inner.downcast_ref::<rustls::Error>().is_some())
            {
                return true;
            }
        }
        let text = current.to_string().to_ascii_lowercase();
        if text.contains("certificate") || text.contains("tls") || text.contains("handshake") {
            return true;
        }
        source = current.source();
    }
    false
}

/// The messages of an error's sources, outermost first, without repeats.
fn error_chain(error: &(dyn std::error::Error + 'static)) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut source = error.source();
    while let Some(current) = source {
        let text = current.to_string();
        // hyper-util's "client error (Connect)" wrappers say nothing to a user.
        if !text.starts_with("client error (") && !parts.iter().any(|part| part.contains(&text)) {
            parts.push(text);
        }
        source = current.source();
    }
    if parts.is_empty() {
        parts.push(error.to_string());
    }
    parts.join(": ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_and_is_capped() {
        let policy = RetryPolicy {
            attempts: 10,
            initial_backoff: Duration::from_millis(100),
            max_backoff: Duration::from_millis(500),
        };
        assert_eq!(policy.backoff(1), Duration::from_millis(100));
        assert_eq!(policy.backoff(2), Duration::from_millis(200));
        assert_eq!(policy.backoff(3), Duration::from_millis(400));
        assert_eq!(policy.backoff(4), Duration::from_millis(500));
        assert_eq!(policy.backoff(60), Duration::from_millis(500));
    }

    #[test]
    fn urls_are_built_under_api_v1_and_encoded() {
        let core = HttpCore::new("http://127.0.0.1:7878/", HttpCoreOptions::default()).unwrap();
        assert_eq!(
            core.url(&["bundles", "a b"]).as_str(),
            "http://127.0.0.1:7878/api/v1/bundles/a%20b"
        );
        let core = HttpCore::new("https://robot/core", HttpCoreOptions::default()).unwrap();
        assert_eq!(
            core.url(&["health"]).as_str(),
            "https://robot/core/api/v1/health"
        );
        assert_eq!(core.describe(), "https://robot/core");
    }

    #[test]
    fn bad_urls_are_refused() {
        for url in [
            "ftp://x",
            "not a url",
            "http://user:pw@robot",
            "http://robot/?q=1",
        ] {
            assert!(matches!(
                HttpCore::new(url, HttpCoreOptions::default()),
                Err(UploadError::InvalidUrl { .. })
            ));
        }
    }

    #[test]
    fn token_is_redacted_from_debug() {
        let options = HttpCoreOptions {
            token: Some("s3cret-token".into()),
            ..HttpCoreOptions::default()
        };
        assert!(!format!("{options:?}").contains("s3cret"));
        let core = HttpCore::new("http://127.0.0.1:1", options).unwrap();
        assert!(!format!("{core:?}").contains("s3cret"));
    }

    #[test]
    fn unreachable_core_is_reported_without_retrying_forever() {
        // Bind and drop a listener so the port is (almost certainly) closed.
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .and_then(|listener| listener.local_addr())
            .map(|addr| addr.port())
            .unwrap();
        let options = HttpCoreOptions {
            retry: RetryPolicy {
                attempts: 2,
                initial_backoff: Duration::from_millis(10),
                max_backoff: Duration::from_millis(10),
            },
            ..HttpCoreOptions::default()
        };
        let core = HttpCore::new(&format!("http://127.0.0.1:{port}"), options).unwrap();
        let error = core.list().unwrap_err();
        assert!(
            matches!(error, UploadError::Unreachable { .. }),
            "{error:?}"
        );
        assert!(error.to_string().contains("cannot reach the core"));
    }
}
