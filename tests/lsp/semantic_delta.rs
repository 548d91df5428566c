//! `textDocument/semanticTokens/range` and `/full/delta` over real JSON-RPC against `lfc lsp`,
//! under UTF-8 and UTF-16 positions.

mod support;

use serde_json::{json, Value};
use support::*;

const TEXT: &str = r#"-- 日本語のコメント 🤖
sem {
  port done "ロボット🤖" ~= "" and child("a").port("p")
  port failed child("a").result.n > 1
  parameterType { float speed; }

  --> a {
    port p true
    resultType { int n; }
  }
}
"#;

/// (line, start, length, type, modifiers) per token, decoded from LSP's relative form.
fn decode(data: &Value) -> Vec<[u64; 5]> {
    let numbers: Vec<u64> = data
        .as_array()
        .expect("data array")
        .iter()
        .map(|v| v.as_u64().expect("u32"))
        .collect();
    assert_eq!(numbers.len() % 5, 0);
    let (mut line, mut start) = (0, 0);
    numbers
        .chunks(5)
        .map(|c| {
            if c[0] > 0 {
                line += c[0];
                start = c[1];
            } else {
                start += c[1];
            }
            [line, start, c[2], c[3], c[4]]
        })
        .collect()
}

/// Applies LSP semantic token edits (integer offsets into the flat array) to `data`.
fn apply(data: &Value, edits: &Value) -> Value {
    let mut numbers: Vec<Value> = data.as_array().expect("data").clone();
    let mut edits: Vec<&Value> = edits.as_array().expect("edits").iter().collect();
    // Edits refer to the original array: apply from the back.
    edits.sort_by_key(|e| std::cmp::Reverse(e["start"].as_u64()));
    for edit in edits {
        let start = edit["start"].as_u64().expect("start") as usize;
        let count = edit["deleteCount"].as_u64().expect("deleteCount") as usize;
        let insert: Vec<Value> = edit["data"].as_array().cloned().unwrap_or_default();
        numbers.splice(start..start + count, insert);
    }
    Value::Array(numbers)
}

fn start(name: &str, encodings: &[&str]) -> (Client, String, bool) {
    let dir = temp_dir(name);
    write_files(&dir, &[("sem.lf", TEXT)]);
    let mut client = Client::start(Some(&dir), encodings);
    let provider = &client.initialize_result["capabilities"]["semanticTokensProvider"];
    assert_eq!(provider["range"], true, "{provider}");
    assert_eq!(provider["full"]["delta"], true, "{provider}");
    let utf8 = client.initialize_result["capabilities"]["positionEncoding"] == "utf-8";
    let file = uri(&dir.join("sem.lf"));
    client.open(&file, 1, TEXT);
    (client, file, utf8)
}

fn full(client: &mut Client, file: &str) -> Value {
    client.call(
        "textDocument/semanticTokens/full",
        json!({ "textDocument": { "uri": file } }),
    )
}

fn range_tokens_are_the_full_tokens_in_the_range(encodings: &[&str], name: &str) {
    let (mut client, file, utf8) = start(name, encodings);
    assert_eq!(utf8, encodings.contains(&"utf-8"));
    let all = decode(&full(&mut client, &file)["data"]);
    // From inside the string with CJK and emoji on line 2 to the middle of line 4.
    let from = position_of(TEXT, "ロボット", 0, 3, utf8);
    let to = position_of(TEXT, "float speed", 0, 2, utf8);
    let result = client.call(
        "textDocument/semanticTokens/range",
        json!({ "textDocument": { "uri": file }, "range": { "start": from, "end": to } }),
    );
    let ranged = decode(&result["data"]);
    let start = (
        from["line"].as_u64().unwrap(),
        from["character"].as_u64().unwrap(),
    );
    let end = (
        to["line"].as_u64().unwrap(),
        to["character"].as_u64().unwrap(),
    );
    let expected: Vec<[u64; 5]> = all
        .iter()
        .filter(|t| (t[0], t[1] + t[2]) > start && (t[0], t[1]) < end)
        .copied()
        .collect();
    assert!(!expected.is_empty() && expected.len() < all.len());
    assert_eq!(ranged, expected);
    // The string token the range starts inside is included, with its encoded length.
    let string_len = if utf8 {
        "\"ロボット🤖\"".len()
    } else {
        "\"ロボット🤖\"".encode_utf16().count()
    } as u64;
    assert_eq!(ranged[0][0], 2);
    assert_eq!(ranged[0][2], string_len);
    client.shutdown();
}

