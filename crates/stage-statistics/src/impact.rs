//! Stage `impact`: impact factors (Eq. 8) at the governing girder, their means per case, and
//! the static deflections of every girder (Figs. 6 and 9).
//!
//! The governing girder of a bridge and load case is the one with the largest static mid-span
//! deflection in the model's own results (paper §5: "the girder carrying the largest amount of
//! load"); `static.parquet` says which it is and which the paper found.

use std::collections::BTreeMap;

use ::engine::{Artifact, Column, Ctx, Handle, Output, Stage, StageError, Table};
use serde::Serialize;

use columns::*;

use ::plan::{Plan, ResponseKind};

pub const ID: &str = "impact";

/// The static mid-span deflection of every girder (Figs. 6 and 9).
pub const STATIC: Handle = Handle::new(ID, "static");
/// One impact factor a crossing, at the governing girder.
pub const IMPACT_FACTORS: Handle = Handle::new(ID, "impact_factors");
/// The mean impact factor of every case.
pub const IM_MEANS: Handle = Handle::new(ID, "im_means");

/// What impact reads: the crossings' table of the paper's response (stage `coupled`) or of
/// another (stage `response`). Their producers are not linked (an edit of the crossings that
/// leaves their tables alone reruns no statistics); the pipeline checks that each is among its
/// producer's outputs (`Pipeline::new`).
pub const COUPLED: Handle = Handle::new("coupled", "coupled");
pub const RESPONSE: Handle = Handle::new("response", "response");

/// The column names of impact's tables (and of the crossings' key columns it reads).
pub mod columns {
    pub use ::study::columns::{BRIDGE, GIRDER, LOAD_CASE, REPLICATE, ROAD_CLASS, SPEED_KMH};
    pub const RD_M: &str = "rd_m";
    pub const RS_M: &str = "rs_m";
    pub const IM: &str = "im";
    pub const GOVERNING: &str = "governing";
    pub const PAPER_GIRDER: &str = "paper_girder";
    pub const MEAN: &str = "mean";
    pub const SD: &str = "sd";
    pub const COUNT: &str = "count";
    pub const COV_OF_MEAN: &str = "cov_of_mean";
    /// The `response` stage's dynamic and static response (another unit than metres).
    pub const RD: &str = "rd";
    pub const RS: &str = "rs";
}

pub struct Impact;

/// The paper's governing girders (Section 5.1-5.2), from data/paper.toml.
pub fn paper_girder(bridge: u32, load_case: u8) -> Option<i64> {
    let p = super::paper::published();
    let t = if load_case == 1 { &p.governing_girder.load_case_1 } else { &p.governing_girder.load_case_2 };
    t.get(&bridge.to_string()).copied()
}

/// The slice of the plan this stage reads (its key's `params`): the response the impact factor
/// is taken from, left out of the key when it is the paper's.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    #[serde(skip_serializing_if = "ResponseKind::is_paper")]
    pub response: ResponseKind,
}

pub fn params(plan: &Plan) -> Params {
    Params { response: plan.response.kind }
}

impl Stage for Impact {
    /// The response only: the crossings' tables say everything else (the paper's girders come
    /// from data/paper.toml, which the code fingerprint covers).
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["coupled", "response"];
    const READS: &'static [Handle] = &[COUPLED, RESPONSE];
    const WRITES: &'static [Handle] = &[STATIC, IMPACT_FACTORS, IM_MEANS];

