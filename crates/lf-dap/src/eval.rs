//! Evaluation in a stopped frame: an LF expression (parsed and lowered by the real front end,
//! as the condition of a port of a one-line wrapper state) evaluated by lf-run as conditions
//! are, or Lua in the state's script environment with the frame's locals.

use lf_model::model::{Body, Expr};

/// Parses `text` as one LF expression; `Err` with the parser's first message.
pub fn parse_lf(text: &str) -> Result<Expr, String> {
    if text.contains("@{") || text.contains("}@") || text.contains('\n') {
        return Err("not a one-line LF expression".into());
    }
    let wrapper = format!("__lfc_eval {{ port value ({text}) }}");
    let parse = lf_syntax::parse(&wrapper);
    if let Some(error) = parse.diagnostics.iter().find(|d| d.is_error()) {
        return Err(error.message.clone());
    }
    let root = lf_model::lower(&parse.file, &wrapper).map_err(|e| {
        e.diagnostics
            .first()
            .map_or_else(|| e.to_string(), |d| d.message.clone())
    })?;
    match root.body {
        Body::State(state) => state
            .ports
            .into_iter()
            .next()
            .map(|p| p.condition)
            .ok_or_else(|| "not an expression".to_string()),
        _ => Err("not an expression".into()),
    }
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
