//! Retry policy for provider calls: which failures are retried, exponential backoff with jitter,
//! and the server's `Retry-After` / `retry-after-ms` hints (seconds or an HTTP date).
//!
//! Every wait is built from outside numbers (headers, settings), so none is trusted: a hint too large
//! for a `Duration` saturates (and is then refused as too long), and no wait ever exceeds [`MAX_WAIT`].

use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// The longest wait between two attempts, whatever the server or the policy asks for.
pub const MAX_WAIT: Duration = Duration::from_secs(300);

/// How often and how patiently a call is retried.
#[derive(Clone, Debug, PartialEq)]
pub struct RetryPolicy {
    /// Attempts in all (1 = no retry).
    pub max_attempts: u32,
    /// Backoff before the second attempt; doubled for each further one.
    pub base_delay: Duration,
    /// Upper bound of the computed backoff.
    pub max_delay: Duration,
    /// A server asking to wait longer than this (or than [`MAX_WAIT`]) is not retried: its error is
    /// returned at once.
    pub max_retry_after: Duration,
}

impl Default for RetryPolicy {
    fn default() -> Self {
        RetryPolicy {
            max_attempts: 4,
            base_delay: Duration::from_millis(500),
            max_delay: Duration::from_secs(20),
            max_retry_after: Duration::from_secs(120),
        }
    }
}

impl RetryPolicy {
    /// The backoff after failed attempt number `attempt` (1-based): `base * 2^(attempt-1)`, capped at
    /// `max_delay` and [`MAX_WAIT`], then scaled by a random factor in [0.5, 1.0] so that clients do
    /// not retry in step.
    pub fn backoff(&self, attempt: u32) -> Duration {
        let exp = attempt.saturating_sub(1).min(20);
        let raw = self.base_delay.saturating_mul(1u32 << exp);
        let capped = raw.min(self.max_delay).min(MAX_WAIT);
        capped.mul_f64(0.5 + fastrand::f64() * 0.5)
    }

    /// The longest server-requested wait that is honoured: `max_retry_after`, at most [`MAX_WAIT`].
    pub fn wait_limit(&self) -> Duration {
        self.max_retry_after.min(MAX_WAIT)
    }

    /// The wait before the next attempt: the server's hint when it gave one, else the backoff.
    /// `None`: the server asked for a longer wait than [`RetryPolicy::wait_limit`], so do not retry.
    pub fn delay(&self, attempt: u32, retry_after: Option<Duration>) -> Option<Duration> {
        match retry_after {
            Some(d) if d > self.wait_limit() => None,
            Some(d) => Some(d),
            None => Some(self.backoff(attempt)),
        }
    }
}

/// HTTP statuses worth another attempt: request timeout, conflict, rate limit, and server errors
/// (including Anthropic's 529 "overloaded").
pub fn is_retryable_status(status: u16) -> bool {
    matches!(status, 408 | 409 | 429) || (500..=599).contains(&status)
}

/// The server's wait hint: `retry-after-ms` (milliseconds, OpenAI) wins over `Retry-After`, which is
/// either delay-seconds or an HTTP date (a date in the past means "now").
pub fn retry_after(headers: &reqwest::header::HeaderMap, now: SystemTime) -> Option<Duration> {
    let get = |name: &str| {
        headers
            .get(name)
            .and_then(|v| v.to_str().ok())
            .map(str::trim)
    };
    if let Some(ms) = get("retry-after-ms").and_then(|v| v.parse::<f64>().ok()) {
        if let Some(d) = seconds(ms / 1000.0) {
            return Some(d);
        }
    }
    let value = get("retry-after")?;
    if let Ok(secs) = value.parse::<f64>() {
        return seconds(secs);
    }
    let when = parse_http_date(value)?;
    Some(when.duration_since(now).unwrap_or(Duration::ZERO))
}

/// A wait of `secs` seconds from a header: `None` for a negative or non-finite number; a number too
/// large for a `Duration` saturates at `Duration::MAX` (which no policy waits for).
fn seconds(secs: f64) -> Option<Duration> {
    if !secs.is_finite() || secs < 0.0 {
        return None;
    }
    Some(Duration::try_from_secs_f64(secs).unwrap_or(Duration::MAX))
}

/// A wait for a message: "42 s", or "more than a year" for absurd hints.
pub fn describe_wait(d: Duration) -> String {
    if d.as_secs() > 366 * 86_400 {
        "more than a year".to_string()
    } else {
        format!("{} s", d.as_secs())
    }
}

/// Parses the IMF-fixdate form of an HTTP date (`Sun, 06 Nov 1994 08:49:37 GMT`), the only one
/// servers are allowed to send (RFC 9110 §5.6.7).
pub fn parse_http_date(s: &str) -> Option<SystemTime> {
    let parts: Vec<&str> = s.split_whitespace().collect();
    let [_weekday, day, month, year, time, zone] = parts.as_slice() else {
        return None;
    };
    if *zone != "GMT" && *zone != "UTC" {
        return None;
    }
    let day: u64 = day.parse().ok()?;
    let year: i64 = year.parse().ok()?;
    const MONTHS: [&str; 12] = [
        "Jan", "Feb", "Mar", "Apr", "May", "Jun", "Jul", "Aug", "Sep", "Oct", "Nov", "Dec",
    ];
    let month = MONTHS.iter().position(|m| m == month)? as i64 + 1;
    let hms: Vec<u64> = time
        .split(':')
        .map(|p| p.parse().ok())
        .collect::<Option<_>>()?;
    let [h, m, sec] = hms.as_slice() else {
        return None;
    };
    // Four-digit years only (RFC 9110): the arithmetic below cannot overflow for them.
    if !(1..=31).contains(&day) || *h > 23 || *m > 59 || *sec > 60 || !(1970..=9999).contains(&year)
    {
        return None;
    }
    let days = days_from_civil(year, month, day as i64);
    let secs = u64::try_from(days).ok()? * 86_400 + h * 3600 + m * 60 + sec;
    UNIX_EPOCH.checked_add(Duration::from_secs(secs))
}

