//! CalculiX as an independent peer of the bridge model: `repro export-mesh`'s deck, solved by
//! `ccx`, against this crate's `uncalibrated_freq_hz` (the modes stage's own solve).
//!
//! Runs only where `ccx` is installed (CI installs it: `.ci/install-calculix.sh`); elsewhere it
//! says so and passes. `REPRO_CALCULIX_BRIDGES=1,2,...,7` compares other bridges (printed table).

use std::path::{Path, PathBuf};
use std::process::Command;

use repro::bridge::calculix::{dat_frequencies, input_deck};
use repro::plan::Plan;
use repro::stage_modes as modes;

/// Modes compared, and the tolerance on each (relative).
const MODES: usize = 10;
const TOLERANCE: f64 = 0.03;

fn ccx_installed() -> bool {
    Command::new("ccx").arg("-v").output().is_ok()
}

fn work_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("repro-calculix-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `ccx` on `dir/job.inp` and returns the frequencies (Hz) of its .dat file.
fn run_ccx(dir: &Path, job: &str) -> Vec<f64> {
    let out = Command::new("ccx").arg(job).current_dir(dir).env("OMP_NUM_THREADS", "2").output().unwrap();
    let f = dat_frequencies(&std::fs::read_to_string(dir.join(format!("{job}.dat"))).unwrap_or_default());
    assert!(
        !f.is_empty(),
        "ccx wrote no eigenvalues for {job}: {}",
        String::from_utf8_lossy(&out.stdout).lines().filter(|l| l.contains("ERROR")).collect::<Vec<_>>().join("; ")
    );
    f
}

#[test]
fn calculix_matches_the_first_ten_modes_of_bridges_2_and_5() {
    if !ccx_installed() {
        assert!(std::env::var_os("REPRO_REQUIRE_CCX").is_none(), "REPRO_REQUIRE_CCX is set (.ci/run) and ccx (CalculiX) is not installed");
        println!("SKIPPED: ccx (CalculiX) is not installed; `apt-get install calculix-ccx` runs this comparison (REPRO_REQUIRE_CCX=1 makes this a failure)");
        return;
    }
    let plan = Plan::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/pipeline.toml"))).unwrap();
    let ids: Vec<u32> = match std::env::var("REPRO_CALCULIX_BRIDGES") {
        Ok(v) => v.split(',').map(|s| s.trim().parse().unwrap()).collect(),
        Err(_) => vec![2, 5],
    };
    let mut worst: f64 = 0.0;
    let params = repro::stages::modes_params(&plan);
    for id in ids {
        let b = plan.bridge(id).unwrap();
        let spec = repro::bridge::plan::bridge_spec(b, &plan.modes);
        // The modes stage's solve, before calibration: `uncalibrated_freq_hz`.
        let ours = modes::solve(&params, b, None).unwrap();
        let dir = work_dir(&format!("b{id}"));
        std::fs::write(dir.join("bridge.inp"), input_deck(&spec, &spec.mesh(), &format!("bridge {id}"), MODES + 2)).unwrap();
        let theirs = run_ccx(&dir, "bridge");
        let _ = std::fs::remove_dir_all(&dir);
        assert!(theirs.len() >= MODES, "bridge {id}: ccx found {} modes", theirs.len());
        // Matched by order: mode i here against mode i there (both sorted by frequency).
        for (i, m) in ours.modes.iter().take(MODES).enumerate() {
            let d = theirs[i] / m.freq_hz - 1.0;
            println!(
                "bridge {id} mode {:>2} {:<17} ours {:>8.3} Hz  CalculiX {:>8.3} Hz  {:+.2} %",
                i + 1,
                m.kind.name(),
                m.freq_hz,
                theirs[i],
                100.0 * d
            );
            worst = worst.max(d.abs());
        }
    }
    assert!(worst < TOLERANCE, "largest difference {:.2} % (tolerance {} %)", 100.0 * worst, 100.0 * TOLERANCE);
}
