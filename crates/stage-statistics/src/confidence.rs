//! Stage `confidence`: the proposed impact factors of Eq. (11) with the code values (Eq. 10,
//! AASHTO LRFD), their confidence levels (Table 5: the fitted Extreme-I CDF at the proposed
//! value, per load case and averaged over them), and the exceedance counts of the check
//! bridges (Table 6).

use serde::Serialize;

use crate::distribution::columns as fit_columns;
use crate::distribution::{groups, sample, GUMBEL_FITS};
use crate::impact::IMPACT_FACTORS;
use crate::sample::rough_classes;
use ::codes::{aashto_standard, aashto_standard_capped, proposed, AASHTO_LRFD};
use ::engine::{Column, Ctx, Handle, Output, Stage, StageError, Table};
use ::plan::{ConfidencePlan, Design, Plan};
use ::road::RoadClass;
use ::stats::{Dist, Family};
use ::study::Spans;
use columns::*;

pub const ID: &str = "confidence";

/// Table 5: the proposed IM of each group and class, and its confidence level.
pub const CONFIDENCE: Handle = Handle::new(ID, "confidence");
/// Table 6: the validation bridges' impact factors above the proposed IM.
pub const EXCEEDANCE: Handle = Handle::new(ID, "exceedance");
/// The code values (AASHTO LRFD, Eq. 10, Eq. 11) of every bridge.
pub const CODES: Handle = Handle::new(ID, "codes");

/// The column names of the confidence stage's tables.
pub mod columns {
    pub use crate::distribution::columns::BRIDGES;
    pub use crate::impact::columns::{BRIDGE, LOAD_CASE, ROAD_CLASS};
    pub const PROPOSED_IM: &str = "proposed_im";
    pub const CONFIDENCE_LC1: &str = "confidence_lc1";
    pub const CONFIDENCE_LC2: &str = "confidence_lc2";
    pub const CONFIDENCE: &str = "confidence";
    pub const EXCEED: &str = "exceed";
    pub const TOTAL: &str = "total";
    pub const SPAN_M: &str = "span_m";
    pub const AASHTO_LRFD: &str = "aashto_lrfd";
    pub const AASHTO_STANDARD: &str = "aashto_standard";
    pub const AASHTO_STANDARD_CAPPED: &str = "aashto_standard_capped";
    /// `proposed_<class>`: Eq. (11) for the class.
    pub const PROPOSED_PREFIX: &str = "proposed_";
}

pub struct Confidence;

/// What the confidence stage reads.
#[derive(Debug, Clone, Serialize)]
pub struct Params {
    pub confidence: ConfidencePlan,
    pub design: Design,
    pub groups: Vec<(String, Vec<u32>)>,
    pub spans: Spans,
}

/// The slice of the plan this stage reads (its key's `params`).
pub fn params(plan: &Plan) -> Params {
    let spans = crate::sample::spans(plan);
    Params { confidence: plan.confidence.clone(), design: plan.design.clone(), groups: groups(&plan.design, &spans), spans }
}

