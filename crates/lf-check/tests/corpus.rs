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
//! - No LF31xx (what scripts mean): the tutorials' scripts read declared fields, existing
//!   children and ports, and set their results in parts (one branch each, so LF3105 looks at
//!   all literals of a state together); `plug_in_vision` changes a *local copy* of
//!   `parameter.socket_pose`, which is not an assignment into `parameter` (LF3102).
//!
//! Franka's compiled `measure_beer` bundle (5.2.0 and 5.3.0), decompiled, has real mistakes in
//! its scripts, listed in `measure_beer_scripts` with a justification each.

use lf_check::{Options, Report};
use lf_syntax::{Code, LineIndex};
use std::path::PathBuf;

use lf_test_support::corpus_root;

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
                d.message
                    .replace(&corpus_root().display().to_string(), "<corpus>")
            ));
        }
    }
    out
}

#[test]
fn the_reference_platform_checks_clean() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let root = corpus_root().join("the_reference_platform");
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

/// The LF31xx of Franka's compiled `measure_beer` bundles, decompiled to `.lf` (each file on
/// its own: the mistakes are inside one machine). Each one is a real mistake:
/// - LF3103 `fe_lib_weight__wait` `child("service_error").result`: no child has that name; the
///   action runs on `child("sleep").port("service_error")`, so `child("sleep")` was meant. The
///   script indexes `nil` and fails whenever the sleep service errs; Franka's compiler checks
///   nothing inside scripts (spec §4.5.4).
#[test]
fn measure_beer_scripts() {
    if lf_test_support::missing_corpus() {
        return;
    }
    let mut out = String::new();
    for version in ["5.2.0", "5.3.0"] {
        let dir = corpus_root().join(format!("measure_beer/{version}/extracted/statemachines"));
        let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
            .expect("corpus folder")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect();
        names.sort();
        for path in names {
            let name = path
                .file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("")
                .to_string();
            let bytes = std::fs::read(&path).expect("corpus file");
            let root = lf_model::from_json(&bytes).expect("Franka's JSON reads");
            let source = lf_model::decompile(&root, &name).expect("decompiles");
            let parse = lf_syntax::parse(&source);
            let model = lf_check::model::FileModel::build(
                &parse.file,
                &source,
                &lf_check::model::NoMachines,
                Vec::new(),
            );
            let index = LineIndex::new(&source);
            for d in model.lua_diagnostics() {
                let at = index.line_col(&source, d.span.start, lf_syntax::Encoding::Scalar);
                out.push_str(&format!(
                    "{version}/{name}.lf:{}:{}: {}[{}] {}\n",
                    at.line + 1,
                    at.column + 1,
                    d.severity,
                    d.code,
                    d.message
                ));
            }
        }
    }
    insta::assert_snapshot!(out);
}
