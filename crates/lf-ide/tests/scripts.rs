//! Editor features inside Lua scripts (issue 14) at a `$0` cursor: completion, hover,
//! definition, references and rename, in multi-line scripts, scripts on the `@{` line, CRLF
//! files and after non-ASCII text.

mod support;
use lf_ide::completion::{self, CompletionKind};
use lf_ide::rename;
use support::{cell, labels, Fixture, CELL};

fn fields(text: &str) -> Vec<(String, String)> {
    let fixture = Fixture::new(text);
    completion::complete(&fixture.snapshot, &fixture.file, fixture.offset)
        .into_iter()
        .map(|item| (item.label, item.detail.unwrap_or_default()))
        .collect()
}

fn pairs(items: &[(&str, &str)]) -> Vec<(String, String)> {
    items
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect()
}

#[test]
fn parameter_dot_lists_the_typed_fields_and_no_state_elements() {
    let got = fields(&cell("local a = 1\n      print(parameter.$0)"));
    assert_eq!(
        got,
        pairs(&[("width", "float"), ("offset", "{ float x; float y; }")])
    );
    let nested = fields(&cell("print(parameter.offset.$0)"));
    assert_eq!(nested, pairs(&[("x", "float"), ("y", "float")]));
    assert_eq!(
        fields(&cell("result.$0")),
        pairs(&[("grasped", "bool"), ("width", "float")])
    );
    assert_eq!(fields(&cell("x = variable.$0")), pairs(&[("tries", "int")]));
}

#[test]
fn a_half_typed_member_still_completes_and_filters_nothing_itself() {
    // `parameter.wi` does not end a statement: full_moon recovers, the context is textual.
    let got = labels(&cell("if parameter.wi$0"));
    assert_eq!(got, vec!["width".to_string(), "offset".to_string()]);
}

#[test]
fn a_script_on_the_opening_line_completes() {
    let text = "m {\n  port done true\n  parameterType { float speed; }\n  entry @{ print(parameter.$0) }@\n}\n";
    assert_eq!(fields(text), pairs(&[("speed", "float")]));
}

#[test]
fn crlf_files_complete_inside_scripts() {
    let text = "m {\r\n  port done true\r\n  parameterType { float speed; }\r\n  entry @{\r\n    local s = 1\r\n    print(parameter.$0)\r\n  }@\r\n}\r\n";
    assert_eq!(fields(text), pairs(&[("speed", "float")]));
}

#[test]
fn an_emoji_before_the_cursor_does_not_shift_the_context() {
    let text = "m {\n  port done true\n  parameterType { float speed; }\n  entry @{ print(\"🤖 ready\", parameter.$0) }@\n}\n";
    assert_eq!(fields(text), pairs(&[("speed", "float")]));
}

#[test]
fn child_result_fields_and_aliases_complete() {
    assert_eq!(
        fields(&cell("print(child(\"close\").result.$0)")),
        pairs(&[("grasped", "bool"), ("error", "string")])
    );
    // A local holding `child("close")` means the same.
    assert_eq!(
        fields(&cell(
            "local c = child(\"close\")\n      print(c.result.$0)"
        )),
        pairs(&[("grasped", "bool"), ("error", "string")])
    );
    assert_eq!(
        labels(&cell("child(\"close\").$0")),
        vec!["port".to_string(), "result".to_string()]
    );
}

#[test]
fn child_and_port_names_complete_inside_their_strings() {
    assert_eq!(
        labels(&cell("print(child(\"$0\"))")),
        vec!["close".to_string(), "open".to_string()]
    );
    assert_eq!(
        labels(&cell("if child(\"close\").port(\"f$0\") then end")),
        vec!["done".to_string(), "failed".to_string()]
    );
    // Other strings get nothing.
    assert!(labels(&cell("print(\"$0\")")).is_empty());
}

#[test]
fn a_name_start_offers_locals_in_scope_robot_names_and_the_standard_library() {
    let text = cell("local speed = 2\n      do local hidden = 1 end\n      print(sp$0)");
    let fixture = Fixture::new(&text);
    let items = completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let has = |label: &str| items.iter().any(|i| i.label == label);
    assert!(has("speed") && has("setResult") && has("printf") && has("string"));
    assert!(has("local") && has("function"), "Lua keywords");
    assert!(!has("hidden"), "a local of a closed block is not in scope");
    assert!(!has("entry") && !has("port"), "no state-body snippets");
    let speed = items.iter().find(|i| i.label == "speed").expect("speed");
    assert_eq!(speed.kind, CompletionKind::Value);
    // Functions insert their call; nothing else inserts anything (no state-body snippets).
    for item in &items {
        match &item.insert {
            Some(completion::Insert::Call(call)) => {
                assert!(call.starts_with(&format!("{}(", item.label)), "{item:?}")
            }
            None => {}
            other => panic!("{} inserts {other:?}", item.label),
        }
    }
    let insert = |label: &str| {
        items
            .iter()
            .find(|i| i.label == label)
            .and_then(|i| i.insert.clone())
    };
    assert_eq!(
        insert("printf"),
        Some(completion::Insert::Call("printf($0)".into()))
    );
    assert_eq!(
        insert("child"),
        Some(completion::Insert::Call("child(\"$1\")$0".into()))
    );
    assert_eq!(
        insert("tostring"),
        Some(completion::Insert::Call("tostring($0)".into()))
    );
    assert_eq!(insert("speed"), None);
    assert_eq!(insert("parameter"), None);
    // A call already written keeps its parentheses.
    let written = Fixture::new(&cell("prin$0(1)"));
    let items = completion::complete(&written.snapshot, &written.file, written.offset);
    assert!(items.iter().all(|i| i.insert.is_none()), "{items:?}");
    let members = labels(&cell("print(string.$0)"));
    assert!(members.contains(&"format".to_string()), "{members:?}");
}

