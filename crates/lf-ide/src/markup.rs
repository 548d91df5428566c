//! Hover texts are Markdown; a client that does not read Markdown gets them as plain text.

/// `markdown` as plain text: code spans and fences lose their backticks, `**bold**` its stars,
/// a link `[text](target)` becomes `text`. Everything else is kept.
pub fn plain(markdown: &str) -> String {
    let mut out = String::with_capacity(markdown.len());
    for line in markdown.split_inclusive('\n') {
        if line.trim_start().starts_with("```") {
            continue;
        }
        let mut rest = line;
        while let Some(c) = rest.chars().next() {
            if c == '`' {
                rest = &rest[1..];
            } else if let Some(after) = rest.strip_prefix("**") {
                rest = after;
            } else if let Some((text, after)) = link(rest) {
                out.push_str(text);
                rest = after;
            } else {
                out.push(c);
                rest = &rest[c.len_utf8()..];
            }
        }
    }
    out
}

/// `[text](target)…` → (`text`, `…`).
fn link(s: &str) -> Option<(&str, &str)> {
    let inner = s.strip_prefix('[')?;
    let close = inner.find("](")?;
    let text = &inner[..close];
    if text.contains('\n') {
        return None;
    }
    let after = &inner[close + 2..];
    let end = after.find(')')?;
    Some((text, &after[end + 1..]))
}

#[cfg(test)]
mod tests {
    use super::plain;

    #[test]
    fn markdown_becomes_plain_text() {
        assert_eq!(plain("**state** `a` in `m`"), "state a in m");
        assert_eq!(
            plain("defined in [b/sources/x.lf:3](file:///w/b/sources/x.lf#L3)"),
            "defined in b/sources/x.lf:3"
        );
        assert_eq!(
            plain("x\n```lf\nresultType bool\n```\ny"),
            "x\nresultType bool\ny"
        );
        assert_eq!(plain("[not a link"), "[not a link");
    }
}
