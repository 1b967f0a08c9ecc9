//! Stage `reliability`: the paper's future work, the reliability index of a girder designed
//! with each impact factor, and the load rating of the bridges (README "Reliability and load
//! rating").
//!
//! For each main bridge, load case, rough road class, design IM (AASHTO LRFD's 0.33, Eq. (10)
//! with its 0.30 cap, Eq. (11) for the class) and share of the live load (finite element,
//! AASHTO): the governing girder's flexure at mid-span ([`rating::girder`]), designed to exactly
//! meet phi Rn = 1.25 DC + 1.50 DW + 1.75 (LL + IM_design), and the limit state
//!
//!   g = R - DC1 - DC2 - DW - LL (1 + IM),
//!
//! with R, DC1, DC2, DW and LL of the LRFD calibration's statistics (`[reliability]`) and IM
//! this study's own Extreme-I fit of the load case and class (the distribution stage's, Table
//! 5's grouping). FORM gives beta, the design point and the importance factors; importance
//! sampling around the design point checks it, with its interval. A FORM that does not
//! converge is a row without a FORM beta, its error said.
//!
//! The rating (`rating.parquet`): the same girder rated by LRFR with the three IMs, its
//! capacity from `designed_with` or from the bridge's `moment_capacity_knm`.

use rayon::prelude::*;
use serde::Serialize;

use ::codes::{aashto_standard_capped, proposed, AASHTO_LRFD};
use ::engine::{Column, Ctx, Handle, Output, Stage, StageError, Table};
use ::rating::girder::{governing, GirderLoads, Share};

use crate::distribution::{columns as fit_columns, GUMBEL_FITS};
use ::plan::reliability::RawVariable;
use ::plan::{Bridge, DesignIm, Plan, RatingPlan, ReliabilityPlan};
use ::rating::lrfr::{designed_resistance, rate};
use ::reliability::{form, monte_carlo, phi, sorm, Form, LimitState, Marginal, Sorm};
use ::road::RoadClass;
use ::vehicle::TruckSpec;

pub const ID: &str = "reliability";

/// beta of every (bridge, load case, class, design IM, share).
pub const RELIABILITY: Handle = Handle::new(ID, "reliability");
/// The random variables of every row of `reliability`.
pub const RELIABILITY_INPUTS: Handle = Handle::new(ID, "reliability_inputs");
/// The LRFR rating factors.
pub const RATING: Handle = Handle::new(ID, "rating");

/// The column names of the reliability stage's tables (`reliability`, `reliability_inputs`,
/// `rating`); `alpha_<variable>` and `design_point_<variable>` are one a variable.
pub mod columns {
    pub use crate::distribution::columns::{DISTRIBUTION, PARAM1, PARAM1_NAME, PARAM2, PARAM2_NAME};
    pub use crate::impact::columns::{BRIDGE, GIRDER, LOAD_CASE, MEAN, ROAD_CLASS, SD};
    pub const BETA_FORM: &str = "beta_form";
    pub const BETA_MC: &str = "beta_mc";
    pub const BETA_MC_HI: &str = "beta_mc_hi";
    pub const BETA_MC_LO: &str = "beta_mc_lo";
    pub const BETA_SORM: &str = "beta_sorm";
    pub const BIAS: &str = "bias";
    pub const CAPACITY_FROM: &str = "capacity_from";
    pub const CAPACITY_KNM: &str = "capacity_knm";
    pub const COV: &str = "cov";
    pub const CURVATURE_MAX: &str = "curvature_max";
    pub const CURVATURE_MIN: &str = "curvature_min";
    pub const DC_KNM: &str = "dc_knm";
    pub const DESIGN_IM: &str = "design_im";
    pub const DISTRIBUTION_FACTOR: &str = "distribution_factor";
    pub const DW_KNM: &str = "dw_knm";
    pub const FORM_ERROR: &str = "form_error";
    pub const FORM_WITHIN_MC: &str = "form_within_mc";
    pub const SORM_WITHIN_MC: &str = "sorm_within_mc";
    pub const FORM_ITERATIONS: &str = "form_iterations";
    pub const IM: &str = "im";
    pub const IM_DESIGN: &str = "im_design";
    pub const LIMIT_STATE: &str = "limit_state";
    pub const LL_IM_KNM: &str = "ll_im_knm";
    pub const MC_LEVEL: &str = "mc_level";
    pub const MC_SAMPLES: &str = "mc_samples";
    pub const NOMINAL_KNM: &str = "nominal_knm";
    pub const PF_FORM: &str = "pf_form";
    pub const PF_MC: &str = "pf_mc";
    pub const PF_MC_SE: &str = "pf_mc_se";
    pub const RATING_IM: &str = "rating_im";
    pub const RF_INVENTORY: &str = "rf_inventory";
    pub const RF_OPERATING: &str = "rf_operating";
    pub const RN_KNM: &str = "rn_knm";
    pub const SHARE: &str = "share";
    pub const TARGET_BETA: &str = "target_beta";
    pub const VARIABLE: &str = "variable";
}