#[test]
fn comments_inside_scripts_complete_nothing() {
    assert!(labels(&cell("-- parameter.$0")).is_empty());
}

fn hover(text: &str) -> String {
    let fixture = Fixture::new(text);
    lf_ide::hover::hover(&fixture.resolver(), &fixture.file, fixture.offset)
        .map(|h| h.markdown)
        .unwrap_or_default()
}

#[test]
fn hovers_inside_scripts_give_types_and_places() {
    let field = hover(&cell("print(parameter.wid$0th)"));
    assert!(field.contains("float width"), "{field}");
    assert!(field.contains("main.lf:6"), "{field}");
    let child = hover(&cell("print(child(\"close\").result.gras$0ped)"));
    assert!(child.contains("bool grasped"), "{child}");
    let local = hover(&cell("local c = child(\"close\")\n      print(c$0)"));
    assert!(
        local.contains("local c") && local.contains("child(\"close\")"),
        "{local}"
    );
    let std = hover(&cell("print(string.for$0mat(\"%d\", 1))"));
    assert!(std.contains("string.format(formatstring, ...)"), "{std}");
    let builtin = hover(&cell("setRes$0ult({ grasped = true, width = 1 })"));
    assert!(builtin.contains("setResult(v)"), "{builtin}");
}

fn definition(text: &str) -> Option<String> {
    let fixture = Fixture::new(text);
    let (file, span) =
        lf_ide::navigation::definition(&fixture.resolver(), &fixture.file, fixture.offset)?;
    let line = file.text[..span.start as usize].matches('\n').count() + 1;
    Some(format!("{}:{line}", Fixture::text(&file, span)))
}

#[test]
fn definitions_from_scripts() {
    assert_eq!(
        definition(&cell("print(parameter.offset.$0x)")),
        Some("x:7".into())
    );
    assert_eq!(
        definition(&cell("print(child(\"clo$0se\").result)")),
        Some("close:17".into())
    );
    assert_eq!(
        definition(&cell(
            "local g = child(\"close\")\n      print(g$0.result.grasped)"
        )),
        Some("g:15".into())
    );
    assert_eq!(
        definition(&cell(
            "local g = child(\"close\")\n      print(g.result.grasp$0ed)"
        )),
        Some("grasped:21".into())
    );
    assert_eq!(
        definition(&cell("setResult({ grasped = true, wid$0th = 1 })")),
        Some("width:11".into())
    );
}

fn renamed(text: &str, new_name: &str) -> Result<String, rename::RenameError> {
    let fixture = Fixture::new(text);
    let edits = rename::rename(&fixture.resolver(), &fixture.file, fixture.offset, new_name)?;
    let mut result = fixture.file.text.clone();
    for (file, spans) in edits {
        assert_eq!(file.key, fixture.file.key);
        let mut spans = spans;
        spans.sort_by_key(|s| std::cmp::Reverse(s.start));
        for span in spans {
            result.replace_range(span.range(), new_name);
        }
    }
    Ok(result)
}

#[test]
fn renaming_a_parameter_field_renames_scripts_and_where_blocks() {
    let text = CELL
        .replace("float width;\n      {", "float wid$0th;\n      {")
        .replace(
            "CURSOR",
            "local p = parameter\n      print(parameter.width, p.width, parameter[\"width\"])",
        );
    let out = renamed(&text, "span").expect("renamed");
    assert!(out.contains("float span;\n      {"), "{out}");
    assert!(
        out.contains("print(parameter.span, p.span, parameter[\"span\"])"),
        "{out}"
    );
    assert!(out.contains("where { span: 0.04;"), "{out}");
    // The result's own `width` is another field and stays.
    assert!(out.contains("bool grasped;\n      float width;"), "{out}");
}

