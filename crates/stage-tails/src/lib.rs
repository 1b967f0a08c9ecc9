//! Stage `tails`: what makes the tails of the impact factors (the non-positive IMs and the
//! crossings far above their case's mean). On demand: `repro run all` leaves it out, `repro
//! tails` (or `repro run tails`) runs it.
//!
//! Every crossing of the main bridges is run again with its whole history, exactly as the
//! coupled stage ran it (the same modes, the same profile stream; its IM must equal
//! `impact_factors`' to 1e-9, or the stage fails). Its IM is then split into the truck's part
//! and the bridge's ([`split`]), and lift-off comes from the crossing's row of `coupled`.

pub mod split;

use std::collections::BTreeMap;

use rayon::prelude::*;
use serde::Serialize;

use config::{Cell, RoadPlan};
use coupled::ModalBridge;
use engine::{Column, Ctx, Handle, Output, Stage, StageError, Table};
use road::RoadClass;
use study::columns::{BRIDGE, GIRDER, LOAD_CASE, REPLICATE, ROAD_CLASS, SPEED_KMH};
use study::Settings;
use vehicle::TruckSpec;

pub use split::{contacts, split, static_under, Split};

pub const ID: &str = "tails";

/// One row a main-bridge crossing: its IM and its split.
pub const TAILS: Handle = Handle::new(ID, "tails");

/// What tails reads of the impact and coupled stages (not linked: their tables, not their code).
pub const IMPACT_FACTORS: Handle = Handle::new("impact", "impact_factors");
pub const COUPLED: Handle = Handle::new("coupled", "coupled");

/// The columns of `tails` beyond the crossings' key columns.
pub mod columns {
    pub const IM: &str = "im";
    pub const CASE_MEAN_IM: &str = "case_mean_im";
    pub const TRUCK_PART: &str = "truck_part";
    pub const BRIDGE_PART: &str = "bridge_part";
    pub const ENTRY_LOAD_RATIO: &str = "entry_load_ratio";
    pub const ENTRY_LOAD_RATE_PER_S: &str = "entry_load_rate_per_s";
    pub const X_PEAK_M: &str = "x_peak_m";
    pub const LOAD_RATIO_AT_PEAK: &str = "load_ratio_at_peak";
    pub const LIFTOFF: &str = "liftoff";
    /// The split's own IM, R_d / R_s - 1 (within 1e-9 of `im`, Eq. 8's as the impact stage
    /// computes it); not published.
    pub const SPLIT_IM: &str = "split_im";
}
use columns::*;

pub struct Tails;

/// What tails reads: the crossings' settings, truck, road and seed, and the main bridges.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub settings: Settings,
    pub truck: TruckSpec,
    pub road: RoadPlan,
    pub seed: u64,
    pub main_bridges: Vec<u32>,
    pub load_cases: Vec<u8>,
}

/// One crossing, split.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    pub cell: Cell,
    /// The governing girder, from 1.
    pub girder: usize,
    /// Its IM in `impact_factors`.
    pub pipeline_im: f64,
    pub case_mean: f64,
    pub liftoff: bool,
    pub split: Split,
}

/// The bridges as the coupled stage builds them, per (bridge, load case).
pub fn bridges(p: &Params, ctx: &Ctx) -> Result<BTreeMap<(u32, u8), ModalBridge>, StageError> {
    let truck = p.truck.model();
    let mut out = BTreeMap::new();
    for &b in &p.main_bridges {
        let data = study::read_bridge_of(ctx, b)?;
        for &lc in &p.load_cases {
            let mb = study::modal_bridge(&p.settings, &data, &truck, &p.settings.lanes(lc)).map_err(StageError::failed)?;
            out.insert((b, lc), mb);
        }
    }
    Ok(out)
}

impl Stage for Tails {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["modes", "coupled", "impact"];
    const READS: &'static [Handle] = &[study::MODES_DECK, study::MODES_GIRDERS, study::MODES_SPECTRUM, COUPLED, IMPACT_FACTORS];
    const WRITES: &'static [Handle] = &[TAILS];
    const ON_DEMAND: bool = true;