pub struct Reliability;

/// What the reliability stage reads.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub seed: u64,
    pub reliability: ReliabilityPlan,
    pub rating: RatingPlan,
    pub bridges: Vec<Bridge>,
    pub load_cases: Vec<u8>,
    pub classes: Vec<RoadClass>,
    pub groups: Vec<(String, Vec<u32>)>,
    pub rsi: std::collections::BTreeMap<RoadClass, f64>,
    pub truck: TruckSpec,
    pub lane_centres_m: Vec<f64>,
}

pub fn params(plan: &Plan) -> Params {
    let spans = crate::sample::spans(plan);
    Params {
        seed: plan.seed,
        reliability: plan.reliability.clone(),
        rating: plan.rating.clone(),
        bridges: plan.design.main_bridges.iter().filter_map(|b| plan.bridge(*b)).cloned().collect(),
        load_cases: plan.design.load_cases.clone(),
        classes: plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect(),
        groups: super::distribution::groups(&plan.design, &spans),
        rsi: plan.confidence.rsi.clone(),
        truck: plan.vehicle.truck.clone(),
        lane_centres_m: plan.coupled.lane_centres_m.clone(),
    }
}

/// The variables' names, in the limit state's order.
pub const VARIABLES: [&str; 6] = ["R", "DC1", "DC2", "DW", "LL", "IM"];

/// g = R - DC1 - DC2 - DW - LL (1 + IM).
pub struct Flexure;

impl LimitState for Flexure {
    fn g(&self, x: &[f64]) -> f64 {
        x[0] - x[1] - x[2] - x[3] - x[4] * (1.0 + x[5])
    }
    fn gradient(&self, x: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&[1.0, -1.0, -1.0, -1.0, -(1.0 + x[5]), -x[4]]);
    }
    /// g falls with IM (for LL > 0) and rises with R.
    fn exact_variables(&self) -> &[usize] {
        &[0, 5]
    }
    /// Given the others: R fails below the load effect S; IM fails above (R - DC - DW) / LL - 1.
    fn conditional_pf(&self, k: usize, x: &[f64], m: &Marginal) -> f64 {
        let dead = x[1] + x[2] + x[3];
        match k {
            0 => m.cdf(dead + x[4] * (1.0 + x[5])),
            _ if x[4] > 0.0 => m.sf((x[0] - dead) / x[4] - 1.0),
            _ if x[4] < 0.0 => m.cdf((x[0] - dead) / x[4] - 1.0),
            _ => f64::from(u8::from(x[0] - dead <= 0.0)),
        }
    }
}

