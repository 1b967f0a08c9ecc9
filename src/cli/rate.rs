//! `repro rate --bridge ID (--class NAME | --profile FILE)`: the LRFR load rating (AASHTO
//! Manual for Bridge Evaluation) of a bridge's governing girder in flexure, with the impact
//! factor three ways: AASHTO LRFD's 0.33, Eq. (10) and the proposed Eq. (11) for the road's
//! class. A profile goes through `repro road`'s class estimate (its PSD fit under
//! `road.convention`) to its class. Prints one JSON line; on a terminal, a table after it.
//!
//! The girder and its loads are the reliability stage's ([`crate::rating::girder`]); the
//! capacity is the bridge's `moment_capacity_knm` when given, otherwise the girder designed to
//! exactly meet Strength I with `rating.designed_with`.

use std::io::IsTerminal;
use std::path::Path;

use serde_json::json;

use super::usage;
use crate::engine::{Mode, Store, Table, Walk};
use crate::plan::{DesignIm, Plan};
use crate::rating::girder::{governing, Share};
use crate::rating::lrfr::{designed_resistance, rate};
use crate::road::RoadClass;
use crate::stage_statistics::reliability::design_im;

/// What `repro rate` is asked, resolved.
pub struct Request<'a> {
    pub bridge: u32,
    pub class: Option<&'a str>,
    pub profile: Option<&'a Path>,
    pub load_case: Option<u8>,
    pub share: Share,
}

#[derive(Debug, clap::Args)]
pub struct Args {
    #[arg(long)]
    bridge: u32,
    /// The road's class (a class of confidence.rsi).
    #[arg(long, conflicts_with = "profile", required_unless_present = "profile")]
    class: Option<String>,
    /// A measured profile (CSV or ERD), classed as `repro road` classes it.
    #[arg(long)]
    profile: Option<std::path::PathBuf>,
    /// One load case [default: every load case of the design].
    #[arg(long)]
    load_case: Option<u8>,
    /// How the live load is shared out to the girders.
    #[arg(long, value_parser = ["finite-element", "aashto"], default_value = "finite-element")]
    share: String,
}

/// `repro rate --bridge N`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    let share = if a.share == "aashto" { Share::Aashto } else { Share::FiniteElement };
    let request = Request { bridge: a.bridge, class: a.class.as_deref(), profile: a.profile.as_deref(), load_case: a.load_case, share };
    rate_cmd(&plan, &env.cli.config, &env.store, &request)
}

/// The road's class: given, or estimated from a profile (with what the estimate says).
fn road_class(plan: &Plan, a: &Request) -> anyhow::Result<(RoadClass, serde_json::Value)> {
    let rated: Vec<&str> = plan.confidence.rsi.keys().map(|c| c.name()).collect();
    match (a.class, a.profile) {
        (Some(name), None) => {
            let class = RoadClass::ROUGH
                .iter()
                .copied()
                .find(|c| c.name() == name)
                .filter(|c| plan.confidence.rsi.contains_key(c))
                .ok_or_else(|| usage(format!("--class {name:?}: must be one of {} (the classes of confidence.rsi)", rated.join(", "))))?;
            Ok((class, json!({ "class": class.name(), "from": "given" })))
        }
        (None, Some(path)) => {
            let (m, _) = super::road::read_profile(path, None)?;
            let u = m.uniform(0).map_err(|e| usage(format!("{}: {e}", path.display())))?;
            let (cl, _, _) = super::road::classify_uniform(plan, &u, super::road::DEFAULT_METHOD, &path.display().to_string())?;
            let placement = cl.paper.ok_or_else(|| usage(format!("{}: its PSD falls in no class of road.convention", path.display())))?;
            if !plan.confidence.rsi.contains_key(&placement.class) {
                return Err(usage(format!(
                    "{}: estimated class {} has no road surface index in confidence.rsi",
                    path.display(),
                    placement.class.name()
                )));
            }
            Ok((
                placement.class,
                json!({ "class": placement.class.name(), "from": "profile", "file": path.display().to_string(), "track": m.tracks[0].name,
                        "phi_at_paper_n0_m3": cl.phi_n0_m3, "iso_class": cl.iso.class.to_string() }),
            ))
        }
        _ => Err(usage("give exactly one of --class NAME and --profile FILE".into())),
    }
}

