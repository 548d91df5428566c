//! A minimal LSP client for the end-to-end tests: spawns the real `lfc lsp`, speaks JSON-RPC with
//! Content-Length framing on its stdin/stdout, and collects notifications.
#![allow(dead_code)]

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

pub const TIMEOUT: Duration = Duration::from_secs(30);

pub struct Client {
    child: Child,
    stdin: Option<ChildStdin>,
    messages: Receiver<Received>,
    next_id: i64,
    /// Notifications (and server requests) received while waiting for something else.
    pub backlog: Vec<Received>,
    pub initialize_result: Value,
}

/// A message from the server and when its last byte was read (latency measurements end there,
/// before the client's own JSON parsing).
pub struct Received {
    pub at: Instant,
    pub message: Value,
}

/// A fresh folder for one test under Cargo's per-target temp dir.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir =
        Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("lsp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create temp dir");
    dir
}

/// Writes `files` (relative path, text) under `dir`.
pub fn write_files(dir: &Path, files: &[(&str, &str)]) {
    for (path, text) in files {
        let path = dir.join(path);
        if let Some(parent) = path.parent() {
            std::fs::create_dir_all(parent).expect("create folder");
        }
        std::fs::write(path, text).expect("write file");
    }
}

pub fn uri(path: &Path) -> String {
    let path = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    let mut out = String::from("file://");
    for byte in path.to_string_lossy().bytes() {
        match byte {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'/' | b'-' | b'_' | b'.' | b'~' => {
                out.push(byte as char)
            }
            _ => out.push_str(&format!("%{byte:02X}")),
        }
    }
    out
}

fn read_message(reader: &mut impl BufRead) -> Option<Received> {
    let mut length = None;
    loop {
        let mut line = String::new();
        if reader.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(value) = line.strip_prefix("Content-Length:") {
            length = value.trim().parse::<usize>().ok();
        }
    }
    let mut body = vec![0; length?];
    reader.read_exact(&mut body).ok()?;
    let at = Instant::now();
    let message = serde_json::from_slice(&body).ok()?;
    Some(Received { at, message })
}

/// A message with its Content-Length header, as sent on the wire.
/// One semantic token at an absolute position (line and column in the negotiated encoding).
#[derive(Debug, Clone, PartialEq)]
pub struct SemanticToken {
    pub line: u64,
    pub column: u64,
    pub length: u64,
    pub kind: String,
}

pub fn framed(message: &Value) -> Vec<u8> {
    let body = serde_json::to_vec(message).expect("serialize");
    let mut framed = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    framed.extend(body);
    framed
}

impl Client {
    /// Starts `lfc lsp` and initializes it with `root` as the workspace folder. `encodings`
    /// is what the client offers as `general.positionEncodings`.
    pub fn start(root: Option<&Path>, encodings: &[&str]) -> Client {
        Client::start_with_options(root, encodings, Value::Null)
    }

    /// Like [`Client::start`], with `initializationOptions`.
    pub fn start_with_options(root: Option<&Path>, encodings: &[&str], options: Value) -> Client {
        // Snippets and Markdown hovers, as VS Code and Neovim declare them.
        let capabilities = json!({
            "general": { "positionEncodings": encodings },
            "textDocument": {
                "completion": { "completionItem": { "snippetSupport": true } },
                "hover": { "contentFormat": ["markdown", "plaintext"] },
            },
        });
        Client::start_with_capabilities(root, capabilities, options)
    }

