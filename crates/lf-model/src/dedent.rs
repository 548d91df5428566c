//! Script text of spec §5.5: scripts are stored without surrounding blank lines or common
//! indentation.

fn is_blank(line: &str) -> bool {
    line.chars()
        .all(|c| matches!(c, ' ' | '\t' | '\r' | '\u{b}' | '\u{c}'))
}

fn is_indent(c: char) -> bool {
    c == ' ' || c == '\t'
}

/// Dedents the content between `@{` and `}@`.
pub fn dedent(content: &str) -> String {
    let normalized = content.replace("\r\n", "\n");
    let mut lines: Vec<&str> = normalized.split('\n').collect();
    // Rule 2: a blank first line is dropped, else it is an inline first line.
    let mut inline_first = false;
    if lines.first().is_some_and(|line| is_blank(line)) {
        lines.remove(0);
    } else if let Some(first) = lines.first_mut() {
        *first = first.trim_start_matches(|c: char| c.is_whitespace());
        inline_first = true;
    }
    // Rule 3: a blank last line is dropped, else its trailing spaces and tabs go.
    let last_is_inline_first = inline_first && lines.len() == 1;
    if !last_is_inline_first && lines.last().is_some_and(|line| is_blank(line)) {
        lines.pop();
    } else if let Some(last) = lines.last_mut() {
        *last = last.trim_end_matches(is_indent);
    }
    // Rule 4: the common indent of the other non-blank lines.
    let skip = usize::from(inline_first);
    let mut common: Option<&str> = None;
    for line in lines.iter().skip(skip).filter(|line| !is_blank(line)) {
        let indent = &line[..line.len() - line.trim_start_matches(is_indent).len()];
        common = Some(match common {
            None => indent,
            Some(previous) => {
                let shared = previous
                    .bytes()
                    .zip(indent.bytes())
                    .take_while(|(a, b)| a == b)
                    .count();
                &previous[..shared]
            }
        });
    }
    let common = common.unwrap_or("");
    // Rule 5 and 6.
    let mut out = String::with_capacity(normalized.len());
    for (i, line) in lines.iter().enumerate() {
        if i > 0 {
            out.push('\n');
        }
        if i < skip {
            out.push_str(line);
        } else if is_blank(line) {
            // Whitespace-only lines become empty.
        } else {
            out.push_str(line.strip_prefix(common).unwrap_or(line));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::dedent;

    #[test]
    fn spec_examples() {
        assert_eq!(
            dedent("\n      local w = 1\n      f(w)\n    "),
            "local w = 1\nf(w)"
        );
        assert_eq!(dedent(" f(\"x\") "), "f(\"x\")");
    }

    #[test]
    fn rule_1_crlf_becomes_lf() {
        assert_eq!(dedent("\r\n  a\r\n  b\r\n"), "a\nb");
    }

    #[test]
    fn rule_2_first_line() {
        // Blank first line dropped.
        assert_eq!(dedent("   \n  a"), "a");
        // Inline first line: leading whitespace stripped, not part of the common indent.
        assert_eq!(
            dedent("  setResult(1)\n      f()\n      g()\n  "),
            "setResult(1)\nf()\ng()"
        );
        assert_eq!(dedent("x\n  y"), "x\ny");
    }

    #[test]
    fn rule_3_drops_or_strips_never_both() {
        // A dropped blank last line leaves the trailing whitespace of the line before it.
        assert_eq!(dedent("\n  a  \n"), "a  ");
        assert_eq!(dedent("\n  a  \n  b \t"), "a  \nb");
    }

    #[test]
    fn rule_3_last_line() {
        assert_eq!(dedent("\n  a\n  \t "), "a");
        assert_eq!(
            dedent("\n      setResult({error_cause = \"x\"}) "),
            "setResult({error_cause = \"x\"})"
        );
        assert_eq!(dedent("\n  a\t \t"), "a");
    }

    #[test]
    fn rule_4_common_prefix_character_by_character() {
        assert_eq!(dedent("\n\t  a\n\t b\n"), " a\nb");
        assert_eq!(dedent("\n    a\n  b\n      c\n"), "  a\nb\n    c");
        // Tabs and spaces are not mixed up.
        assert_eq!(dedent("\n\ta\n  b\n"), "\ta\n  b");
    }

    #[test]
    fn rule_5_blank_lines_and_trailing_whitespace() {
        assert_eq!(dedent("\n    a\n       \n    b  \n    c\n"), "a\n\nb  \nc");
        // Blank lines do not count for the common indent.
        assert_eq!(dedent("\n    a\n\n    b\n"), "a\n\nb");
    }

    #[test]
    fn rule_6_empty_scripts() {
        assert_eq!(dedent(""), "");
        assert_eq!(dedent("   "), "");
        assert_eq!(dedent("\n\n"), "");
    }
}
