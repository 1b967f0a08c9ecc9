//! The study's outputs: the runs and the indices as Parquet, GSA.md, and the figures.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::analysis::{value, Departure, Screening};
use super::evaluate::{interval, Metrics, AGREEING};
use super::file::{unit, Study};
use super::nearest::Nearest;
use super::Run;
use crate::engine::{Column, Table};
use crate::gsa::{SaltelliDesign, SobolResult};
use crate::plot::{Chart, Dash, Marker, Series, Style, COLORS};

pub struct Outputs<'a> {
    pub stem: &'a str,
    pub study: &'a Study,
    pub runs: &'a [Run],
    pub deps: &'a [Departure],
    pub screening: &'a Screening,
    pub kept: &'a [usize],
    pub sobol: Option<&'a (SaltelliDesign, Vec<Result<SobolResult, String>>)>,
    pub nearest: Option<&'a Nearest>,
    /// The base run's metrics (the distance to the paper is relative to them).
    pub base: &'a Metrics,
}

impl Outputs<'_> {
    /// Writes every output, each atomically; returns their paths.
    pub fn write(&self, results: &Path, figures: &Path) -> anyhow::Result<Vec<PathBuf>> {
        let write = |path: PathBuf, bytes: &[u8]| -> anyhow::Result<PathBuf> {
            crate::engine::store::write_atomic(&path, bytes).map_err(|e| anyhow::anyhow!("results I/O at {}: {e}", path.display()))?;
            Ok(path)
        };
        let s = self.stem;
        let mut out = vec![
            write(results.join(format!("{s}_runs.parquet")), &self.runs_table().to_parquet()?)?,
            write(results.join(format!("{s}_indices.parquet")), &self.indices_table().to_parquet()?)?,
        ];
        // Each figure in as many pages as a journal page needs; the full detail is in the tables.
        let n = self.study.factors.len();
        for (name, charts, cell) in [
            ("morris", self.morris_charts(), (700, 240 + 22 * n as u32)),
            ("sobol", self.sobol_charts(), (700, 240 + 22 * self.kept.len() as u32)),
            ("curves", self.curve_charts(), (560, 420)),
        ] {
            // No charts: no pages, and an earlier run's pages of this figure are removed.
            let pics = if charts.is_empty() {
                Vec::new()
            } else {
                crate::plot::pages(&charts, 2, cell, crate::plot::Print::Double).map_err(anyhow::Error::msg)?
            };
            out.extend(super::super::pages::write(figures, &format!("{s}_{name}"), &pics)?);
        }
        out.push(write(results.join(format!("{}.md", s.to_uppercase())), self.markdown().as_bytes())?);
        Ok(out)
    }

    /// One row per run: its design, every factor's value (NaN: the base's), its error, its
    /// cost, every departure metric.
    fn runs_table(&self) -> Table {
        let r = self.runs;
        let mut t = Table::new()
            .with("run", Column::I64((0..r.len() as i64).collect()))
            .with("design", Column::Str(r.iter().map(|x| x.design.to_string()).collect()))
            .with("error", Column::Str(r.iter().map(|x| x.result.as_ref().err().cloned().unwrap_or_default()).collect()));
        // Factor columns are prefixed, so no factor's name meets another column's.
        for (i, f) in self.study.factors.iter().enumerate() {
            t = t.with(&format!("factor: {}", f.factor.name), Column::F64(r.iter().map(|x| x.values[i]).collect()));
        }
        let dist = |x: &Run| x.result.as_ref().map_or(f64::NAN, |m| super::nearest::distance(&m.0, self.base, self.deps));
        t = t.with("distance to the paper", Column::F64(r.iter().map(dist).collect()));
        for d in self.deps {
            t = t.with(&d.metric, Column::F64(r.iter().map(|x| x.result.as_ref().map_or(f64::NAN, |m| value(&m.0, &d.metric).0)).collect()));
            let ci: Vec<(f64, f64)> = r.iter().map(|x| x.result.as_ref().map_or((f64::NAN, f64::NAN), |m| interval(&m.0, &d.metric))).collect();
            if ci.iter().any(|c| c.0.is_finite()) {
                t = t.with(&format!("{} lo", d.metric), Column::F64(ci.iter().map(|c| c.0).collect()));
                t = t.with(&format!("{} hi", d.metric), Column::F64(ci.iter().map(|c| c.1).collect()));
            }
        }
        t
    }

    /// Per departure and factor: Morris's mu*, its interval, mu, sigma, the threshold and the
    /// verdict; and Sobol's S1 and ST with intervals where the factor was kept.
    fn indices_table(&self) -> Table {
        struct Row {
            method: &'static str,
            departure: String,
            factor: String,
            v: [f64; 9],
            used: i64,
            flag: bool,
        }
        let mut rows: Vec<Row> = Vec::new();
        for (j, (dj, stats)) in self.screening.rows.iter().enumerate() {
            for (i, (s, ci)) in stats.iter().enumerate() {
                rows.push(Row {
                    method: "morris",
                    departure: self.deps[*dj].what.clone(),
                    factor: s.name.clone(),
                    v: [s.mu_star, ci.0, ci.1, s.mu, s.sigma, self.screening.thresholds[j], f64::NAN, f64::NAN, f64::NAN],
                    used: s.used as i64,
                    flag: self.screening.ruled_out(j, i),
                });
            }
        }
        if let Some((_, res)) = self.sobol {
            for (j, r) in res.iter().enumerate() {
                let Ok(r) = r else { continue };
                for ix in &r.indices {
                    rows.push(Row {
                        method: "sobol",
                        departure: self.deps[j].what.clone(),
                        factor: ix.name.clone(),
                        v: [
                            ix.first,
                            ix.first_interval.0,
                            ix.first_interval.1,
                            ix.total,
                            ix.total_interval.0,
                            ix.total_interval.1,
                            ix.interaction_interval.0,
                            ix.interaction_interval.1,
                            r.variance,
                        ],
                        used: r.rows_used as i64,
                        flag: ix.interaction,
                    });
                }
            }
        }
        let col = |k: usize| Column::F64(rows.iter().map(|r| r.v[k]).collect());
        Table::new()
            .with("method", Column::Str(rows.iter().map(|r| r.method.to_string()).collect()))
            .with("departure", Column::Str(rows.iter().map(|r| r.departure.clone()).collect()))
            .with("factor", Column::Str(rows.iter().map(|r| r.factor.clone()).collect()))
            .with("index", col(0))
            .with("index_lo", col(1))
            .with("index_hi", col(2))
            .with("mu_or_total", col(3))
            .with("sigma_or_total_lo", col(4))
            .with("threshold_or_total_hi", col(5))
            .with("interaction_lo", col(6))
            .with("interaction_hi", col(7))
            .with("variance", col(8))
            .with("used", Column::I64(rows.iter().map(|r| r.used).collect()))
            .with("ruled_out_or_interaction", Column::Bool(rows.iter().map(|r| r.flag).collect()))
    }

    fn markdown(&self) -> String {
        let st = self.study;
        let mut s = String::new();
        let w = &mut s;
        let ok = self.runs.iter().filter(|r| r.result.is_ok()).count();
        let _ = writeln!(w, "# {}\n", st.title);
        let _ = writeln!(
            w,
            "Written by `repro study {}` (seed {}): {} runs on one cache ({} completed); `results/{s}_runs.parquet` has every run, `results/{s}_indices.parquet` every index, the figures `{s}_morris`, `{s}_sobol`, `{s}_curves` the same. The times are what the command prints, not kept here, so a rerun from the cache writes the same bytes.\n",
            st.path.display(),
            st.seed,
            self.runs.len(),
            ok,
            s = self.stem
        );
        let _ =
            writeln!(w, "## The factors and their ranges\n\n| factor | range | scale | the base on it (0 to 1) | reason |\n|---|---|---|---|---|");
        for f in &st.factors {
            let at = if f.base_u.is_nan() { "-".to_string() } else { format!("{:.2}", f.base_u) };
            let _ = writeln!(
                w,
                "| {} | {} to {} | {:?} | {at} | {} |",
                f.factor.name,
                f.describe(f.factor.lo),
                f.describe(f.factor.hi),
                f.factor.scale,
                f.source
            );
        }
        let _ = writeln!(
            w,
            "\n## Screening (Morris: {} trajectories, {} levels)\n\nmu* is in the metric's units per unit of a factor's normalised range; its {:.0} % bootstrap interval in brackets. A factor is ruled out for a departure only where the interval's upper end is below the threshold (a tenth of the base's distance from the paper's side, at least one count or 0.01), and only over the range above.\n",
            st.morris.trajectories,
            st.morris.levels,
            st.morris.level * 100.0
        );
        for (j, (dj, stats)) in self.screening.rows.iter().enumerate() {
            let d = &self.deps[*dj];
            let base = self.runs.first().and_then(Run::metrics).map_or(f64::NAN, |m| value(&m, &d.metric).0);
            let _ = writeln!(
                w,
                "**{}** ({}; the paper: {}; base {}; threshold {}):\n",
                d.what,
                d.metric,
                d.paper,
                crate::plot::tick(base),
                crate::plot::tick(self.screening.thresholds[j])
            );
            let mut order: Vec<usize> = (0..stats.len()).collect();
            order.sort_by(|&a, &b| stats[b].0.mu_star.total_cmp(&stats[a].0.mu_star));
            let _ = writeln!(w, "| factor | mu* [interval] | mu | sigma | effects | verdict |\n|---|---|---|---|---|---|");
            for i in order {
                let (m, ci) = &stats[i];
                let verdict = if self.screening.ruled_out(j, i) { "ruled out over its range" } else { "moves it (or inconclusive)" };
                let _ = writeln!(
                    w,
                    "| {} | {:.4} [{:.4}, {:.4}] | {:.4} | {:.4} | {} of {} | {verdict} |",
                    m.name, m.mu_star, ci.0, ci.1, m.mu, m.sigma, m.used, m.total
                );
            }
            let _ = writeln!(w);
        }
        let names: Vec<&str> = self.kept.iter().map(|&i| st.factors[i].factor.name.as_str()).collect();
        let _ = writeln!(w, "Kept for the variance decomposition: {}.\n", if names.is_empty() { "none".into() } else { names.join(", ") });
        if let Some((design, res)) = self.sobol {
            let _ = writeln!(w, "## Variance decomposition (Sobol', N = {}: {} runs)\n", design.rows(), design.rows() * (self.kept.len() + 2));
            for (j, r) in res.iter().enumerate() {
                let d = &self.deps[j];
                match r {
                    Err(e) => {
                        let _ = writeln!(w, "**{}**: not estimated: {e}\n", d.what);
                    }
                    Ok(r) => {
                        let _ = writeln!(
                            w,
                            "**{}** ({} of {} rows used):\n\n| factor | S1 [interval] | ST [interval] | interaction |\n|---|---|---|---|",
                            d.what, r.rows_used, r.rows_total
                        );
                        for ix in &r.indices {
                            let _ = writeln!(
                                w,
                                "| {} | {:.3} [{:.3}, {:.3}] | {:.3} [{:.3}, {:.3}] | {} |",
                                ix.name,
                                ix.first,
                                ix.first_interval.0,
                                ix.first_interval.1,
                                ix.total,
                                ix.total_interval.0,
                                ix.total_interval.1,
                                if ix.interaction { "yes: ST - S1 above its interval's zero" } else { "not shown" }
                            );
                        }
                        let _ = writeln!(w);
                    }
                }
            }
        }
        let curves: Vec<&Run> = self.runs.iter().filter(|r| r.design == "curve").collect();
        if !curves.is_empty() {
            let _ = writeln!(w, "## Response curves (one factor along its range, the others at the base)\n\nIn brackets each point's interval: for the trends and the COV share the report's bootstrap interval over replicates (`bootstrap.parquet`); for the counts (`counts.rs`) the families' passes and Extreme-I's verdicts from the cells certain to pass (or to match the paper) to those that may, by each cell's bootstrap interval on chi-square; the non-positive IMs a bootstrap over every case's replicates; the agreeing checks from those that agree to those that agree or are inconclusive.\n");
            for &i in self.kept {
                let f = &st.factors[i];
                let pts: Vec<&&Run> = curves.iter().filter(|r| !r.values[i].is_nan()).collect();
                let _ = writeln!(
                    w,
                    "**{}**:\n\n| departure | {} |\n|---|{}",
                    f.factor.name,
                    pts.iter().map(|r| f.describe(r.values[i])).collect::<Vec<_>>().join(" | "),
                    "---|".repeat(pts.len())
                );
                for d in self.deps {
                    let row: Vec<String> = pts
                        .iter()
                        .map(|r| match &r.result {
                            Ok((m, _)) => {
                                let (v, of) = value(m, &d.metric);
                                let (lo, hi) = interval(m, &d.metric);
                                let ci =
                                    if lo.is_finite() { format!(" [{}, {}]", crate::plot::tick(lo), crate::plot::tick(hi)) } else { String::new() };
                                format!(
                                    "{}{ci}{}",
                                    crate::plot::tick(v),
                                    if v.is_finite() && (d.distance)(v, of) == 0.0 { " (paper's side)" } else { "" }
                                )
                            }
                            Err(_) => "failed".into(),
                        })
                        .collect();
                    let _ = writeln!(w, "| {} | {} |", d.what, row.join(" | "));
                }
                let _ = writeln!(w);
            }
        }
        if let Some(n) = self.nearest {
            self.nearest_section(w, n);
        }
        for (k, r) in self.runs.iter().enumerate() {
            if let Err(e) = &r.result {
                let _ = writeln!(w, "Run {k} ({}) failed: {e}\n", r.design);
            }
        }
        s
    }

    /// The configuration nearest the paper: the search, the factors' values, the distance term
    /// by term, the agreements against the base, and the runs nearly as near.
    fn nearest_section(&self, w: &mut String, n: &Nearest) {
        let st = self.study;
        let (d, d0) = (n.distance(), n.base_distance());
        let _ = writeln!(
            w,
            "## The configuration nearest the paper\n\nA seeded search over the {} factors screening keeps, within their ranges, for the smallest distance to the paper's published statements ({} new points; `nearest.rs` gives the method). Run {} is the nearest: distance **{}** against the base's {}. It is written to `{}` and, after this report, run fully into the folder `{}` of the results directory (its REPORT.md; `repro study` exits 1 if that run fails); it is a reading, not the default. The tables' term counts verdicts, and wider intervals agree more easily: the agreements below show which moved.\n",
            n.factors.len(),
            n.evaluated,
            n.run,
            crate::plot::tick(d),
            crate::plot::tick(d0),
            n.config.display(),
            n.results
        );
        let _ = writeln!(w, "| factor | the base | the nearest |\n|---|---|---|");
        for &i in &n.factors {
            let f = &st.factors[i];
            let base = if f.base_u.is_nan() { "the base's".to_string() } else { f.describe(f.factor.value(f.base_u)) };
            let v = if n.values[i].is_nan() { base.clone() } else { f.describe(n.values[i]) };
            let _ = writeln!(w, "| {} | {base} | {v} |", f.factor.name);
        }
        let _ = writeln!(w, "\nThe distance, term by term (each 0 on the paper's side; a statement's term is its distance from the paper over the base's, so 1 at a base off the paper's side):\n\n| term | the base | the nearest |\n|---|---|---|");
        for ((name, b), (_, v)) in n.base_terms.iter().zip(&n.terms) {
            let left = if *v == 0.0 { " (reached)" } else { " (remains)" };
            let _ = writeln!(w, "| {name} | {} | {}{left} |", crate::plot::tick(*b), crate::plot::tick(*v));
        }
        let _ = writeln!(w, "| **sum** | {} | {} |\n", crate::plot::tick(d0), crate::plot::tick(d));
        if let Some(Ok((m, _))) = self.runs.get(n.run).map(|r| &r.result) {
            let _ = writeln!(
                w,
                "Against the base, every departure of the study:\n\n| departure | the paper | the base | the nearest |\n|---|---|---|---|"
            );
            for dp in self.deps {
                let (b, v) = (value(self.base, &dp.metric).0, value(m, &dp.metric).0);
                let _ = writeln!(w, "| {} | {} | {} | {} |", dp.what, dp.paper, crate::plot::tick(b), crate::plot::tick(v));
            }
            let agree = |x: &Metrics| x.iter().find(|(k, _)| k.starts_with(AGREEING)).map_or(f64::NAN, |x| x.1);
            let _ = writeln!(w, "\nReproduction checks that agree: {} at the base, {} at the nearest.\n", agree(self.base), agree(m));
        }
        let _ = writeln!(
            w,
            "How unique it is: {} other run{} that move only these factors lie at a distance of at most {} (at least {} of the way from the base's {} to the optimum's {}){}",
            n.near.len(),
            if n.near.len() == 1 { "" } else { "s" },
            crate::plot::tick(n.limit),
            crate::plot::tick(1.0 - n.within),
            crate::plot::tick(d0),
            crate::plot::tick(d),
            if n.near.is_empty() { ".\n" } else { ":\n" }
        );
        for &(i, x) in &n.near {
            let _ =
                writeln!(w, "- run {i} ({}), distance {}: {}", self.runs[i].design, crate::plot::tick(x), super::describe(st, &self.runs[i].values));
        }
        if !n.near.is_empty() {
            let _ = writeln!(w);
        }
    }

    /// Per departure, a dot plot: a row per factor, its mu* with its interval and its sigma, and
    /// the screening threshold; one key for the figure.
    fn morris_charts(&self) -> Vec<Chart> {
        let names: Vec<String> = self.study.factors.iter().map(|f| f.factor.name.clone()).collect();
        let mut charts: Vec<Chart> = self
            .screening
            .rows
            .iter()
            .enumerate()
            .map(|(j, (dj, stats))| {
                let mut series = intervals(stats.iter().enumerate().map(|(i, s)| (i as f64, s.1)), COLORS[0]);
                series.push(Series::points(
                    "\u{3bc}* (line: its interval)",
                    stats.iter().enumerate().map(|(i, s)| (s.0.mu_star, i as f64)).collect(),
                    COLORS[0],
                ));
                series.push(
                    Series::points("\u{3c3}", stats.iter().enumerate().map(|(i, s)| (s.0.sigma, i as f64 + 0.3)).collect(), COLORS[1])
                        .styled(Style { color: COLORS[1], marker: Marker::Square, dash: Dash::Solid }),
                );
                let t = self.screening.thresholds[j];
                series.push(Series::line("screening threshold", vec![(t, -0.5), (t, stats.len() as f64 - 0.5)], COLORS[6]).dashed());
                Chart {
                    title: self.deps[*dj].what.clone(),
                    x_label: format!("\u{3bc}*, \u{3c3}: {}", super::super::sweep::axis_of(&self.deps[*dj].metric).0),
                    y_categories: Some(names.clone()),
                    y_range: Some((-0.5, names.len() as f64 - 0.5)),
                    series,
                    ..Default::default()
                }
            })
            .collect();
        keyed(&mut charts);
        charts
    }

    /// Per departure, a dot plot: a row per kept factor, its S1 and ST with their intervals; one
    /// key for the figure.
    fn sobol_charts(&self) -> Vec<Chart> {
        let Some((_, res)) = self.sobol else { return Vec::new() };
        let mut charts: Vec<Chart> = res
            .iter()
            .enumerate()
            .filter_map(|(j, r)| {
                let r = r.as_ref().ok()?;
                let mut series = intervals(r.indices.iter().enumerate().map(|(i, x)| (i as f64, x.first_interval)), COLORS[0]);
                series.extend(intervals(r.indices.iter().enumerate().map(|(i, x)| (i as f64 + 0.3, x.total_interval)), COLORS[1]));
                series.push(Series::points(
                    "S1, first order (line: its interval)",
                    r.indices.iter().enumerate().map(|(i, x)| (x.first, i as f64)).collect(),
                    COLORS[0],
                ));
                series.push(
                    Series::points(
                        "ST, total (line: its interval)",
                        r.indices.iter().enumerate().map(|(i, x)| (x.total, i as f64 + 0.3)).collect(),
                        COLORS[1],
                    )
                    .styled(Style { color: COLORS[1], marker: Marker::Square, dash: Dash::Solid }),
                );
                Some(Chart {
                    title: self.deps[j].what.clone(),
                    x_label: "Sobol\u{2019} index".into(),
                    y_categories: Some(r.indices.iter().map(|x| x.name.clone()).collect()),
                    y_range: Some((-0.5, r.indices.len() as f64 - 0.5)),
                    series,
                    ..Default::default()
                })
            })
            .collect();
        keyed(&mut charts);
        charts
    }

    /// Per departure: each kept factor's curve over its normalised range, with its intervals,
    /// and the paper's side shaded (the values at zero distance from it, over the chart's span).
    fn curve_charts(&self) -> Vec<Chart> {
        let curves: Vec<&Run> = self.runs.iter().filter(|r| r.design == "curve").collect();
        if curves.is_empty() {
            return Vec::new();
        }
        let mut charts: Vec<Chart> = self
            .deps
            .iter()
            .map(|d| {
                let mut series: Vec<Series> = self
                    .kept
                    .iter()
                    .enumerate()
                    .map(|(c, &i)| {
                        let f = &self.study.factors[i].factor;
                        let ok: Vec<(&Run, &super::evaluate::Metrics)> =
                            curves.iter().filter(|r| !r.values[i].is_nan()).filter_map(|r| r.result.as_ref().ok().map(|m| (*r, &m.0))).collect();
                        let pts = ok.iter().map(|(r, m)| (unit(f, r.values[i]), value(m, &d.metric).0)).collect();
                        let line = Series::line(&f.name, pts, COLORS[0]).styled(crate::stage_figures::styles::nth(c));
                        let ci: Vec<(f64, f64)> = ok.iter().map(|(_, m)| interval(m, &d.metric)).collect();
                        if ci.iter().all(|c| c.0.is_finite()) && !ci.is_empty() {
                            line.with_band(ci)
                        } else {
                            line
                        }
                    })
                    .collect();
                // The paper's side: where the distance is zero, on a grid over the values drawn.
                let ys: Vec<f64> = series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1).chain(s.band.iter().flat_map(|b| [b.0, b.1])))
                    .filter(|y| y.is_finite())
                    .collect();
                let of = curves.iter().find_map(|r| r.result.as_ref().ok().map(|m| value(&m.0, &d.metric).1)).unwrap_or(f64::NAN);
                if let (Some(lo), Some(hi)) = (ys.iter().copied().reduce(f64::min), ys.iter().copied().reduce(f64::max)) {
                    let pad = 0.25 * (hi - lo).max(0.1 * hi.abs()).max(1e-3);
                    let (a, b) = (lo - pad, hi + pad);
                    let grid: Vec<f64> = (0..=400).map(|k| a + (b - a) * k as f64 / 400.0).collect();
                    let inside: Vec<f64> = grid.iter().copied().filter(|&y| (d.distance)(if d.count { y.round() } else { y }, of) == 0.0).collect();
                    if let (Some(&p0), Some(&p1)) = (inside.first(), inside.last()) {
                        // A count's side is one value: a line; otherwise the band, its line on
                        // the edge that faces the data (the middle when both are inside).
                        let at = if d.count && p1 - p0 < 1.0 {
                            (0.5 * (p0 + p1)).round()
                        } else if p0 <= a {
                            p1
                        } else if p1 >= b {
                            p0
                        } else {
                            0.5 * (p0 + p1)
                        };
                        let side = Series::line("the paper's side", vec![(0.0, at), (1.0, at)], COLORS[7]).dashed();
                        series.push(if d.count && p1 - p0 < 1.0 { side } else { side.with_band(vec![(p0, p1), (p0, p1)]) });
                    }
                }
                let y_label = super::super::sweep::axis_of(&d.metric).0;
                Chart {
                    title: d.what.clone(),
                    x_label: "position on the factor's range (0 to 1)".into(),
                    y_label,
                    series,
                    x_range: Some((0.0, 1.0)),
                    ..Default::default()
                }
            })
            .collect();
        keyed(&mut charts);
        charts
    }
}

/// An interval per row of a dot plot: a line from lo to hi at height y, unlabelled.
fn intervals(rows: impl Iterator<Item = (f64, (f64, f64))>, color: crate::plot::RGBColor) -> Vec<Series> {
    rows.filter(|(_, (lo, hi))| lo.is_finite() && hi.is_finite()).map(|(y, (lo, hi))| Series::line("", vec![(lo, y), (hi, y)], color)).collect()
}

/// One key for a figure's panels: the labelled series of its panels, once each, in a key panel
/// of their own; the panels keep no labels (panel labels (a), (b), ... on every panel).
fn keyed(charts: &mut Vec<Chart>) {
    let mut rows: Vec<Series> = Vec::new();
    for s in charts.iter().flat_map(|c| c.series.iter()).filter(|s| !s.label.is_empty()) {
        if !rows.iter().any(|r| r.label == s.label) {
            let mut r = s.clone();
            r.band.clear();
            rows.push(r);
        }
    }
    for c in charts.iter_mut() {
        c.series.iter_mut().for_each(|s| s.label.clear());
    }
    if !rows.is_empty() {
        charts.push(Chart { title: "key".into(), series: rows, legend_only: true, ..Default::default() });
    }
    crate::stage_figures::names::label_panels(charts);
}
