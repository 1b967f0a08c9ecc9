//! Stage `confidence`: the proposed impact factors of Eq. (11) with the code values (Eq. 10,
//! AASHTO LRFD), their confidence levels (Table 5: the fitted Extreme-I CDF at the proposed
//! value, per load case and averaged over them), and the exceedance counts of the check
//! bridges (Table 6).

use serde::Serialize;

use super::distribution::{groups, sample};
use crate::codes::{aashto_standard, aashto_standard_capped, proposed, AASHTO_LRFD};
use crate::engine::{Column, Ctx, Output, Stage, StageError, Table};
use crate::plan::{ConfidencePlan, Design, Plan};
use crate::road::RoadClass;
use crate::stats::{Dist, Family};
use crate::study::Spans;

pub const ID: &str = "confidence";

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
    let spans = crate::stages::spans(plan);
    Params { confidence: plan.confidence.clone(), design: plan.design.clone(), groups: groups(&plan.design, &spans), spans }
}

impl Stage for Confidence {
    type Params = Params;
    const ID: &'static str = ID;
    const PACKAGE: &'static str = env!("CARGO_PKG_NAME");
    const DEPS: &'static [&'static str] = &["impact", "distribution"];

    fn run(&self, plan: &Params, ctx: &Ctx) -> Result<Vec<Output>, StageError> {
        let fits = ctx.table("distribution", "gumbel_fits")?;
        let ims = ctx.table("impact", "impact_factors")?;
        let classes: Vec<RoadClass> = plan.design.road_classes.iter().copied().filter(|c| *c != RoadClass::Smooth).collect();
        let span = |id: u32| plan.spans.get(id);
        let (fb, fl, fc, fu, fbeta) = (fits.strs("bridges")?, fits.i64s("load_case")?, fits.strs("road_class")?, fits.f64s("u")?, fits.f64s("beta")?);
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
            .with("bridges", Column::Str(c.0))
            .with("road_class", Column::Str(c.1))
            .with("proposed_im", Column::F64(c.2))
            .with("confidence_lc1", Column::F64(c.3))
            .with("confidence_lc2", Column::F64(c.4))
            .with("confidence", Column::F64(c.5));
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
            .with("bridge", Column::I64(e.0))
            .with("load_case", Column::I64(e.1))
            .with("road_class", Column::Str(e.2))
            .with("exceed", Column::I64(e.3))
            .with("total", Column::I64(e.4))
            .with("proposed_im", Column::F64(e.5));
        // The code values beside the proposal, per bridge.
        let ids = plan.design.bridges();
        let mut codes = Table::new()
            .with("bridge", Column::I64(ids.iter().map(|b| *b as i64).collect()))
            .with("span_m", Column::F64(ids.iter().map(|b| span(*b)).collect()))
            .with("aashto_lrfd", Column::F64(vec![AASHTO_LRFD; ids.len()]))
            .with("aashto_standard", Column::F64(ids.iter().map(|b| aashto_standard(span(*b))).collect()))
            .with("aashto_standard_capped", Column::F64(ids.iter().map(|b| aashto_standard_capped(span(*b))).collect()));
        for &class in &classes {
            codes = codes.with(
                &format!("proposed_{}", class.name()),
                Column::F64(ids.iter().map(|b| proposed(span(*b), plan.confidence.rsi[&class])).collect()),
            );
        }
        Ok(vec![
            Output::table("confidence", &conf, Some("confidence.parquet"))?,
            Output::table("exceedance", &exc, Some("exceedance.parquet"))?,
            Output::table("codes", &codes, Some("codes.parquet"))?,
        ])
    }
}
