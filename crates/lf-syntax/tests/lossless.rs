//! The lossless invariant and "never panics" as properties: random bytes, random strings and
//! random mixes of Lingua Franka fragments. Tokens must tile the input, their texts must
//! concatenate to it, and every diagnostic range must lie inside it on character boundaries.

use proptest::prelude::*;

const FRAGMENTS: &[&str] = &[
    "port",
    "entry",
    "exit",
    "action",
    "barrier",
    "where",
    "clientData",
    "parameterType",
    "resultType",
    "variableType",
    "true",
    "false",
    "nil",
    "and",
    "or",
    "not",
    "int",
    "float",
    "string",
    "bool",
    "require",
    "a",
    "b_1",
    "child",
    "parameter",
    "@{",
    "}@",
    "@{ f() }@",
    "-->",
    "--",
    "-- c\n",
    "->",
    "<-",
    "<",
    "-",
    "{",
    "}",
    "[",
    "]",
    "(",
    ")",
    ".",
    "..",
    ",",
    ";",
    ":",
    "==",
    "~=",
    "<=",
    ">=",
    ">",
    "+",
    "*",
    "/",
    "%",
    "#",
    "\"",
    "\"s\"",
    "\"\\q\"",
    "1",
    "1.5",
    "60.",
    "2e-3",
    ".5",
    "0x1F",
    "3px",
    " ",
    "\n",
    "\r\n",
    "\t",
    "=",
    "'",
    "@",
    "~",
    "\\",
    "é",
    "状态",
    "😀",
    "\u{FEFF}",
    "\r",
];

fn check(text: &str) {
    let parse = lf_syntax::parse(text);
    let mut offset = 0u32;
    let mut rebuilt = String::with_capacity(text.len());
    for token in &parse.tokens {
        assert_eq!(token.span.start, offset, "tokens tile the input");
        assert!(token.span.end > token.span.start);
        rebuilt.push_str(token.span.text(text));
        offset = token.span.end;
    }
    assert_eq!(rebuilt, text);
    for d in &parse.diagnostics {
        assert!(
            d.span.start <= d.span.end && d.span.end as usize <= text.len(),
            "{d:?}"
        );
        assert!(text.is_char_boundary(d.span.start as usize), "{d:?}");
        assert!(text.is_char_boundary(d.span.end as usize), "{d:?}");
    }
    if let Some(root) = &parse.file.root {
        assert!(root.span.end as usize <= text.len());
        assert!(text.is_char_boundary(root.span.start as usize));
        assert!(text.is_char_boundary(root.span.end as usize));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn fragment_mixes(parts in prop::collection::vec(prop::sample::select(FRAGMENTS), 0..80)) {
        check(&parts.concat());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3_000, ..ProptestConfig::default() })]

    #[test]
    fn random_strings(text in any::<String>()) {
        check(&text);
    }

    #[test]
    fn random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        let parse = lf_syntax::parse_bytes(&bytes);
        let mut offset = 0u32;
        for token in &parse.tokens {
            prop_assert_eq!(token.span.start, offset);
            offset = token.span.end;
        }
        prop_assert_eq!(offset as usize, bytes.len());
        let rebuilt: Vec<u8> = parse
            .tokens
            .iter()
            .flat_map(|t| bytes[t.span.range()].iter().copied())
            .collect();
        prop_assert_eq!(rebuilt, bytes.clone());
        if std::str::from_utf8(&bytes).is_err() {
            prop_assert_eq!(parse.diagnostics.len(), 1);
            prop_assert_eq!(parse.diagnostics[0].code, lf_syntax::Code::LF0001);
        }
    }

    /// Valid-looking programs with one fragment spliced in somewhere.
    #[test]
    fn spliced_programs(at in 0usize..400, part in prop::sample::select(FRAGMENTS)) {
        let base = "r {\n  port done child(\"a\").port(\"ok\") or x[1] > -2\n  clientData { name: \"r\"; d: @{ x }@; }\n  parameterType { []{ [3]float p; } ps; }\n  --> a <- lib { port ok -> b } where { ps: [1, 2.5]; }\n  barrier b { -> c }\n  c { action result == nil @{ f() }@ }\n} where { t: 1; }\n";
        let mut cut = at.min(base.len());
        while !base.is_char_boundary(cut) {
            cut -= 1;
        }
        check(&format!("{}{}{}", &base[..cut], part, &base[cut..]));
    }
}
