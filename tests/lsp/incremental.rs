//! Incremental text sync: the server applies ranged `didChange`s exactly as the editor does.
//! Random edits (CJK, emoji, newlines, several changes per notification) in both position
//! encodings; afterwards `textDocument/formatting`, which returns the formatted whole document,
//! must equal the formatter's output for the text the client holds: any byte the server got
//! wrong shows.

mod support;

use lf_gen::Rng;
use serde_json::json;
use support::*;

/// The text inside the script stays opaque to the `.lf` grammar (it never holds `@` or `}`),
/// so every intermediate text parses and formatting never refuses.
/// Not in canonical style (the spaces after `edited`), so formatting always answers with the
/// whole document.
const START: &str =
    "edited    {\n  --> a {\n    port done true\n    action result == nil @{\n      x = 1\n    }@\n  }\n}\n";
const PIECES: &[&str] = &[
    "y",
    "ключ",
    "日本語",
    "🤖",
    "👩‍🔧",
    "\n",
    " = ",
    "-- é\n",
    "ab\ncd",
    "😀😀",
    "\t",
];

/// A char boundary in `lo..=hi`.
fn boundary(text: &str, rng: &mut Rng, lo: usize, hi: usize) -> usize {
    let mut at = lo + rng.below(hi - lo + 1);
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    at.max(lo)
}

fn formatted_by_server(client: &mut Client, file: &str) -> String {
    let edits = client.call(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": file }, "options": { "tabSize": 2, "insertSpaces": true } }),
    );
    match edits.as_array().map(Vec::as_slice) {
        Some([edit]) => edit["newText"].as_str().expect("newText").to_string(),
        _ => panic!("unexpected formatting answer: {edits}"),
    }
}

fn random_edits(utf8: bool, seed: u64) {
    let mut client = Client::start(None, if utf8 { &["utf-8"] } else { &["utf-16"] });
    let file = "file:///virtual/edited.lf";
    let mut text = START.to_string();
    client.open(file, 1, &text);
    let mut rng = Rng::new(seed);
    for version in 2..60 {
        let mut changes = Vec::new();
        for _ in 0..1 + rng.below(3) {
            // The editable region: the script's content.
            let lo = text.find("@{").unwrap() + 2;
            let hi = text.find("}@").unwrap();
            let start = boundary(&text, &mut rng, lo, hi);
            let end = match rng.chance(50) {
                true => boundary(&text, &mut rng, start, hi.min(start + 12)),
                false => start,
            };
            let inserted: String = (0..rng.below(3)).map(|_| rng.pick(PIECES)).collect();
            changes.push(json!({
                "range": { "start": position_at(&text, start, utf8), "end": position_at(&text, end, utf8) },
                "text": inserted,
            }));
            text.replace_range(start..end, &inserted);
        }
        client.notify(
            "textDocument/didChange",
            json!({ "textDocument": { "uri": file, "version": version }, "contentChanges": changes }),
        );
    }
    let expected = lf_syntax::format::format(&text).expect("the client's text formats");
    let server = formatted_by_server(&mut client, file);
    assert_eq!(
        server, expected,
        "server text diverged (utf8: {utf8}, seed {seed})"
    );
    assert!(client.shutdown().success());
}

#[test]
fn random_ranged_edits_keep_the_server_text_equal_to_the_editor_text_utf16() {
    for seed in 1..4 {
        random_edits(false, seed);
    }
}

#[test]
fn random_ranged_edits_keep_the_server_text_equal_to_the_editor_text_utf8() {
    for seed in 1..4 {
        random_edits(true, seed);
    }
}

#[test]
fn the_server_offers_incremental_sync() {
    let client = Client::start(None, &["utf-16"]);
    let sync = &client.initialize_result["capabilities"]["textDocumentSync"];
    assert_eq!(sync["change"], 2, "{sync}");
    assert!(client.shutdown().success());
}

#[test]
fn out_of_range_and_inverted_ranges_are_clamped_and_the_server_keeps_serving() {
    let mut client = Client::start(None, &["utf-16"]);
    let file = "file:///virtual/clamped.lf";
    client.open(file, 1, "clamped { port p true }\n");
    // Past the end of line 0 means its end (before the `\n`); past the last line, the end of
    // the text. An inverted range is read as its reverse: the space after `clamped`.
    let changes = json!([
        { "range": { "start": { "line": 0, "character": 400 }, "end": { "line": 9, "character": 0 } },
          "text": "-- tail\n" },
        { "range": { "start": { "line": 0, "character": 8 }, "end": { "line": 0, "character": 7 } },
          "text": "\n" },
    ]);
    client.notify(
        "textDocument/didChange",
        json!({ "textDocument": { "uri": file, "version": 2 }, "contentChanges": changes }),
    );
    let diagnostics = client.diagnostics(file, Some(2));
    assert!(
        diagnostics.iter().all(|d| d["severity"] != 1),
        "{diagnostics:?}"
    );
    let expected = lf_syntax::format::format("clamped\n{ port p true }-- tail\n").unwrap();
    assert_eq!(formatted_by_server(&mut client, file), expected);
    assert!(client.shutdown().success());
}
