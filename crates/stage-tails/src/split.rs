//! The split of a crossing's impact factor in two, by the quasi-static response
//! R_q(t) = sum_c P_c(t) I_g(x_c(t), y_c): the governing girder's static mid-span deflection
//! under the truck's *dynamic* tyre forces at their positions.
//!
//!   IM = (max R_q / R_s - 1)            the truck part: its axle loads, applied statically
//!      + (R_d - max R_q) / R_s          the bridge part: the bridge's own vibration
//!
//! (R_d, R_s of Eq. 8). The truck's state at the entry is the load ratio sum_c P_c / W - 1 when
//! the front axle reaches the bridge, with its rate (the phase of the body bounce).

use coupled::{History, ModalBridge};
use vehicle::VehicleModel;

/// One crossing, split.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    pub im: f64,
    pub truck_part: f64,
    pub bridge_part: f64,
    /// sum P / W - 1 when the front axle reaches the bridge, and its rate (1/s).
    pub entry_load: f64,
    pub entry_rate_per_s: f64,
    /// Front-axle position of the dynamic maximum, m from the entry support.
    pub x_peak_m: f64,
    /// sum P / W - 1 at the dynamic maximum.
    pub load_at_peak: f64,
}

/// The contacts of the vehicles of a crossing: (position behind the front contact, line,
/// static force), in the order of the history's tyre forces (vehicle by vehicle).
pub fn contacts(bridge: &ModalBridge, vehicle: &VehicleModel, centres: &[f64]) -> Result<Vec<(f64, usize, f64)>, String> {
    let (_, p) = vehicle.equilibrium(&vec![0.0; vehicle.contacts.len()]);
    let mut out = Vec::new();
    for y in centres {
        for (c, pc) in vehicle.contacts.iter().zip(&p) {
            let line = bridge.line_at(y + c.y_m).ok_or_else(|| format!("no wheel line at y = {} m", y + c.y_m))?;
            out.push((c.x_m, line, *pc));
        }
    }
    Ok(out)
}

/// Girder g's static mid-span deflection under `force(c)` at every contact, front axle at x.
pub fn static_under(bridge: &ModalBridge, wheels: &[(f64, usize, f64)], g: usize, x_front: f64, force: impl Fn(usize) -> f64) -> f64 {
    let n = bridge.girder_phi.len();
    let (mut f, mut df) = (vec![0.0; n], vec![0.0; n]);
    let mut sum = 0.0;
    for (c, &(xc, line, _)) in wheels.iter().enumerate() {
        if bridge.influence[line].eval(x_front + xc, &mut f, &mut df) {
            sum += force(c) * f[g];
        }
    }
    sum
}

