//! Hover, completion, symbols, folding, semantic tokens, code actions and the state-machine
//! diagram over real JSON-RPC against `lfc lsp`.

mod support;

use serde_json::{json, Value};
use support::*;

fn start(name: &str) -> (Client, String, String) {
    let (dir, app, motion) = app_workspace(name);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let app_uri = uri(&app);
    client.open(&app_uri, 1, APP);
    client.diagnostics(&app_uri, Some(1));
    (client, app_uri, uri(&motion))
}

fn at(text: &str, needle: &str, n: usize, delta: usize) -> Value {
    position_of(text, needle, n, delta, true)
}

fn hover(client: &mut Client, uri: &str, position: Value) -> String {
    let result = client.call("textDocument/hover", text_document_position(uri, position));
    assert_eq!(result["contents"]["kind"], "markdown", "{result}");
    result["contents"]["value"]
        .as_str()
        .unwrap_or_default()
        .to_string()
}

#[test]
fn hover_on_states_links_barriers_builtins_and_types() {
    let (mut client, app, _) = start("hover");
    let link = hover(&mut client, &app, at(APP, "--> work", 0, 5));
    assert!(link.contains("**link** `work`"), "{link}");
    assert!(link.contains("links to `motion`"), "{link}");
    assert!(link.contains("motion.lf"), "{link}");
    assert!(link.contains("`done`"), "{link}");
    assert!(link.contains("parameterType { float speed; }"), "{link}");
    let state = hover(&mut client, &app, at(APP, "  wait {", 0, 3));
    assert!(state.contains("**state** `wait`"), "{state}");
    assert!(
        state.contains("`success` when `result` → `work`"),
        "{state}"
    );
    assert!(state.contains("resultType bool"), "{state}");
    let barrier = hover(&mut client, &app, at(APP, "barrier both", 0, 9));
    assert!(barrier.contains("**barrier** `both`"), "{barrier}");
    assert!(barrier.contains("`work`, `wait`"), "{barrier}");
    let child = hover(&mut client, &app, at(APP, "child(", 0, 1));
    assert!(child.contains("child state"), "{child}");
    let set_result = hover(&mut client, &app, at(APP, "setResult", 0, 3));
    assert!(set_result.contains("setResult(v)"), "{set_result}");
    let ty = hover(&mut client, &app, at(APP, "parameterType", 0, 3));
    assert!(
        ty.contains("parameterType { float timeout; { float x; float y; } pose; }"),
        "{ty}"
    );
    let field = hover(&mut client, &app, at(APP, "parameter.timeout", 0, 12));
    assert!(field.contains("float timeout;"), "{field}");
    client.shutdown();
}

fn labels(result: &Value) -> Vec<String> {
    let items = match result {
        Value::Array(items) => items.clone(),
        other => other["items"].as_array().cloned().unwrap_or_default(),
    };
    let mut out: Vec<String> = items
        .iter()
        .map(|i| i["label"].as_str().unwrap_or_default().to_string())
        .collect();
    out.sort();
    out
}

fn complete(client: &mut Client, uri: &str, version: i64, text: &str, marker: &str) -> Vec<String> {
    let offset = text.find(marker).expect("marker");
    let clean = text.replacen(marker, "", 1);
    client.change(uri, version, &clean);
    let position = position_of(&clean, "", 0, offset, true);
    labels(&client.call(
        "textDocument/completion",
        text_document_position(uri, position),
    ))
}

