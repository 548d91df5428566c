//! Fields of a child's result over real JSON-RPC against `lfc lsp`: `child("x").result.f` for an
//! inline child, a child linking a workspace machine (another file) and a dynamic link; go to
//! definition, hover and completion, with UTF-8 and UTF-16 positions.

mod support;

use serde_json::{json, Value};
use support::*;

const CELL: &str = r#"cell {
  port done "ロボット🤖" ~= "" and child("plan").result.pose.x > 0.5 and child("grab").result.width < 2.0
  port failed child("grab").result.ok == false or child("ask").result.name == ""
  parameterType {
    float speed;
    { port done resultType { string name; } } asker;
  }

  --> plan {
    port ok true -> grab
    resultType {
      { float x; float y; } pose;
      [3]float joints;
    }
  }

  grab <- gripper {
    port done -> ask
  } where { speed: child("plan").result.pose.y; }

  ask <- parameter.asker {
    port done
  }
}
"#;

const GRIPPER: &str = r#"gripper {
  port done result.ok
  parameterType { float speed; }
  resultType {
    bool ok;
    float width;
  }
  entry @{ setResult({ ok = true, width = 0.1 }) }@
}
"#;

struct Session {
    client: Client,
    cell: String,
    gripper: String,
    utf8: bool,
}