impl Stage for Confidence {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["impact", "distribution"];
    const READS: &'static [Handle] = &[IMPACT_FACTORS, GUMBEL_FITS];
    const WRITES: &'static [Handle] = &[CONFIDENCE, EXCEEDANCE, CODES];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let fits = ctx.read(GUMBEL_FITS)?;
        let ims = ctx.read(IMPACT_FACTORS)?;
        let classes = rough_classes(&plan.design.road_classes);
        let span = |id: u32| plan.spans.get(id);
        let (fb, fl, fc, fu, fbeta) = (
            fits.strs(fit_columns::BRIDGES)?,
            fits.i64s(fit_columns::LOAD_CASE)?,
            fits.strs(fit_columns::ROAD_CLASS)?,
            fits.f64s(fit_columns::U)?,
            fits.f64s(fit_columns::BETA)?,
        );
        let gumbel = |name: &str, lc: u8, class: RoadClass| {
            (0..fits.height()).find(|&i| fb[i] == name && fl[i] == lc as i64 && fc[i] == class.name()).map(|i| Dist {
                family: Family::ExtremeI,
                a: fu[i],
                b: fbeta[i],
            })
        };
        // Table 5.
        let mut c: (Vec<String>, Vec<String>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) = Default::default();
        for (name, ids) in plan.groups.clone() {
            let l = ids.iter().map(|&b| span(b)).fold(f64::INFINITY, f64::min);
            for &class in &classes {
                let im = proposed(l, plan.confidence.rsi[&class]);
                let level =
                    |lc: u8| if plan.design.load_cases.contains(&lc) { gumbel(&name, lc, class).map_or(f64::NAN, |d| d.cdf(im)) } else { f64::NAN };
                let (a, b) = (level(1), level(2));
                let both: Vec<f64> = [a, b].into_iter().filter(|v| !v.is_nan()).collect();
                c.0.push(name.clone());
                c.1.push(class.name().into());
                c.2.push(im);
                c.3.push(a);
                c.4.push(b);
                c.5.push(both.iter().sum::<f64>() / both.len() as f64);
            }
        }
        let conf = Table::new()
            .with(BRIDGES, Column::Str(c.0))
            .with(ROAD_CLASS, Column::Str(c.1))
            .with(PROPOSED_IM, Column::F64(c.2))
            .with(CONFIDENCE_LC1, Column::F64(c.3))
            .with(CONFIDENCE_LC2, Column::F64(c.4))
            .with(columns::CONFIDENCE, Column::F64(c.5));
        // Table 6: exceedances of the proposed value by the check bridges.
        let mut e: (Vec<i64>, Vec<i64>, Vec<String>, Vec<i64>, Vec<i64>, Vec<f64>) = Default::default();
        for &b in &plan.design.validation_bridges {
            for &lc in &plan.design.load_cases {
                for &class in &classes {
                    let x = sample(&ims, &[b], lc, class)?;
                    if x.is_empty() {
                        return Err(StageError::failed(format!("no impact factors for validation bridge {b}, load case {lc}, {}", class.name())));
                    }
                    let im = proposed(span(b), plan.confidence.rsi[&class]);
                    e.0.push(b as i64);
                    e.1.push(lc as i64);
                    e.2.push(class.name().into());
                    e.3.push(x.iter().filter(|v| **v > im).count() as i64);
                    e.4.push(x.len() as i64);
                    e.5.push(im);
                }
            }
        }
        let exc = Table::new()
            .with(BRIDGE, Column::I64(e.0))
            .with(LOAD_CASE, Column::I64(e.1))
            .with(ROAD_CLASS, Column::Str(e.2))
            .with(EXCEED, Column::I64(e.3))
            .with(TOTAL, Column::I64(e.4))
            .with(PROPOSED_IM, Column::F64(e.5));
        // The code values beside the proposal, per bridge.
        let ids = plan.design.bridges();
        let mut codes = Table::new()
            .with(BRIDGE, Column::I64(ids.iter().map(|b| *b as i64).collect()))
            .with(SPAN_M, Column::F64(ids.iter().map(|b| span(*b)).collect()))
            .with(columns::AASHTO_LRFD, Column::F64(vec![AASHTO_LRFD; ids.len()]))
            .with(AASHTO_STANDARD, Column::F64(ids.iter().map(|b| aashto_standard(span(*b))).collect()))
            .with(AASHTO_STANDARD_CAPPED, Column::F64(ids.iter().map(|b| aashto_standard_capped(span(*b))).collect()));
        for &class in &classes {
            codes = codes.with(
                &format!("{PROPOSED_PREFIX}{}", class.name()),
                Column::F64(ids.iter().map(|b| proposed(span(*b), plan.confidence.rsi[&class])).collect()),
            );
        }
        Ok(vec![
            Output::of(CONFIDENCE, &conf, Some("confidence.parquet"))?,
            Output::of(EXCEEDANCE, &exc, Some("exceedance.parquet"))?,
            Output::of(CODES, &codes, Some("codes.parquet"))?,
        ])
    }
}
