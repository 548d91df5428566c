//! Evaluation in a stopped frame: an LF expression (parsed and lowered by the real front end,
//! `lf_run::expr::parse`) evaluated by lf-run as conditions are, or Lua in the state's script
//! environment with the frame's locals.

use lf_model::model::Expr;

/// Parses `text` as one LF expression; `Err` with the parser's first message.
pub fn parse_lf(text: &str) -> Result<Expr, String> {
    if text.contains("@{") || text.contains("}@") {
        return Err("a script block is not an LF expression".into());
    }
    lf_run::expr::parse(text)
}

/// `{expression}`s of a logpoint message, in order, with the text between them.
pub enum Piece<'a> {
    Text(&'a str),
    Expression(&'a str),
}

pub fn log_pieces(message: &str) -> Vec<Piece<'_>> {
    let mut out = Vec::new();
    let mut rest = message;
    while let Some(open) = rest.find('{') {
        let Some(close) = rest[open..].find('}') else {
            break;
        };
        if open > 0 {
            out.push(Piece::Text(&rest[..open]));
        }
        out.push(Piece::Expression(&rest[open + 1..open + close]));
        rest = &rest[open + close + 1..];
    }
    if !rest.is_empty() {
        out.push(Piece::Text(rest));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lf_expressions_parse_and_garbage_does_not() {
        assert!(parse_lf(r#"child("close").result.width"#).is_ok());
        assert!(parse_lf(r#"service("gripper").operation("grasp").status == "success""#).is_ok());
        assert!(parse_lf("parameter.speed * 2").is_ok());
        assert!(parse_lf("local x = ").is_err());
        assert!(parse_lf("} bad {").is_err());
    }

    #[test]
    fn log_messages_split_at_braces() {
        let pieces = log_pieces("x is {parameter.x}, y {y}!");
        let shown: Vec<String> = pieces
            .iter()
            .map(|p| match p {
                Piece::Text(t) => format!("T{t}"),
                Piece::Expression(e) => format!("E{e}"),
            })
            .collect();
        assert_eq!(shown, ["Tx is ", "Eparameter.x", "T, y ", "Ey", "T!"]);
    }
}
