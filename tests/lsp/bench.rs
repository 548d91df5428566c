//! Latency harness for `lfc lsp` (ignored by default): didChange → publishDiagnostics, hover,
//! definition, and completion and signature help inside a script, on generated 200 KB and 2 MB
//! files (crates/lf-gen), measured over real JSON-RPC.
//!
//! ```text
//! cargo test -p lfc-tests --release --test lsp_bench -- --ignored --nocapture
//! ```

mod support;

use support::*;
use serde_json::{json, Value};
use std::time::{Duration, Instant};

fn percentile(samples: &mut [Duration], p: f64) -> Duration {
    samples.sort();
    let index = ((samples.len() as f64 - 1.0) * p).round() as usize;
    samples[index]
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1000.0
}

/// The position right after the `n`th `needle` whose following text starts a name.
fn after(text: &str, needle: &str) -> Value {
    position_of(text, needle, 0, needle.len(), true)
}

/// What the benchmark edits: a finished app (checks clean) or the syntactic generator's output,
/// which parses but breaks most rules (about four diagnostics per kilobyte), the worst case for
/// publishing.
#[derive(Clone, Copy)]
enum Input {
    Clean,
    Noisy,
}

fn run(label: &str, input: Input, bytes: usize, rounds: usize) {
    let dir = temp_dir(&format!("bench-{}", label.replace(' ', "-")));
    let text = match input {
        Input::Clean => lf_gen::clean_state_machine("bench", bytes, 42),
        Input::Noisy => lf_gen::state_machine("bench", bytes, 42),
    };
    write_files(&dir, &[("bench.lf", &text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("bench.lf"));
    client.open(&file, 1, &text);
    let large = text.len() > 128 * 1024;
    client.diagnostics(&file, Some(1));
    if large {
        client.diagnostics(&file, Some(1));
    }

    // Each edit types a Lua comment into a script in the middle of the file: one script
    // changes, as when someone is typing.
    let script = text[text.len() / 2..]
        .find("@{")
        .map(|at| text.len() / 2 + at + 2)
        .expect("a script in the second half");
    let at = position_at(&text, script, true);
    let mut first = Vec::new();
    let mut full = Vec::new();
    let mut ranged = Vec::new();
    let mut hovers_after_edit = Vec::new();
    let hover_at = after(&text, "--> ");
    let mut count = 0;
    for round in 0..rounds * 2 {
        let version = round as i64 + 2;
        // First whole-text changes (full sync), then one-line insertions (incremental sync, what
        // VS Code and Neovim send), each typed at the same place.
        let whole = round < rounds;
        let change = match whole {
            true => {
                let changed = format!("{} -- edit {round}\n{}", &text[..script], &text[script..]);
                json!({ "text": changed })
            }
            false => {
                json!({ "range": { "start": at, "end": at }, "text": format!(" -- edit {round}\n") })
            }
        };
        let message = framed(&json!({
            "jsonrpc": "2.0",
            "method": "textDocument/didChange",
            "params": {
                "textDocument": { "uri": file, "version": version },
                "contentChanges": [change],
            },
        }));
        // From the first byte written to the last byte of the publication read.
        let start = Instant::now();
        client.send_raw(&message);
        let published = |p: &Value| p["uri"] == file && p["version"] == version;
        let arrived = client.notification_received("textDocument/publishDiagnostics", published);
        if whole {
            first.push(arrived.at - start);
        }
        let arrived = match large {
            true => client.notification_received("textDocument/publishDiagnostics", published),
            false => arrived,
        };
        match whole {
            true => full.push(arrived.at - start),
            false => ranged.push(arrived.at - start),
        }
        count = arrived.message["params"]["diagnostics"]
            .as_array()
            .map_or(0, Vec::len);
        if !whole {
            // The first request after an edit's diagnostics: it waits for whatever of the new
            // text's model is not built yet.
            let start = Instant::now();
            let result = client.call(
                "textDocument/hover",
                text_document_position(&file, hover_at.clone()),
            );
            hovers_after_edit.push(start.elapsed());
            assert!(result.get("contents").is_some(), "hover answered: {result}");
        }
    }

    // Signature help inside the string of a script's `local v = service("s").event("e")`
    // before the edited place (its position stays the same in every version).
    let local = text[..script]
        .rfind(" = service(\"")
        .expect("a script's service call before the edit");
    let event = local + text[local..].find(".event(\"").expect("its .event(") + 8;
    let signature_at = position_at(&text, event, true);
    let definition_at = after(&text, "-> ");
    let mut hovers = Vec::new();
    let mut definitions = Vec::new();
    let mut completions = Vec::new();
    let mut signatures = Vec::new();
    for _ in 0..rounds * 3 {
        let start = Instant::now();
        let result = client.call(
            "textDocument/signatureHelp",
            text_document_position(&file, signature_at.clone()),
        );
        signatures.push(start.elapsed());
        assert!(
            result["signatures"][0]["label"]
                .as_str()
                .is_some_and(|label| label.contains(".event(")),
            "signature help answered inside the script: {result}"
        );
        // Completion inside the script being typed into (Lua names: locals, the robot's API,
        // the standard library).
        let start = Instant::now();
        let result = client.call(
            "textDocument/completion",
            text_document_position(&file, at.clone()),
        );
        completions.push(start.elapsed());
        assert!(
            result.as_array().is_some_and(|items| !items.is_empty())
                || result["items"]
                    .as_array()
                    .is_some_and(|items| !items.is_empty()),
            "completion answered inside the script: {result}"
        );
        let start = Instant::now();
        let result = client.call(
            "textDocument/hover",
            text_document_position(&file, hover_at.clone()),
        );
        hovers.push(start.elapsed());
        assert!(result.get("contents").is_some(), "hover answered: {result}");
        let start = Instant::now();
        let result = client.call(
            "textDocument/definition",
            text_document_position(&file, definition_at.clone()),
        );
        definitions.push(start.elapsed());
        assert!(
            result.get("range").is_some(),
            "definition answered: {result}"
        );
    }
    println!(
        "{label} ({} bytes, {count} diagnostics): didChange→first publishDiagnostics p50 {:.1} ms p95 {:.1} ms; \
         →full analysis p50 {:.1} ms (ranged edit {:.1} ms); hover right after an edit p50 {:.1} ms p95 {:.1} ms; hover p50 {:.1} ms p95 {:.1} ms; definition p50 {:.1} ms p95 {:.1} ms; completion in a script p50 {:.1} ms p95 {:.1} ms; signature help in a script p50 {:.1} ms p95 {:.1} ms; server peak RSS {} MiB",
        text.len(),
        ms(percentile(&mut first, 0.5)),
        ms(percentile(&mut first, 0.95)),
        ms(percentile(&mut full, 0.5)),
        ms(percentile(&mut ranged, 0.5)),
        ms(percentile(&mut hovers_after_edit, 0.5)),
        ms(percentile(&mut hovers_after_edit, 0.95)),
        ms(percentile(&mut hovers, 0.5)),
        ms(percentile(&mut hovers, 0.95)),
        ms(percentile(&mut definitions, 0.5)),
        ms(percentile(&mut definitions, 0.95)),
        ms(percentile(&mut completions, 0.5)),
        ms(percentile(&mut completions, 0.95)),
        ms(percentile(&mut signatures, 0.5)),
        ms(percentile(&mut signatures, 0.95)),
        client.server_peak_rss_kib().unwrap_or(0) / 1024,
    );
    client.shutdown();
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_200_kb() {
    run("200 KB", Input::Clean, 200 * 1024, 20);
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_2_mb() {
    run("2 MB", Input::Clean, 2 * 1024 * 1024, 8);
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_200_kb_full_of_errors() {
    run("200 KB noisy", Input::Noisy, 200 * 1024, 20);
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_2_mb_full_of_errors() {
    run("2 MB noisy", Input::Noisy, 2 * 1024 * 1024, 8);
}

#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_10_mb() {
    run("10 MB", Input::Clean, 10 * 1024 * 1024, 4);
}

/// An edit in one file of a 1,000-file workspace (20 bundles × 50 clean files of 23 KB, linked
/// across bundles): what re-analysis costs when the workspace is large and the file small.
#[test]
#[ignore = "benchmark: run with --ignored --nocapture (release build for real figures)"]
fn latency_in_a_1000_file_workspace() {
    let dir = temp_dir("bench-workspace");
    lf_gen::clean_workspace(&dir, 20, 50, 23_000, 1).expect("workspace written");
    let path = dir.join("bundle_19/sources");
    let path = std::fs::read_dir(&path)
        .expect("sources")
        .flatten()
        .map(|e| e.path())
        .find(|p| p.extension().is_some_and(|e| e == "lf"))
        .expect("a file");
    let text = std::fs::read_to_string(&path).expect("read");
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&path);
    let start = Instant::now();
    client.open(&file, 1, &text);
    client.diagnostics(&file, Some(1));
    let opened = start.elapsed();
    let script = text.find("@{").expect("a script") + 2;
    let at = position_at(&text, script, true);
    let mut edits = Vec::new();
    for round in 0..20 {
        let version = round + 2;
        let message = framed(&json!({
            "jsonrpc": "2.0",
            "method": "textDocument/didChange",
            "params": {
                "textDocument": { "uri": file, "version": version },
                "contentChanges": [{ "range": { "start": at, "end": at }, "text": format!(" -- {round}\n") }],
            },
        }));
        let start = Instant::now();
        client.send_raw(&message);
        let published = |p: &Value| p["uri"] == file && p["version"] == version;
        let arrived = client.notification_received("textDocument/publishDiagnostics", published);
        assert_eq!(arrived.message["params"]["diagnostics"], json!([]));
        edits.push(arrived.at - start);
    }
    println!(
        "1,000-file workspace: first diagnostics after open {:.0} ms (includes the start-up scan); \
         ranged edit → publishDiagnostics p50 {:.1} ms p95 {:.1} ms; server peak RSS {} MiB",
        ms(opened),
        ms(percentile(&mut edits, 0.5)),
        ms(percentile(&mut edits, 0.95)),
        client.server_peak_rss_kib().unwrap_or(0) / 1024,
    );
    client.shutdown();
}