/// The design IM of a bridge of span `span_m` on class `class`.
pub fn design_im(kind: DesignIm, span_m: f64, rsi: f64) -> f64 {
    match kind {
        DesignIm::AashtoLrfd => AASHTO_LRFD,
        DesignIm::AashtoStandard => aashto_standard_capped(span_m),
        DesignIm::Proposed => proposed(span_m, rsi),
    }
}

/// One row's random variables: (nominal, bias, cov, marginal) of R, DC1, DC2, DW, LL, and IM's
/// fit (nominal NaN).
pub fn variables(r: &ReliabilityPlan, loads: &GirderLoads, rn: f64, im: Marginal) -> Result<Vec<(f64, f64, f64, Marginal)>, String> {
    let v = |nominal: f64, s: &RawVariable, what: &str| {
        Marginal::of_mean_cov(s.distribution, s.bias * nominal, s.cov).map(|m| (nominal, s.bias, s.cov, m)).map_err(|e| format!("{what}: {e}"))
    };
    let d = &loads.dead;
    let mut out = vec![
        v(rn, &r.resistance, "R")?,
        v(d.dc1, &r.girder_weight, "DC1")?,
        v(d.dc2, &r.deck_weight, "DC2")?,
        v(d.dw, &r.wearing_surface, "DW")?,
        v(loads.ll_static(), &r.live_load, "LL")?,
    ];
    out.push((f64::NAN, f64::NAN, im.sd() / im.mean(), im.checked().map_err(|e| format!("IM: {e}"))?));
    Ok(out)
}

/// One row's result.
struct Row {
    bridge: u32,
    load_case: u8,
    class: RoadClass,
    kind: DesignIm,
    share: Share,
    loads: GirderLoads,
    im_design: f64,
    rn: f64,
    vars: Vec<(f64, f64, f64, Marginal)>,
    form: Result<Form, String>,
    sorm: Option<Sorm>,
    mc: ::reliability::MonteCarlo,
}

impl Stage for Reliability {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["modes", "distribution"];
    const READS: &'static [Handle] = &[::study::MODES_DECK, ::study::MODES_GIRDERS, ::study::MODES_SPECTRUM, GUMBEL_FITS];
    const WRITES: &'static [Handle] = &[RELIABILITY, RELIABILITY_INPUTS, RATING];