#[test]
fn completion_in_each_context() {
    let (mut client, app, _) = start("completion");
    let base = "app {\n  port Success child(\"|\")\n  parameterType { float timeout; { float x; } pose; }\n  --> work <- motion {\n    port done -> wait\n  }\n  wait {\n    port success result -> work\n  }\n}\n";
    assert_eq!(
        complete(&mut client, &app, 2, base, "|"),
        vec!["wait", "work"]
    );
    let port = base.replace("child(\"|\")", "child(\"work\").port(\"|\")");
    assert_eq!(
        complete(&mut client, &app, 3, &port, "|"),
        vec!["done", "failed"]
    );
    let sibling = base
        .replace("child(\"|\")", "true")
        .replace("-> wait", "-> |");
    assert_eq!(
        complete(&mut client, &app, 4, &sibling, "|"),
        vec!["wait", "work"]
    );
    let machine = base
        .replace("child(\"|\")", "true")
        .replace("<- motion", "<- |");
    assert_eq!(
        complete(&mut client, &app, 5, &machine, "|"),
        vec!["motion"]
    );
    let field = base.replace("child(\"|\")", "parameter.|");
    assert_eq!(
        complete(&mut client, &app, 6, &field, "|"),
        vec!["pose", "timeout"]
    );
    let nested = base.replace("child(\"|\")", "parameter.pose.|");
    assert_eq!(complete(&mut client, &app, 7, &nested, "|"), vec!["x"]);
    let ty = base
        .replace("child(\"|\")", "true")
        .replace("{ float timeout;", "{ float timeout; |");
    let types = complete(&mut client, &app, 8, &ty, "|");
    assert_eq!(types, vec!["bool", "float", "int", "string"]);
    let element = base
        .replace("child(\"|\")", "true")
        .replace("  wait {\n", "  wait {\n    |\n");
    let elements = complete(&mut client, &app, 9, &element, "|");
    for keyword in [
        "-->",
        "action",
        "barrier",
        "clientData",
        "entry",
        "exit",
        "port",
        "resultType",
    ] {
        assert!(elements.contains(&keyword.to_string()), "{elements:?}");
    }
    let client_data = base
        .replace("child(\"|\")", "true")
        .replace("  wait {\n", "  clientData { |}\n  wait {\n");
    let keys = complete(&mut client, &app, 10, &client_data, "|");
    assert!(
        keys.contains(&"type".to_string()) && keys.contains(&"name".to_string()),
        "{keys:?}"
    );
    let value = base
        .replace("child(\"|\")", "true")
        .replace("  wait {\n", "  clientData { type: |}\n  wait {\n");
    assert_eq!(
        complete(&mut client, &app, 11, &value, "|"),
        vec!["\"app\"", "\"group\""]
    );
    client.shutdown();
}

