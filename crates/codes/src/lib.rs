//! Code impact factors: AASHTO LRFD (0.33), AASHTO Standard (Eq. 10) and the paper's
//! proposal (Eq. 11).

/// AASHTO LRFD dynamic load allowance for the design truck.
pub const AASHTO_LRFD: f64 = 0.33;

/// Eq. (10), AASHTO Standard: IM = 15.24 / (L + 38.10), L in metres.
pub fn aashto_standard(span_m: f64) -> f64 {
    15.24 / (span_m + 38.10)
}

/// Eq. (10) with the code's cap of 0.30.
pub fn aashto_standard_capped(span_m: f64) -> f64 {
    aashto_standard(span_m).min(0.30)
}

/// The span below which Eq. (11) grows, m.
pub const REFERENCE_SPAN_M: f64 = 16.76;

/// The bridge groups of Table 5 (and of the Extreme-I fits behind it): each bridge shorter
/// than [`REFERENCE_SPAN_M`] on its own, the longer ones together. `bridges`: (id, span m).
pub fn table5_groups(bridges: &[(u32, f64)]) -> Vec<Vec<u32>> {
    let mut out: Vec<Vec<u32>> = bridges.iter().filter(|b| b.1 < REFERENCE_SPAN_M).map(|b| vec![b.0]).collect();
    let long: Vec<u32> = bridges.iter().filter(|b| b.1 >= REFERENCE_SPAN_M).map(|b| b.0).collect();
    if !long.is_empty() {
        out.push(long);
    }
    out
}

/// Eq. (11): IM = RSI x (0.33 + 0.01 (16.76 - L)) for L < 16.76 m, RSI x 0.33 otherwise.
pub fn proposed(span_m: f64, rsi: f64) -> f64 {
    let base = if span_m < REFERENCE_SPAN_M { 0.33 + 0.01 * (REFERENCE_SPAN_M - span_m) } else { 0.33 };
    rsi * base
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_11_reproduces_table_5_and_eq_10_its_values() {
        // Table 5, proposed IM (two decimals), RSI 6, 3, 1.5, 1, 0.7.
        let rsi = [6.0, 3.0, 1.5, 1.0, 0.7];
        let b1 = [2.44, 1.22, 0.61, 0.41, 0.28];
        let b25 = [1.98, 0.99, 0.50, 0.33, 0.23];
        for i in 0..5 {
            assert_eq!((proposed(9.14, rsi[i]) * 100.0).round() / 100.0, b1[i]);
            for span in [16.76, 24.38, 32.0, 39.62] {
                assert_eq!((proposed(span, rsi[i]) * 100.0).round() / 100.0, b25[i], "span {span}");
            }
        }
        assert!((aashto_standard(9.14) - 0.3226).abs() < 1e-4);
        assert_eq!(aashto_standard_capped(9.14), 0.30);
        assert!((aashto_standard(39.62) - 0.1961).abs() < 1e-4);
    }
}
