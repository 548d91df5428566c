//! A self-contained HTML page of a diagram, to open offline: the Mermaid text, the mermaid library
//! and the viewer script of the VS Code diagram view (`editors/vscode/media/diagram.js`, which
//! renders, fits, zooms and pans) are all inlined, and the page's Content-Security-Policy forbids
//! every fetch, so it works the same with and without a network.

/// mermaid 11.9.0, the copy the VS Code extension ships (`editors/vscode/media/mermaid.min.js`).
const MERMAID: &str = include_str!("../../../../editors/vscode/media/mermaid.min.js");
/// The diagram view's script, shared with the VS Code webview.
const VIEWER: &str = include_str!("../../../../editors/vscode/media/diagram.js");
/// The diagram view's style sheet, shared with the VS Code webview.
const STYLE: &str = include_str!("../../../../editors/vscode/media/diagram.css");

/// The legend's keys of a coverage overlay (`diagram.css` colours them as the Mermaid classes).
const COVERAGE_KEYS: &str = r#"<span class="key covered">covered (count)</span><span class="key never">never reached</span>"#;

/// The page for `mermaid` text, titled `title`; `covered`: the text has a coverage overlay.
pub fn page(title: &str, mermaid: &str, covered: bool) -> String {
    let title = escape_text(title);
    let coverage_keys = if covered { COVERAGE_KEYS } else { "" };
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="UTF-8">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; style-src 'unsafe-inline'; script-src 'unsafe-inline'; img-src data:; font-src data:">
<meta name="viewport" content="width=device-width, initial-scale=1.0">
<meta name="generator" content="lfc graph">
<title>{title}</title>
<style>
{STYLE}
</style>
</head>
<body class="lfc-page">
<div id="toolbar"><span id="title">{title}</span><span id="legend" title="What the shapes mean"><span class="key first">● first child</span><span class="key link">link ← machine</span><span class="key barrier">barrier</span><span class="key port">port</span>{coverage_keys}</span><span id="controls"><button id="zoom-out" title="Zoom out">−</button><button id="zoom-fit" title="Fit to the window">Fit</button><button id="zoom-in" title="Zoom in">+</button></span></div>
<div id="error"></div>
<div id="viewport"><div id="diagram"></div></div>
<details><summary>Mermaid source</summary><pre id="source">{source}</pre></details>
<script>
{mermaid_js}
</script>
<script>
{viewer_js}
</script>
</body>
</html>
"#,
        source = escape_text(mermaid),
        mermaid_js = inline_script(MERMAID),
        viewer_js = inline_script(VIEWER),
    )
}

fn escape_text(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Script text that cannot end its `<script>` element early: `</script` and `<!--` only occur
/// in JavaScript strings and regular expressions, where `\x3C` means the same `<`.
fn inline_script(code: &str) -> String {
    code.replace("</script", "\\x3C/script")
        .replace("<!--", "\\x3C!--")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_inlines_everything_and_escapes_the_source() {
        let page = page("a<b.lf", "stateDiagram-v2\n  a --> b : x<y & z", false);
        assert!(page.contains("<title>a&lt;b.lf</title>"));
        assert!(page.contains("a --&gt; b : x&lt;y &amp; z"));
        assert!(page.contains("default-src 'none'"));
        // Each <script> element ends where it should: exactly two open and two close.
        assert_eq!(page.matches("<script>").count(), 2);
        assert_eq!(page.matches("</script>").count(), 2);
        assert!(
            !page.contains("src=\"http"),
            "nothing is loaded from a network"
        );
    }
}
