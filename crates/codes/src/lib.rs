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

/// The span slope of Eq. (11), per metre below 16.76 m.
pub const SPAN_SLOPE: f64 = 0.01;

/// Eq. (11): IM = RSI x (0.33 + 0.01 (16.76 - L)) for L < 16.76 m, RSI x 0.33 otherwise.
pub fn proposed(span_m: f64, rsi: f64) -> f64 {
    eq11_form(span_m, rsi, SPAN_SLOPE)
}

/// Eq. (11)'s form with its class term `rsi` and its span slope `slope` free:
/// rsi x (0.33 + slope x (16.76 - L)) below 16.76 m, rsi x 0.33 past it.
pub fn eq11_form(span_m: f64, rsi: f64, slope: f64) -> f64 {
    rsi * (AASHTO_LRFD + slope * (REFERENCE_SPAN_M - span_m).max(0.0))
}

/// Eq. (11)'s form fitted to design values by least squares on their logarithms.
/// `x[c][g]` is the design value of class c for span `spans[g]`. Returns each class's term and
/// the one span slope. For a given slope the class terms are closed-form (the geometric mean of
/// x / (0.33 + slope d) over the spans, d = (16.76 - L)+); the slope is found by golden-section
/// search, from where every 0.33 + slope d is still positive up to 1 per metre. The slope is
/// NaN when no span is below 16.76 m. None when a value is not positive and finite.
pub fn fit_eq11_form(spans: &[f64], x: &[Vec<f64>]) -> Option<(Vec<f64>, f64)> {
    if x.iter().flatten().any(|v| !(v.is_finite() && *v > 0.0)) || x.iter().any(|c| c.len() != spans.len()) || spans.is_empty() {
        return None;
    }
    let d: Vec<f64> = spans.iter().map(|l| (REFERENCE_SPAN_M - l).max(0.0)).collect();
    let terms = |slope: f64| -> Vec<f64> {
        x.iter().map(|c| (c.iter().zip(&d).map(|(v, d)| (v / (AASHTO_LRFD + slope * d)).ln()).sum::<f64>() / c.len() as f64).exp()).collect()
    };
    let residual = |slope: f64| -> f64 {
        let r = terms(slope);
        x.iter().zip(&r).map(|(c, r)| c.iter().zip(&d).map(|(v, d)| (v.ln() - (r * (AASHTO_LRFD + slope * d)).ln()).powi(2)).sum::<f64>()).sum()
    };
    let dmax = d.iter().copied().fold(0.0, f64::max);
    if dmax == 0.0 {
        return Some((terms(0.0), f64::NAN));
    }
    let (mut a, mut b) = (-AASHTO_LRFD / dmax * (1.0 - 1e-9), 1.0);
    let g = (5f64.sqrt() - 1.0) / 2.0;
    for _ in 0..200 {
        let (c1, c2) = (b - g * (b - a), a + g * (b - a));
        if residual(c1) <= residual(c2) {
            b = c2;
        } else {
            a = c1;
        }
    }
    let slope = (a + b) / 2.0;
    Some((terms(slope), slope))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_form_fit_recovers_eq_11_from_its_own_values_and_a_known_slope() {
        let spans = [9.14, 16.76];
        let rsi = [0.7, 1.0, 1.5, 3.0, 6.0];
        let x: Vec<Vec<f64>> = rsi.iter().map(|r| spans.iter().map(|l| proposed(*l, *r)).collect()).collect();
        let (r, s) = fit_eq11_form(&spans, &x).unwrap();
        assert!((s - 0.01).abs() < 1e-9, "{s}");
        assert!(r.iter().zip(&rsi).all(|(a, b)| (a - b).abs() < 1e-9), "{r:?}");
        // A steeper slope, and noise that the least squares splits between the two spans.
        let x: Vec<Vec<f64>> = rsi.iter().map(|r| spans.iter().map(|l| eq11_form(*l, *r, 0.03)).collect()).collect();
        assert!((fit_eq11_form(&spans, &x).unwrap().1 - 0.03).abs() < 1e-9);
        let mut y = x.clone();
        y[0][0] *= 1.1;
        let (_, s) = fit_eq11_form(&spans, &y).unwrap();
        // Only one class of five moved: the slope moves by a fifth of its log-ratio's change.
        let want = ((0.33 + 0.03 * 7.62) * 1.1f64.powf(0.2) - 0.33) / 7.62;
        assert!((s - want).abs() < 1e-9, "{s} vs {want}");
        // Every span at or past 16.76 m: no slope; a non-positive value: no fit.
        assert!(fit_eq11_form(&[16.76, 24.0], &[vec![0.3, 0.3]]).unwrap().1.is_nan());
        assert!(fit_eq11_form(&spans, &[vec![0.3, -0.1]]).is_none());
    }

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
