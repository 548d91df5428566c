//! Lua scripts over real JSON-RPC against `lfc lsp` (issue 14): completion after `parameter.`
//! inside a script (the state's fields, no state-body snippets; an emoji before the cursor
//! under UTF-16), rename of a parameterType field as one `WorkspaceEdit` (the type, the script
//! and the parent's `where` block, and a linking file's `where`), semantic tokens inside the
//! script, and LF31xx diagnostics published as warnings.

mod support;

use serde_json::{json, Value};
use support::*;

const GRIP: &str = "grip {
  port done true
  parameterType {
    float width;
    bool firm;
  }
  entry @{
    print(\"🤖\", parameter.width)
    local p = parameter
    if p.firm then printf(\"%1\", parameter.width) end
  }@
}
";

const CELL: &str = "cell {
  port done child(\"g\").port(\"done\")
  --> g <- grip {
    port done
  } where { width: 0.04; firm: true; }
}
";

fn start(name: &str, encodings: &[&str]) -> (Client, std::path::PathBuf, String, String) {
    let dir = temp_dir(&format!("scripts-{name}"));
    write_files(
        &dir,
        &[
            ("cells/manifest.json", r#"{"version":"1.0"}"#),
            ("cells/sources/grip.lf", GRIP),
            ("cells/sources/cell.lf", CELL),
        ],
    );
    let client = Client::start(Some(&dir), encodings);
    let grip = uri(&dir.join("cells/sources/grip.lf"));
    let cell = uri(&dir.join("cells/sources/cell.lf"));
    (client, dir, grip, cell)
}

fn labels(result: &Value) -> Vec<(String, Value)> {
    result
        .as_array()
        .or_else(|| result["items"].as_array())
        .cloned()
        .unwrap_or_default()
        .into_iter()
        .map(|item| {
            (
                item["label"].as_str().unwrap_or_default().to_string(),
                item.clone(),
            )
        })
        .collect()
}

#[test]
fn completion_after_parameter_inside_a_script_lists_the_fields() {
    for (encodings, utf8) in [(&["utf-16"][..], false), (&["utf-8"][..], true)] {
        let (mut client, dir, grip, _) = start(if utf8 { "c8" } else { "c16" }, encodings);
        client.open(&grip, 1, GRIP);
        client.diagnostics(&grip, Some(1));
        // Right after `parameter.` (the emoji before it counts 2 UTF-16 units).
        let position = position_of(GRIP, "parameter.width)", 0, 10, utf8);
        let result = client.call(
            "textDocument/completion",
            text_document_position(&grip, position),
        );
        let items = labels(&result);
        let names: Vec<&str> = items.iter().map(|(l, _)| l.as_str()).collect();
        assert_eq!(names, vec!["width", "firm"], "{result}");
        assert_eq!(items[0].1["detail"], "float");
        assert!(
            items
                .iter()
                .all(|(_, item)| item.get("insertTextFormat").is_none()
                    || item["insertTextFormat"] == 1),
            "no snippets inside scripts: {result}"
        );
        assert!(client.shutdown().success());
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
}

#[test]
fn lf31_diagnostics_are_warnings() {
    let (mut client, dir, grip, _) = start("diag", &["utf-8"]);
    let text = GRIP.replace("parameter.width)\n", "parameter.widht)\n");
    client.open(&grip, 1, &text);
    let diagnostics = client.diagnostics(&grip, Some(1));
    let found = diagnostics
        .iter()
        .find(|d| d["code"] == "LF3101")
        .unwrap_or_else(|| panic!("{diagnostics:?}"));
    assert_eq!(found["severity"], 2);
    assert_eq!(
        found["range"]["start"],
        position_of(&text, "widht", 0, 0, true)
    );
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

/// The edits of a `WorkspaceEdit` applied to `text` (changes of `uri` only).
fn apply(edit: &Value, uri: &str, text: &str) -> String {
    let edits: Vec<Value> = match edit.get("changes") {
        Some(changes) => changes[uri].as_array().cloned().unwrap_or_default(),
        None => edit["documentChanges"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|c| c["textDocument"]["uri"] == uri)
            .flat_map(|c| c["edits"].as_array().cloned().unwrap_or_default())
            .collect(),
    };
    let offset_of = |position: &Value| {
        let line = position["line"].as_u64().unwrap() as usize;
        let character = position["character"].as_u64().unwrap() as usize;
        let line_start: usize = text.split_inclusive('\n').take(line).map(str::len).sum();
        line_start + character
    };
    let mut spans: Vec<(usize, usize, String)> = edits
        .iter()
        .map(|e| {
            (
                offset_of(&e["range"]["start"]),
                offset_of(&e["range"]["end"]),
                e["newText"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    spans.sort_by_key(|(start, ..)| std::cmp::Reverse(*start));
    let mut out = text.to_string();
    for (start, end, new) in spans {
        out.replace_range(start..end, &new);
    }
    out
}

#[test]
fn renaming_a_field_edits_the_type_the_scripts_and_the_where_blocks_at_once() {
    let (mut client, dir, grip, cell) = start("rename", &["utf-8"]);
    client.open(&grip, 1, GRIP);
    client.open(&cell, 1, CELL);
    client.diagnostics(&grip, Some(1));
    // The linking file's link resolves once lf-check has analysed it.
    client.diagnostics(&cell, Some(1));
    let edit = client.call(
        "textDocument/rename",
        json!({
            "textDocument": { "uri": grip },
            "position": position_of(GRIP, "width;", 0, 1, true),
            "newName": "span",
        }),
    );
    let grip_after = apply(&edit, &grip, GRIP);
    assert!(grip_after.contains("float span;"), "{grip_after}");
    assert!(
        grip_after.contains("print(\"🤖\", parameter.span)"),
        "{grip_after}"
    );
    assert!(
        grip_after.contains("printf(\"%1\", parameter.span)"),
        "{grip_after}"
    );
    let cell_after = apply(&edit, &cell, CELL);
    assert!(
        cell_after.contains("where { span: 0.04; firm: true; }"),
        "{edit}"
    );
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn semantic_tokens_cover_the_lua_inside_scripts() {
    let (mut client, dir, grip, _) = start("tokens", &["utf-8"]);
    client.open(&grip, 1, GRIP);
    let decoded = client.semantic_tokens(&grip);
    let kind_at = |needle: &str, n: usize| {
        let position = position_of(GRIP, needle, n, 0, true);
        let (l, c) = (position["line"].as_u64(), position["character"].as_u64());
        decoded
            .iter()
            .find(|t| Some(t.line) == l && Some(t.column) == c)
            .map(|t| t.kind.clone())
    };
    assert_eq!(kind_at("local p", 0).as_deref(), Some("keyword"));
    assert_eq!(kind_at("\"🤖\"", 0).as_deref(), Some("string"));
    assert_eq!(kind_at("print(", 0).as_deref(), Some("function"));
    assert_eq!(kind_at("parameter.width)", 0).as_deref(), Some("variable"));
    assert_eq!(kind_at("width)", 0).as_deref(), Some("property"));
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