    /// Starts `lfc lsp` and initializes it with exactly `capabilities`.
    pub fn start_with_capabilities(
        root: Option<&Path>,
        capabilities: Value,
        options: Value,
    ) -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
            .arg("lsp")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn lfc lsp");
        let stdout = child.stdout.take().expect("stdout");
        let stdin = child.stdin.take();
        let (sender, messages) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            while let Some(message) = read_message(&mut reader) {
                if sender.send(message).is_err() {
                    break;
                }
            }
        });
        let mut client = Client {
            child,
            stdin,
            messages,
            next_id: 1,
            backlog: Vec::new(),
            initialize_result: Value::Null,
        };
        let folders = match root {
            Some(root) => json!([{ "uri": uri(root), "name": "test" }]),
            None => Value::Null,
        };
        let response = client.request(
            "initialize",
            json!({
                "processId": null,
                "rootUri": root.map(uri),
                "workspaceFolders": folders,
                "capabilities": capabilities,
                "initializationOptions": options,
            }),
        );
        client.initialize_result = response["result"].clone();
        client.notify("initialized", json!({}));
        client
    }

    pub fn send_raw(&mut self, bytes: &[u8]) {
        let stdin = self.stdin.as_mut().expect("stdin open");
        stdin.write_all(bytes).expect("write to server");
        stdin.flush().expect("flush");
    }

    pub fn send(&mut self, message: &Value) {
        self.send_raw(&framed(message));
    }

    pub fn notify(&mut self, method: &str, params: Value) {
        self.send(&json!({ "jsonrpc": "2.0", "method": method, "params": params }));
    }

    fn receive(&mut self, deadline: Instant) -> Option<Received> {
        let left = deadline.saturating_duration_since(Instant::now());
        match self.messages.recv_timeout(left) {
            Ok(message) => Some(message),
            Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => None,
        }
    }

    /// Sends a request and waits for its response (the whole message, `result` or `error`).
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        let id = self.next_id;
        self.next_id += 1;
        self.send(&json!({ "jsonrpc": "2.0", "id": id, "method": method, "params": params }));
        self.response(id)
    }

    pub fn response(&mut self, id: i64) -> Value {
        let deadline = Instant::now() + TIMEOUT;
        while let Some(received) = self.receive(deadline) {
            let message = &received.message;
            if message.get("id") == Some(&json!(id)) && message.get("method").is_none() {
                return received.message;
            }
            self.backlog.push(received);
        }
        panic!("no response to request {id}");
    }

    /// The result of a request, failing the test on an error answer.
    pub fn call(&mut self, method: &str, params: Value) -> Value {
        let response = self.request(method, params);
        assert!(
            response.get("error").is_none(),
            "{method} failed: {response}"
        );
        response["result"].clone()
    }

    /// Waits for a notification matching `predicate` (looking at the backlog first).
    pub fn notification(&mut self, method: &str, predicate: impl Fn(&Value) -> bool) -> Value {
        let mut received = self.notification_received(method, predicate);
        received.message["params"].take()
    }

    /// Like [`Client::notification`], the whole message with its arrival time.
    pub fn notification_received(
        &mut self,
        method: &str,
        predicate: impl Fn(&Value) -> bool,
    ) -> Received {
        let matches = |m: &Value| m["method"] == method && predicate(&m["params"]);
        if let Some(i) = self.backlog.iter().position(|r| matches(&r.message)) {
            return self.backlog.remove(i);
        }
        let deadline = Instant::now() + TIMEOUT;
        while let Some(received) = self.receive(deadline) {
            if matches(&received.message) {
                return received;
            }
            self.backlog.push(received);
        }
        let backlog: Vec<&Value> = self.backlog.iter().map(|r| &r.message).collect();
        panic!("no {method} notification arrived; backlog: {backlog:?}");
    }

    /// Drops the diagnostics already received for `uri` (so that the next wait sees only
    /// what the server publishes after this point).
    pub fn forget_diagnostics(&mut self, uri: &str) {
        self.backlog.retain(|r| {
            r.message["method"] != "textDocument/publishDiagnostics"
                || r.message["params"]["uri"] != uri
        });
    }

    /// The diagnostics published for `uri` at `version` (`None`: files read from disk).
    pub fn diagnostics(&mut self, uri: &str, version: Option<i64>) -> Vec<Value> {
        let params = self.notification("textDocument/publishDiagnostics", |p| {
            p["uri"] == uri && p.get("version").and_then(Value::as_i64) == version
        });
        match params {
            Value::Object(mut params) => match params.remove("diagnostics") {
                Some(Value::Array(diagnostics)) => diagnostics,
                _ => Vec::new(),
            },
            _ => Vec::new(),
        }
    }

    pub fn open(&mut self, uri: &str, version: i64, text: &str) {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": uri, "languageId": "lf", "version": version, "text": text } }),
        );
    }

    pub fn change(&mut self, uri: &str, version: i64, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": uri, "version": version }, "contentChanges": [{ "text": text }] }),
        );
    }

    /// The server process's peak resident memory so far, in KiB (Linux: `VmHWM`).
    /// `textDocument/semanticTokens/full` of `uri`, decoded from the relative five-number
    /// encoding into absolute tokens named by the server's legend.
    pub fn semantic_tokens(&mut self, uri: &str) -> Vec<SemanticToken> {
        let legend = self.initialize_result["capabilities"]["semanticTokensProvider"]["legend"]
            ["tokenTypes"]
            .clone();
        let result = self.call(
            "textDocument/semanticTokens/full",
            json!({ "textDocument": { "uri": uri } }),
        );
        let data: Vec<u64> = result["data"]
            .as_array()
            .expect("semantic tokens data")
            .iter()
            .map(|v| v.as_u64().expect("a token number"))
            .collect();
        assert_eq!(data.len() % 5, 0, "tokens come in fives: {data:?}");
        let (mut line, mut column) = (0, 0);
        data.chunks(5)
            .map(|chunk| {
                if chunk[0] > 0 {
                    line += chunk[0];
                    column = chunk[1];
                } else {
                    column += chunk[1];
                }
                let kind = legend[chunk[3] as usize]
                    .as_str()
                    .expect("a token type in the legend");
                SemanticToken {
                    line,
                    column,
                    length: chunk[2],
                    kind: kind.to_string(),
                }
            })
            .collect()
    }

    pub fn server_peak_rss_kib(&self) -> Option<u64> {
        let status = std::fs::read_to_string(format!("/proc/{}/status", self.child.id())).ok()?;
        let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
        line.split_whitespace().nth(1)?.parse().ok()
    }

    /// Ends the session with `shutdown` + `exit` and returns the exit status.
    pub fn shutdown(mut self) -> ExitStatus {
        let response = self.request("shutdown", Value::Null);
        assert!(
            response.get("error").is_none(),
            "shutdown failed: {response}"
        );
        self.notify("exit", Value::Null);
        drop(self.stdin.take());
        let deadline = Instant::now() + TIMEOUT;
        loop {
            if let Some(status) = self.child.try_wait().expect("wait") {
                return status;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("lfc lsp did not exit after `exit`");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Client {
    /// Waits for the process to end after an `exit` sent without `shutdown`.
    pub fn shutdown_status_after_exit(mut self) -> ExitStatus {
        drop(self.stdin.take());
        let deadline = Instant::now() + TIMEOUT;
        loop {
            if let Some(status) = self.child.try_wait().expect("wait") {
                return status;
            }
            if Instant::now() > deadline {
                let _ = self.child.kill();
                panic!("lfc lsp did not exit");
            }
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}

impl Drop for Client {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// `{ line, character }` of the `n`th (0-based) occurrence of `needle` in `text`, plus `delta`
/// bytes, in the given encoding.
pub fn position_of(text: &str, needle: &str, n: usize, delta: usize, utf8: bool) -> Value {
    let mut from = 0;
    let mut offset = None;
    for _ in 0..=n {
        let found = text[from..].find(needle).expect("needle in text") + from;
        offset = Some(found);
        from = found + needle.len();
    }
    position_at(text, offset.expect("needle") + delta, utf8)
}

/// The LSP position of byte `offset` (lines end at `\n`; columns in UTF-8 bytes or UTF-16
/// units), computed independently of the server's line index.
pub fn position_at(text: &str, offset: usize, utf8: bool) -> Value {
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let line_start = before.rfind('\n').map(|i| i + 1).unwrap_or(0);
    let column = if utf8 {
        offset - line_start
    } else {
        text[line_start..offset].encode_utf16().count()
    };
    json!({ "line": line, "character": column })
}

pub fn text_document_position(uri: &str, position: Value) -> Value {
    json!({ "textDocument": { "uri": uri }, "position": position })
}

pub const APP: &str = r#"-- The app of the navigation tests.
app {
  port Success child("work").port("done")
  port Error child("work").port("failed") or child("wait").port("success")
  parameterType {
    float timeout;
    { float x; float y; } pose;
  }
  clientData { type: "app"; name: "App"; }

  --> work <- motion {
    port done -> wait
    port failed
  } where { speed: parameter.timeout; }

  wait {
    port success result -> work
    resultType bool
    entry @{ setResult(true) }@
  }

  barrier both {
    -> work
    -> wait
  }
}
"#;

pub const MOTION: &str = r#"motion {
  port done child("go").port("ok")
  port failed false
  parameterType { float speed; }

  --> go {
    port ok true
  }
}
"#;

/// A bundle `nav` with `app.lf` and `motion.lf`; returns (folder, app path, motion path).
pub fn app_workspace(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let dir = temp_dir(name);
    write_files(
        &dir,
        &[
            ("nav/manifest.json", r#"{"version":"1.0"}"#),
            ("nav/sources/app.lf", APP),
            ("nav/sources/motion.lf", MOTION),
        ],
    );
    let app = dir.join("nav/sources/app.lf");
    let motion = dir.join("nav/sources/motion.lf");
    (dir, app, motion)
}
