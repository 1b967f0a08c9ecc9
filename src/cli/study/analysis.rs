//! The study's estimates: per departure metric, Morris's mu*, mu and sigma of every factor with
//! the interval on mu*, the factors screening keeps, and Sobol's indices on them.
//!
//! A factor is "ruled out" for a departure only where the upper end of its mu* interval lies
//! below the departure's threshold: a tenth of the base's distance from the paper's side, and at
//! least the metric's resolution (one count; 0.01 otherwise). mu* is in the metric's units per
//! unit of the factor's normalised range (`repro_gsa`), so a factor below it moves the metric, on
//! average over the others, by less than a tenth of the way to the paper across its whole range.

use super::evaluate::{Metrics, AGREEING};
use crate::gsa::{Bootstrap, MorrisDesign, MorrisStats, SaltelliDesign, SobolResult};

/// A departure the study follows: its words, the paper's side, and how far a value is from it.
pub struct Departure {
    pub what: String,
    pub metric: String,
    pub paper: String,
    /// The distance of a value (and the count it is out of) from the paper's side: 0 there.
    pub distance: Box<dyn Fn(f64, f64) -> f64>,
    pub count: bool,
}

/// The departures of CAUSES.md, and the count of agreeing reproduction checks (the paper's
/// side: every check agrees), each with the metric's full name in `base`.
pub fn departures(base: &Metrics) -> Vec<Departure> {
    let name = |prefix: &str| base.iter().find(|(k, _)| k.starts_with(prefix)).map(|(k, _)| k.clone());
    let mut out: Vec<Departure> = super::super::sweep::departures()
        .into_iter()
        .filter_map(|(what, prefix, paper, _, far)| {
            let metric = name(prefix)?;
            let count = metric.contains("(of ") || prefix.contains("passes");
            Some(Departure { what: what.to_string(), metric, paper, distance: far, count })
        })
        .collect();
    if let Some(metric) = name(AGREEING) {
        out.push(Departure {
            what: "reproduction checks that agree".into(),
            metric,
            paper: "every check".into(),
            distance: Box::new(|v, of| of - v),
            count: true,
        });
    }
    out
}

/// A metric's value in a run, and the count it is out of ("... (of 350)"; NaN if none).
pub fn value(m: &Metrics, metric: &str) -> (f64, f64) {
    m.iter().find(|(k, _)| k == metric).map_or((f64::NAN, f64::NAN), |(k, x)| {
        (*x, k.rsplit_once("(of ").and_then(|(_, n)| n.trim_end_matches(')').parse().ok()).unwrap_or(f64::NAN))
    })
}

/// The threshold below which mu* rules a factor out (see the module's words).
pub fn threshold(d: &Departure, base: &Metrics) -> f64 {
    let (v, of) = value(base, &d.metric);
    let resolution = if d.count { 1.0 } else { 0.01 };
    (0.1 * (d.distance)(v, of)).max(resolution)
}

/// Per departure, the Morris statistics of every factor (NaN outputs skipped) and their mu*
/// intervals.
pub struct Screening {
    pub rows: Vec<(usize, Vec<(MorrisStats, (f64, f64))>)>,
    pub thresholds: Vec<f64>,
}

pub fn screen(design: &MorrisDesign, runs: &[Option<Metrics>], deps: &[Departure], base: &Metrics, boot: &Bootstrap) -> Result<Screening, String> {
    let mut rows = Vec::new();
    let mut thresholds = Vec::new();
    for (j, d) in deps.iter().enumerate() {
        let y: Vec<f64> = runs.iter().map(|r| r.as_ref().map_or(f64::NAN, |m| value(m, &d.metric).0)).collect();
        let stats = crate::gsa::elementary_effects(design, &y).map_err(|e| e.to_string())?;
        let with: Vec<_> = stats
            .into_iter()
            .map(|s| {
                let ci = s
                    .mu_star_interval(&Bootstrap { seed: boot.seed ^ (j as u64).wrapping_mul(0x9e37_79b9), ..*boot })
                    .unwrap_or((f64::NAN, f64::NAN));
                (s, ci)
            })
            .collect();
        rows.push((j, with));
        thresholds.push(threshold(d, base));
    }
    Ok(Screening { rows, thresholds })
}

impl Screening {
    /// Whether factor `i` is ruled out for departure `j`: its mu* interval's upper end is below
    /// the threshold (an interval that could not be computed rules nothing out).
    pub fn ruled_out(&self, j: usize, i: usize) -> bool {
        let hi = self.rows[j].1[i].1 .1;
        hi.is_finite() && hi < self.thresholds[j]
    }

    /// The factors screening keeps, at most `keep`: those not ruled out for some departure,
    /// ranked by their largest mu* over threshold (the first of equals by order).
    pub fn kept(&self, factors: usize, keep: usize) -> Vec<usize> {
        let score = |i: usize| {
            self.rows
                .iter()
                .enumerate()
                .filter(|(j, _)| !self.ruled_out(*j, i))
                .map(|(j, r)| r.1[i].0.mu_star / self.thresholds[j])
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let mut idx: Vec<usize> = (0..factors).filter(|&i| score(i) > f64::NEG_INFINITY).collect();
        idx.sort_by(|&a, &b| score(b).total_cmp(&score(a)).then(a.cmp(&b)));
        idx.truncate(keep);
        idx.sort_unstable();
        idx
    }
}

/// Sobol' indices per departure, on the Saltelli design's runs.
pub fn sobol(design: &SaltelliDesign, runs: &[Option<Metrics>], deps: &[Departure], boot: &Bootstrap) -> Vec<Result<SobolResult, String>> {
    deps.iter()
        .map(|d| {
            let y: Vec<f64> = runs.iter().map(|r| r.as_ref().map_or(f64::NAN, |m| value(m, &d.metric).0)).collect();
            crate::gsa::sobol_indices(design, &y, boot).map_err(|e| e.to_string())
        })
        .collect()
}
