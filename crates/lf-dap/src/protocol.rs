//! DAP's wire format: `Content-Length: N\r\n\r\n` + N bytes of JSON, and the three message
//! kinds. Requests are read into [`Request`]; responses and events are written from serde
//! types ([`crate::types`]) with the adapter's own sequence numbers.

use serde::{Deserialize, Serialize};
use serde_json::Value as Json;
use std::io::{self, BufRead, Read, Write};

/// The largest frame accepted (a launch with a big inline parameter fits easily).
pub const MAX_FRAME: usize = 64 << 20;

#[derive(Debug, thiserror::Error)]
pub enum FrameError {
    #[error("the stream ended")]
    Closed,
    #[error("I/O: {0}")]
    Io(#[from] io::Error),
    /// A broken header: the stream cannot be resynchronised past it reliably, but the server
    /// answers and goes on reading.
    #[error("malformed frame header: {0}")]
    Header(String),
}

/// Reads one frame's body. Unknown headers are skipped; `Content-Length` is required.
pub fn read_frame<R: BufRead>(input: &mut R) -> Result<Vec<u8>, FrameError> {
    let mut length = None;
    let mut saw_header = false;
    loop {
        let mut line = Vec::new();
        let n = Read::take(&mut *input, 8192).read_until(b'\n', &mut line)?;
        if n == 0 {
            return Err(if saw_header {
                FrameError::Header("the stream ended inside a header".into())
            } else {
                FrameError::Closed
            });
        }
        if !line.ends_with(b"\n") {
            return Err(FrameError::Header("a header line longer than 8 KiB".into()));
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            if !saw_header {
                continue; // blank lines between frames
            }
            break;
        }
        saw_header = true;
        let Some((name, value)) = text.split_once(':') else {
            return Err(FrameError::Header(format!("`{text}` is not `Name: value`")));
        };
        if name.trim().eq_ignore_ascii_case("content-length") {
            let value = value.trim();
            match value.parse::<usize>() {
                Ok(n) if n <= MAX_FRAME => length = Some(n),
                Ok(n) => {
                    return Err(FrameError::Header(format!(
                        "Content-Length {n} is over the limit of {MAX_FRAME} bytes"
                    )))
                }
                Err(_) => {
                    return Err(FrameError::Header(format!(
                        "Content-Length `{value}` is not a number"
                    )))
                }
            }
        }
    }
    let Some(length) = length else {
        return Err(FrameError::Header("no Content-Length header".into()));
    };
    let mut body = vec![0; length];
    input.read_exact(&mut body)?;
    Ok(body)
}

pub fn write_frame(output: &mut dyn Write, message: &Json) -> io::Result<()> {
    let body = serde_json::to_vec(message)?;
    write!(output, "Content-Length: {}\r\n\r\n", body.len())?;
    output.write_all(&body)?;
    output.flush()
}

/// A request as the client sends it; `arguments` are parsed per command.
#[derive(Deserialize, Debug)]
pub struct Request {
    pub seq: i64,
    #[serde(rename = "type")]
    pub kind: String,
    pub command: String,
    #[serde(default)]
    pub arguments: Json,
}

#[derive(Serialize, Debug)]
pub struct Response<'a> {
    pub seq: i64,
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub request_seq: i64,
    pub success: bool,
    pub command: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<Json>,
}

#[derive(Serialize, Debug)]
pub struct Event<'a> {
    pub seq: i64,
    #[serde(rename = "type")]
    pub kind: &'static str,
    pub event: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub body: Option<Json>,
}

/// Numbers the messages the adapter sends and writes them.
pub struct Writer<W: Write> {
    out: W,
    seq: i64,
}

impl<W: Write> Writer<W> {
    pub fn new(out: W) -> Self {
        Writer { out, seq: 0 }
    }

    fn next(&mut self) -> i64 {
        self.seq += 1;
        self.seq
    }

    pub fn respond(
        &mut self,
        request_seq: i64,
        command: &str,
        outcome: Result<Option<Json>, String>,
    ) -> io::Result<()> {
        let seq = self.next();
        let (success, message, body) = match outcome {
            Ok(body) => (true, None, body),
            Err(message) => (
                false,
                Some(message.clone()),
                Some(
                    serde_json::json!({ "error": { "id": 1, "format": message.replace('{', "(").replace('}', ")"), "showUser": true } }),
                ),
            ),
        };
        let response = Response {
            seq,
            kind: "response",
            request_seq,
            success,
            command,
            message,
            body,
        };
        write_frame(&mut self.out, &serde_json::to_value(response)?)
    }

    pub fn event(&mut self, event: &str, body: Option<Json>) -> io::Result<()> {
        let seq = self.next();
        let event = Event {
            seq,
            kind: "event",
            event,
            body,
        };
        write_frame(&mut self.out, &serde_json::to_value(event)?)
    }
}