/// Days since 1970-01-01 of a proleptic Gregorian date (Howard Hinnant's algorithm).
fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;
    use reqwest::header::{HeaderMap, HeaderValue};

    #[test]
    fn http_dates() {
        let t = parse_http_date("Sun, 06 Nov 1994 08:49:37 GMT").unwrap();
        assert_eq!(t.duration_since(UNIX_EPOCH).unwrap().as_secs(), 784_111_777);
        let t = parse_http_date("Thu, 01 Jan 1970 00:00:00 GMT").unwrap();
        assert_eq!(t, UNIX_EPOCH);
        let t = parse_http_date("Tue, 29 Feb 2000 12:00:00 GMT").unwrap();
        assert_eq!(t.duration_since(UNIX_EPOCH).unwrap().as_secs(), 951_825_600);
        assert!(parse_http_date("yesterday").is_none());
        assert!(parse_http_date("Sun, 06 Foo 1994 08:49:37 GMT").is_none());
        assert!(parse_http_date("Sun, 06 Nov 1994 25:49:37 GMT").is_none());
    }

    #[test]
    fn retry_after_forms() {
        let now = UNIX_EPOCH + Duration::from_secs(784_111_770);
        let mut h = HeaderMap::new();
        assert_eq!(retry_after(&h, now), None);
        h.insert("retry-after", HeaderValue::from_static("3"));
        assert_eq!(retry_after(&h, now), Some(Duration::from_secs(3)));
        h.insert(
            "retry-after",
            HeaderValue::from_static("Sun, 06 Nov 1994 08:49:37 GMT"),
        );
        assert_eq!(retry_after(&h, now), Some(Duration::from_secs(7)));
        let later = now + Duration::from_secs(100);
        assert_eq!(retry_after(&h, later), Some(Duration::ZERO));
        h.insert("retry-after-ms", HeaderValue::from_static("250"));
        assert_eq!(retry_after(&h, now), Some(Duration::from_millis(250)));
        let mut bad = HeaderMap::new();
        bad.insert("retry-after", HeaderValue::from_static("-1"));
        assert_eq!(retry_after(&bad, now), None);
    }

    #[test]
    fn absurd_hints_saturate_and_are_refused_never_panic() {
        let now = UNIX_EPOCH + Duration::from_secs(784_111_770);
        let policy = RetryPolicy::default();
        for (name, value) in [
            ("retry-after", "1e20"),
            ("retry-after", "18446744073709551616"),
            ("retry-after", "1e308"),
            ("retry-after-ms", "1e300"),
            ("retry-after-ms", "18446744073709551616000"),
            ("retry-after", "Fri, 31 Dec 9999 23:59:59 GMT"),
        ] {
            let mut h = HeaderMap::new();
            h.insert(name, HeaderValue::from_static(value));
            let d = retry_after(&h, now).expect(value);
            assert!(d > MAX_WAIT, "{name}: {value} -> {d:?}");
            assert_eq!(policy.delay(1, Some(d)), None, "{name}: {value}");
        }
        for value in [
            "NaN",
            "inf",
            "-inf",
            "-0.5",
            "Sun, 06 Nov 99999999999 08:49:37 GMT",
        ] {
            let mut h = HeaderMap::new();
            h.insert("retry-after", HeaderValue::from_static(value));
            assert_eq!(retry_after(&h, now), None, "{value}");
        }
        assert_eq!(describe_wait(Duration::MAX), "more than a year");
        assert_eq!(describe_wait(Duration::from_secs(90)), "90 s");
    }

    #[test]
    fn no_wait_exceeds_the_cap_whatever_the_policy() {
        let p = RetryPolicy {
            max_attempts: 100,
            base_delay: Duration::MAX,
            max_delay: Duration::MAX,
            max_retry_after: Duration::MAX,
        };
        for attempt in [1, 2, 30, u32::MAX] {
            assert!(p.backoff(attempt) <= MAX_WAIT);
            assert!(p.delay(attempt, None).is_some_and(|d| d <= MAX_WAIT));
        }
        assert_eq!(p.delay(1, Some(MAX_WAIT)), Some(MAX_WAIT));
        assert_eq!(p.delay(1, Some(MAX_WAIT + Duration::from_secs(1))), None);
    }

    #[test]
    fn backoff_grows_with_jitter_and_caps() {
        let p = RetryPolicy {
            max_attempts: 5,
            base_delay: Duration::from_millis(100),
            max_delay: Duration::from_millis(300),
            max_retry_after: Duration::from_secs(2),
        };
        for _ in 0..50 {
            let b1 = p.backoff(1);
            assert!(b1 >= Duration::from_millis(50) && b1 <= Duration::from_millis(100));
            let b2 = p.backoff(2);
            assert!(b2 >= Duration::from_millis(100) && b2 <= Duration::from_millis(200));
            let b9 = p.backoff(9);
            assert!(b9 >= Duration::from_millis(150) && b9 <= Duration::from_millis(300));
        }
        assert_eq!(
            p.delay(1, Some(Duration::from_secs(1))),
            Some(Duration::from_secs(1))
        );
        assert_eq!(p.delay(1, Some(Duration::from_secs(3))), None);
        assert!([408, 409, 429, 500, 503, 529]
            .iter()
            .all(|s| is_retryable_status(*s)));
        assert!(![400, 401, 403, 404, 422]
            .iter()
            .any(|s| is_retryable_status(*s)));
    }
}
