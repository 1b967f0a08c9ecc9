//! `[vehicle]`: the truck's bodies (with their pivots) and axles, checked into the vehicle
//! room's [`TruckSpec`], and found stable on its tyres.

use serde::{Deserialize, Serialize};

use super::checker::{invalid, num, Invalid};
use vehicle::{Axle, Body, Pivot, TruckSpec};

/// Names (vehicle, bodies, axles) are labels: at most this many characters.
pub const MAX_NAME_CHARS: usize = 100;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawVehicle {
    pub name: String,
    pub gravity_m_s2: f64,
    pub bodies: Vec<RawBody>,
    pub axles: Vec<RawAxle>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBody {
    pub name: String,
    pub mass_kg: f64,
    pub pitch_inertia_kg_m2: f64,
    pub roll_inertia_kg_m2: f64,
    pub x_m: f64,
    pub pivot: Option<RawPivot>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawPivot {
    pub body: String,
    pub x_m: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxle {
    pub name: String,
    pub body: String,
    pub x_m: f64,
    pub mass_kg: f64,
    /// Default m B^2 / 3 [choice].
    pub roll_inertia_kg_m2: Option<f64>,
    pub half_track_m: f64,
    pub suspension_stiffness_n_per_m: f64,
    pub suspension_damping_ns_per_m: f64,
    pub tyre_stiffness_n_per_m: f64,
    pub tyre_damping_ns_per_m: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct VehiclePlan {
    pub name: String,
    pub truck: TruckSpec,
}

impl TryFrom<RawVehicle> for VehiclePlan {
    type Error = Invalid;

    fn try_from(v: RawVehicle) -> Result<Self, Invalid> {
        names(&v)?;
        if v.bodies.is_empty() || v.axles.is_empty() {
            return Err(invalid(
                "vehicle.bodies",
                format!("{} bodies, {} axles", v.bodies.len(), v.axles.len()),
                "a vehicle needs at least one body and one axle",
            ));
        }
        // Positive, and a planet's: the impact factor divides by the static deflection the weight
        // makes (Eq. 8); below 1 m/s2 it vanishes into the dynamic part's round-off.
        let gravity = num("vehicle.gravity_m_s2", v.gravity_m_s2, 1.0, 100.0, false)?;
        let mut bodies: Vec<Body> = Vec::new();
        for (i, b) in v.bodies.iter().enumerate() {
            let k = |f: &str| format!("vehicle.bodies[{i}].{f}");
            if bodies.iter().any(|o| o.name == b.name) {
                return Err(invalid(&k("name"), format!("{:?}", b.name), "body names must be unique"));
            }
            let pivot = match &b.pivot {
                None if i > 0 => return Err(invalid(&k("pivot"), "(missing)", "every body after the first hangs on a pivot of an earlier body")),
                None => None,
                Some(_) if i == 0 => return Err(invalid(&k("pivot"), "(given)", "the first body stands on its own axles; it has no pivot")),
                Some(p) => {
                    let parent = bodies
                        .iter()
                        .position(|o| o.name == p.body)
                        .ok_or_else(|| invalid(&k("pivot.body"), format!("{:?}", p.body), "must name a body declared before this one"))?;
                    Some(Pivot { parent, x_m: num(&k("pivot.x_m"), p.x_m, -100.0, 100.0, false)? })
                }
            };
            bodies.push(Body {
                name: b.name.clone(),
                mass_kg: num(&k("mass_kg"), b.mass_kg, 0.0, 1e7, true)?,
                pitch_inertia_kg_m2: num(&k("pitch_inertia_kg_m2"), b.pitch_inertia_kg_m2, 0.0, 1e9, true)?,
                roll_inertia_kg_m2: num(&k("roll_inertia_kg_m2"), b.roll_inertia_kg_m2, 0.0, 1e9, true)?,
                x_m: num(&k("x_m"), b.x_m, -100.0, 100.0, false)?,
                pivot,
            });
        }
        let mut axles = Vec::new();
        for (i, a) in v.axles.iter().enumerate() {
            let k = |f: &str| format!("vehicle.axles[{i}].{f}");
            let body = bodies.iter().position(|o| o.name == a.body).ok_or_else(|| {
                let names: Vec<&str> = bodies.iter().map(|b| b.name.as_str()).collect();
                invalid(&k("body"), format!("{:?}", a.body), &format!("must be one of the bodies: {}", names.join(", ")))
            })?;
            let mass_kg = num(&k("mass_kg"), a.mass_kg, 0.0, 1e6, true)?;
            let half_track_m = num(&k("half_track_m"), a.half_track_m, 0.0, 10.0, true)?;
            let roll = a.roll_inertia_kg_m2.unwrap_or(mass_kg * half_track_m * half_track_m / 3.0);
            axles.push(Axle {
                name: a.name.clone(),
                body,
                x_m: num(&k("x_m"), a.x_m, -100.0, 100.0, false)?,
                mass_kg,
                roll_inertia_kg_m2: num(&k("roll_inertia_kg_m2"), roll, 0.0, 1e9, true)?,
                half_track_m,
                suspension_stiffness_n_per_m: num(&k("suspension_stiffness_n_per_m"), a.suspension_stiffness_n_per_m, 0.0, 1e12, true)?,
                suspension_damping_ns_per_m: num(&k("suspension_damping_ns_per_m"), a.suspension_damping_ns_per_m, 0.0, 1e12, false)?,
                tyre_stiffness_n_per_m: num(&k("tyre_stiffness_n_per_m"), a.tyre_stiffness_n_per_m, 0.0, 1e12, true)?,
                tyre_damping_ns_per_m: num(&k("tyre_damping_ns_per_m"), a.tyre_damping_ns_per_m, 0.0, 1e12, false)?,
            });
        }
        // Every body must be carried: by an axle, or (through its pivot) by a body that is.
        for (i, b) in bodies.iter().enumerate() {
            if !axles.iter().any(|a| a.body == i) && i == 0 {
                return Err(invalid("vehicle.axles", format!("none on {:?}", b.name), "the first body needs at least one axle"));
            }
        }
        let truck = TruckSpec { bodies, axles, gravity_m_s2: gravity };
        let m = truck.model();
        if m.stiffness_on_ground().cholesky().is_none() {
            return Err(invalid(
                "vehicle",
                format!("{:?}", v.name),
                "is not stable on its tyres (a body with no axle under it, or a pivot that leaves a mechanism)",
            ));
        }
        Ok(VehiclePlan { name: v.name, truck })
    }
}

/// Labels are short: a name is displayed, never computed with.
fn names(v: &RawVehicle) -> Result<(), Invalid> {
    let mut named: Vec<(String, &str)> = vec![("vehicle.name".into(), v.name.as_str())];
    named.extend(v.bodies.iter().enumerate().map(|(i, b)| (format!("vehicle.bodies[{i}].name"), b.name.as_str())));
    named.extend(v.axles.iter().enumerate().map(|(i, a)| (format!("vehicle.axles[{i}].name"), a.name.as_str())));
    for (key, name) in named {
        let n = name.chars().count();
        if n > MAX_NAME_CHARS || name.trim().is_empty() {
            return Err(invalid(&key, format!("{name:?}"), &format!("must be a label of 1 to {MAX_NAME_CHARS} characters (this one has {n})")));
        }
    }
    let axles: Vec<&str> = v.axles.iter().map(|a| a.name.as_str()).collect();
    for (j, a) in axles.iter().enumerate() {
        if axles[..j].contains(a) {
            return Err(invalid(&format!("vehicle.axles[{j}].name"), format!("{a:?}"), "axle names must be unique"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One body on two axles.
    const OK: &str = "name = \"two-axle\"\ngravity_m_s2 = 9.81\n\
        [[bodies]]\nname = \"cab\"\nmass_kg = 10000.0\npitch_inertia_kg_m2 = 20000.0\nroll_inertia_kg_m2 = 8000.0\nx_m = 0.0\n\
        [[axles]]\nname = \"front\"\nbody = \"cab\"\nx_m = 2.0\nmass_kg = 500.0\nhalf_track_m = 0.9\nsuspension_stiffness_n_per_m = 4e5\nsuspension_damping_ns_per_m = 2e3\ntyre_stiffness_n_per_m = 1e6\ntyre_damping_ns_per_m = 1e3\n\
        [[axles]]\nname = \"rear\"\nbody = \"cab\"\nx_m = -2.0\nmass_kg = 500.0\nhalf_track_m = 0.9\nroll_inertia_kg_m2 = 100.0\nsuspension_stiffness_n_per_m = 4e5\nsuspension_damping_ns_per_m = 2e3\ntyre_stiffness_n_per_m = 1e6\ntyre_damping_ns_per_m = 1e3\n";

    fn vehicle(text: &str) -> Result<VehiclePlan, String> {
        let raw: RawVehicle = toml::from_str(text).map_err(|e| e.message().to_string())?;
        VehiclePlan::try_from(raw).map_err(|e| e.to_string())
    }

    #[test]
    fn a_vehicle_is_read_with_its_defaults() {
        let v = vehicle(OK).unwrap();
        assert_eq!((v.name.as_str(), v.truck.bodies.len(), v.truck.axles.len()), ("two-axle", 1, 2));
        // roll inertia: m B^2 / 3 unless given.
        assert_eq!(v.truck.axles[0].roll_inertia_kg_m2, 500.0 * 0.9 * 0.9 / 3.0);
        assert_eq!(v.truck.axles[1].roll_inertia_kg_m2, 100.0);
        assert!((v.truck.model().length_m() - 4.0).abs() < 1e-12);
    }

    #[test]
    fn the_paper_truck_is_a_tractor_and_a_trailer_on_a_pivot() {
        let table: toml::Table = toml::from_str(include_str!("../../../pipeline.toml")).unwrap();
        let raw: RawVehicle = table["vehicle"].clone().try_into().unwrap();
        let v = VehiclePlan::try_from(raw).unwrap();
        assert_eq!(v.truck.bodies[1].pivot.as_ref().map(|p| (p.parent, p.x_m)), Some((0, -2.215)));
        assert_eq!(v.truck.axles.iter().map(|a| a.body).collect::<Vec<_>>(), [0, 0, 1]);
    }

    #[test]
    fn bad_vehicles_name_the_key() {
        let long = format!("name = \"{}\"", "x".repeat(MAX_NAME_CHARS + 1));
        for (from, to, want) in [
            ("name = \"two-axle\"", long.as_str(), "`vehicle.name` = \"xxxx"),
            ("name = \"two-axle\"", "name = \" \"", "`vehicle.name` = \" \": must be a label of 1 to 100 characters (this one has 1)"),
            ("name = \"rear\"", "name = \"front\"", "`vehicle.axles[1].name` = \"front\": axle names must be unique"),
            ("gravity_m_s2 = 9.81", "gravity_m_s2 = -9.81", "`vehicle.gravity_m_s2` = -9.81"),
            ("mass_kg = 10000.0", "mass_kg = 0.0", "`vehicle.bodies[0].mass_kg` = 0: must be a finite number in (0, 10000000]"),
            ("x_m = 0.0\n", "x_m = 0.0\npivot = { body = \"cab\", x_m = 1.0 }\n", "`vehicle.bodies[0].pivot` = (given)"),
            ("body = \"cab\"\nx_m = -2.0", "body = \"trailer\"\nx_m = -2.0", "`vehicle.axles[1].body` = \"trailer\": must be one of the bodies: cab"),
            ("mass_kg = 500.0", "mass_kg = -1.0", "`vehicle.axles[0].mass_kg` = -1"),
            ("half_track_m = 0.9\nroll", "half_track_m = 0.0\nroll", "`vehicle.axles[1].half_track_m` = 0"),
            ("tyre_stiffness_n_per_m = 1e6", "tyre_stiffness_n_per_m = 0.0", "`vehicle.axles[0].tyre_stiffness_n_per_m` = 0"),
            ("suspension_damping_ns_per_m = 2e3", "suspension_damping_ns_per_m = -1.0", "`vehicle.axles[0].suspension_damping_ns_per_m` = -1"),
            ("roll_inertia_kg_m2 = 100.0", "roll_inertia_kg_m2 = nan", "`vehicle.axles[1].roll_inertia_kg_m2` = NaN"),
        ] {
            assert!(OK.contains(from), "{from}");
            let e = vehicle(&OK.replacen(from, to, 1)).unwrap_err();
            assert!(e.starts_with(want), "{to:.40}: {e}");
        }
        // A second body with no axle and no pivot, and a vehicle without axles.
        let two = OK.replacen(
            "[[axles]]",
            "[[bodies]]\nname = \"box\"\nmass_kg = 1.0\npitch_inertia_kg_m2 = 1.0\nroll_inertia_kg_m2 = 1.0\nx_m = 0.0\n[[axles]]",
            1,
        );
        assert!(vehicle(&two).unwrap_err().starts_with("`vehicle.bodies[1].pivot` = (missing)"));
        let body = OK.split("[[axles]]").next().unwrap();
        let none = body.replacen("gravity_m_s2 = 9.81\n", "gravity_m_s2 = 9.81\naxles = []\n", 1);
        assert!(vehicle(&none).unwrap_err().starts_with("`vehicle.bodies` = 1 bodies, 0 axles: a vehicle needs at least one body and one axle"));
    }
}