/// The split of one crossing's IM at girder g (R_d, R_s as the run found them). Checks the
/// contact order on the way: under the static forces the sum must be the history's static
/// deflection.
pub fn split(bridge: &ModalBridge, vehicle: &VehicleModel, centres: &[f64], h: &History, g: usize, rd: f64, rs: f64) -> Result<Split, String> {
    let wheels = contacts(bridge, vehicle, centres)?;
    let weight: f64 = wheels.iter().map(|w| w.2).sum();
    let load = |n: usize| h.tyre_force_n.iter().map(|p| p[n]).sum::<f64>() / weight - 1.0;
    let mut rq_max = f64::NEG_INFINITY;
    for n in 0..h.t_s.len() {
        let x = h.x_front_m[n];
        let st = static_under(bridge, &wheels, g, x, |c| wheels[c].2);
        if (st - h.static_m[g][n]).abs() > 1e-9 * rs.abs().max(1e-30) {
            return Err(format!("the contacts do not match the history's static deflection at step {n} ({st} against {})", h.static_m[g][n]));
        }
        rq_max = rq_max.max(static_under(bridge, &wheels, g, x, |c| h.tyre_force_n[c][n]));
    }
    let entry = h.x_front_m.iter().position(|&x| x >= 0.0).unwrap_or(0);
    let dt = if h.t_s.len() > 1 { h.t_s[1] - h.t_s[0] } else { 1.0 };
    let rate = if entry > 0 && entry + 1 < h.t_s.len() { (load(entry + 1) - load(entry - 1)) / (2.0 * dt) } else { 0.0 };
    let peak = (0..h.t_s.len()).max_by(|&a, &b| h.deflection_m[g][a].total_cmp(&h.deflection_m[g][b])).unwrap_or(0);
    Ok(Split {
        im: rd / rs - 1.0,
        truck_part: rq_max / rs - 1.0,
        bridge_part: (rd - rq_max) / rs,
        entry_load: load(entry),
        entry_rate_per_s: rate,
        x_peak_m: h.x_front_m[peak],
        load_at_peak: load(peak),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant moving force on a beam: its tyre force is its weight, so R_q is R_s and the
    /// truck part is zero up to the history's sampling of the static maximum (below 1e-5 at
    /// 1 ms); the bridge part is then the whole IM.
    #[test]
    fn a_moving_force_has_no_truck_part() {
        let beam = ModalBridge::beam(20.0, 2e10, 8000.0, 0.02, 3);
        let force = vehicle::moving_forces(&[(0.0, 1e5)]);
        let settings = study::Settings {
            dt_s: 0.0005,
            damping_ratio: 0.02,
            free_vibration_periods: 1.0,
            static_correction: true,
            lane_centres_m: vec![0.0, 0.0],
            approach_m: 0.0,
            contact: coupled::ContactLaw::Unilateral,
        };
        let profile = road::Profile { x0_m: -5.0, spacing_m: 0.05, elevation_m: vec![0.0; 2000], slope: vec![0.0; 2000] };
        let res = study::crossing::run(&settings, &beam, &force, &[0.0], &profile, 20.0, true).unwrap();
        let s = split(&beam, &force, &[0.0], res.history.as_ref().unwrap(), 0, res.rd_m[0], res.rs_m[0]).unwrap();
        assert!(s.truck_part.abs() < 1e-5, "{s:?}");
        assert!((s.truck_part + s.bridge_part - s.im).abs() < 1e-12);
        assert!(s.im > 0.01, "a 20 m/s force on a 20 m beam amplifies: {s:?}");
        assert!(s.entry_load.abs() < 1e-12);
    }

    /// A sprung mass bouncing onto the bridge: its tyre force varies, so the truck part is
    /// nonzero and follows the load ratio at the peak.
    #[test]
    fn a_bouncing_mass_has_a_truck_part() {
        let beam = ModalBridge::beam(20.0, 2e10, 8000.0, 0.02, 3);
        let mass = vehicle::sprung_mass(10000.0, 4e5, 2e3, 9.81);
        let settings = study::Settings {
            dt_s: 0.0005,
            damping_ratio: 0.02,
            free_vibration_periods: 1.0,
            static_correction: true,
            lane_centres_m: vec![0.0, 0.0],
            approach_m: 20.0,
            contact: coupled::ContactLaw::Unilateral,
        };
        // A 1 cm sine of 7 m wavelength on the approach sets the mass (2 Hz) bouncing.
        let k = 2.0 * std::f64::consts::PI / 7.0;
        let x = |i: usize| -21.0 + i as f64 * 0.05;
        let elevation: Vec<f64> = (0..2000).map(|i| if x(i) < 0.0 { 0.01 * (k * x(i)).sin() } else { 0.0 }).collect();
        let slope: Vec<f64> = (0..2000).map(|i| if x(i) < 0.0 { 0.01 * k * (k * x(i)).cos() } else { 0.0 }).collect();
        let profile = road::Profile { x0_m: -21.0, spacing_m: 0.05, elevation_m: elevation, slope };
        let res = study::crossing::run(&settings, &beam, &mass, &[0.0], &profile, 15.0, true).unwrap();
        let s = split(&beam, &mass, &[0.0], res.history.as_ref().unwrap(), 0, res.rd_m[0], res.rs_m[0]).unwrap();
        assert!(s.truck_part.abs() > 0.02, "{s:?}");
        assert!(s.entry_load.abs() > 0.01, "{s:?}");
        assert!((s.truck_part + s.bridge_part - s.im).abs() < 1e-12);
    }
}