    fn run(&self, p: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let fits = ctx.read(GUMBEL_FITS)?;
        let (fb, fl, fc, fu, fbeta) = (
            fits.strs(fit_columns::BRIDGES)?,
            fits.i64s(fit_columns::LOAD_CASE)?,
            fits.strs(fit_columns::ROAD_CLASS)?,
            fits.f64s(fit_columns::U)?,
            fits.f64s(fit_columns::BETA)?,
        );
        let truck = p.truck.model();
        let gravity = p.truck.gravity_m_s2;
        let r = &p.reliability;
        // Every row's inputs, in a fixed order.
        let mut jobs = Vec::new();
        for b in &p.bridges {
            let data = ::study::read_bridge_of(ctx, b.id)?;
            let group = p
                .groups
                .iter()
                .find(|g| g.1.contains(&b.id))
                .map(|g| g.0.clone())
                .ok_or_else(|| StageError::failed(format!("bridge {} is in no group", b.id)))?;
            for &lc in &p.load_cases {
                let centres: Vec<f64> = p.lane_centres_m.iter().take(lc as usize).copied().collect();
                for share in Share::ALL {
                    let loads = governing(b, share, Some((&data.mesh, &data.influence[..])), &truck, &centres, &r.wearing, gravity)
                        .map_err(StageError::failed)?;
                    for &class in &p.classes {
                        let i = (0..fits.height())
                            .find(|&i| fb[i] == group && fl[i] == lc as i64 && fc[i] == class.name())
                            .ok_or_else(|| StageError::failed(format!("no Extreme-I fit of bridges {group}, load case {lc}, {}", class.name())))?;
                        let im = Marginal::ExtremeI { u: fu[i], beta: fbeta[i] };
                        for kind in DesignIm::ALL {
                            jobs.push((b.id, b.span_m, lc, class, kind, share, loads.clone(), im));
                        }
                    }
                }
            }
        }
        let rows: Vec<Result<Row, String>> = jobs
            .into_par_iter()
            .map(|(bridge, span, load_case, class, kind, share, loads, im)| {
                let im_design = design_im(kind, span, p.rsi[&class]);
                let rn = designed_resistance(loads.dead.dc(), loads.dead.dw, loads.ll_im(im_design), r.resistance_factor);
                let vars = variables(r, &loads, rn, im)?;
                let marginals: Vec<Marginal> = vars.iter().map(|v| v.3).collect();
                let form = form(&marginals, &Flexure).map_err(|e| e.to_string());
                let sorm = form.as_ref().ok().and_then(|f| sorm(&marginals, &Flexure, f));
                let centre = form.as_ref().map_or(vec![0.0; marginals.len()], |f| f.u_star.clone());
                let id = format!("b{bridge}-lc{load_case}-{}-{}-{}", class.name(), kind.name(), share.name());
                let mut rng = ::rng::stream(p.seed, ID, &id);
                let mc = monte_carlo(&marginals, &Flexure, &centre, r.monte_carlo_samples, r.monte_carlo_level, &mut rng);
                Ok(Row { bridge, load_case, class, kind, share, loads, im_design, rn, vars, form, sorm, mc })
            })
            .collect();
        let rows: Vec<Row> = rows.into_iter().collect::<Result<_, _>>().map_err(StageError::failed)?;
        ctx.count("rows", rows.len() as u64);
        ctx.count("draws", rows.iter().map(|r| r.mc.samples as u64).sum());
        Ok(vec![
            Output::of(RELIABILITY, &results(&rows, r.target_beta), Some("reliability.parquet"))?,
            Output::of(RELIABILITY_INPUTS, &inputs(&rows), Some("reliability_inputs.parquet"))?,
            Output::of(RATING, &ratings(p, &rows), Some("rating.parquet"))?,
        ])
    }
}

/// The key columns of a row.
fn keys(rows: &[Row], t: Table) -> Table {
    t.with(columns::BRIDGE, Column::I64(rows.iter().map(|r| r.bridge as i64).collect()))
        .with(columns::LOAD_CASE, Column::I64(rows.iter().map(|r| r.load_case as i64).collect()))
        .with(columns::ROAD_CLASS, Column::Str(rows.iter().map(|r| r.class.name().to_string()).collect()))
        .with(columns::DESIGN_IM, Column::Str(rows.iter().map(|r| r.kind.name().to_string()).collect()))
        .with(columns::SHARE, Column::Str(rows.iter().map(|r| r.share.name().to_string()).collect()))
}