    fn run(&self, p: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        // The paper's response is the coupled stage's; another comes from the response stage,
        // with the same rows (its `rd`, `rs` stand in `rd_m`, `rs_m`: m, or strain).
        let (t, rd_col, rs_col) = match p.response {
            ResponseKind::MidspanDeflection => (ctx.read(COUPLED)?, RD_M, RS_M),
            ResponseKind::PeakDeflection | ResponseKind::BottomStrain => (ctx.read(RESPONSE)?, RD, RS),
        };
        let (bridge, lc, speed, class, rep, girder) =
            (t.i64s(BRIDGE)?, t.i64s(LOAD_CASE)?, t.f64s(SPEED_KMH)?, t.strs(ROAD_CLASS)?, t.i64s(REPLICATE)?, t.i64s(GIRDER)?);
        let (rd, rs) = (t.f64s(rd_col)?, t.f64s(rs_col)?);
        // Static deflection per (bridge, load case, girder): the same in every case.
        let mut stat: BTreeMap<(i64, i64, i64), f64> = BTreeMap::new();
        for i in 0..t.height() {
            stat.entry((bridge[i], lc[i], girder[i])).or_insert(rs[i]);
        }
        let mut governing: BTreeMap<(i64, i64), (i64, f64)> = BTreeMap::new();
        for (&(b, l, g), &v) in &stat {
            let e = governing.entry((b, l)).or_insert((g, v));
            if v > e.1 {
                *e = (g, v);
            }
        }
        let static_t = Table::new()
            .with(BRIDGE, Column::I64(stat.keys().map(|k| k.0).collect()))
            .with(LOAD_CASE, Column::I64(stat.keys().map(|k| k.1).collect()))
            .with(GIRDER, Column::I64(stat.keys().map(|k| k.2).collect()))
            .with(RS_M, Column::F64(stat.values().copied().collect()))
            .with(GOVERNING, Column::Bool(stat.keys().map(|k| governing[&(k.0, k.1)].0 == k.2).collect()))
            .with(PAPER_GIRDER, Column::I64(stat.keys().map(|k| paper_girder(k.0 as u32, k.1 as u8).unwrap_or(0)).collect()));
        // Impact factors at the governing girder, Eq. (8): IM = (R_d - R_s) / R_s.
        let rows: Vec<usize> = (0..t.height()).filter(|&i| governing[&(bridge[i], lc[i])].0 == girder[i]).collect();
        let im: Vec<f64> = rows.iter().map(|&i| (rd[i] - rs[i]) / rs[i]).collect();
        ctx.count("impact factors", im.len() as u64);
        let pick_i = |v: &[i64]| Column::I64(rows.iter().map(|&i| v[i]).collect());
        let pick_f = |v: &[f64]| Column::F64(rows.iter().map(|&i| v[i]).collect());
        let im_t = Table::new()
            .with(BRIDGE, pick_i(bridge))
            .with(LOAD_CASE, pick_i(lc))
            .with(SPEED_KMH, pick_f(speed))
            .with(ROAD_CLASS, Column::Str(rows.iter().map(|&i| class[i].clone()).collect()))
            .with(REPLICATE, pick_i(rep))
            .with(GIRDER, pick_i(girder))
            .with(RD_M, pick_f(rd))
            .with(RS_M, pick_f(rs))
            .with(IM, Column::F64(im.clone()));
        Ok(vec![
            Output::of(STATIC, &static_t, Some("static.parquet"))?,
            Output::of(IMPACT_FACTORS, &im_t, Some("impact_factors.parquet"))?,
            Output::of(IM_MEANS, &means(&im_t)?, Some("im_means.parquet"))?,
        ])
    }

    fn summary(&self, outputs: &[Artifact]) -> Vec<String> {
        let Some(a) = outputs.iter().find(|a| a.record.name == STATIC.name) else { return Vec::new() };
        let Ok(t) = Table::from_parquet(&a.bytes) else { return Vec::new() };
        let (Ok(b), Ok(l), Ok(g), Ok(gov), Ok(p)) = (t.i64s(BRIDGE), t.i64s(LOAD_CASE), t.i64s(GIRDER), t.bools(GOVERNING), t.i64s(PAPER_GIRDER))
        else {
            return Vec::new();
        };
        (0..t.height())
            .filter(|&i| gov[i])
            .map(|i| {
                let paper = if p[i] == 0 {
                    "the paper does not say".to_string()
                } else if p[i] == g[i] {
                    format!("paper: {} (agrees)", p[i])
                } else {
                    format!("paper: {} (DIFFERS)", p[i])
                };
                format!("bridge {}, load case {}: governing girder {} ({paper})", b[i], l[i], g[i])
            })
            .collect()
    }
}

/// Mean, standard deviation (n - 1), count and coefficient of variation of the mean per
/// (bridge, load case, speed, class): the paper's check that 20 runs suffice (COV < 10 %).
fn means(t: &Table) -> Result<Table, StageError> {
    let (b, l, s, c, im) = (t.i64s(BRIDGE)?, t.i64s(LOAD_CASE)?, t.f64s(SPEED_KMH)?, t.strs(ROAD_CLASS)?, t.f64s(IM)?);
    let mut groups: Vec<((i64, i64, f64, String), Vec<f64>)> = Vec::new();
    for i in 0..t.height() {
        let k = (b[i], l[i], s[i], c[i].clone());
        match groups.last_mut() {
            Some((gk, v)) if *gk == k => v.push(im[i]),
            _ => groups.push((k, vec![im[i]])),
        }
    }
    let stat = |v: &[f64]| ::stats::dist::moments(v);
    Ok(Table::new()
        .with(BRIDGE, Column::I64(groups.iter().map(|g| g.0 .0).collect()))
        .with(LOAD_CASE, Column::I64(groups.iter().map(|g| g.0 .1).collect()))
        .with(SPEED_KMH, Column::F64(groups.iter().map(|g| g.0 .2).collect()))
        .with(ROAD_CLASS, Column::Str(groups.iter().map(|g| g.0 .3.clone()).collect()))
        .with(MEAN, Column::F64(groups.iter().map(|g| stat(&g.1).0).collect()))
        .with(SD, Column::F64(groups.iter().map(|g| stat(&g.1).1).collect()))
        .with(COUNT, Column::I64(groups.iter().map(|g| g.1.len() as i64).collect()))
        .with(
            COV_OF_MEAN,
            Column::F64(
                groups
                    .iter()
                    .map(|g| {
                        let (m, sd) = stat(&g.1);
                        sd / (g.1.len() as f64).sqrt() / m
                    })
                    .collect(),
            ),
        ))
}