#[test]
fn range_tokens_utf8() {
    range_tokens_are_the_full_tokens_in_the_range(&["utf-8"], "semrange8");
}

#[test]
fn range_tokens_utf16() {
    range_tokens_are_the_full_tokens_in_the_range(&["utf-16"], "semrange16");
}

fn delta_applied_to_the_previous_data_is_the_new_full(encodings: &[&str], name: &str) {
    let (mut client, file, _) = start(name, encodings);
    let first = full(&mut client, &file);
    let first_id = first["resultId"].as_str().expect("resultId").to_string();
    // Edit: a new child with a port, and a longer name before the emoji line's string.
    let edited = TEXT
        .replace("port done \"ロボット", "port finished \"ロボット")
        .replace("  --> a {", "  b {\n    port q false\n  }\n\n  --> a {");
    client.change(&file, 2, &edited);
    let delta = client.call(
        "textDocument/semanticTokens/full/delta",
        json!({ "textDocument": { "uri": file }, "previousResultId": first_id }),
    );
    let edits = delta.get("edits").expect("a delta, not full tokens");
    assert!(delta.get("data").is_none(), "{delta}");
    let delta_id = delta["resultId"].as_str().expect("resultId").to_string();
    assert_ne!(delta_id, first_id);
    let patched = apply(&first["data"], edits);
    // One edit, smaller than the whole array (the common prefix and suffix are kept).
    let list = edits.as_array().unwrap();
    assert_eq!(list.len(), 1, "{delta}");
    assert!(list[0]["start"].as_u64().unwrap() > 0, "{delta}");
    let fresh = full(&mut client, &file);
    assert_eq!(patched, fresh["data"]);
    assert_ne!(patched, first["data"]);
    // No change since the last result: no edits.
    let fresh_id = fresh["resultId"].as_str().unwrap().to_string();
    let same = client.call(
        "textDocument/semanticTokens/full/delta",
        json!({ "textDocument": { "uri": file }, "previousResultId": fresh_id }),
    );
    assert_eq!(same["edits"], json!([]), "{same}");
    // A superseded id (only the last result is kept) and an unknown one get the full tokens.
    for previous in [first_id.as_str(), "no-such-id"] {
        let answer = client.call(
            "textDocument/semanticTokens/full/delta",
            json!({ "textDocument": { "uri": file }, "previousResultId": previous }),
        );
        assert!(answer.get("edits").is_none(), "{answer}");
        assert_eq!(answer["data"], fresh["data"]);
        assert!(answer["resultId"].is_string());
    }
    client.shutdown();
}

#[test]
fn delta_utf8() {
    delta_applied_to_the_previous_data_is_the_new_full(&["utf-8"], "semdelta8");
}

#[test]
fn delta_utf16() {
    delta_applied_to_the_previous_data_is_the_new_full(&["utf-16"], "semdelta16");
}

#[test]
fn result_ids_are_per_document_and_unknown_documents_are_errors() {
    let (mut client, file, _) = start("semunknown", &["utf-8"]);
    let id = full(&mut client, &file)["resultId"]
        .as_str()
        .expect("resultId")
        .to_string();
    // Another document does not know this id: full tokens.
    let other = "untitled:other.lf";
    let text = "other {\n  port p true\n}\n";
    client.open(other, 1, text);
    let answer = client.call(
        "textDocument/semanticTokens/full/delta",
        json!({ "textDocument": { "uri": other }, "previousResultId": id }),
    );
    assert!(answer.get("edits").is_none(), "{answer}");
    assert_eq!(decode(&answer["data"]).len(), 4, "{answer}");
    // The first document still has its result.
    let answer = client.call(
        "textDocument/semanticTokens/full/delta",
        json!({ "textDocument": { "uri": file }, "previousResultId": id }),
    );
    assert_eq!(answer["edits"], json!([]), "{answer}");
    for (method, extra) in [
        (
            "textDocument/semanticTokens/full/delta",
            json!({ "previousResultId": "1" }),
        ),
        (
            "textDocument/semanticTokens/range",
            json!({ "range": { "start": { "line": 0, "character": 0 }, "end": { "line": 1, "character": 0 } } }),
        ),
    ] {
        let mut params = extra;
        params["textDocument"] = json!({ "uri": "file:///nowhere/missing.lf" });
        let response = client.request(method, params);
        assert_eq!(response["error"]["code"], -32602, "{response}");
    }
    // The server keeps serving.
    assert!(full(&mut client, &file)["data"].is_array());
    client.shutdown();
}
