//! A small DAP client for the end-to-end tests: spawns the real `lfc dap`, frames requests with
//! Content-Length headers and reads responses and events with a timeout. Every message the
//! server sends, and every request sent as valid, is checked against the protocol's JSON
//! schema ([`schema`]).

#![allow(dead_code)]

pub mod schema;

use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::Duration;

pub const TIMEOUT: Duration = Duration::from_secs(60);

pub fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("dap/fixtures")
}

pub fn fixture(name: &str) -> String {
    std::fs::canonicalize(fixtures().join(name))
        .expect("fixture")
        .display()
        .to_string()
}

pub struct Client {
    child: Child,
    stdin: ChildStdin,
    messages: Receiver<Option<Value>>,
    seq: i64,
    /// Events read while waiting for something else, oldest first.
    pub events: Vec<Value>,
    /// The transcript: requests sent and messages received, in order.
    pub sent: Vec<Value>,
    pub received: Vec<Value>,
}

impl Client {
    pub fn start() -> Client {
        let mut child = Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
            .arg("dap")
            .current_dir(fixtures())
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("spawn lfc dap");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut reader = BufReader::new(stdout);
            loop {
                let mut length = None;
                loop {
                    let mut line = String::new();
                    match reader.read_line(&mut line) {
                        Ok(0) | Err(_) => {
                            let _ = tx.send(None);
                            return;
                        }
                        Ok(_) => {}
                    }
                    let line = line.trim_end();
                    if line.is_empty() {
                        break;
                    }
                    if let Some(n) = line.strip_prefix("Content-Length: ") {
                        length = n.parse::<usize>().ok();
                    }
                }
                let mut body = vec![0; length.expect("Content-Length from lfc dap")];
                if reader.read_exact(&mut body).is_err() {
                    let _ = tx.send(None);
                    return;
                }
                let value: Value = serde_json::from_slice(&body).expect("JSON from lfc dap");
                if tx.send(Some(value)).is_err() {
                    return;
                }
            }
        });
        Client {
            child,
            stdin,
            messages: rx,
            seq: 0,
            events: Vec::new(),
            sent: Vec::new(),
            received: Vec::new(),
        }
    }

    /// Writes raw bytes (for hostile input).
    pub fn send_raw(&mut self, bytes: &[u8]) {
        self.stdin.write_all(bytes).expect("write");
        self.stdin.flush().expect("flush");
    }

    /// Sends a request, which must be a valid DAP request by the schema.
    pub fn send(&mut self, command: &str, arguments: Value) -> i64 {
        let seq = self.send_unchecked(command, arguments);
        schema::assert_conforms(&self.sent[self.sent.len() - 1]);
        seq
    }

    /// Sends a request that may break the protocol on purpose (hostile input).
    pub fn send_unchecked(&mut self, command: &str, arguments: Value) -> i64 {
        self.seq += 1;
        let message = json!({ "seq": self.seq, "type": "request", "command": command, "arguments": arguments });
        self.sent.push(message.clone());
        let body = serde_json::to_vec(&message).expect("json");
        let mut frame = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
        frame.extend_from_slice(&body);
        self.send_raw(&frame);
        self.seq
    }

    fn read(&mut self) -> Value {
        match self.messages.recv_timeout(TIMEOUT) {
            Ok(Some(value)) => {
                schema::assert_conforms(&value);
                self.received.push(value.clone());
                value
            }
            Ok(None) => panic!(
                "lfc dap closed its output; events so far: {:#?}",
                self.events
            ),
            Err(_) => panic!(
                "no message from lfc dap in {TIMEOUT:?}; events: {:#?}",
                self.events
            ),
        }
    }

    /// The response to request `seq` (events read meanwhile are kept).
    pub fn response(&mut self, seq: i64) -> Value {
        loop {
            let message = self.read();
            if message["type"] == "response" && message["request_seq"] == seq {
                return message;
            }
            if message["type"] == "event" {
                self.events.push(message);
            }
        }
    }

    /// Sends a request and returns its successful response's body.
    pub fn request(&mut self, command: &str, arguments: Value) -> Value {
        let seq = self.send(command, arguments);
        let response = self.response(seq);
        assert_eq!(response["success"], true, "{command} failed: {response:#}");
        response["body"].clone()
    }

    /// Sends a request that must fail (its arguments may be hostile); returns the message.
    pub fn failing(&mut self, command: &str, arguments: Value) -> String {
        let seq = self.send_unchecked(command, arguments);
        let response = self.response(seq);
        assert_eq!(
            response["success"], false,
            "{command} should fail: {response:#}"
        );
        response["message"].as_str().unwrap_or_default().to_string()
    }

    /// The next event named `name` (earlier ones of other names are kept).
    pub fn event(&mut self, name: &str) -> Value {
        if let Some(i) = self.events.iter().position(|e| e["event"] == name) {
            return self.events.remove(i);
        }
        loop {
            let message = self.read();
            if message["type"] == "event" && message["event"] == name {
                return message;
            }
            if message["type"] == "event" {
                self.events.push(message);
            }
        }
    }

    /// initialize + launch + initialized.
    pub fn launch(&mut self, arguments: Value) -> Value {
        let capabilities = self.request(
            "initialize",
            json!({ "adapterID": "lf", "linesStartAt1": true }),
        );
        self.request("launch", arguments);
        self.event("initialized");
        capabilities
    }

    /// The next `stopped` event's body, or `None` when the run exits first.
    pub fn stopped_or_exited(&mut self) -> Option<Value> {
        if let Some(i) = self
            .events
            .iter()
            .position(|e| e["event"] == "stopped" || e["event"] == "exited")
        {
            let event = self.events.remove(i);
            return (event["event"] == "stopped").then(|| event["body"].clone());
        }
        loop {
            let message = self.read();
            if message["type"] == "event" && message["event"] == "stopped" {
                return Some(message["body"].clone());
            }
            if message["type"] == "event" && message["event"] == "exited" {
                self.events.push(message);
                return None;
            }
            if message["type"] == "event" {
                self.events.push(message);
            }
        }
    }

    /// Launches `file` with breakpoints at `lines` and runs to the first: the stopped thread.
    pub fn run_to(&mut self, file: &str, lines: &[u32]) -> i64 {
        self.launch(json!({ "program": file }));
        self.set_breakpoints(file, lines);
        self.request("configurationDone", json!({}));
        self.stopped()["threadId"]
            .as_i64()
            .expect("a stopped event names its thread")
    }

    pub fn stopped(&mut self) -> Value {
        self.event("stopped")["body"].clone()
    }

    pub fn set_breakpoints(&mut self, file: &str, lines: &[u32]) -> Value {
        let breakpoints: Vec<Value> = lines.iter().map(|l| json!({ "line": l })).collect();
        self.request(
            "setBreakpoints",
            json!({ "source": { "path": file }, "breakpoints": breakpoints }),
        )
    }

    pub fn stack(&mut self, thread: i64) -> Vec<Value> {
        self.request("stackTrace", json!({ "threadId": thread }))["stackFrames"]
            .as_array()
            .cloned()
            .unwrap_or_default()
    }

    /// `name: value` of every variable of every scope of frame `frame` (one level).
    pub fn scope_variables(&mut self, frame: i64) -> Vec<(String, Vec<(String, String)>)> {
        let scopes = self.request("scopes", json!({ "frameId": frame }))["scopes"].clone();
        let mut out = Vec::new();
        for scope in scopes.as_array().cloned().unwrap_or_default() {
            let reference = scope["variablesReference"].as_i64().unwrap_or(0);
            let vars = self.variables(reference);
            out.push((scope["name"].as_str().unwrap_or("").to_string(), vars));
        }
        out
    }

    pub fn variables(&mut self, reference: i64) -> Vec<(String, String)> {
        self.request("variables", json!({ "variablesReference": reference }))["variables"]
            .as_array()
            .cloned()
            .unwrap_or_default()
            .iter()
            .map(|v| {
                (
                    v["name"].as_str().unwrap_or("").to_string(),
                    v["value"].as_str().unwrap_or("").to_string(),
                )
            })
            .collect()
    }

    pub fn evaluate(&mut self, expression: &str, frame: Option<i64>) -> String {
        let mut arguments = json!({ "expression": expression, "context": "repl" });
        if let Some(frame) = frame {
            arguments["frameId"] = json!(frame);
        }
        self.request("evaluate", arguments)["result"]
            .as_str()
            .unwrap_or("")
            .to_string()
    }

    /// Output events' text so far, in order.
    pub fn output(&self) -> String {
        self.events
            .iter()
            .filter(|e| e["event"] == "output")
            .map(|e| e["body"]["output"].as_str().unwrap_or(""))
            .collect()
    }

    pub fn disconnect(mut self) {
        self.request("disconnect", json!({}));
        let status = self.child.wait().expect("wait");
        assert!(status.success(), "lfc dap exited with {status}");
    }

    /// Waits for the server to exit and returns whether it exited cleanly.
    pub fn wait(mut self) -> bool {
        drop(self.stdin);
        self.child.wait().map(|s| s.success()).unwrap_or(false)
    }
}

/// The value of `name` in a scope list.
pub fn value_of<'a>(
    scopes: &'a [(String, Vec<(String, String)>)],
    scope: &str,
    name: &str,
) -> Option<&'a str> {
    scopes
        .iter()
        .find(|(s, _)| s == scope)?
        .1
        .iter()
        .find(|(n, _)| n == name)
        .map(|(_, v)| v.as_str())
}
