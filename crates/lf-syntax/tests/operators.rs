//! The one operator table (`BinaryOp`, `UnaryOp` in `ast.rs`) is what the parser groups by.

use lf_syntax::ast::{BinaryOp, ExprKind, UnaryOp};

fn condition(text: &str) -> lf_syntax::ast::Expr {
    let source = format!("m {{ port p {text} }}");
    let parse = lf_syntax::parse(&source);
    assert!(
        parse.diagnostics.is_empty(),
        "{source}: {:?}",
        parse.diagnostics
    );
    let root = parse.file.root.expect("a root");
    let port = root.ports()[0].clone();
    port.condition.expect("a condition")
}

#[test]
fn symbols_round_trip() {
    for op in BinaryOp::ALL {
        assert_eq!(BinaryOp::from_symbol(op.as_str()), Some(op));
    }
    for op in UnaryOp::ALL {
        assert_eq!(UnaryOp::from_symbol(op.as_str()), Some(op));
        assert!(BinaryOp::ALL
            .iter()
            .all(|binary| binary.precedence() < UnaryOp::PRECEDENCE));
    }
    assert_eq!(BinaryOp::from_symbol("**"), None);
}

/// `a op1 b op2 c` groups as the table's precedence and associativity say, for every pair.
#[test]
fn the_parser_groups_by_the_table() {
    for first in BinaryOp::ALL {
        for second in BinaryOp::ALL {
            let text = format!("a {} b {} c", first.as_str(), second.as_str());
            let ExprKind::Binary { op, lhs, rhs, .. } = condition(&text).kind else {
                panic!("{text}: not a binary expression");
            };
            let left_first = first.precedence() > second.precedence()
                || (first.precedence() == second.precedence() && !first.is_right_associative());
            if left_first {
                assert_eq!(op, second, "{text}");
                assert!(
                    matches!(lhs.kind, ExprKind::Binary { op, .. } if op == first),
                    "{text}"
                );
            } else {
                assert_eq!(op, first, "{text}");
                assert!(
                    matches!(rhs.kind, ExprKind::Binary { op, .. } if op == second),
                    "{text}"
                );
            }
        }
    }
}

/// Prefix operators bind tighter than any binary operator.
#[test]
fn unary_binds_tighter_than_binary() {
    for op in BinaryOp::ALL {
        let text = format!("not a {} b", op.as_str());
        let ExprKind::Binary { lhs, .. } = condition(&text).kind else {
            panic!("{text}: not a binary expression");
        };
        assert!(matches!(lhs.kind, ExprKind::Unary { .. }), "{text}");
    }
}