fn results(rows: &[Row], target: f64) -> Table {
    let f = |g: &dyn Fn(&Row) -> f64| Column::F64(rows.iter().map(g).collect());
    let form = |g: &dyn Fn(&Form) -> f64| Column::F64(rows.iter().map(|r| r.form.as_ref().map_or(f64::NAN, g)).collect());
    let mut t = keys(rows, Table::new())
        .with(columns::GIRDER, Column::I64(rows.iter().map(|r| r.loads.girder as i64).collect()))
        .with(columns::DISTRIBUTION_FACTOR, f(&|r| r.loads.df))
        .with(columns::IM_DESIGN, f(&|r| r.im_design))
        .with(columns::RN_KNM, f(&|r| r.rn))
        .with(columns::BETA_FORM, form(&|x| x.beta))
        .with(columns::PF_FORM, form(&|x| phi(-x.beta)))
        .with(columns::FORM_ITERATIONS, Column::I64(rows.iter().map(|r| r.form.as_ref().map_or(-1, |x| x.iterations as i64)).collect()))
        .with(columns::FORM_ERROR, Column::Str(rows.iter().map(|r| r.form.as_ref().err().cloned().unwrap_or_default()).collect()))
        .with(columns::BETA_SORM, f(&|r| r.sorm.as_ref().map_or(f64::NAN, |s| s.beta)))
        .with(columns::CURVATURE_MIN, f(&|r| r.sorm.as_ref().map_or(f64::NAN, |s| s.curvatures[0])))
        .with(columns::CURVATURE_MAX, f(&|r| r.sorm.as_ref().map_or(f64::NAN, |s| s.curvatures[s.curvatures.len() - 1])))
        .with(columns::BETA_MC, f(&|r| r.mc.beta))
        .with(columns::BETA_MC_LO, f(&|r| r.mc.beta_lo))
        .with(columns::BETA_MC_HI, f(&|r| r.mc.beta_hi))
        .with(columns::PF_MC, f(&|r| r.mc.pf))
        .with(columns::PF_MC_SE, f(&|r| r.mc.se))
        .with(columns::MC_SAMPLES, Column::I64(rows.iter().map(|r| r.mc.samples as i64).collect()))
        .with(columns::MC_LEVEL, f(&|r| r.mc.level))
        .with(
            columns::FORM_WITHIN_MC,
            Column::Bool(rows.iter().map(|r| r.form.as_ref().is_ok_and(|x| r.mc.beta_lo <= x.beta && x.beta <= r.mc.beta_hi)).collect()),
        )
        .with(
            columns::SORM_WITHIN_MC,
            Column::Bool(rows.iter().map(|r| r.sorm.as_ref().is_some_and(|x| r.mc.beta_lo <= x.beta && x.beta <= r.mc.beta_hi)).collect()),
        )
        .with(columns::TARGET_BETA, f(&|_| target));
    for (i, v) in VARIABLES.iter().enumerate() {
        t = t.with(&format!("alpha_{v}"), form(&|x| x.alpha[i]));
    }
    for (i, v) in VARIABLES.iter().enumerate() {
        t = t.with(&format!("design_point_{v}"), form(&|x| x.x_star[i]));
    }
    t
}

fn inputs(rows: &[Row]) -> Table {
    let n = VARIABLES.len();
    let each = |g: &dyn Fn(&Row, usize) -> f64| Column::F64(rows.iter().flat_map(|r| (0..n).map(move |i| g(r, i))).collect());
    let rep = |g: &dyn Fn(&Row) -> String| Column::Str(rows.iter().flat_map(|r| std::iter::repeat_n(g(r), n)).collect());
    Table::new()
        .with(columns::BRIDGE, Column::I64(rows.iter().flat_map(|r| std::iter::repeat_n(r.bridge as i64, n)).collect()))
        .with(columns::LOAD_CASE, Column::I64(rows.iter().flat_map(|r| std::iter::repeat_n(r.load_case as i64, n)).collect()))
        .with(columns::ROAD_CLASS, rep(&|r| r.class.name().into()))
        .with(columns::DESIGN_IM, rep(&|r| r.kind.name().into()))
        .with(columns::SHARE, rep(&|r| r.share.name().into()))
        .with(columns::LIMIT_STATE, rep(&|_| "g = R - DC1 - DC2 - DW - LL (1 + IM)".into()))
        .with(columns::VARIABLE, Column::Str(rows.iter().flat_map(|_| VARIABLES.iter().map(|v| v.to_string())).collect()))
        .with(columns::DISTRIBUTION, Column::Str(rows.iter().flat_map(|r| r.vars.iter().map(|v| v.3.family().name().to_string())).collect()))
        .with(columns::NOMINAL_KNM, each(&|r, i| r.vars[i].0))
        .with(columns::BIAS, each(&|r, i| r.vars[i].1))
        .with(columns::MEAN, each(&|r, i| r.vars[i].3.mean()))
        .with(columns::SD, each(&|r, i| r.vars[i].3.sd()))
        .with(columns::COV, each(&|r, i| r.vars[i].2))
        .with(columns::PARAM1_NAME, Column::Str(rows.iter().flat_map(|r| r.vars.iter().map(|v| v.3.params()[0].0.to_string())).collect()))
        .with(columns::PARAM1, each(&|r, i| r.vars[i].3.params()[0].1))
        .with(columns::PARAM2_NAME, Column::Str(rows.iter().flat_map(|r| r.vars.iter().map(|v| v.3.params()[1].0.to_string())).collect()))
        .with(columns::PARAM2, each(&|r, i| r.vars[i].3.params()[1].1))
}

