//! Girder sections: the standard AASHTO-PCI I-girders, and the properties a beam element needs.
//!
//! Shapes [public, PCI section tables], inches: depth / top flange / bottom flange / web, and
//! the centroid height above the bottom yb. Types II-IV reproduce the paper's A and I exactly;
//! the paper's "Type V" values match a 72-in Type VI scaled by ~1.08 (`docs/PARAMETERS.md`).
//!
//! A and the strong-axis I are used as given (the paper's Table 1). The weak-axis inertia and
//! the torsion constant, which the paper does not give and which matter little for vertical
//! response, come from a simplified I whose two flanges share one thickness t_f chosen so that
//! the simplified area equals A [inferred]:
//! A = web (d - 2 t_f) + (b_top + b_bot) t_f,  I_z = t_f (b_top^3 + b_bot^3)/12 + (d - 2 t_f) web^3/12,
//! J = (b_top t_f^3 + b_bot t_f^3 + (d - 2 t_f) web^3) / 3.

const IN: f64 = 0.0254;

/// A standard AASHTO girder type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AashtoShape {
    pub name: &'static str,
    pub depth_in: f64,
    pub top_flange_in: f64,
    pub bottom_flange_in: f64,
    pub web_in: f64,
    pub yb_in: f64,
    pub area_in2: f64,
    pub inertia_in4: f64,
}

pub const AASHTO: [AashtoShape; 5] = [
    AashtoShape {
        name: "II",
        depth_in: 36.0,
        top_flange_in: 12.0,
        bottom_flange_in: 18.0,
        web_in: 6.0,
        yb_in: 15.83,
        area_in2: 369.0,
        inertia_in4: 50_979.0,
    },
    AashtoShape {
        name: "III",
        depth_in: 45.0,
        top_flange_in: 16.0,
        bottom_flange_in: 22.0,
        web_in: 7.0,
        yb_in: 20.27,
        area_in2: 560.0,
        inertia_in4: 125_390.0,
    },
    AashtoShape {
        name: "IV",
        depth_in: 54.0,
        top_flange_in: 20.0,
        bottom_flange_in: 26.0,
        web_in: 8.0,
        yb_in: 24.73,
        area_in2: 789.0,
        inertia_in4: 260_741.0,
    },
    AashtoShape {
        name: "V",
        depth_in: 63.0,
        top_flange_in: 42.0,
        bottom_flange_in: 28.0,
        web_in: 8.0,
        yb_in: 31.96,
        area_in2: 1013.0,
        inertia_in4: 521_180.0,
    },
    AashtoShape {
        name: "VI",
        depth_in: 72.0,
        top_flange_in: 42.0,
        bottom_flange_in: 28.0,
        web_in: 8.0,
        yb_in: 36.38,
        area_in2: 1085.0,
        inertia_in4: 733_320.0,
    },
];

pub fn aashto(name: &str) -> Option<&'static AashtoShape> {
    AASHTO.iter().find(|s| s.name == name)
}

/// What the model needs of a girder, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GirderSection {
    pub area_m2: f64,
    /// Strong axis (vertical bending).
    pub inertia_m4: f64,
    /// Weak axis (lateral bending).
    pub inertia_weak_m4: f64,
    pub torsion_m4: f64,
    pub depth_m: f64,
    /// Centroid height above the bottom.
    pub yb_m: f64,
}

impl GirderSection {
    /// A girder of a standard shape with A, I, depth and yb as given (or the shape's own).
    pub fn from_shape(shape: &AashtoShape, area_m2: f64, inertia_m4: f64, depth_m: f64, yb_m: f64) -> Self {
        let (d, bt, bb, w) = (depth_m, shape.top_flange_in * IN, shape.bottom_flange_in * IN, shape.web_in * IN);
        // A = w (d - 2 tf) + (bt + bb) tf  =>  tf = (A - w d) / (bt + bb - 2 w)
        let tf = ((area_m2 - w * d) / (bt + bb - 2.0 * w)).clamp(0.02 * d, 0.45 * d);
        let hw = d - 2.0 * tf;
        let inertia_weak_m4 = tf * (bt.powi(3) + bb.powi(3)) / 12.0 + hw * w.powi(3) / 12.0;
        let torsion_m4 = (bt * tf.powi(3) + bb * tf.powi(3) + hw * w.powi(3)) / 3.0;
        GirderSection { area_m2, inertia_m4, inertia_weak_m4, torsion_m4, depth_m, yb_m }
    }

    pub fn shape_defaults(shape: &AashtoShape) -> (f64, f64, f64, f64) {
        (shape.area_in2 * IN * IN, shape.inertia_in4 * IN.powi(4), shape.depth_in * IN, shape.yb_in * IN)
    }
}

/// A solid rectangle b x h (diaphragms): (A, I about the axis parallel to b, I about the
/// axis parallel to h, J) with J = beta b t^3 for t the smaller side (Roark).
pub fn rectangle(b: f64, h: f64) -> (f64, f64, f64, f64) {
    let (long, short) = if b > h { (b, h) } else { (h, b) };
    let r = long / short;
    let beta = 1.0 / 3.0 - 0.21 / r * (1.0 - 1.0 / (12.0 * r.powi(4)));
    (b * h, b * h.powi(3) / 12.0, h * b.powi(3) / 12.0, beta * long * short.powi(3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_table_1_values_are_the_standard_shapes_ii_to_iv() {
        for (name, a, i) in [("II", 0.238, 2.122e-2), ("III", 0.361, 5.219e-2), ("IV", 0.509, 10.853e-2)] {
            let (sa, si, _, _) = GirderSection::shape_defaults(aashto(name).unwrap());
            assert!((sa / a - 1.0).abs() < 2e-3, "{name} A {sa}");
            assert!((si / i - 1.0).abs() < 2e-3, "{name} I {si}");
        }
    }

    #[test]
    fn simplified_section_reproduces_the_area() {
        let s = aashto("II").unwrap();
        let (a, i, d, yb) = GirderSection::shape_defaults(s);
        let g = GirderSection::from_shape(s, a, i, d, yb);
        let tf = (a - s.web_in * IN * d) / ((s.top_flange_in + s.bottom_flange_in - 2.0 * s.web_in) * IN);
        let area = s.web_in * IN * (d - 2.0 * tf) + (s.top_flange_in + s.bottom_flange_in) * IN * tf;
        assert!((area - a).abs() < 1e-12);
        assert!(g.inertia_weak_m4 > 0.0 && g.inertia_weak_m4 < g.inertia_m4);
        assert!(g.torsion_m4 > 0.0 && g.torsion_m4 < g.inertia_m4);
    }

    #[test]
    fn square_torsion_constant() {
        let (_, _, _, j) = rectangle(1.0, 1.0);
        assert!((j - 0.1406).abs() < 2e-3, "{j}");
    }
}
