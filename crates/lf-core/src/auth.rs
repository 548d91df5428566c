//! Bearer-token authentication. The token is compared in constant time and never logged.

use crate::api::ApiError;
use axum::http::{header::AUTHORIZATION, HeaderMap, StatusCode};

/// How the core authenticates requests.
#[derive(Clone)]
pub enum Auth {
    /// Every request except `GET /api/v1/health` needs `Authorization: Bearer <token>`.
    Token(String),
    /// No authentication (only allowed on a loopback address).
    Disabled,
}

impl std::fmt::Debug for Auth {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Auth::Token(_) => f.write_str("Auth::Token(<redacted>)"),
            Auth::Disabled => f.write_str("Auth::Disabled"),
        }
    }
}

impl Auth {
    pub fn enabled(&self) -> bool {
        matches!(self, Auth::Token(_))
    }

    /// 401 without a usable bearer token, 403 with a wrong one.
    pub fn check(&self, headers: &HeaderMap) -> Result<(), ApiError> {
        let Auth::Token(expected) = self else {
            return Ok(());
        };
        let given = headers
            .get(AUTHORIZATION)
            .and_then(|value| value.to_str().ok())
            .and_then(|value| {
                let (scheme, token) = value.split_once(' ')?;
                scheme.eq_ignore_ascii_case("bearer").then(|| token.trim())
            });
        match given {
            None => Err(ApiError::new(
                StatusCode::UNAUTHORIZED,
                "unauthorized",
                "this core needs a token: send `Authorization: Bearer <token>`",
            )),
            Some(token) if constant_time_eq(token.as_bytes(), expected.as_bytes()) => Ok(()),
            Some(_) => Err(ApiError::new(
                StatusCode::FORBIDDEN,
                "forbidden",
                "the token is wrong",
            )),
        }
    }
}

/// Compares without an early exit, so the time taken does not tell how much of a guess matched.
/// (The length of the expected token may still show; it is not a secret worth hiding.)
pub fn constant_time_eq(given: &[u8], expected: &[u8]) -> bool {
    let mut difference = (given.len() ^ expected.len()) as u64;
    for index in 0..given.len().max(expected.len()) {
        let a = given.get(index).copied().unwrap_or(0);
        let b = expected.get(index).copied().unwrap_or(0);
        difference |= u64::from(a ^ b);
    }
    std::hint::black_box(difference) == 0
}

#[cfg(test)]
mod tests {
    use super::*;
    use axum::http::HeaderValue;

    fn headers(value: &str) -> HeaderMap {
        let mut headers = HeaderMap::new();
        headers.insert(AUTHORIZATION, HeaderValue::from_str(value).unwrap());
        headers
    }

    #[test]
    fn compares_whole_tokens() {
        assert!(constant_time_eq(b"abc", b"abc"));
        assert!(!constant_time_eq(b"abc", b"abd"));
        assert!(!constant_time_eq(b"ab", b"abc"));
        assert!(!constant_time_eq(b"abcd", b"abc"));
        assert!(!constant_time_eq(b"", b"abc"));
    }

    #[test]
    fn status_per_case() {
        let auth = Auth::Token("s3cret".into());
        assert!(auth.check(&headers("Bearer s3cret")).is_ok());
        assert!(auth.check(&headers("bearer s3cret")).is_ok());
        assert_eq!(auth.check(&HeaderMap::new()).unwrap_err().status, 401);
        assert_eq!(
            auth.check(&headers("Basic s3cret")).unwrap_err().status,
            401
        );
        assert_eq!(auth.check(&headers("Bearer nope")).unwrap_err().status, 403);
        assert!(Auth::Disabled.check(&HeaderMap::new()).is_ok());
        assert!(!format!("{auth:?}").contains("s3cret"));
    }
}