#[test]
fn document_and_workspace_symbols() {
    let (mut client, app, _) = start("symbols");
    let result = client.call(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": app } }),
    );
    let root = &result[0];
    assert_eq!(root["name"], "app");
    let children: Vec<&str> = root["children"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(
        children,
        vec!["Success", "Error", "parameterType", "work", "wait", "both"]
    );
    let work = &root["children"][3];
    assert_eq!(work["detail"], "link to motion (first)");
    let ports: Vec<&str> = work["children"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(ports, vec!["done", "failed"]);
    let fields: Vec<&str> = root["children"][2]["children"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(fields, vec!["timeout", "pose"]);

    let result = client.call("workspace/symbol", json!({ "query": "go" }));
    let names: Vec<&str> = result
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, vec!["go"]);
    assert!(result[0]["location"]["uri"]
        .as_str()
        .unwrap()
        .ends_with("motion.lf"));
    let all = client.call("workspace/symbol", json!({ "query": "" }));
    assert_eq!(all.as_array().unwrap().len(), 6, "{all}");
    client.shutdown();
}

#[test]
fn folding_ranges_cover_states_scripts_types_and_comment_runs() {
    let dir = temp_dir("folding");
    let text = "-- one\n-- two\nfold {\n  parameterType {\n    float a;\n  }\n  entry @{\n    print(1)\n  }@\n  --> s {\n    port p true\n  }\n}\n";
    write_files(&dir, &[("fold.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("fold.lf"));
    client.open(&file, 1, text);
    let result = client.call(
        "textDocument/foldingRange",
        json!({ "textDocument": { "uri": file } }),
    );
    let mut ranges: Vec<(u64, u64, String)> = result
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["startLine"].as_u64().unwrap(),
                r["endLine"].as_u64().unwrap(),
                r["kind"].as_str().unwrap_or("").to_string(),
            )
        })
        .collect();
    ranges.sort();
    assert_eq!(
        ranges,
        vec![
            (0, 1, "comment".to_string()),
            (2, 12, "region".to_string()),
            (3, 5, String::new()),
            (6, 8, String::new()),
            (9, 11, "region".to_string()),
        ]
    );
    client.shutdown();
}

#[test]
fn semantic_tokens_classify_names() {
    let dir = temp_dir("semantic");
    let text = "sem {\n  port done child(\"a\").port(\"p\") -- c\n  --> a { port p true }\n}\n";
    write_files(&dir, &[("sem.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("sem.lf"));
    client.open(&file, 1, text);
    let decoded = client.semantic_tokens(&file);
    let kind_at = |l: u64, c: u64| {
        decoded
            .iter()
            .find(|t| t.line == l && t.column == c)
            .map(|t| t.kind.clone())
    };
    assert_eq!(kind_at(0, 0).as_deref(), Some("class")); // sem
    assert_eq!(kind_at(1, 2).as_deref(), Some("keyword")); // port
    assert_eq!(kind_at(1, 7).as_deref(), Some("property")); // done
    assert_eq!(kind_at(1, 12).as_deref(), Some("function")); // child
    assert_eq!(kind_at(1, 18).as_deref(), Some("string")); // "a"
    assert_eq!(kind_at(1, 33).as_deref(), Some("comment"));
    assert_eq!(kind_at(2, 2).as_deref(), Some("operator")); // -->
    assert_eq!(kind_at(2, 6).as_deref(), Some("class")); // a
    assert_eq!(kind_at(2, 17).as_deref(), Some("keyword")); // true
    client.shutdown();
}

fn actions(client: &mut Client, uri: &str, range: Value) -> Vec<Value> {
    let result = client.call(
        "textDocument/codeAction",
        json!({ "textDocument": { "uri": uri }, "range": range, "context": { "diagnostics": [] } }),
    );
    result.as_array().cloned().unwrap_or_default()
}

#[test]
fn code_actions_fix_root_name_typos_and_missing_first_child() {
    let dir = temp_dir("actions");
    let text =
        "Hello {\n  port done child(\"wrok\").port(\"sucess\")\n  work { port success true }\n}\n";
    write_files(&dir, &[("hello.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("hello.lf"));
    client.open(&file, 1, text);
    // Fixes are the analysis's: ask once its diagnostics are out, as editors do.
    client.diagnostics(&file, Some(1));
    let point = |needle: &str, delta: usize| {
        let p = at(text, needle, 0, delta);
        json!({ "start": p, "end": p })
    };
    let root = actions(&mut client, &file, point("Hello", 1));
    let titles: Vec<&str> = root.iter().map(|a| a["title"].as_str().unwrap()).collect();
    assert!(
        titles.contains(&"Rename the state to `hello` (the file's name)"),
        "{titles:?}"
    );
    let fix = root
        .iter()
        .find(|a| a["title"].as_str().unwrap().starts_with("Rename"))
        .unwrap();
    assert_eq!(fix["edit"]["changes"][&file][0]["newText"], "hello");
    assert_one_fix_per_edit(&root, &file);

    let typo = actions(&mut client, &file, point("wrok", 1));
    let fix = typo
        .iter()
        .find(|a| a["title"].as_str().unwrap().contains("`work`"))
        .expect("did you mean work");
    assert_eq!(fix["title"], "Did you mean `work`? (`wrok` → `work`)");
    assert_eq!(fix["edit"]["changes"][&file][0]["newText"], "work");
    assert_one_fix_per_edit(&typo, &file);

    // With the child name fixed, the port typo gets its own suggestion.
    let fixed = text.replace("wrok", "work");
    client.change(&file, 2, &fixed);
    client.diagnostics(&file, Some(2));
    let p = at(&fixed, "sucess", 0, 2);
    let port = actions(&mut client, &file, json!({ "start": p, "end": p }));
    assert!(
        port.iter()
            .any(|a| a["title"] == "Did you mean `success`? (`sucess` → `success`)"),
        "{port:?}"
    );

    // LF1005 is reported at the state whose children lack `-->`: its fix is offered there.
    let p = at(&fixed, "Hello", 0, 1);
    let first = actions(&mut client, &file, json!({ "start": p, "end": p }));
    let fix = first
        .iter()
        .find(|a| a["title"].as_str().unwrap().contains("first child"))
        .expect("--> fix");
    let edit = &fix["edit"]["changes"][&file][0];
    assert_eq!(edit["newText"], "--> ");
    assert_eq!(edit["range"]["start"], at(&fixed, "work {", 0, 0));
    assert_one_fix_per_edit(&first, &file);
    client.shutdown();
}

/// No problem is offered twice: the server once recomputed lf-check's fixes beside the ones
/// lf-check attached, so a root named unlike its file offered two renames.
fn assert_one_fix_per_edit(actions: &[Value], file: &str) {
    let mut edits: Vec<String> = actions
        .iter()
        .map(|a| a["edit"]["changes"][file].to_string())
        .collect();
    let count = edits.len();
    edits.sort();
    edits.dedup();
    assert_eq!(
        edits.len(),
        count,
        "the same edit offered twice: {actions:#?}"
    );
}

#[test]
fn state_machine_diagram_request() {
    let (mut client, app, _) = start("diagram");
    let result = client.call(
        "lfc/stateMachineDiagram",
        json!({ "textDocument": { "uri": app } }),
    );
    let mermaid = result["mermaid"].as_str().unwrap();
    assert!(mermaid.starts_with("stateDiagram-v2\n"), "{mermaid}");
    assert!(mermaid.contains("state \"app\" as app {"), "{mermaid}");
    assert!(mermaid.contains("[*] --> app__work"), "{mermaid}");
    assert!(
        mermaid.contains("state \"work ← motion\" as app__work"),
        "{mermaid}"
    );
    assert!(
        mermaid.contains("app__work --> app__wait : done"),
        "{mermaid}"
    );
    assert!(mermaid.contains("class app__both barrier"), "{mermaid}");
    assert!(mermaid.contains("app__both --> app__work"), "{mermaid}");
    assert!(mermaid.contains("app__both --> app__wait"), "{mermaid}");
    // Ports without `->` end in the root's ports that read them.
    assert!(
        mermaid.contains("state \"Error\" as app__port__Error"),
        "{mermaid}"
    );
    assert!(
        mermaid.contains("app__work --> app__port__Error : failed"),
        "{mermaid}"
    );
    let sub = client.call(
        "lfc/stateMachineDiagram",
        json!({ "textDocument": { "uri": app }, "state": "wait" }),
    );
    let sub = sub["mermaid"].as_str().unwrap();
    assert!(
        sub.contains("  state \"wait\" as app__wait {\n    state \"success\" as app__wait__port__success\n  }\n"),
        "{sub}"
    );
    let missing = client.request(
        "lfc/stateMachineDiagram",
        json!({ "textDocument": { "uri": app }, "state": "nope" }),
    );
    assert!(missing["error"]["message"]
        .as_str()
        .unwrap()
        .contains("no state `nope`"));
    // With the editor's last coverage run: counts and the never reached.
    let covered = client.call(
        "lfc/stateMachineDiagram",
        json!({ "textDocument": { "uri": app }, "coverage": {
            "states": { "app": 2, "app.work": 2, "app.wait": 0 },
            "ports": [["app.work", "done", 0], ["app.work", "failed", 2]],
        } }),
    );
    let covered = covered["mermaid"].as_str().unwrap();
    for line in [
        "state \"work ← motion (2×)\" as app__work",
        "state \"wait (never)\" as app__wait",
        "app__work --> app__wait : done (never)",
        "app__work --> app__port__Error : failed (2×)",
    ] {
        assert!(covered.contains(line), "{line}\n{covered}");
    }
    client.shutdown();
}

#[test]
fn graph_cli_prints_mermaid_and_dot() {
    let (_, app, _) = app_workspace("graph-cli");
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["graph", app.to_str().unwrap()])
        .output()
        .expect("run lfc graph");
    assert!(output.status.success());
    let mermaid = String::from_utf8(output.stdout).unwrap();
    assert!(
        mermaid.contains("app__work --> app__wait : done"),
        "{mermaid}"
    );
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args([
            "graph",
            app.to_str().unwrap(),
            "--format",
            "dot",
            "--state",
            "app",
        ])
        .output()
        .expect("run lfc graph");
    assert!(output.status.success());
    let dot = String::from_utf8(output.stdout).unwrap();
    assert!(dot.starts_with("digraph \"app\" {"), "{dot}");
    assert!(
        dot.contains("\"app__work\" -> \"app__wait\" [label=\"done\"];"),
        "{dot}"
    );
    let output = std::process::Command::new(env!("CARGO_BIN_EXE_lfc-under-test"))
        .args(["graph", app.to_str().unwrap(), "--state", "nope"])
        .output()
        .expect("run lfc graph");
    assert_eq!(output.status.code(), Some(2));
}

#[test]
fn formatting_returns_the_formatter_output_and_refuses_broken_files() {
    let dir = temp_dir("format");
    let text = "fmt {\nport   done   true\n  --> a {port p true}\n}\n";
    write_files(&dir, &[("fmt.lf", text)]);
    let mut client = Client::start(Some(&dir), &["utf-8"]);
    let file = uri(&dir.join("fmt.lf"));
    client.open(&file, 1, text);
    let params = json!({ "textDocument": { "uri": file }, "options": { "tabSize": 2, "insertSpaces": true } });
    let result = client.call("textDocument/formatting", params.clone());
    let edits = result.as_array().unwrap();
    assert_eq!(edits.len(), 1);
    let expected = lf_syntax_format(text);
    assert_eq!(edits[0]["newText"], expected);
    assert_eq!(
        edits[0]["range"]["start"],
        json!({ "line": 0, "character": 0 })
    );
    // Already formatted: no edits.
    client.change(&file, 2, &expected);
    let result = client.call("textDocument/formatting", params.clone());
    assert_eq!(result, json!([]));
    client.change(&file, 3, "fmt { port done }\n");
    let response = client.request("textDocument/formatting", params);
    assert!(
        response["error"]["message"]
            .as_str()
            .unwrap()
            .contains("syntax error"),
        "{response}"
    );
    client.shutdown();
}

/// The formatter's output for `text` (the one `lfc fmt` uses).
fn lf_syntax_format(text: &str) -> String {
    lf_syntax::format::format(text).expect("formattable")
}

#[test]
fn hover_on_a_library_machine_says_where_it_comes_from() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let dir = temp_dir("library");
    let text = "lib_user {\n  --> w <- fe_lib_weight__wait { port success }\n}\n";
    write_files(&dir, &[("lib_user.lf", text)]);
    let library = lf_test_support::corpus("measure_beer/5.3.0/extracted/statemachines");
    let mut client = Client::start_with_options(
        Some(&dir),
        &["utf-8"],
        json!({ "libPath": [library.to_str().unwrap()] }),
    );
    let file = uri(&dir.join("lib_user.lf"));
    client.open(&file, 1, text);
    let diagnostics = client.diagnostics(&file, Some(1));
    assert!(
        diagnostics.iter().all(|d| d["code"] != "LF5009"),
        "found on the library path: {diagnostics:?}"
    );
    let markdown = hover(&mut client, &file, at(text, "fe_lib_weight", 0, 3));
    assert!(markdown.contains("fe_lib_weight__wait.json"), "{markdown}");
    let result = client.call(
        "textDocument/definition",
        text_document_position(&file, at(text, "fe_lib_weight", 0, 3)),
    );
    assert_eq!(result, Value::Null, "no source to go to");
    // Library machines complete after `<-`, their ports inside `.port("…")`.
    let linking = "lib_user {\n  port done child(\"w\").port(\"|\")\n  --> w <- fe_lib_weight__wait { port success }\n  x <- | {}\n}\n";
    let first = linking.replacen("<- | {}", "<- fe_lib_weight__wait {}", 1);
    assert_eq!(
        complete(&mut client, &file, 2, &first, "|"),
        vec!["error", "success"]
    );
    let second = linking.replacen("port(\"|\")", "port(\"success\")", 1);
    let machines = complete(&mut client, &file, 3, &second, "|");
    assert!(
        machines.contains(&"fe_lib_weight__wait".to_string()),
        "{machines:?}"
    );
    assert!(
        machines.contains(&"measure_beer".to_string()),
        "{machines:?}"
    );
    client.shutdown();
}
