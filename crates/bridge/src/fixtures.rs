//! The paper's bridges as fixtures for the tests of this room and the rooms above (feature
//! `fixtures`, which only dev-dependencies enable).

use crate::model::{BridgeSpec, Material};
use crate::section::{aashto, GirderSection};

/// Bridge 1 of the paper, coarse.
pub fn bridge_1(element_length_m: f64) -> BridgeSpec {
    let shape = aashto("II").unwrap();
    let (a, i, d, yb) = GirderSection::shape_defaults(shape);
    BridgeSpec {
        span_m: 9.14,
        girders: 5,
        girder_spacing_m: 2.13,
        deck_width_m: 10.67,
        deck_thickness_m: 0.2,
        girder: GirderSection::from_shape(shape, a, i, d, yb),
        girder_material: Material { e_pa: 30e9, poisson: 0.2, density_kg_m3: 2400.0 },
        deck_material: Material { e_pa: 25e9, poisson: 0.2, density_kg_m3: 2400.0 },
        diaphragm_thickness_m: 0.25,
        diaphragm_depth_m: d - 0.15,
        intermediate_diaphragms: 0,
        barrier_mass_kg_per_m: 480.0,
        element_length_m,
        element_width_m: 0.6,
        support_penalty: 1e4,
        drilling_factor: 1e-3,
        supported: true,
    }
}