    fn run(&self, p: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let ims = ctx.read(IMPACT_FACTORS)?;
        let coupled = ctx.read(COUPLED)?;
        let truck = p.truck.model();
        let bridges = bridges(p, ctx)?;
        // Lift-off per crossing (any girder's row carries it).
        let (cb, cl, cs, cc, cr, lift) = (
            coupled.i64s(BRIDGE)?,
            coupled.i64s(LOAD_CASE)?,
            coupled.f64s(SPEED_KMH)?,
            coupled.strs(ROAD_CLASS)?,
            coupled.i64s(REPLICATE)?,
            coupled.bools(LIFTOFF)?,
        );
        let mut lifted = BTreeMap::new();
        for i in 0..coupled.height() {
            lifted.insert((cb[i], cl[i], cs[i].to_bits(), cc[i].clone(), cr[i]), lift[i]);
        }
        let (b, l, s, c, r, g, im) = (
            ims.i64s(BRIDGE)?,
            ims.i64s(LOAD_CASE)?,
            ims.f64s(SPEED_KMH)?,
            ims.strs(ROAD_CLASS)?,
            ims.i64s(REPLICATE)?,
            ims.i64s(GIRDER)?,
            ims.f64s(IM)?,
        );
        let mut sums: BTreeMap<(i64, i64, u64, String), (f64, usize)> = BTreeMap::new();
        let rows: Vec<usize> = (0..ims.height()).filter(|&i| p.main_bridges.contains(&(b[i] as u32))).collect();
        for &i in &rows {
            let e = sums.entry((b[i], l[i], s[i].to_bits(), c[i].clone())).or_insert((0.0, 0));
            e.0 += im[i];
            e.1 += 1;
        }
        let out: Vec<Result<Row, StageError>> = rows
            .par_iter()
            .map(|&i| {
                let class = RoadClass::from_name(&c[i]).ok_or_else(|| StageError::failed(format!("road class {:?}", c[i])))?;
                let cell = Cell { bridge: b[i] as u32, load_case: l[i] as u8, speed_kmh: s[i], class, replicate: r[i] as u32 };
                let bridge = &bridges[&(cell.bridge, cell.load_case)];
                let centres = p.settings.lanes(cell.load_case);
                let spec = study::spec_of(&p.road, &cell, bridge.span_m, p.seed);
                let profile = study::profile_of(&spec, p.seed, &cell.id());
                let res =
                    study::crossing::run(&p.settings, bridge, &truck, &centres, &profile, cell.speed_kmh / 3.6, true).map_err(StageError::failed)?;
                let gi = g[i] as usize - 1;
                let h = res.history.as_ref().ok_or_else(|| StageError::failed(format!("crossing {}: no history", cell.id())))?;
                let split = split(bridge, &truck, &centres, h, gi, res.rd_m[gi], res.rs_m[gi])
                    .map_err(|e| StageError::failed(format!("crossing {}: {e}", cell.id())))?;
                // A NaN on either side fails too.
                if !((split.im - im[i]).abs() <= 1e-9) {
                    return Err(StageError::failed(format!(
                        "crossing {}: rerun IM {} differs from impact_factors.parquet's {}: the cache and this code disagree",
                        cell.id(),
                        split.im,
                        im[i]
                    )));
                }
                let (sum, n) = sums[&(b[i], l[i], s[i].to_bits(), c[i].clone())];
                Ok(Row {
                    girder: gi + 1,
                    pipeline_im: im[i],
                    case_mean: sum / n as f64,
                    liftoff: lifted.get(&(b[i], l[i], s[i].to_bits(), c[i].clone(), r[i])).copied().unwrap_or(false),
                    cell,
                    split,
                })
            })
            .collect();
        let rows: Vec<Row> = out.into_iter().collect::<Result<_, _>>()?;
        ctx.count("crossings", rows.len() as u64);
        Ok(vec![Output::of(TAILS, &table(&rows), None)?])
    }
}

/// The rows as the `tails` table.
pub fn table(rows: &[Row]) -> Table {
    let f = |v: fn(&Row) -> f64| Column::F64(rows.iter().map(v).collect());
    let cells: Vec<Cell> = rows.iter().map(|r| r.cell).collect();
    let key = study::columns::per_girder(&cells, &vec![1; rows.len()]).without(GIRDER);
    key.with(GIRDER, Column::I64(rows.iter().map(|r| r.girder as i64).collect()))
        .with(IM, f(|r| r.pipeline_im))
        .with(CASE_MEAN_IM, f(|r| r.case_mean))
        .with(TRUCK_PART, f(|r| r.split.truck_part))
        .with(BRIDGE_PART, f(|r| r.split.bridge_part))
        .with(ENTRY_LOAD_RATIO, f(|r| r.split.entry_load))
        .with(ENTRY_LOAD_RATE_PER_S, f(|r| r.split.entry_rate_per_s))
        .with(X_PEAK_M, f(|r| r.split.x_peak_m))
        .with(LOAD_RATIO_AT_PEAK, f(|r| r.split.load_at_peak))
        .with(LIFTOFF, Column::Bool(rows.iter().map(|r| r.liftoff).collect()))
        .with(SPLIT_IM, f(|r| r.split.im))
}

/// The rows of a `tails` table.
pub fn rows(t: &Table) -> Result<Vec<Row>, StageError> {
    let (b, l, s, c, r, g) = (t.i64s(BRIDGE)?, t.i64s(LOAD_CASE)?, t.f64s(SPEED_KMH)?, t.strs(ROAD_CLASS)?, t.i64s(REPLICATE)?, t.i64s(GIRDER)?);
    let f = |n: &str| t.f64s(n);
    let (im, mean, tp, bp, el, er, xp, lp, si) = (
        f(IM)?,
        f(CASE_MEAN_IM)?,
        f(TRUCK_PART)?,
        f(BRIDGE_PART)?,
        f(ENTRY_LOAD_RATIO)?,
        f(ENTRY_LOAD_RATE_PER_S)?,
        f(X_PEAK_M)?,
        f(LOAD_RATIO_AT_PEAK)?,
        f(SPLIT_IM)?,
    );
    let lift = t.bools(LIFTOFF)?;
    (0..t.height())
        .map(|i| {
            let class = RoadClass::from_name(&c[i]).ok_or_else(|| StageError::failed(format!("road class {:?}", c[i])))?;
            Ok(Row {
                cell: Cell { bridge: b[i] as u32, load_case: l[i] as u8, speed_kmh: s[i], class, replicate: r[i] as u32 },
                girder: g[i] as usize,
                pipeline_im: im[i],
                case_mean: mean[i],
                liftoff: lift[i],
                split: Split {
                    im: si[i],
                    truck_part: tp[i],
                    bridge_part: bp[i],
                    entry_load: el[i],
                    entry_rate_per_s: er[i],
                    x_peak_m: xp[i],
                    load_at_peak: lp[i],
                },
            })
        })
        .collect()
}