fn start(name: &str, encodings: &[&str]) -> Session {
    let dir = temp_dir(&format!("fields-{name}"));
    write_files(
        &dir,
        &[
            ("cells/manifest.json", r#"{"version":"1.0"}"#),
            ("cells/sources/cell.lf", CELL),
            ("cells/sources/gripper.lf", GRIPPER),
        ],
    );
    let mut client = Client::start(Some(&dir), encodings);
    let cell = uri(&dir.join("cells/sources/cell.lf"));
    let gripper = uri(&dir.join("cells/sources/gripper.lf"));
    client.open(&cell, 1, CELL);
    client.diagnostics(&cell, Some(1));
    let utf8 = client.initialize_result["capabilities"]["positionEncoding"] == "utf-8";
    assert_eq!(utf8, encodings.contains(&"utf-8"));
    Session {
        client,
        cell,
        gripper,
        utf8,
    }
}

impl Session {
    fn at(&self, text: &str, needle: &str, n: usize, delta: usize) -> Value {
        position_of(text, needle, n, delta, self.utf8)
    }

    fn range(&self, text: &str, needle: &str, n: usize, delta: usize, len: usize) -> Value {
        let start = self.at(text, needle, n, delta);
        let end = self.at(text, needle, n, delta + len);
        json!({ "start": start, "end": end })
    }

    fn definition(&mut self, position: Value) -> Value {
        let uri = self.cell.clone();
        self.client.call(
            "textDocument/definition",
            text_document_position(&uri, position),
        )
    }

    fn hover(&mut self, uri: &str, position: Value) -> String {
        let result = self
            .client
            .call("textDocument/hover", text_document_position(uri, position));
        assert_eq!(result["contents"]["kind"], "markdown", "{result}");
        result["contents"]["value"]
            .as_str()
            .unwrap_or_default()
            .to_string()
    }

    fn completion(&mut self, uri: &str, position: Value) -> Vec<(String, String)> {
        let result = self.client.call(
            "textDocument/completion",
            text_document_position(uri, position),
        );
        let items = result
            .as_array()
            .or_else(|| result["items"].as_array())
            .cloned()
            .unwrap_or_default();
        items
            .iter()
            .map(|item| {
                (
                    item["label"].as_str().unwrap_or_default().to_string(),
                    item["detail"].as_str().unwrap_or_default().to_string(),
                )
            })
            .collect()
    }
}

fn definition_of_child_result_fields(encodings: &[&str]) {
    let name = if encodings.contains(&"utf-8") {
        "def8"
    } else {
        "def16"
    };
    let mut s = start(name, encodings);
    // Inline child: `child("plan").result.pose.x` → `x` in plan's resultType (same file); the
    // line has CJK and an emoji before the cursor.
    let result = s.definition(s.at(CELL, "result.pose.x", 0, 12));
    assert_eq!(result["uri"], s.cell.as_str());
    assert_eq!(result["range"], s.range(CELL, "float x;", 0, 6, 1));
    // … and `pose` itself.
    let result = s.definition(s.at(CELL, "result.pose.x", 0, 8));
    assert_eq!(result["range"], s.range(CELL, "pose;", 0, 0, 4));
    // In a `where` (the parent's scope): `child("plan").result.pose.y`.
    let result = s.definition(s.at(CELL, "result.pose.y", 0, 12));
    assert_eq!(result["range"], s.range(CELL, "float y;", 0, 6, 1));
    // A child linking gripper.lf: the field is in the other file.
    let result = s.definition(s.at(CELL, "result.width", 0, 8));
    assert_eq!(result["uri"], s.gripper.as_str());
    assert_eq!(result["range"], s.range(GRIPPER, "width;", 0, 0, 5));
    let result = s.definition(s.at(CELL, "result.ok", 0, 7));
    assert_eq!(result["uri"], s.gripper.as_str());
    assert_eq!(result["range"], s.range(GRIPPER, "ok;", 0, 0, 2));
    // `.result` itself: the child's `resultType` declaration (the linked machine's for a link).
    let result = s.definition(s.at(CELL, "result.pose.x", 0, 3));
    assert_eq!(result["uri"], s.cell.as_str());
    assert_eq!(
        result["range"],
        s.range(CELL, "resultType {\n      {", 0, 0, 10)
    );
    let result = s.definition(s.at(CELL, "result.ok", 0, 6));
    assert_eq!(result["uri"], s.gripper.as_str());
    assert_eq!(result["range"], s.range(GRIPPER, "resultType", 0, 0, 10));
    // A dynamic link (`ask <- parameter.asker`): the field inside the interface type's
    // resultType, and `.result` itself: that type.
    let result = s.definition(s.at(CELL, "result.name", 0, 8));
    assert_eq!(result["uri"], s.cell.as_str());
    assert_eq!(result["range"], s.range(CELL, "name; } } asker", 0, 0, 4));
    let result = s.definition(s.at(CELL, "result.name", 0, 2));
    assert_eq!(
        result["range"],
        s.range(CELL, "{ string name; }", 0, 0, "{ string name; }".len())
    );
    // Not a field of the result: nothing.
    let text = CELL.replace("result.width", "result.widht");
    s.client.change(&s.cell.clone(), 2, &text);
    let result = s.definition(s.at(&text, "result.widht", 0, 8));
    assert_eq!(result, Value::Null);
    s.client.shutdown();
}

#[test]
fn definition_of_child_result_fields_utf8() {
    definition_of_child_result_fields(&["utf-8", "utf-16"]);
}

#[test]
fn definition_of_child_result_fields_utf16() {
    definition_of_child_result_fields(&["utf-16"]);
}

#[test]
fn hover_shows_the_field_type_and_where_it_is_declared() {
    let mut s = start("hover", &["utf-16"]);
    let cell = s.cell.clone();
    let markdown = s.hover(&cell, s.at(CELL, "result.pose.x", 0, 8));
    assert!(
        markdown.contains("**field** `child(\"plan\").result.pose`"),
        "{markdown}"
    );
    assert!(
        markdown.contains("{ float x; float y; } pose;"),
        "{markdown}"
    );
    assert!(markdown.contains("resultType of `cell.plan`"), "{markdown}");
    let markdown = s.hover(&cell, s.at(CELL, "result.width", 0, 9));
    assert!(markdown.contains("float width;"), "{markdown}");
    assert!(
        markdown.contains("`gripper` (linked by `grab`)"),
        "{markdown}"
    );
    assert!(markdown.contains("gripper.lf"), "{markdown}");
    // `.result` itself: the whole result type.
    let markdown = s.hover(&cell, s.at(CELL, "result.ok", 0, 2));
    assert!(
        markdown.contains("**result** of child `grab`"),
        "{markdown}"
    );
    assert!(
        markdown.contains("resultType { bool ok; float width; }"),
        "{markdown}"
    );
    // A dynamic link: the result type of the interface its target has.
    let markdown = s.hover(&cell, s.at(CELL, "result.name", 0, 8));
    assert!(markdown.contains("string name;"), "{markdown}");
    assert!(
        markdown.contains("interface of `parameter.asker`"),
        "{markdown}"
    );
    // An undeclared field says so.
    let text = CELL.replace("result.pose.x", "result.pose.z");
    s.client.change(&cell, 2, &text);
    let markdown = s.hover(&cell, s.at(&text, "result.pose.z", 0, 12));
    assert!(markdown.contains("not declared"), "{markdown}");
    s.client.shutdown();
}

#[test]
fn completion_after_child_result_lists_its_fields() {
    for encodings in [&["utf-8"][..], &["utf-16"][..]] {
        let name = format!("complete-{}", encodings[0]);
        let mut s = start(&name, encodings);
        let cell = s.cell.clone();
        // A half-typed condition (on a line with CJK and an emoji) before the next element.
        let mut version = 1;
        let mut complete = |s: &mut Session, typed: &str| {
            let line = format!("  port probe \"日本🤖\" ~= \"\" and {typed}\n  parameterType {{");
            let text = CELL.replacen("  parameterType {", &line, 1);
            version += 1;
            s.client.change(&cell, version, &text);
            let needle = format!("and {typed}");
            s.completion(&cell, s.at(&text, &needle, 0, needle.len()))
        };
        let pairs = |list: &[(&str, &str)]| -> Vec<(String, String)> {
            list.iter()
                .map(|(a, b)| (a.to_string(), b.to_string()))
                .collect()
        };
        assert_eq!(
            complete(&mut s, "child(\"grab\").result."),
            pairs(&[("ok", "bool"), ("width", "float")]),
            "{encodings:?}"
        );
        assert_eq!(
            complete(&mut s, "child(\"plan\").result.pose."),
            pairs(&[("x", "float"), ("y", "float")])
        );
        assert_eq!(
            complete(&mut s, "child(\"plan\").result."),
            pairs(&[("pose", "{ float x; float y; }"), ("joints", "[3]float")])
        );
        assert_eq!(
            complete(&mut s, "child(\"ask\").result."),
            pairs(&[("name", "string")])
        );
        // Right after `child("plan").` the members are still `port` and `result`.
        let labels: Vec<String> = complete(&mut s, "child(\"plan\").")
            .into_iter()
            .map(|(label, _)| label)
            .collect();
        assert_eq!(labels, vec!["port".to_string(), "result".to_string()]);
        // In the middle of an existing path: `child("ask").result.|name`.
        s.client.change(&cell, 99, CELL);
        let items = s.completion(&cell, s.at(CELL, "child(\"ask\").result.name", 0, 20));
        assert_eq!(items, pairs(&[("name", "string")]));
        s.client.shutdown();
    }
}

#[test]
fn references_of_a_result_field_include_child_result_uses_in_other_files() {
    let mut s = start("refs", &["utf-8"]);
    let gripper = s.gripper.clone();
    s.client.open(&gripper, 1, GRIPPER);
    let params = json!({
        "textDocument": { "uri": gripper },
        "position": s.at(GRIPPER, "width;", 0, 1),
        "context": { "includeDeclaration": true },
    });
    let result = s.client.call("textDocument/references", params);
    let mut found: Vec<(String, Value)> = result
        .as_array()
        .expect("locations")
        .iter()
        .map(|l| (l["uri"].as_str().unwrap().to_string(), l["range"].clone()))
        .collect();
    found.sort_by_key(|(u, r)| (u.clone(), r.to_string()));
    let mut expected = vec![
        (s.gripper.clone(), s.range(GRIPPER, "width;", 0, 0, 5)),
        (s.cell.clone(), s.range(CELL, "result.width", 0, 7, 5)),
        // The key of the `setResult{…}` literal in the entry script (issue 14).
        (s.gripper.clone(), s.range(GRIPPER, "width = 0.1", 0, 0, 5)),
    ];
    expected.sort_by_key(|(u, r)| (u.clone(), r.to_string()));
    assert_eq!(found, expected);
    s.client.shutdown();
}

/// `child("w").result.f` where w links a machine known only as compiled JSON on the library
/// path (Franka's `fe_lib_weight__wait`, `resultType { string error_cause; }`).
#[test]
fn result_fields_of_a_library_machine_complete_and_hover_from_its_compiled_json() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let dir = temp_dir("fields-library");
    let text = "weigh {\n  port failed child(\"w\").result.error_cause ~= \"\"\n  --> w <- fe_lib_weight__wait {\n    port success\n  } where { timeout: 5.0; desired_weight: 0.3; }\n}\n";
    write_files(&dir, &[("weigh.lf", text)]);
    let library = lf_test_support::corpus("measure_beer/5.3.0/extracted/statemachines");
    let mut client = Client::start_with_options(
        Some(&dir),
        &["utf-16"],
        json!({ "libPath": [library.to_str().unwrap()] }),
    );
    let file = uri(&dir.join("weigh.lf"));
    client.open(&file, 1, text);
    let diagnostics = client.diagnostics(&file, Some(1));
    assert!(
        diagnostics.iter().all(|d| d["severity"] == 4),
        "only hints: {diagnostics:?}"
    );

    let hover = |client: &mut Client, text: &str, needle: &str, delta: usize| {
        let position = position_of(text, needle, 0, delta, false);
        let result = client.call(
            "textDocument/hover",
            text_document_position(&file, position),
        );
        result["contents"]["value"]
            .as_str()
            .unwrap_or_default()
            .to_string()
    };
    let markdown = hover(&mut client, text, "error_cause", 2);
    assert!(markdown.contains("string error_cause;"), "{markdown}");
    assert!(markdown.contains("fe_lib_weight__wait.json"), "{markdown}");
    let markdown = hover(&mut client, text, "result.error", 2);
    assert!(
        markdown.contains("resultType { string error_cause; }"),
        "{markdown}"
    );
    let result = client.call(
        "textDocument/definition",
        text_document_position(&file, position_of(text, "error_cause", 0, 2, false)),
    );
    assert_eq!(result, Value::Null, "compiled JSON has no source to go to");

    let typing = text.replacen(".result.error_cause ~= \"\"", ".result.", 1);
    client.change(&file, 2, &typing);
    let position = position_of(&typing, "result.", 0, 7, false);
    let result = client.call(
        "textDocument/completion",
        text_document_position(&file, position),
    );
    let items = result
        .as_array()
        .or_else(|| result["items"].as_array())
        .cloned()
        .unwrap_or_default();
    let labels: Vec<(&str, &str)> = items
        .iter()
        .map(|i| {
            (
                i["label"].as_str().unwrap_or(""),
                i["detail"].as_str().unwrap_or(""),
            )
        })
        .collect();
    assert_eq!(labels, vec![("error_cause", "string")]);
    assert!(client.shutdown().success());
}