pub fn rate_cmd(plan: &Plan, cfg: &Path, store: &Store, a: &Request) -> anyhow::Result<i32> {
    let b = plan.bridge(a.bridge).ok_or_else(|| {
        let ids: Vec<String> = plan.bridges.iter().map(|b| b.id.to_string()).collect();
        usage(format!("--bridge {}: no such bridge in {}; ids are {}", a.bridge, cfg.display(), ids.join(", ")))
    })?;
    let cases: Vec<u8> = match a.load_case {
        Some(lc) if plan.design.load_cases.contains(&lc) => vec![lc],
        Some(lc) => return Err(usage(format!("--load-case {lc}: must be one of {:?} (design.load_cases)", plan.design.load_cases))),
        None => plan.design.load_cases.clone(),
    };
    let (class, road) = road_class(plan, a)?;
    let data = match a.share {
        Share::Aashto => None,
        Share::FiniteElement => {
            if !plan.design.bridges().contains(&b.id) {
                return Err(usage(format!(
                    "--bridge {}: not in the design of {}, so it has no finite-element model; add it to design.main_bridges, or use --share aashto",
                    b.id,
                    cfg.display()
                )));
            }
            Some(modes_of(plan, store, b.id)?)
        }
    };
    let truck = plan.vehicle.truck.model();
    let r = &plan.reliability;
    let rsi = plan.confidence.rsi[&class];
    let f = crate::rating::Factors { phi: r.resistance_factor, ..plan.rating.factors };
    let mut out = Vec::new();
    for lc in cases {
        let centres: Vec<f64> = plan.coupled.lane_centres_m.iter().take(lc as usize).copied().collect();
        let loads =
            governing(b, a.share, data.as_ref().map(|d| (&d.mesh, &d.influence[..])), &truck, &centres, &r.wearing, plan.vehicle.truck.gravity_m_s2)
                .map_err(anyhow::Error::msg)?;
        let (rn, from) = match b.moment_capacity_knm {
            Some(c) => (c, "given".to_string()),
            None => {
                let im = design_im(plan.rating.designed_with, b.span_m, rsi);
                (
                    designed_resistance(loads.dead.dc(), loads.dead.dw, loads.ll_im(im), r.resistance_factor),
                    format!("designed with {}", plan.rating.designed_with.name()),
                )
            }
        };
        let ratings: Vec<serde_json::Value> = DesignIm::ALL
            .iter()
            .map(|&k| {
                let im = design_im(k, b.span_m, rsi);
                let x = rate(&f, rn, loads.dead.dc(), loads.dead.dw, loads.ll_im(im));
                json!({ "im": k.name(), "value": im, "ll_im_knm": loads.ll_im(im), "inventory": x.inventory, "operating": x.operating, "capacity_knm": x.capacity })
            })
            .collect();
        out.push(json!({
            "load_case": lc, "girder": loads.girder, "distribution_factor": loads.df, "dc_knm": loads.dead.dc(), "dw_knm": loads.dead.dw,
            "rn_knm": rn, "capacity_from": from, "outside_aashto_range": loads.outside, "ratings": ratings,
        }));
    }
    let summary = json!({ "bridge": b.id, "span_m": b.span_m, "road": road, "rsi": rsi, "share": a.share.name(), "load_cases": out });
    println!("{summary}");
    if std::io::stdout().is_terminal() {
        print!("{}", table(&summary));
    }
    Ok(0)
}

/// The rating as a text table.
fn table(s: &serde_json::Value) -> String {
    let mut t = format!(
        "bridge {} ({} m), road {}, share {}\n",
        s["bridge"],
        s["span_m"],
        s["road"]["class"].as_str().unwrap_or("?"),
        s["share"].as_str().unwrap_or("?")
    );
    t += &format!("{:>4} {:>6} {:<16} {:>6} {:>10} {:>10} {:>10}\n", "LC", "girder", "IM", "value", "LL+IM kNm", "inventory", "operating");
    for lc in s["load_cases"].as_array().into_iter().flatten() {
        for r in lc["ratings"].as_array().into_iter().flatten() {
            t += &format!(
                "{:>4} {:>6} {:<16} {:>6.3} {:>10.1} {:>10.3} {:>10.3}\n",
                lc["load_case"],
                lc["girder"],
                r["im"].as_str().unwrap_or(""),
                r["value"].as_f64().unwrap_or(f64::NAN),
                r["ll_im_knm"].as_f64().unwrap_or(f64::NAN),
                r["inventory"].as_f64().unwrap_or(f64::NAN),
                r["operating"].as_f64().unwrap_or(f64::NAN)
            );
        }
    }
    t
}

/// The modes stage's fields of bridge `id`, through the cache (`repro rate`, `repro simulate`).
pub(super) fn modes_of(plan: &Plan, store: &Store, id: u32) -> anyhow::Result<crate::study::BridgeData> {
    let walk = Walk { pipeline: &crate::stages::pipeline(), plan, store, progress: false };
    let reports = walk.walk(&["modes".to_string()], Mode::Execute).map_err(anyhow::Error::msg)?;
    let rep = &reports[0];
    if let crate::engine::State::Failed(e) = &rep.state {
        anyhow::bail!("stage modes failed: {e}");
    }
    let get = |n: &str| -> anyhow::Result<Table> {
        let a =
            rep.outputs.iter().find(|a| a.record.name == format!("{n}_b{id}")).ok_or_else(|| anyhow::anyhow!("the modes stage has no {n}_b{id}"))?;
        Ok(Table::from_parquet(&a.bytes)?)
    };
    Ok(crate::study::read_bridge(&get("deck")?, &get("girders")?, &get("spectrum")?)?)
}
