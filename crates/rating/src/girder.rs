//! The governing girder of a bridge and load case and its mid-span loads, Strength I: what the
//! reliability stage and `repro rate` both rate.
//!
//! - Dead loads from the geometry (`rating::dead`).
//! - The HL-93 live load per lane (`rating::live`), shared out to the girders two ways: by the
//!   finite-element influence fields with the study's own truck in the load case's lanes,
//!   placed where the design truck gives its largest mid-span moment (`Share::FiniteElement`),
//!   or by AASHTO's distribution factors (`Share::Aashto`).
//! - The governing girder: the one whose Strength I demand with AASHTO LRFD's IM (0.33) is the
//!   largest, so that every design IM rates the same girder.

use serde::Serialize;

use bridge::field::DeckField;
use bridge::model::Mesh;
use bridge::plan::Bridge;
use vehicle::VehicleModel;

use crate::{aashto_share, dead_loads, fe_share, hl93_moment, DeadLoads, Hl93, WearingSurface};

/// How the live load is shared out to the girders.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Share {
    FiniteElement,
    Aashto,
}

impl Share {
    pub const ALL: [Share; 2] = [Share::FiniteElement, Share::Aashto];
    pub fn name(self) -> &'static str {
        match self {
            Share::FiniteElement => "finite-element",
            Share::Aashto => "aashto",
        }
    }
}

/// The governing girder's loads for one load case and share.
#[derive(Debug, Clone, Serialize)]
pub struct GirderLoads {
    /// Girder number from 1 (girder 1 at the most negative y); for AASHTO, an edge or an
    /// interior girder (1 or 2).
    pub girder: usize,
    pub dead: DeadLoads,
    /// Its distribution factor in lanes, multiple presence included.
    pub df: f64,
    /// HL-93 per lane.
    pub hl93: Hl93,
    /// AASHTO's formulas used outside their range, if so.
    pub outside: Vec<String>,
}

impl GirderLoads {
    /// LL + IM of the girder, IM on the truck or tandem.
    pub fn ll_im(&self, im: f64) -> f64 {
        self.df * self.hl93.with_im(im)
    }
    /// The static design live load (no IM).
    pub fn ll_static(&self) -> f64 {
        self.df * self.hl93.r#static()
    }
}

/// The study's truck's wheels (x from the first support, y across, load kN) with its front
/// axle where its axles give the largest mid-span moment, in each lane of `centres`.
pub fn wheels(truck: &VehicleModel, span_m: f64, centres: &[f64]) -> Vec<(f64, f64, f64)> {
    let (_, p) = truck.equilibrium(&vec![0.0; truck.contacts.len()]);
    let mut axles: Vec<(f64, f64)> = Vec::new();
    for (c, pc) in truck.contacts.iter().zip(&p) {
        match axles.iter_mut().find(|a| (a.0 + c.x_m).abs() < 1e-9) {
            Some(a) => a.1 += pc / 1000.0,
            None => axles.push((-c.x_m, pc / 1000.0)),
        }
    }
    let (x_front, _) = crate::live::critical_position(&axles, span_m);
    centres.iter().flat_map(|y| truck.contacts.iter().zip(&p).map(move |(c, pc)| (x_front + c.x_m, y + c.y_m, pc / 1000.0))).collect()
}

/// The governing girder of bridge `b` under `centres.len()` trucks, shared by `share`.
/// `fields`: the bridge's finite-element mesh and its influence fields, needed for
/// `Share::FiniteElement`. Err when a wheel is off the deck.
pub fn governing(
    b: &Bridge,
    share: Share,
    fields: Option<(&Mesh, &[DeckField])>,
    truck: &VehicleModel,
    centres: &[f64],
    ws: &WearingSurface,
    gravity: f64,
) -> Result<GirderLoads, String> {
    let hl93 = hl93_moment(b.span_m);
    let (candidates, outside): (Vec<(usize, f64)>, Vec<String>) = match share {
        Share::FiniteElement => {
            let (mesh, influence) = fields.ok_or("the finite-element share needs the bridge's influence fields")?;
            let mut mesh = mesh.clone();
            let x0 = mesh.xs[0];
            mesh.xs.iter_mut().for_each(|x| *x -= x0);
            let s = fe_share(influence, &mesh, &wheels(truck, b.span_m, centres), centres.len())
                .ok_or_else(|| format!("bridge {}: a wheel of the lanes {centres:?} is off the deck (coupled.lane_centres_m)", b.id))?;
            (s.factors.into_iter().enumerate().collect(), s.outside)
        }
        Share::Aashto => {
            let s = aashto_share(b, centres.len(), ws.barrier_width_m);
            // [interior, exterior]: girder 2 stands for the interior ones, girder 1 for an edge.
            (vec![(1, s.factors[0]), (0, s.factors[1])], s.outside)
        }
    };
    let demand = |g: usize, df: f64| {
        let d = dead_loads(b, g, ws, gravity);
        1.25 * d.dc() + 1.5 * d.dw + 1.75 * df * hl93.with_im(codes::AASHTO_LRFD)
    };
    let (g, df) =
        candidates
            .iter()
            .copied()
            .fold((0, f64::NAN), |best, (g, df)| if best.1.is_nan() || demand(g, df) > demand(best.0, best.1) { (g, df) } else { best });
    Ok(GirderLoads { girder: g + 1, dead: dead_loads(b, g, ws, gravity), df, hl93, outside })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trucks_wheels_sit_where_its_axles_give_the_largest_midspan_moment() {
        let truck = vehicle::hs20().model();
        let span = 24.38;
        let w = wheels(&truck, span, &[1.83, -1.83]);
        assert_eq!(w.len(), 2 * truck.contacts.len());
        // Every wheel's load summed is two trucks' weight.
        let weight: f64 = w.iter().map(|x| x.2).sum();
        assert!((weight - 2.0 * truck.weight() / 1000.0).abs() < 1e-6 * weight, "{weight}");
        // Some axle is at mid-span, and no other placement of the axles gives more moment.
        assert!(w.iter().any(|x| (x.0 - span / 2.0).abs() < 1e-9));
        let axles: Vec<(f64, f64)> = w[..truck.contacts.len()].iter().map(|x| (w[0].0 - x.0, x.2)).collect();
        let at = |x: f64| crate::live::midspan_moment_at(&axles, span, x);
        let best = at(w[0].0);
        assert!((0..400).map(|k| k as f64 * 0.1).all(|x| at(x) <= best + 1e-9));
    }
}
