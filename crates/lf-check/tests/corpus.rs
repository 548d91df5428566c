//! The whole reference corpus as one workspace: zero errors, only LF5009 and LF5010 (spec §1,
//! "Baseline").
//!
//! Why the warnings are right:
//! - LF5009: the sources link Franka libraries installed on robots and not public
//!   (`move_via_with_move_configuration`, `set_move_configuration`, `move_velocity`,
//!   `apply_force`, `set_safety`, `reset_errors_library`); no library path is given.
//! - LF5010: `plug_in_fci_app.lf` (bundle `fci_tutorial`) links `convert_safety` from bundle
//!   `ride_tutorial`, and every official manifest is just `{"version":"1.0"}`, so no bundle lists
//!   its dependencies.

use lf_check::{Options, Report};
use lf_syntax::{Code, LineIndex};
use std::path::PathBuf;

use lf_test_support::CORPUS;

fn render(report: &Report) -> String {
    let mut out = String::new();
    for document in &report.documents {
        let index = LineIndex::new(&document.text);
        let path = document.path.display().to_string();
        let path = path
            .split("the_reference_platform/")
            .last()
            .unwrap_or(&path);
        for d in &document.diagnostics {
            let at = index.line_col(&document.text, d.span.start, lf_syntax::Encoding::Scalar);
            out.push_str(&format!(
                "{path}:{}:{}: {}[{}] {}\n",
                at.line + 1,
                at.column + 1,
                d.severity,
                d.code,
                d.message.replace(CORPUS, "<corpus>")
            ));
        }
    }
    out
}

#[test]
fn the_reference_platform_checks_clean() {
    let root = PathBuf::from(CORPUS).join("the_reference_platform");
    let report = lf_check::check_paths(&[root], Options::default()).expect("corpus loads");
    assert_eq!(report.files, 11, "{report:#?}");
    assert_eq!(report.bundles, 4);
    let rendered = render(&report);
    for document in &report.documents {
        for d in &document.diagnostics {
            assert!(
                matches!(d.code, Code::LF5009 | Code::LF5010),
                "unexpected diagnostic:\n{rendered}"
            );
        }
    }
    assert!(!report.has_errors());
    insta::assert_snapshot!(rendered);
}