#[test]
fn renaming_from_a_script_use_works_and_clashes_are_refused() {
    let text = cell("setResult({ grasped = true, width = 1 })\n      print(result.gras$0ped)");
    let out = renamed(&text, "holding").expect("renamed");
    assert!(out.contains("bool holding;"), "{out}");
    assert!(
        out.contains("setResult({ holding = true, width = 1 })"),
        "{out}"
    );
    assert!(out.contains("print(result.holding)"), "{out}");
    assert!(matches!(
        renamed(&text, "width"),
        Err(rename::RenameError::FieldClash { .. })
    ));
    assert!(matches!(
        renamed(&text, "end"),
        Err(rename::RenameError::LuaKeyword(_))
    ));
}

#[test]
fn renaming_a_local_renames_its_uses_only() {
    let text = cell(
        "local g$0 = child(\"close\")\n      print(g.result.grasped, g)\n      do local g = 1 end",
    );
    let out = renamed(&text, "gripper").expect("renamed");
    assert!(out.contains("local gripper = child(\"close\")"), "{out}");
    assert!(
        out.contains("print(gripper.result.grasped, gripper)"),
        "{out}"
    );
    assert!(out.contains("do local g = 1 end"), "{out}");
}

#[test]
fn references_and_highlights_include_lua_uses() {
    let text = cell("print(parameter.width)\n      local w = parameter.width");
    let text = text.replacen("float width;\n      {", "float wid$0th;\n      {", 1);
    let fixture = Fixture::new(&text);
    let uses = lf_ide::navigation::highlights(&fixture.resolver(), &fixture.file, fixture.offset)
        .expect("uses");
    // The declaration, two script uses and the `where` key.
    assert_eq!(
        uses.len(),
        4,
        "{:?}",
        uses.iter().map(|u| u.span).collect::<Vec<_>>()
    );
    assert_eq!(uses.iter().filter(|u| u.declaration).count(), 1);
}

#[test]
fn scripts_are_highlighted_by_meaning() {
    use lf_ide::highlight::TokenClass;
    let text =
        cell("local g = child(\"close\") -- c\n      print(parameter.width, g, 1, string.format)");
    let fixture = Fixture::new(&text);
    let highlights = lf_ide::highlight::highlights(&fixture.file);
    let class_of = |needle: &str, n: usize| {
        let at = text
            .match_indices(needle)
            .nth(n)
            .map(|(i, _)| i as u32)
            .expect("needle");
        highlights
            .iter()
            .find(|h| h.span.start == at)
            .map(|h| (h.class, h.declaration, h.builtin))
    };
    assert_eq!(
        class_of("local g", 0),
        Some((TokenClass::Keyword, false, false))
    );
    assert_eq!(
        class_of("g = child", 0),
        Some((TokenClass::Variable, true, false))
    );
    assert_eq!(
        class_of("child(\"close\") --", 0),
        Some((TokenClass::Function, false, true))
    );
    assert_eq!(
        class_of("\"close\") --", 0),
        Some((TokenClass::String, false, false))
    );
    assert_eq!(
        class_of("-- c", 0),
        Some((TokenClass::Comment, false, false))
    );
    assert_eq!(
        class_of("print(", 0),
        Some((TokenClass::Function, false, true))
    );
    assert_eq!(
        class_of("parameter.width", 0),
        Some((TokenClass::Variable, false, true))
    );
    assert_eq!(
        class_of("width, g", 0),
        Some((TokenClass::Property, false, false))
    );
    assert_eq!(
        class_of("g, 1", 0),
        Some((TokenClass::Variable, false, false))
    );
    assert_eq!(
        class_of("1, string", 0),
        Some((TokenClass::Number, false, false))
    );
    assert_eq!(
        class_of("string.format", 0),
        Some((TokenClass::Namespace, false, true))
    );
    assert_eq!(
        class_of("format)", 0),
        Some((TokenClass::Function, false, true))
    );
    // The script's delimiters stay marked as the embedded language's.
    assert_eq!(class_of("@{", 0), Some((TokenClass::Macro, false, false)));
}

#[test]
fn script_items_carry_a_plain_detail_and_markdown_documentation() {
    let fixture = Fixture::new(&cell("$0"));
    let items = completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let set = items
        .iter()
        .find(|i| i.label == "setResult")
        .expect("setResult");
    assert_eq!(set.detail.as_deref(), Some("setResult(v)"));
    assert!(set
        .documentation
        .as_deref()
        .is_some_and(|d| d.contains("sets the state's `result`")));
    let fixture = Fixture::new(&cell("print(string.$0)"));
    let items = completion::complete(&fixture.snapshot, &fixture.file, fixture.offset);
    let format = items.iter().find(|i| i.label == "format").expect("format");
    assert_eq!(
        format.detail.as_deref(),
        Some("string.format(formatstring, ...)")
    );
    assert_eq!(
        format.documentation.as_deref(),
        Some("Formats its arguments like C's `printf`.")
    );
    assert_eq!(
        format.insert,
        Some(completion::Insert::Call("format($0)".into()))
    );
}
