//! Quick fixes: exactly the fixes lf-check attached to the diagnostics under the range (root
//! named unlike its file, "did you mean", a missing `-->`, …). Nothing is recomputed here, so
//! each problem offers one fix, the same one `lfc check` prints.

use crate::source::Source;
use lf_syntax::{Code, Span};

pub struct Fix {
    pub title: String,
    /// The diagnostic code the fix answers, to link it with the client's diagnostics.
    pub code: Option<Code>,
    pub edits: Vec<(Span, String)>,
    pub preferred: bool,
}

/// The fixes of `source`'s diagnostics that overlap `range` and edit this file only. A
/// diagnostic's only fix is the preferred one.
pub fn fixes(source: &Source, range: Span) -> Vec<Fix> {
    let mut out = Vec::new();
    for diagnostic in source.diagnostics() {
        if !overlaps(diagnostic.span, range) {
            continue;
        }
        let local: Vec<_> = diagnostic
            .fixes
            .iter()
            .filter(|fix| fix.edits.iter().all(|e| e.file.is_none()))
            .collect();
        let preferred = local.len() == 1;
        for fix in local {
            out.push(Fix {
                title: fix.title.clone(),
                code: Some(diagnostic.code),
                edits: fix
                    .edits
                    .iter()
                    .map(|e| (e.span, e.replacement.clone()))
                    .collect(),
                preferred,
            });
        }
    }
    out
}

fn overlaps(a: Span, b: Span) -> bool {
    a.start <= b.end && b.start <= a.end
}
