//! Dotted version numbers (`^[0-9]+(\.[0-9]+)*$`, spec §6.2) and their order.

use std::cmp::Ordering;

/// The numeric components of a version, or `None` when it is not dotted numbers.
pub fn parse(version: &str) -> Option<Vec<u64>> {
    if version.is_empty() {
        return None;
    }
    version
        .split('.')
        .map(|part| {
            if part.is_empty() || !part.bytes().all(|byte| byte.is_ascii_digit()) {
                None
            } else {
                part.parse::<u64>().ok()
            }
        })
        .collect()
}

/// Compares two valid versions numerically; missing components count as 0 (`1.0` = `1`).
pub fn compare(left: &[u64], right: &[u64]) -> Ordering {
    let length = left.len().max(right.len());
    for index in 0..length {
        let a = left.get(index).copied().unwrap_or(0);
        let b = right.get(index).copied().unwrap_or(0);
        match a.cmp(&b) {
            Ordering::Equal => continue,
            other => return other,
        }
    }
    Ordering::Equal
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cmp(a: &str, b: &str) -> Ordering {
        compare(&parse(a).unwrap(), &parse(b).unwrap())
    }

    #[test]
    fn numeric_not_lexical() {
        assert_eq!(cmp("1.10", "1.9"), Ordering::Greater);
        assert_eq!(cmp("1.0", "1"), Ordering::Equal);
        assert_eq!(cmp("2", "10"), Ordering::Less);
        assert_eq!(cmp("5.3.0", "5.2.9"), Ordering::Greater);
    }

    #[test]
    fn rejects_non_dotted_numbers() {
        for bad in [
            "",
            "1.",
            ".1",
            "1.0-beta",
            "v1",
            "1..2",
            "99999999999999999999999",
        ] {
            assert!(parse(bad).is_none(), "{bad}");
        }
    }
}
