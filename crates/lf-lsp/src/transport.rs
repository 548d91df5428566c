//! Framing guard between stdio and tower-lsp-server. The server's reader stops for good at the
//! first undecodable message (tokio-util ends a framed stream after a decode error), so every
//! frame is checked here first: well-formed frames pass through unchanged, a frame whose body is
//! not JSON (or whose header is broken) is answered with a JSON-RPC parse error (-32700, id
//! null) and dropped, and the session goes on. Output frames are written whole, one at a time.

use tokio::io::{AsyncRead, AsyncReadExt, AsyncWrite, AsyncWriteExt};
use tokio::sync::mpsc;

/// Largest accepted message (a 10 MB document is about 10 MB of JSON).
const MAX_MESSAGE: usize = 256 * 1024 * 1024;

fn frame(body: &[u8]) -> Vec<u8> {
    let mut out = format!("Content-Length: {}\r\n\r\n", body.len()).into_bytes();
    out.extend_from_slice(body);
    out
}

fn parse_error() -> Vec<u8> {
    frame(br#"{"jsonrpc":"2.0","error":{"code":-32700,"message":"Parse error"},"id":null}"#)
}

/// Reads frames from `input`; forwards good ones to `server`, reports bad ones on `errors`.
pub async fn guard_input<R, W>(mut input: R, mut server: W, errors: mpsc::Sender<Vec<u8>>)
where
    R: AsyncRead + Unpin,
    W: AsyncWrite + Unpin,
{
    let mut buffer: Vec<u8> = Vec::new();
    let mut chunk = vec![0u8; 64 * 1024];
    let mut eof = false;
    loop {
        // Header block.
        let header_end = loop {
            if let Some(end) = find(&buffer, b"\r\n\r\n") {
                break Some(end);
            }
            if eof {
                break None;
            }
            match input.read(&mut chunk).await {
                Ok(0) | Err(_) => eof = true,
                Ok(n) => buffer.extend_from_slice(&chunk[..n]),
            }
        };
        let Some(header_end) = header_end else {
            return;
        };
        let headers = String::from_utf8_lossy(&buffer[..header_end]).into_owned();
        let length = headers.lines().find_map(|line| {
            let (name, value) = line.split_once(':')?;
            name.trim()
                .eq_ignore_ascii_case("content-length")
                .then(|| value.trim().parse::<usize>().ok())?
        });
        buffer.drain(..header_end + 4);
        let Some(length) = length.filter(|l| *l <= MAX_MESSAGE) else {
            let _ = errors.send(parse_error()).await;
            // Resynchronise at the next header.
            match find(&buffer, b"Content-Length") {
                Some(at) => {
                    buffer.drain(..at);
                }
                None => buffer.clear(),
            }
            continue;
        };
        while buffer.len() < length && !eof {
            match input.read(&mut chunk).await {
                Ok(0) | Err(_) => eof = true,
                Ok(n) => buffer.extend_from_slice(&chunk[..n]),
            }
        }
        if buffer.len() < length {
            return;
        }
        let body: Vec<u8> = buffer.drain(..length).collect();
        // Validate without building a tree: a 10 MB didOpen is checked in one pass.
        let valid = body.iter().find(|b| !b.is_ascii_whitespace()) == Some(&b'{')
            && serde_json::from_slice::<serde::de::IgnoredAny>(&body).is_ok();
        if valid {
            if server.write_all(&frame(&body)).await.is_err() {
                return;
            }
            let _ = server.flush().await;
        } else {
            let _ = errors.send(parse_error()).await;
        }
    }
}

/// Splits the server's output into frames and queues each whole.
pub async fn frames_from_server<R>(mut output: R, frames: mpsc::Sender<Vec<u8>>)
where
    R: AsyncRead + Unpin,
{
    let mut buffer: Vec<u8> = Vec::new();
    let mut chunk = vec![0u8; 64 * 1024];
    loop {
        while let Some(end) = find(&buffer, b"\r\n\r\n") {
            let headers = String::from_utf8_lossy(&buffer[..end]).into_owned();
            let length = headers
                .lines()
                .find_map(|line| {
                    let (name, value) = line.split_once(':')?;
                    name.trim()
                        .eq_ignore_ascii_case("content-length")
                        .then(|| value.trim().parse::<usize>().ok())?
                })
                .unwrap_or(0);
            if buffer.len() < end + 4 + length {
                break;
            }
            let whole: Vec<u8> = buffer.drain(..end + 4 + length).collect();
            if frames.send(whole).await.is_err() {
                return;
            }
        }
        match output.read(&mut chunk).await {
            Ok(0) | Err(_) => return,
            Ok(n) => buffer.extend_from_slice(&chunk[..n]),
        }
    }
}

/// Writes the server's frames and the guard's error answers to `out`, whole and one at a time,
/// until the server's side is done.
pub async fn write_frames<W>(
    mut out: W,
    mut server: mpsc::Receiver<Vec<u8>>,
    mut errors: mpsc::Receiver<Vec<u8>>,
) where
    W: AsyncWrite + Unpin,
{
    loop {
        let frame = tokio::select! {
            frame = server.recv() => match frame {
                Some(frame) => frame,
                None => return,
            },
            Some(frame) = errors.recv() => frame,
        };
        if out.write_all(&frame).await.is_err() {
            return;
        }
        let _ = out.flush().await;
    }
}

fn find(haystack: &[u8], needle: &[u8]) -> Option<usize> {
    haystack.windows(needle.len()).position(|w| w == needle)
}
