//! Files over 4 GiB in the language server (spans are `u32` byte offsets, see lf-syntax's
//! `read.rs`): a workspace file that large is never read or lexed; it gets one error saying why,
//! and every other file is still analysed with the whole workspace (links included). The file
//! is sparse (`File::set_len`): its length says 4 GiB + 1, no byte of it is stored.
//!
//! Not reachable here: a `didOpen` that large (the transport refuses messages over 256 MiB) and
//! edits that grow a buffer past 4 GiB (that would take 17 such messages); `did_change` keeps
//! the last text of such a buffer and says so with `window/showMessage`.

mod support;

use serde_json::{json, Value};
use support::*;

const WAIT: &str = "wait {\n  port done true\n  port error false\n}\n";
// `donee` is not a port of `wait`: LF1016 needs the other file of the workspace.
const APP: &str = "app {\n  port done child(\"w\").port(\"done\")\n  --> w <- wait {\n    port donee -> w\n    port done\n  }\n}\n";

fn codes(diagnostics: &[Value]) -> Vec<&str> {
    diagnostics
        .iter()
        .filter_map(|d| d["code"].as_str())
        .collect()
}

#[test]
fn a_workspace_file_over_4_gib_is_an_error_and_the_rest_is_still_checked() {
    let dir = temp_dir("too-large");
    write_files(
        &dir,
        &[
            ("apps/manifest.json", "{ \"version\": \"1.0\" }\n"),
            ("apps/sources/app.lf", APP),
            ("apps/sources/wait.lf", WAIT),
        ],
    );
    let huge = dir.join("apps/sources/huge.lf");
    let file = std::fs::File::create(&huge).expect("create");
    file.set_len(lf_syntax::MAX_FILE_LEN + 1).expect("set_len");
    drop(file);

    let mut client = Client::start(Some(&dir), &["utf-16"]);
    let diagnostics = client.diagnostics(&uri(&huge), None);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    let message = diagnostics[0]["message"].as_str().unwrap_or("");
    assert!(
        message.contains("4294967296 bytes long; lfc reads source files up to 4 GiB")
            && message.contains("not analysed"),
        "{message}"
    );
    assert_eq!(diagnostics[0]["severity"], 1);
    assert_eq!(
        diagnostics[0]["range"],
        json!({ "start": { "line": 0, "character": 0 }, "end": { "line": 0, "character": 0 } })
    );

    // The rest of the workspace is analysed as a whole, not dropped for the huge file.
    let app = client.diagnostics(&uri(&dir.join("apps/sources/app.lf")), None);
    assert!(codes(&app).contains(&"LF1016"), "{app:?}");

    // The server is not holding 4 GiB: it never read the file.
    if let Some(peak) = client.server_peak_rss_kib() {
        assert!(peak < 512 * 1024, "peak RSS {peak} KiB");
    }

    // Shrunk on disk to a real machine: analysed again, the error goes away.
    std::fs::write(&huge, "huge {\n  port done true\n}\n").expect("shrink");
    client.forget_diagnostics(&uri(&huge));
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": uri(&huge), "type": 2 }] }),
    );
    let diagnostics = client.diagnostics(&uri(&huge), None);
    assert!(
        diagnostics
            .iter()
            .all(|d| !d["message"].as_str().unwrap_or("").contains("4 GiB")),
        "{diagnostics:?}"
    );
    assert!(client.shutdown().success());
    std::fs::remove_dir_all(&dir).expect("clean up");
}
