//! Numbers in messages, as a person reads them: what a user wrote, shortest round trip in
//! exponent form when very small or large (never 300 digits); a derived number (a conversion,
//! an estimate) to a few significant digits (`60 km/h`, not `60.00000000000001 km/h`).

/// A number as a person reads it: the shortest string that reads back to the same value, in
/// exponent form when it is very small or very large (never 300 digits).
pub fn show(x: f64) -> String {
    let a = x.abs();
    if x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A derived number (a conversion, an estimate) to `digits` significant digits: `60 km/h`,
/// not `60.00000000000001 km/h`.
pub fn sig(x: f64, digits: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..15).contains(&e) {
        let s = format!("{:.*e}", digits.saturating_sub(1), x);
        let (m, exp) = s.split_once('e').unwrap_or((&s, "0"));
        let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
        return format!("{m}e{exp}");
    }
    let decimals = (digits as i32 - 1 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_a_person_writes_them() {
        assert_eq!(show(2.221441469079183e-22), "2.221441469079183e-22");
        assert_eq!(show(0.002), "0.002");
        assert_eq!(show(1e15), "1e15");
        assert_eq!(show(-1e300), "-1e300");
        assert_eq!(show(60.0), "60");
        assert_eq!(sig(60.00000000000001, 6), "60");
        assert_eq!(sig(16.7612, 4), "16.76");
        assert_eq!(sig(1.5e-7, 4), "1.5e-7");
        assert_eq!(sig(123456789.0, 4), "123456789");
    }
}
