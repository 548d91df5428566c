//! Number text of spec §5.4: the Haskell-aeson form of the shortest round-trip decimal.

/// Prints `value` as Franka's files do: `120`, `-1`, `0`, `0.25`, `9.81`, `5.0e-2`.
///
/// Non-finite values cannot come from source text (LF0005); they print as `null`, as JSON has
/// no spelling for them.
pub fn format(value: f64) -> String {
    if !value.is_finite() {
        return "null".to_string();
    }
    if value == 0.0 {
        return "0".to_string();
    }
    let mut out = String::new();
    if value < 0.0 {
        out.push('-');
    }
    // `{:e}` gives the shortest digits that round-trip: `d[.ddd]e<E>`, |v| = d.ddd × 10^E.
    let scientific = format!("{:e}", value.abs());
    let (mantissa, exponent) = scientific.split_once('e').unwrap_or((&scientific, "0"));
    let digits: String = mantissa.chars().filter(char::is_ascii_digit).collect();
    let digits = digits.trim_end_matches('0');
    let digits = if digits.is_empty() { "0" } else { digits };
    let exponent: i64 = exponent.parse().unwrap_or(0);
    // With |v| = 0.d₁…dₙ × 10^e.
    let e = exponent + 1;
    let n = digits.len() as i64;
    if e >= n {
        out.push_str(digits);
        out.extend(std::iter::repeat_n('0', (e - n) as usize));
    } else if e == 0 {
        out.push_str("0.");
        out.push_str(digits);
    } else if (1..=7).contains(&e) {
        let (whole, fraction) = digits.split_at(e as usize);
        out.push_str(whole);
        out.push('.');
        out.push_str(fraction);
    } else {
        let (first, rest) = digits.split_at(1);
        out.push_str(first);
        out.push('.');
        out.push_str(if rest.is_empty() { "0" } else { rest });
        out.push('e');
        out.push_str(&(e - 1).to_string());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::format;

    #[test]
    fn observed_spellings() {
        assert_eq!(format(120.0), "120");
        assert_eq!(format(-1.0), "-1");
        assert_eq!(format(0.0), "0");
        assert_eq!(format(-0.0), "0");
        assert_eq!(format(1.0), "1");
        assert_eq!(format(0.05), "5.0e-2");
    }

    #[test]
    fn each_rule() {
        // Rule 3: whole numbers, trailing zeros from the exponent.
        assert_eq!(format(2500.0), "2500");
        assert_eq!(format(1e21), "1000000000000000000000");
        // Rule 4: 0 ≤ e ≤ 7.
        assert_eq!(format(0.25), "0.25");
        assert_eq!(format(9.81), "9.81");
        assert_eq!(format(1234567.5), "1234567.5");
        assert_eq!(format(-2.5), "-2.5");
        assert_eq!(format(0.5), "0.5");
        // Rule 5: scientific otherwise.
        assert_eq!(format(7.0e-4), "7.0e-4");
        assert_eq!(format(12345678.5), "1.23456785e7");
        assert_eq!(format(0.015), "1.5e-2");
        assert_eq!(format(-0.0007), "-7.0e-4");
        assert_eq!(format(1.5e-10), "1.5e-10");
    }

    #[test]
    fn shortest_round_trip() {
        for value in [
            0.1,
            0.2 + 0.1,
            1.0 / 3.0,
            123.456,
            6.02214076e23,
            5e-324,
            f64::MAX,
        ] {
            let text = format(value);
            assert_eq!(text.parse::<f64>().unwrap(), value, "{text}");
        }
        assert_eq!(format(f64::NAN), "null");
    }
}