/// The LRFR rating of every row's girder with the row's IM as the rating IM; the capacity from
/// the bridge's `moment_capacity_knm`, or designed with `designed_with`.
fn ratings(p: &Params, rows: &[Row]) -> Table {
    let f = &p.rating.factors;
    let rated: Vec<(&Row, f64, &'static str, ::rating::Rating)> = rows
        .iter()
        .map(|r| {
            let b = p.bridges.iter().find(|b| b.id == r.bridge).expect("a row's bridge is in the plan");
            let (rn, source) = match b.moment_capacity_knm {
                Some(c) => (c, "given"),
                None => {
                    let im = design_im(p.rating.designed_with, b.span_m, p.rsi[&r.class]);
                    (
                        designed_resistance(r.loads.dead.dc(), r.loads.dead.dw, r.loads.ll_im(im), p.reliability.resistance_factor),
                        p.rating.designed_with.name(),
                    )
                }
            };
            let f = ::rating::Factors { phi: p.reliability.resistance_factor, ..*f };
            (r, rn, source, rate(&f, rn, r.loads.dead.dc(), r.loads.dead.dw, r.loads.ll_im(r.im_design)))
        })
        .collect();
    let rows_only: Vec<&Row> = rated.iter().map(|x| x.0).collect();
    let col = |g: &dyn Fn(&(&Row, f64, &'static str, ::rating::Rating)) -> f64| Column::F64(rated.iter().map(g).collect());
    Table::new()
        .with(columns::BRIDGE, Column::I64(rows_only.iter().map(|r| r.bridge as i64).collect()))
        .with(columns::LOAD_CASE, Column::I64(rows_only.iter().map(|r| r.load_case as i64).collect()))
        .with(columns::ROAD_CLASS, Column::Str(rows_only.iter().map(|r| r.class.name().to_string()).collect()))
        .with(columns::RATING_IM, Column::Str(rows_only.iter().map(|r| r.kind.name().to_string()).collect()))
        .with(columns::SHARE, Column::Str(rows_only.iter().map(|r| r.share.name().to_string()).collect()))
        .with(columns::GIRDER, Column::I64(rows_only.iter().map(|r| r.loads.girder as i64).collect()))
        .with(columns::IM, Column::F64(rows_only.iter().map(|r| r.im_design).collect()))
        .with(columns::CAPACITY_FROM, Column::Str(rated.iter().map(|x| x.2.to_string()).collect()))
        .with(columns::RN_KNM, col(&|x| x.1))
        .with(columns::CAPACITY_KNM, col(&|x| x.3.capacity))
        .with(columns::DC_KNM, Column::F64(rows_only.iter().map(|r| r.loads.dead.dc()).collect()))
        .with(columns::DW_KNM, Column::F64(rows_only.iter().map(|r| r.loads.dead.dw).collect()))
        .with(columns::LL_IM_KNM, Column::F64(rows_only.iter().map(|r| r.loads.ll_im(r.im_design)).collect()))
        .with(columns::RF_INVENTORY, col(&|x| x.3.inventory))
        .with(columns::RF_OPERATING, col(&|x| x.3.operating))
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::rating::{hl93_moment, DeadLoads};

    fn plan() -> ReliabilityPlan {
        Plan::parse(include_str!("../../../pipeline.toml"), std::path::Path::new("pipeline.toml")).unwrap().reliability
    }

    #[test]
    fn the_conditional_pf_is_the_share_of_draws_that_fail() {
        // Given the other variables, P[g <= 0] over R (k = 0) or over IM (k = 5), against the
        // share of 200 000 draws of that variable with g <= 0 (within 4 standard errors), with
        // LL above and below zero.
        let r = Marginal::LogNormal { mean: 3000.0, sd: 300.0 };
        let im = Marginal::ExtremeI { u: 0.25, beta: 0.12 };
        let mut rng = ::rng::stream(5, "test", "conditional");
        let n = 200_000;
        for (x, k, m) in [
            ([f64::NAN, 900.0, 300.0, 100.0, 1400.0, 0.3], 0, r),
            ([2900.0, 900.0, 300.0, 100.0, 1300.0, f64::NAN], 5, im),
            ([780.0, 900.0, 300.0, 100.0, -400.0, f64::NAN], 5, im),
        ] {
            let p = Flexure.conditional_pf(k, &x, &m);
            let value = m.value_at();
            let fails = (0..n)
                .filter(|_| {
                    let mut y = x;
                    y[k] = value(::reliability::phi_inv(::rng::uniform(&mut rng).clamp(1e-300, 1.0 - 1e-16)));
                    Flexure.g(&y) <= 0.0
                })
                .count() as f64
                / n as f64;
            let se = (p * (1.0 - p) / n as f64).sqrt().max(1e-6);
            assert!(p > 1e-3 && p < 1.0 - 1e-3, "a case with both outcomes: {p}");
            assert!((fails - p).abs() < 4.0 * se, "k = {k}, LL = {}: {fails} drawn against {p}", x[4]);
        }
    }

    fn loads() -> GirderLoads {
        GirderLoads { girder: 5, dead: DeadLoads { dc1: 300.0, dc2: 340.0, dw: 130.0 }, df: 0.33, hl93: hl93_moment(16.76), outside: Vec::new() }
    }

    #[test]
    fn the_limit_state_gradient_is_its_derivative() {
        let x = [2000.0, 300.0, 340.0, 130.0, 500.0, 0.4];
        let mut g = [0.0; 6];
        Flexure.gradient(&x, &mut g);
        for i in 0..6 {
            let h = 1e-6 * (1.0 + x[i]);
            let (mut up, mut dn) = (x, x);
            up[i] += h;
            dn[i] -= h;
            let fd = (Flexure.g(&up) - Flexure.g(&dn)) / (2.0 * h);
            assert!((fd - g[i]).abs() < 1e-6 * (1.0 + g[i].abs()), "{i}: {fd} {}", g[i]);
        }
    }

    #[test]
    fn beta_grows_with_the_design_im_and_falls_with_the_im_it_meets() {
        let r = plan();
        let l = loads();
        let beta = |im_design: f64, im: Marginal| {
            let rn = designed_resistance(l.dead.dc(), l.dead.dw, l.ll_im(im_design), r.resistance_factor);
            let v: Vec<Marginal> = variables(&r, &l, rn, im).unwrap().iter().map(|v| v.3).collect();
            form(&v, &Flexure).unwrap().beta
        };
        let im = Marginal::ExtremeI { u: 0.2, beta: 0.08 };
        let b: Vec<f64> = [0.2, 0.33, 0.5, 1.0].iter().map(|&d| beta(d, im)).collect();
        assert!(b.windows(2).all(|w| w[1] > w[0]), "{b:?}");
        // A rougher road (a larger IM) lowers beta at the same design.
        assert!(beta(0.33, Marginal::ExtremeI { u: 0.5, beta: 0.2 }) < b[1]);
        // The inputs' means are bias x nominal.
        let v = variables(&r, &l, 1900.0, im).unwrap();
        assert!((v[0].3.mean() - 1.05 * 1900.0).abs() < 1e-9 && (v[4].3.mean() - 1.25 * l.ll_static()).abs() < 1e-9);
    }
}
