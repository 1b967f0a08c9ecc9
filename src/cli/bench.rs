//! `repro bench`: timings of the expensive stages, computed from the configuration without
//! the cache. Medians over repeats; the machines are shared, so read ratios, not absolutes.

use std::time::Instant;

use crate::plan::Plan;
use crate::stages::{modes_params, profiles_params};
use crate::study;
use crate::{stage_coupled as coupled, stage_modes as modes};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// What to time.
    #[arg(value_parser = ["modes", "coupled"])]
    what: String,
    /// Repeats per measurement (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// `coupled`: crossings integrated together, at most (the coupled stage's batch is the
    /// default; 1 times them one by one). The sample is the same whatever the value.
    #[arg(long, default_value_t = crate::stage_coupled::LANES as u64, value_parser = clap::value_parser!(u64).range(1..=10_000))]
    lanes: u64,
    /// `coupled`: also time the sample cut into 1..=N shards as `repro run --shard K/N` cuts
    /// the coupled stage (whole batches), each shard on its own, all threads: the per-shard
    /// times and the makespan on N such machines.
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..=64))]
    shards: Option<u64>,
}

/// `repro bench modes|coupled`.
pub fn run(env: &super::env::Env, a: &Args) -> anyhow::Result<i32> {
    let plan = env.plan()?;
    match a.what.as_str() {
        "modes" => modes_bench(&plan, a.repeat.max(1))?,
        "coupled" => coupled_bench(&plan, a.repeat.max(1), a.lanes as usize, a.shards.map(|n| n as usize))?,
        other => unreachable!("clap admits only the listed benches, not {other}"),
    }
    Ok(0)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn timed<T>(f: impl FnOnce() -> T) -> (f64, T) {
    let t0 = Instant::now();
    let out = f();
    (t0.elapsed().as_secs_f64(), out)
}

pub fn modes_bench(plan: &Plan, repeat: usize) -> anyhow::Result<()> {
    let params = modes_params(plan);
    let mut times = Vec::new();
    let mut dofs = 0;
    for _ in 0..repeat {
        let (t, r) = timed(|| modes::compute(&params));
        let (solved, _) = r.map_err(|e| anyhow::anyhow!("{e}"))?;
        dofs = solved.iter().map(|s| s.dofs).sum();
        times.push(t);
    }
    println!(
        "modes stage: {} bridges, {dofs} DOFs in all, {} threads: median {:.3} s over {repeat} runs (min {:.3}, max {:.3})",
        params.bridges.len(),
        rayon::current_num_threads(),
        median(times.clone()),
        times.iter().cloned().fold(f64::INFINITY, f64::min),
        times.iter().cloned().fold(0.0, f64::max),
    );
    // Mesh refinement of the largest bridge, one thread's work: how time grows with DOFs.
    let Some(big) = params.bridges.iter().max_by(|a, b| a.span_m.total_cmp(&b.span_m)).cloned() else { return Ok(()) };
    println!("mesh refinement, bridge {} (one bridge, one thread):", big.id);
    println!("  {:>6} {:>10} {:>8} {:>10} {:>9} {:>6}", "factor", "element_m", "dofs", "median_s", "f1_hz", "modes");
    let mut pts = Vec::new();
    for factor in [2.0, 1.414, 1.0, 0.707, 0.5] {
        let mut b = big.clone();
        b.element_length_m *= factor;
        b.element_width_m *= factor;
        let mut ts = Vec::new();
        let mut out = None;
        for _ in 0..repeat.max(1) {
            let (t, r) = timed(|| modes::solve(&params, &b, None));
            ts.push(t);
            out = Some(r.map_err(|e| anyhow::anyhow!("{e}"))?);
        }
        let s = out.expect("at least one run");
        let t = median(ts);
        println!("  {factor:>6.3} {:>10.3} {:>8} {t:>10.3} {:>9.4} {:>6}", b.element_length_m, s.dofs, s.modes[s.f1_index].freq_hz, s.modes.len());
        pts.push(((s.dofs as f64).ln(), t.ln()));
    }
    let n = pts.len() as f64;
    let (mx, my) = (pts.iter().map(|p| p.0).sum::<f64>() / n, pts.iter().map(|p| p.1).sum::<f64>() / n);
    let slope = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!("  time grows as DOFs^{slope:.2} over this range");
    Ok(())
}

/// Times the coupled crossings (no cache) as the coupled stage computes them: batched by bridge,
/// load case and speed, `lanes` at a time (the stage's `LANES` by default). The sample is the
/// first `LANES` crossings of every (bridge, load case, speed): for the paper, every crossing. Every crossing of a cell takes the same steps,
/// so crossings per second and the cost per step compare with a sample of one replicate per
/// cell (what this bench timed before the lanes). The crossings are built as the coupled stage
/// builds them (the study layer), from the same tables.
pub fn coupled_bench(plan: &Plan, repeat: usize, lanes: usize, shards: Option<usize>) -> anyhow::Result<()> {
    use rayon::prelude::*;
    let mp = modes_params(plan);
    let (solved, scale) = modes::compute(&mp).map_err(|e| anyhow::anyhow!("{e}"))?;
    let settings = crate::stages::settings(plan);
    let truck = plan.vehicle.truck.model();
    let profiles = profiles_params(plan);
    let all = crate::study::cells(&plan.design);
    // The first batch of every (bridge, load case, speed), in case order.
    let sample: Vec<_> = {
        let batch = coupled::batches(&all);
        let mut taken: std::collections::BTreeMap<u64, usize> = Default::default();
        all.iter()
            .zip(&batch)
            .filter(|(_, b)| {
                let n = taken.entry(**b).or_default();
                *n += 1;
                *n <= coupled::LANES
            })
            .map(|(c, _)| *c)
            .collect()
    };
    let mut bridges = std::collections::BTreeMap::new();
    for (s, k) in solved.iter().zip(&scale) {
        let (deck, girders, spectrum) = modes::tables_of(s, *k);
        let data = study::read_bridge(&deck, &girders, &spectrum)?;
        for &lc in &plan.design.load_cases {
            bridges.insert((s.id, lc), study::modal_bridge(&settings, &data, &truck, &settings.lanes(lc))?);
        }
    }
    let profiles: Vec<_> = sample.iter().map(|c| study::profile_of(&profiles.spec(c), plan.seed, &c.id())).collect();
    let steps_of = |c: &study::Cell| {
        let mb = &bridges[&(c.bridge, c.load_case)];
        let v = c.speed_kmh / 3.6;
        let f1 = mb.omega[0] / (2.0 * std::f64::consts::PI);
        ((settings.approach_m + mb.span_m + truck.length_m()) / v + settings.free_vibration_periods / f1) / settings.dt_s
    };
    let steps: f64 = sample.iter().map(steps_of).sum();
    // Batched as the coupled stage batches them: the cells of one bridge, load case and speed.
    let all_ix: Vec<usize> = (0..sample.len()).collect();
    let chunks = crate::engine::batches_of(&coupled::batches(&sample), &all_ix, lanes);
    let run = |chunks: &[Vec<usize>]| -> anyhow::Result<crate::coupled::Work> {
        let r = chunks
            .par_iter()
            .map(|ix| {
                let c = &sample[ix[0]];
                let roads: Vec<_> = ix.iter().map(|&i| profiles[i].clone()).collect();
                let (rs, w) = coupled::run_cases(&settings, &bridges[&(c.bridge, c.load_case)], &truck, c, &roads);
                rs.into_iter().collect::<Result<Vec<_>, _>>().map(|_| w)
            })
            .collect::<Result<Vec<_>, _>>();
        let mut work = crate::coupled::Work::default();
        for w in r.map_err(|e| anyhow::anyhow!("{e}"))? {
            work.add(&w);
        }
        Ok(work)
    };
    let mut times = Vec::new();
    let mut work = crate::coupled::Work::default();
    for _ in 0..repeat {
        let (t, w) = timed(|| run(&chunks));
        work = w?;
        times.push(t);
    }
    let t = median(times);
    let threads = rayon::current_num_threads();
    let all_steps: f64 = all.iter().map(steps_of).sum();
    println!(
        "coupled: {} crossings (the first {} of every bridge, load case and speed, in {} batches of up to {lanes}), {threads} threads, median {t:.3} s over {repeat} runs",
        sample.len(),
        coupled::LANES,
        chunks.len()
    );
    println!(
        "  {:.0} crossings/s; {:.2} us per time step per thread ({:.0} steps in all)",
        sample.len() as f64 / t,
        t * threads as f64 / steps * 1e6,
        steps
    );
    println!("  last run: {}", work.summary());
    println!("  the whole design ({} crossings, {:.2e} steps): about {:.1} s of crossings cold", all.len(), all_steps, t * all_steps / steps);
    if let Some(n) = shards {
        shard_bench(&sample, lanes, n, repeat, |c: &[Vec<usize>]| run(c).map(|_| ()))?;
    }
    Ok(())
}

/// The sample cut by `repro run --shard K/N`'s rule ([`crate::engine::Shard::select_batches`]:
/// whole batches, the shards' crossings within one batch of each other), for N = 1..=`n`; the
/// rule ranks by case id here, by cache key in the stage, so the batches dealt differ but not
/// their sizes. Each shard's batches are timed alone (median of `repeat`); the makespan is the
/// slowest shard: the stage's wall time on N machines like this one.
fn shard_bench(
    sample: &[study::Cell],
    lanes: usize,
    n: usize,
    repeat: usize,
    run: impl Fn(&[Vec<usize>]) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let keys: Vec<String> = sample.iter().map(study::Cell::id).collect();
    let batch = coupled::batches(sample);
    println!("  shards (each alone, {} threads; whole batches of up to {lanes}):", rayon::current_num_threads());
    println!("  {:>6} {:>5} {:>9} {:>9} {:>10} {:>12}", "shards", "shard", "crossings", "batches", "median_s", "crossings/s");
    let mut one = f64::NAN;
    for shards in 1..=n {
        let mut makespan: f64 = 0.0;
        for k in 1..=shards {
            let mine = crate::engine::Shard::new(k, shards).expect("1 <= k <= shards").select_batches(&keys, &batch, lanes);
            // The shard's cases batched as the stage batches what it is given.
            let ix: Vec<usize> = (0..sample.len()).filter(|&i| mine[i]).collect();
            let own = crate::engine::batches_of(&batch, &ix, lanes);
            let crossings: usize = own.iter().map(Vec::len).sum();
            let mut ts = Vec::new();
            for _ in 0..repeat {
                let (t, r) = timed(|| run(&own));
                r?;
                ts.push(t);
            }
            let t = median(ts);
            makespan = makespan.max(t);
            println!("  {shards:>6} {k:>5} {crossings:>9} {:>9} {t:>10.3} {:>12.0}", own.len(), crossings as f64 / t);
        }
        if shards == 1 {
            one = makespan;
        }
        println!("  {shards:>6} makespan {makespan:.3} s: {:.2}x one machine", one / makespan);
    }
    Ok(())
}
