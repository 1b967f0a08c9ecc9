//! The real `repro` binary in a temporary directory: what a user sees.

use std::path::PathBuf;

use crate::common::{files, Dir, Out};

const SMALL: &str = r#"
seed = 7
[design]
main_bridges = [1]
validation_bridges = []
load_cases = [1]
speeds_kmh = [30, 60]
road_classes = ["good", "poor"]
replicates = 2
[road]
convention = "omega-table"
n1_cycle_per_m = 0.01
n2_cycle_per_m = 3.0
bands = 200
spacing_m = 0.05
approach_m = 30.0
lead_m = 15.0
run_out_m = 40.0
sample_replicates = 1
periodogram_points = 256
[modes]
cutoff_hz = 40.0
min_modes = 6
max_modes = 60
support_penalty = 1e4
drilling_factor = 1e-3
tolerance = 1e-10
[coupled]
dt_s = 0.002
damping_ratio = 0.02                    # [choice] eta of every mode
free_vibration_periods = 1.0            # [choice] run on for one period of the first mode after the last axle leaves
static_correction = true                # [choice] add the truncated modes' static response (mode acceleration)
lane_centres_m = [1.83, -1.83]          # [inferred] two 3.66 m lanes centred on the deck; lane 1 (girder 4/5 side) is Load Case I
history_case = "b1-lc1-v30-good-r1"      # the crossing kept whole: results/crossing_sample.parquet

# The HS20-44 truck [paper] Table 2, 3D, 11 DOF; geometry [inferred] docs/PARAMETERS.md: tractor CG at
# x = 0, front axle at +L1, drive axle at -L2, fifth wheel at -L5, trailer CG at -(L5 + L6), rear
# axle L4 behind the trailer CG; springs, dampers and tyres per side at +-B.
[vehicle]
name = "HS20-44"
gravity_m_s2 = 9.81

[[vehicle.bodies]]
name = "tractor"
mass_kg = 2612.0
pitch_inertia_kg_m2 = 2022.0
roll_inertia_kg_m2 = 8544.0
x_m = 0.0

[[vehicle.bodies]]
name = "trailer"
mass_kg = 26113.0
pitch_inertia_kg_m2 = 33153.0           # [paper] as labelled (smaller than roll: odd; see configs/)
roll_inertia_kg_m2 = 181216.0
x_m = -4.553                            # -(L5 + L6) = -(2.215 + 2.338)
pivot = { body = "tractor", x_m = -2.215 }   # fifth wheel, L5 behind the tractor CG

[[vehicle.axles]]
name = "front"
body = "tractor"
x_m = 1.698                             # L1
mass_kg = 490.0
half_track_m = 1.1                      # B [inferred] half the wheel track
suspension_stiffness_n_per_m = 242604.0
suspension_damping_ns_per_m = 2190.0
tyre_stiffness_n_per_m = 875082.0
tyre_damping_ns_per_m = 2000.0
# roll_inertia_kg_m2 defaults to mass B^2 / 3 [choice]

[[vehicle.axles]]
name = "drive"
body = "tractor"
x_m = -2.569                            # -L2
mass_kg = 808.0
half_track_m = 1.1
suspension_stiffness_n_per_m = 1903172.0
suspension_damping_ns_per_m = 7882.0
tyre_stiffness_n_per_m = 3503307.0
tyre_damping_ns_per_m = 2000.0

[[vehicle.axles]]
name = "rear"
body = "trailer"
x_m = -6.836                            # -(L5 + L6 + L4) = -(2.215 + 2.338 + 2.283)
mass_kg = 653.0
half_track_m = 1.1
suspension_stiffness_n_per_m = 1969034.0
suspension_damping_ns_per_m = 7182.0
tyre_stiffness_n_per_m = 3507429.0
tyre_damping_ns_per_m = 2000.0
[statistics]
intervals = 10                          # [paper] histogram intervals of the chi-square test
level = 0.99                            # [paper] threshold chi2(0.99, 10 - 1 - 2) = 18.48
fit = "moments"                         # [choice] or "maximum-likelihood"
interval_scheme = "equal-width"         # [choice] between the sample's min and max; or "equal-probability"

[confidence]
rsi = { very_good = 0.7, good = 1.0, average = 1.5, poor = 3.0, very_poor = 6.0 }
[figures]
mode_shapes_bridge = 1
modes_shown = 4

[reliability]
target_beta = 3.5
resistance = { distribution = "log-normal", bias = 1.05, cov = 0.075 }
resistance_factor = 1.0
girder_weight = { distribution = "normal", bias = 1.03, cov = 0.08 }
deck_weight = { distribution = "normal", bias = 1.05, cov = 0.10 }
wearing_surface = { distribution = "normal", bias = 1.00, cov = 0.25 }
live_load = { distribution = "normal", bias = 1.25, cov = 0.12 }
wearing_surface_thickness_m = 0.089
wearing_surface_unit_weight_kn_m3 = 22.0
barrier_width_m = 0.46
monte_carlo_samples = 2000
monte_carlo_level = 0.95
[rating]
gamma_dc = 1.25
gamma_dw = 1.50
gamma_ll_inventory = 1.75
gamma_ll_operating = 1.35
condition_factor = 1.0
system_factor = 1.0
designed_with = "aashto-lrfd"

[bridge_defaults]
girders = 5
girder_spacing_m = 2.13
deck_width_m = 10.67
deck_thickness_m = 0.20
girder_e_pa = 30e9
deck_e_pa = 25e9
density_kg_m3 = 2400.0
poisson = 0.2
diaphragm_thickness_m = 0.25
diaphragm_clearance_m = 0.15
barrier_mass_kg_per_m = 480.0
element_length_m = 1.5
element_width_m = 1.1
[[bridges]]
id = 1
span_m = 9.14
girder_type = "II"
intermediate_diaphragms = 0
calibrate_f1_hz = 15.51
"#;

fn results(d: &Dir) -> Vec<(String, Vec<u8>)> {
    ["profiles_sample.parquet", "profiles_stats.parquet"].iter().map(|f| (f.to_string(), d.read(&format!("results/{f}")))).collect()
}

#[test]
fn run_all_completes_and_a_second_run_is_fresh() {
    let d = Dir::new(SMALL);
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    for stage in ["modes", "profiles", "coupled", "response", "impact", "distribution", "confidence", "reliability", "figures", "report"] {
        assert!(o.stdout().contains(&format!("{stage:<13} computed")), "{stage}: {}", o.all());
    }
    // The reliability study's files, every FORM row with its Monte Carlo check.
    let rel = repro::engine::Table::from_parquet(&d.read("results/reliability.parquet")).unwrap();
    assert_eq!(rel.height(), 2 * 3 * 2, "1 bridge, 1 load case, 2 classes, 3 design IMs, 2 shares");
    assert!(rel.f64s("beta_mc").unwrap().iter().all(|b| b.is_finite()));
    let inputs = repro::engine::Table::from_parquet(&d.read("results/reliability_inputs.parquet")).unwrap();
    assert_eq!(inputs.height(), 6 * rel.height());
    assert!(d.read("results/rating.parquet").len() > 100 && d.read("figures/reliability.png").len() > 1000);
    assert!(String::from_utf8(d.read("results/REPORT.md")).unwrap().contains("the reliability index of the proposed IM"));
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert_eq!(o.stdout().lines().filter(|l| l.ends_with(" fresh")).count(), 10, "{}", o.all());
    let o = d.run(&["run", "profiles"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert_eq!(o.stdout().trim(), "profiles      fresh");
    let manifest: serde_json::Value = serde_json::from_slice(&d.read("results/manifest.json")).unwrap();
    let rec = &manifest["files"]["results/profiles_stats.parquet"];
    assert_eq!(rec["stage"], "profiles");
    assert_eq!(rec["params"]["road"]["bands"], 200);
    // Nothing volatile in the manifest: a rerun of the same code changes no committed byte.
    let keys: Vec<&String> = rec.as_object().unwrap().keys().collect();
    assert_eq!(keys, ["crate_version", "hash", "key", "params", "stage"], "{rec}");
    // The provenance goes to the run log beside the cache, one line per publish.
    let log = String::from_utf8(d.read("cache/runs.jsonl")).unwrap();
    let first: serde_json::Value = serde_json::from_str(log.lines().next().unwrap()).unwrap();
    assert!(first["unix_time_s"].as_u64().unwrap() > 1_700_000_000 && first["files"].as_array().unwrap().len() > 10, "{first}");
    assert!(first.get("git_commit").is_some() && first.get("host").is_some(), "{first}");
    // The page of the run, made after the publish from the published files: the report in it,
    // and the manifest it was made from recorded, so status tells a stale page.
    let page = String::from_utf8(d.read("results/index.html")).unwrap();
    assert!(page.contains("<meta name=\"repro-source\" content=\"manifest.json=") && page.contains("id=\"check-0\""), "{page}");
    assert!(page.contains("the reliability index of the proposed IM") && !page.contains("<script"), "the report, and no script");
    assert_eq!(d.run(&["status"]).code(), 0);
    // A study written beside the run after the page: the page is stale until a run writes it anew.
    d.write("results/SENSITIVITY.md", "# Sensitivity of the paper's conclusions\n\nA study written later.\n");
    let o = d.run(&["status"]);
    assert!(o.code() == 1 && o.stderr().contains("index.html: made before SENSITIVITY.md was written"), "{}", o.all());
    assert_eq!(d.run(&["run", "all"]).code(), 0);
    assert_eq!(d.run(&["status"]).code(), 0);
    let page = String::from_utf8(d.read("results/index.html")).unwrap();
    assert!(page.contains("A study written later.") && page.contains("href=\"#sensitivity\""), "the study in the page");
    d.write("results/SENSITIVITY.md", "# Sensitivity\n\nchanged\n");
    let o = d.run(&["status"]);
    assert!(o.code() == 1 && o.stderr().contains("made from another SENSITIVITY.md"), "{}", o.all());
}

#[test]
fn dry_run_exit_code_says_whether_anything_would_run() {
    let d = Dir::new(SMALL);
    let o = d.run(&["run", "profiles", "--dry-run"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stdout().contains("missing"), "{}", o.all());
    assert!(!d.path().join("results").exists() && !d.path().join("cache").exists(), "a dry run writes nothing");
    d.run(&["run", "profiles"]);
    assert_eq!(d.run(&["run", "profiles", "--dry-run"]).code(), 0);
}

#[test]
fn a_changed_parameter_is_named_by_status_and_explain() {
    let d = Dir::new(SMALL);
    d.run(&["run", "profiles"]);
    d.write("pipeline.toml", &SMALL.replace("bands = 200", "bands = 100"));
    let o = d.run(&["status"]);
    assert!(o.stdout().contains("profiles      stale: parameter road.bands: 200 -> 100"), "{}", o.all());
    assert!(o.stdout().contains("modes         missing (never run)"), "{}", o.all());
    assert!(o.stdout().contains("coupled       waiting for modes"), "{}", o.all());
    let o = d.run(&["explain", "profiles"]);
    assert!(o.stdout().contains("- parameter road.bands: 200 -> 100"), "{}", o.all());
    let o = d.run(&["why", "profiles"]);
    assert!(o.stdout().contains("road.bands"), "{}", o.all());
    let o = d.run(&["run", "profiles"]);
    assert!(o.stdout().contains("computed"), "{}", o.all());
    assert!(d.run(&["explain", "profiles"]).stdout().contains("fresh"));
}

#[test]
fn a_corrupted_cache_object_is_detected_and_recomputed() {
    let d = Dir::new(SMALL);
    d.run(&["run", "profiles"]);
    let before = results(&d);
    let objects: Vec<PathBuf> = files(&d.path().join("cache/objects"));
    assert!(!objects.is_empty());
    for (i, p) in objects.iter().enumerate() {
        let mut b = std::fs::read(p).unwrap();
        if i % 2 == 0 {
            b.truncate(b.len() / 2);
        } else {
            let n = b.len() / 2;
            b[n] ^= 0xff;
        }
        std::fs::write(p, b).unwrap();
    }
    std::fs::remove_dir_all(d.path().join("results")).unwrap();
    let o = d.run(&["run", "profiles"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stderr().contains("damaged cache entry not used"), "{}", o.all());
    assert!(o.stdout().contains("computed"), "{}", o.all());
    assert_eq!(results(&d), before);
}

#[test]
fn jobs_1_and_jobs_2_give_byte_identical_results() {
    let (a, b) = (Dir::new(SMALL), Dir::new(SMALL));
    assert_eq!(a.run(&["--jobs", "1", "run", "all"]).code(), 0);
    assert_eq!(b.run(&["run", "all", "--jobs", "2"]).code(), 0);
    let files: Vec<String> = std::fs::read_dir(a.path().join("results"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|f| f.ends_with(".parquet") || f.ends_with(".md"))
        .collect();
    assert!(files.len() >= 14, "{files:?}");
    for f in files {
        assert_eq!(a.read(&format!("results/{f}")), b.read(&format!("results/{f}")), "{f} differs between --jobs 1 and 2");
    }
}

#[test]
fn two_concurrent_runs_on_one_cache_both_finish() {
    let d = Dir::new(&SMALL.replace("replicates = 2", "replicates = 40"));
    let spawned: Vec<_> = (0..2).map(|_| d.cmd(&["run", "profiles"]).stdout(std::process::Stdio::null()).spawn().unwrap()).collect();
    for mut c in spawned {
        assert!(c.wait().unwrap().success());
    }
    let o = d.run(&["run", "profiles"]);
    assert_eq!(o.stdout().trim(), "profiles      fresh", "{}", o.all());
}

#[test]
fn a_run_killed_mid_way_leaves_a_cache_that_a_later_run_can_trust() {
    let config = SMALL.replace("replicates = 2", "replicates = 400");
    let reference = Dir::new(&config);
    assert_eq!(reference.run(&["run", "profiles"]).code(), 0);
    let d = Dir::new(&config);
    for delay_ms in [50u64, 200, 400] {
        let mut child = d.cmd(&["run", "profiles"]).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = child.kill();
        let _ = child.wait();
    }
    let o = d.run(&["run", "profiles"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert_eq!(results(&d), results(&reference));
}

#[test]
fn diff_names_parameters_stages_and_rows() {
    let d = Dir::new(SMALL);
    d.write("b.toml", &SMALL.replace("\"omega-table\"", "\"iso8608\""));
    let o = d.run(&["diff", "pipeline.toml", "b.toml"]);
    let out = o.stdout();
    assert!(out.contains("road.convention: \"omega-table\" -> \"iso8608\""), "{}", o.all());
    assert!(out.contains("road.phi_n0_m3.good: 4e-6 -> "), "{}", o.all());
    assert!(out.contains("profiles      differs: parameter road.convention"), "{}", o.all());
    assert!(out.contains("modes         same key: computed once, shared"), "{}", o.all());
    assert!(out.contains("coupled       differs: ") && out.contains("upstream artifact profiles/specs changed"), "{}", o.all());
    assert!(out.contains("profiles_stats.parquet: 2 of 2 rows differ"), "{}", o.all());
    assert!(out.contains("road_class=good: phi_n0_m3 4.00000e-6 -> 2.52662e-5 (+531.655%)"), "{}", o.all());
    // The same config on both sides shares everything.
    let o = d.run(&["diff", "pipeline.toml", "pipeline.toml"]);
    assert!(o.stdout().contains("profiles      same key"), "{}", o.all());
    assert!(o.stdout().contains("profiles_stats.parquet: identical"), "{}", o.all());
}

#[test]
fn gc_removes_what_the_config_does_not_reach() {
    let d = Dir::new(SMALL);
    d.write("b.toml", &SMALL.replace("bands = 200", "bands = 150"));
    d.run(&["run", "profiles"]);
    d.run(&["--config", "b.toml", "run", "profiles"]);
    let n = files(&d.path().join("cache")).len();
    let o = d.run(&["gc", "--dry-run"]);
    assert!(o.stdout().contains("would remove"), "{}", o.all());
    assert_eq!(files(&d.path().join("cache")).len(), n, "a dry run removes nothing");
    let o = d.run(&["gc"]);
    assert!(o.stdout().contains("removed"), "{}", o.all());
    assert!(files(&d.path().join("cache")).len() < n);
    assert_eq!(d.run(&["run", "profiles"]).stdout().trim(), "profiles      fresh");
    assert!(d.run(&["--config", "b.toml", "run", "profiles"]).stdout().contains("computed"));
    // Both configs keep both.
    let o = d.run(&["gc", "pipeline.toml", "b.toml"]);
    assert!(o.stdout().contains("removed 0 files"), "{}", o.all());
}

/// Bad configurations: each gives exit code 2, names the key, and writes nothing.
#[test]
fn bad_configs_are_refused_with_the_key_named_and_nothing_written() {
    let table: &[(&str, &str, &str)] = &[
        ("[road]", "[road]\ncolour = \"red\"", "unknown field `colour`"),
        ("bands = 200\n", "", "missing field `bands`"),
        ("spacing_m = 0.05", "spacing_m = 0.5", "`road.spacing_m` = 0.5: too coarse"),
        ("n1_cycle_per_m = 0.01", "n1_cycle_per_m = 5.0", "`road.n1_cycle_per_m` = 5: must be below"),
        ("n2_cycle_per_m = 3.0", "n2_cycle_per_m = nan", "`road.n2_cycle_per_m` = NaN: must be a finite number"),
        ("speeds_kmh = [30, 60]", "speeds_kmh = [30, inf]", "`design.speeds_kmh[1]` = inf"),
        ("speeds_kmh = [30, 60]", "speeds_kmh = [-30]", "`design.speeds_kmh[0]` = -30"),
        ("[\"good\", \"poor\"]", "[\"excellent\"]", "unknown variant `excellent`"),
        ("bands = 200", "bands = -5", "`road.bands` = -5"),
        ("bands = 200", "bands = 0", "`road.bands` = 0"),
        ("main_bridges = [1]", "main_bridges = [9]", "`design.main_bridges` = 9"),
        ("\"omega-table\"", "\"explicit\"\nphi_n0_m3 = { good = -1e-6, poor = 1e-6 }", "`road.phi_n0_m3.good` = -1e-6"),
        ("\"omega-table\"", "\"explicit\"\nphi_n0_m3 = { good = 1e-6 }", "`road.phi_n0_m3.poor` = (missing)"),
        ("\"omega-table\"", "\"iso\"", "`road.convention` = \"iso\""),
        ("load_cases = [1]", "load_cases = [3]", "`design.load_cases` = [3]"),
        ("replicates = 2", "replicates = 0", "`design.replicates` = 0"),
        ("span_m = 9.14", "span_m = 0.0", "`bridges[0].span_m` = 0"),
        ("seed = 7", "seed = \"abc\"", "invalid type"),
        ("periodogram_points = 256", "periodogram_points = 300", "`road.periodogram_points` = 300: must be a power of two"),
        ("periodogram_points = 256", "periodogram_points = 4096", "must not exceed the"),
        ("girder_type = \"II\"", "girder_type = \"VII\"", "`bridges[0].girder_type` = \"VII\": must be one of"),
        ("girders = 5", "girders = 0", "`bridges[0].girders` = 0"),
        ("deck_thickness_m = 0.20", "deck_thickness_m = -0.2", "`bridges[0].deck_thickness_m` = -0.2"),
        ("span_m = 9.14", "span_m = 9.14\nspan_x = 1", "unknown field `span_x`"),
        ("intermediate_diaphragms = 0", "intermediate_diaphragms = 5", "`bridges[0].intermediate_diaphragms` = 5: does not fit"),
        ("element_length_m = 1.5", "element_length_m = 4.0", "`bridges[0].element_length_m` = 4: too coarse"),
        ("deck_width_m = 10.67", "deck_width_m = 8.0", "`bridges[0].deck_width_m` = 8: must exceed"),
        ("calibrate_f1_hz = 15.51", "calibrate_like = 3", "`bridges[0].calibrate_like` = 3"),
        ("min_modes = 6", "min_modes = 0", "`modes.min_modes` = 0"),
        ("max_modes = 60", "max_modes = 2", "`modes.max_modes` = 2"),
        ("girder_e_pa = 30e9", "girder_e_pa = nan", "`bridges[0].girder_e_pa` = NaN"),
        ("interval_scheme = \"equal-width\"", "interval_scheme = \"equal-width\"\nmin_expected = -1.0\n#", "`statistics.min_expected` = -1"),
        ("fit = \"moments\"", "fit = \"median\"", "unknown variant `median`"),
        // The reliability study's statistics and the rating's capacity.
        ("bias = 1.05, cov = 0.075", "bias = 1.05, cov = 0.0", "`reliability.resistance.cov` = 0"),
        ("bias = 1.25, cov = 0.12", "bias = 0.0, cov = 0.12", "`reliability.live_load.bias` = 0"),
        ("distribution = \"log-normal\", bias = 1.05", "distribution = \"gamma\", bias = 1.05", "unknown variant `gamma`"),
        (
            "span_m = 9.14",
            "span_m = 9.14\nmoment_capacity_knm = 50.0",
            "`bridges[0].moment_capacity_knm` = 50: must exceed the heaviest girder's dead-load moment",
        ),
        ("monte_carlo_level = 0.95", "monte_carlo_level = 1.5", "`reliability.monte_carlo_level` = 1.5"),
    ];
    for (from, to, want) in table {
        assert!(SMALL.contains(from), "test table: {from:?} not in the config");
        let d = Dir::new(&SMALL.replacen(from, to, 1));
        for args in [&["run", "all"][..], &["status"], &["run", "profiles", "--dry-run"]] {
            let o = d.run(args);
            assert_eq!(o.code(), 2, "{to:?} {args:?}: {}", o.all());
            assert!(o.stderr().contains(want), "{to:?}: expected {want:?} in\n{}", o.all());
        }
        let left: Vec<_> = std::fs::read_dir(d.path()).unwrap().flatten().map(|e| e.file_name()).collect();
        assert_eq!(left, vec![std::ffi::OsString::from("pipeline.toml")], "{to:?}: nothing may be written");
    }
    let d = Dir::new(SMALL);
    let o = d.run(&["run", "nosuchstage"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("unknown stage `nosuchstage`"), "{}", o.all());
    let o = d.run(&["--config", "missing.toml", "run"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("missing.toml"), "{}", o.all());
    assert_eq!(d.run(&["--jobs", "0", "run"]).code(), 2);
}

#[test]
fn export_mesh_writes_a_calculix_deck_and_refuses_unknown_bridges() {
    let d = Dir::new(SMALL);
    let o = d.run(&["export-mesh", "--bridge", "1", "b1.inp"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let text = String::from_utf8(d.read("b1.inp")).unwrap();
    for k in ["*NODE", "*ELEMENT, TYPE=S4", "*ELEMENT, TYPE=B31, ELSET=GIRDERS", "*BOUNDARY", "*FREQUENCY"] {
        assert!(text.contains(k), "missing {k}");
    }
    let o = d.run(&["export-mesh", "--bridge", "9", "b9.inp"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("--bridge 9: no such bridge"), "{}", o.all());
    assert!(!d.path().join("b9.inp").exists());
}

#[test]
fn an_added_speed_computes_only_the_new_crossings() {
    let d = Dir::new(SMALL);
    assert!(d.run(&["run", "coupled"]).stdout().contains("8 of 8 cases computed"));
    d.write("pipeline.toml", &SMALL.replace("speeds_kmh = [30, 60]", "speeds_kmh = [30, 60, 90]"));
    let o = d.run(&["run", "coupled"]);
    assert!(o.stdout().contains("coupled       computed") && o.stdout().contains("4 of 12 cases computed, 8 cached"), "{}", o.all());
    assert!(o.stdout().contains("modes         fresh"), "{}", o.all());
}

#[test]
fn bad_vehicle_and_coupled_keys_are_named() {
    let table: &[(&str, &str, &str)] = &[
        ("body = \"trailer\"", "body = \"semi\"", "`vehicle.axles[2].body` = \"semi\": must be one of the bodies: tractor, trailer"),
        ("mass_kg = 490.0", "mass_kg = -490.0", "`vehicle.axles[0].mass_kg` = -490"),
        ("pivot = { body = \"tractor\", x_m = -2.215 }", "", "`vehicle.bodies[1].pivot` = (missing)"),
        ("dt_s = 0.002", "dt_s = 0.0", "`coupled.dt_s` = 0"),
        ("lane_centres_m = [1.83, -1.83]", "lane_centres_m = []", "`coupled.lane_centres_m` = []"),
        ("lead_m = 15.0", "lead_m = 5.0", "`road.lead_m` = 5: must be at least the vehicle's length"),
        (
            "speeds_kmh = [30, 60]",
            "speeds_kmh = [30, 150]",
            "`coupled.dt_s` = 0.002: must be at most 1.6000e-3 s: 5 steps a period of the road band v n2 = 125.0 Hz",
        ),
    ];
    for (from, to, want) in table {
        assert!(SMALL.contains(from), "test table: {from:?} not in the config");
        let d = Dir::new(&SMALL.replacen(from, to, 1));
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 2, "{to:?}: {}", o.all());
        assert!(o.stderr().contains(want), "{to:?}: expected {want:?} in\n{}", o.all());
    }
    // A time step too coarse for the truck's highest frequency (35.7 Hz; the road band v n2 at
    // 60 km/h allows 4 ms): refused by the configuration, with the allowed maximum.
    let d = Dir::new(&SMALL.replace("dt_s = 0.002", "dt_s = 0.01"));
    let o = d.run(&["run", "coupled"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(
        o.stderr().contains("`coupled.dt_s` = 0.01") && o.stderr().contains("must be at most 3.5009e-3 s: 8 steps a period of the vehicle"),
        "{}",
        o.all()
    );
    // Fine for the road but too coarse for the bridge's modes: the stage stops before any
    // crossing, naming the key, and nothing is cached.
    let d = Dir::new(&SMALL.replace("dt_s = 0.002", "dt_s = 0.0035"));
    let o = d.run(&["run", "coupled"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stderr().contains("too coarse") && o.stderr().contains("coupled.dt_s = 0.0035"), "{}", o.all());
    assert!(!d.path().join("cache/cases/coupled").exists(), "nothing cached for failed cases");
}

#[test]
fn simulate_runs_one_crossing_and_reports_json() {
    let d = Dir::new(SMALL);
    let case = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/beam_moving_force.toml")).unwrap();
    d.write("case.toml", &case);
    let o = d.run(&["simulate", "case.toml", "--out", "sim"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let j: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    let pl3 = 1e5 * 20f64.powi(3) / (48.0 * 1.05e10);
    assert!((j["rs_m"].as_f64().unwrap() / pl3 - 1.0).abs() < 1e-6, "{j}");
    assert!(j["im"].as_f64().unwrap() > 0.0 && j["girder"] == 1);
    assert!(d.path().join("sim/history.parquet").exists() && d.path().join("sim/deflection.png").exists());
    assert!(crate::common::assert_print_ready(&d.path().join("sim")) > 0);
    // A pipeline bridge reproduces the pipeline's own crossing.
    d.write(
        "b1.toml",
        "[bridge]\nkind = \"pipeline\"\nid = 1\n[vehicle]\nkind = \"hs20\"\n[run]\nspeed_kmh = 30\nroad_class = \"good\"\nreplicate = 2\n",
    );
    let o = d.run(&["simulate", "b1.toml", "--out", "sim1"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let j: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    d.run(&["run", "coupled"]);
    let t = repro::engine::Table::from_parquet(&d.read("results/coupled.parquet")).unwrap();
    let row = (0..t.height())
        .find(|&i| {
            t.f64s("speed_kmh").unwrap()[i] == 30.0
                && t.strs("road_class").unwrap()[i] == "good"
                && t.i64s("replicate").unwrap()[i] == 2
                && t.i64s("girder").unwrap()[i] == j["girder"].as_i64().unwrap()
        })
        .unwrap();
    assert_eq!(t.f64s("rd_m").unwrap()[row], j["rd_m"].as_f64().unwrap());
    // Bad input: exit 2 naming the key.
    d.write("bad.toml", &case.replace("speed_m_s = 25.0", "speed_m_s = -25.0"));
    let o = d.run(&["simulate", "bad.toml"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("`run.speed_m_s` = -25"), "{}", o.all());
    d.write("bad2.toml", &case.replace("kind = \"beam\"", "kind = \"arch\""));
    assert_eq!(d.run(&["simulate", "bad2.toml"]).code(), 2);
}

#[test]
fn verify_compares_with_the_paper_and_exact_checks_hold() {
    // The small design has one main bridge and no check bridges: the table-6 and pooled rows
    // are absent, the formula checks (Eq. 11, the threshold) still hold.
    let d = Dir::new(&SMALL.replace("replicates = 2", "replicates = 3").replace("speeds_kmh = [30, 60]", "speeds_kmh = [30, 60, 90, 120]"));
    let o = d.run(&["verify"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let out = o.stdout();
    assert!(out.contains("formula checks: 11 passed, 0 failed"), "{}", o.all());
    assert!(out.contains("Eq. 11 proposed IM, bridges 1, very_poor"), "{}", o.all());
    // The three kinds are printed apart, in this order, and every check is in one of them.
    let (r, f, c) = (out.find("reproduction checks (").unwrap(), out.find("formula checks (").unwrap(), out.find("calibration (").unwrap());
    assert!(r < f && f < c, "{out}");
    assert!(out[f..c].contains("Eq. 11") && !out[r..f].contains("Eq. 11") && out[c..].contains("f1 of bridge 1 after calibration"), "{out}");
    assert!(
        out[r..f].contains("chi-square, extreme-i, load case 1, good") && out[r..f].contains("chi-square, extreme-i, bridges 1, load case 1, good"),
        "{out}"
    );
    let t = d.read("results/verification.parquet");
    assert!(!t.is_empty());
    let boot = d.read("results/bootstrap.parquet");
    assert!(!boot.is_empty());
    let report = String::from_utf8(d.read("results/REPORT.md")).unwrap();
    assert!(
        report.contains("## Table 5")
            && report.contains("## Reproduction checks")
            && report.contains("## Formula checks")
            && report.contains("## Calibration")
            && report.contains("## What was fitted"),
        "{report}"
    );
    // A changed RSI breaks the formula check against Table 5: exit 1.
    d.write("pipeline.toml", &String::from_utf8(d.read("pipeline.toml")).unwrap().replace("very_poor = 6.0", "very_poor = 5.0"));
    let o = d.run(&["verify"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stdout().contains("FAIL       Eq. 11 proposed IM, bridges 1, very_poor"), "{}", o.all());
}

#[test]
fn sweep_runs_a_base_and_variants_on_one_cache_and_reports_a_bad_key() {
    let d = Dir::new(SMALL);
    d.write(
        "sweep.toml",
        r#"
base = "pipeline.toml"
[[variant]]
name = "damping 0.05"
factor = "damping ratio"
set = { "coupled.damping_ratio" = 0.05 }
[[variant]]
name = "merged intervals"
set = { "statistics.min_expected" = 5.0 }
[[variant]]
name = "not a key"
set = { "coupled.no_such_key" = "x" }
[[variant]]
name = "from a file"
config = "variant.toml"
"#,
    );
    // A variant may be a whole configuration file; its overrides are the keys that differ.
    d.write("variant.toml", "base = \"pipeline.toml\"\n[coupled]\ndamping_ratio = 0.03\n");
    let o = d.run(&["sweep", "sweep.toml", "--check"]);
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stdout().contains("ok       damping 0.05") && o.stdout().contains("INVALID  not a key"), "{}", o.all());
    assert!(o.stdout().contains("variant.toml: coupled.damping_ratio = 0.03"), "{}", o.all());
    assert!(!d.path().join("results").exists(), "--check runs nothing");
    assert_eq!(d.run(&["run", "all"]).code(), 0);
    let before = d.read("results/REPORT.md");
    let o = d.run(&["sweep", "sweep.toml"]);
    // The unknown key is reported by name, the other variants still run; exit 1.
    assert_eq!(o.code(), 1, "{}", o.all());
    assert!(o.stderr().contains("not a key") && o.stderr().contains("no_such_key"), "{}", o.all());
    assert!(o.stdout().contains("damping 0.05") && o.stdout().contains("merged intervals"), "{}", o.all());
    // The statistics-only variant reuses every crossing of the base: it computes no case.
    let line = o.stdout().lines().find(|l| l.starts_with("merged intervals")).unwrap().to_string();
    assert!(line.contains("; 0 cases computed") && !line.contains("coupled"), "{line}");
    let line = o.stdout().lines().find(|l| l.starts_with("damping 0.05")).unwrap().to_string();
    assert!(line.contains("coupled") && !line.contains(" 0 cases computed"), "{line}");
    // The outputs are named after the sweep file.
    let table = repro::engine::Table::from_parquet(&d.read("results/sweep.parquet")).unwrap();
    let (variant, metric) = (table.strs("variant").unwrap(), table.strs("metric").unwrap());
    let per = metric.iter().filter(|m| variant[0] == "base" && !m.is_empty()).count() / 4;
    assert_eq!(table.height(), 4 * per, "base and three variants, the same metrics each");
    assert!(metric.iter().any(|m| m == "mean IM, very_poor") && metric.iter().any(|m| m.starts_with("extreme-i passes")));
    let value = table.f64s("value").unwrap();
    let at = |v: &str, m: &str| (0..table.height()).find(|&i| variant[i] == v && metric[i] == m).map(|i| value[i]).unwrap();
    assert!(at("damping 0.05", "mean IM, poor") < at("base", "mean IM, poor"), "more damping, smaller IM");
    assert_eq!(at("merged intervals", "mean IM, poor"), at("base", "mean IM, poor"), "statistics do not change the impact factors");
    let file = at("from a file", "mean IM, poor");
    assert!(file < at("base", "mean IM, poor") && file > at("damping 0.05", "mean IM, poor"), "3 % damping lies between 2 and 5 %");
    let page = crate::common::pages(&d.path().join("figures"), "sweep").first().cloned().expect("a page of the figure");
    let (w, h, ink) = crate::common::inspect::inspect(&std::fs::read(page).unwrap()).unwrap();
    assert!(w > 0 && h > 0 && ink > 0.01);
    assert!(crate::common::assert_print_ready(&d.path().join("figures")) > 0);
    let md = String::from_utf8(d.read("results/SWEEP.md")).unwrap();
    assert!(md.contains("mean IM grows with road class") && md.contains("Not run: variant \"not a key\""), "{md}");
    assert!(md.contains("### The departures from the paper, variant by variant") && md.contains("| speed: no clear trend | below 1.25 |"), "{md}");
    // The base's published set is left as `run all` made it: REPORT.md links to SENSITIVITY.md,
    // and the manifest still describes every file (status exits 0, no mixed set).
    let report = String::from_utf8(d.read("results/REPORT.md")).unwrap();
    assert!(report.contains("## Sensitivity") && report.contains("SENSITIVITY.md"), "{report}");
    assert_eq!(d.read("results/REPORT.md"), before, "the sweep does not touch REPORT.md");
    let o = d.run(&["status"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    // A sweep named like another command's figure would overwrite or delete it: exit 2.
    d.write("reliability.toml", "base = \"pipeline.toml\"\n[[variant]]\nname = \"x\"\nset = { seed = 3 }\n");
    let o = d.run(&["sweep", "reliability.toml"]);
    assert!(o.code() == 2 && o.stderr().contains("rename the sweep file"), "{}", o.all());
    assert!(d.path().join("figures/reliability.png").exists(), "the run's figure is left alone");
    // A sweep file with a typo is exit 2.
    d.write("bad.toml", "base = \"pipeline.toml\"\n[[variant]]\nname = \"x\"\nsett = {}\n");
    assert_eq!(d.run(&["sweep", "bad.toml"]).code(), 2);
    // `config` and `set` together, or a config file that is not there: exit 2, naming the variant.
    d.write("both.toml", "base = \"pipeline.toml\"\n[[variant]]\nname = \"x\"\nconfig = \"variant.toml\"\nset = { seed = 3 }\n");
    let o = d.run(&["sweep", "both.toml"]);
    assert!(o.code() == 2 && o.stderr().contains("exclude each other"), "{}", o.all());
    d.write("missing.toml", "base = \"pipeline.toml\"\n[[variant]]\nname = \"x\"\nconfig = \"nowhere.toml\"\n");
    let o = d.run(&["sweep", "missing.toml"]);
    assert!(o.code() == 2 && o.stderr().contains("nowhere.toml"), "{}", o.all());
}

/// `repro tails` reruns every main-bridge crossing, checks its IM against the cache's, and
/// splits it: truck part + bridge part = IM in every row; the extreme crossings become case
/// files that `repro simulate` runs to the same IM.
#[test]
fn tails_split_every_crossing_and_write_simulate_cases() {
    let d = Dir::new(SMALL);
    assert_eq!(d.run(&["run", "impact"]).code(), 0);
    let o = d.run(&["tails"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let t = repro::engine::Table::from_parquet(&d.read("results/tails.parquet")).unwrap();
    let ims = repro::engine::Table::from_parquet(&d.read("results/impact_factors.parquet")).unwrap();
    assert_eq!(t.height(), ims.height(), "one row per crossing of the main bridges");
    let (im, tp, bp) = (t.f64s("im").unwrap(), t.f64s("truck_part").unwrap(), t.f64s("bridge_part").unwrap());
    for i in 0..t.height() {
        assert!((tp[i] + bp[i] - im[i]).abs() < 1e-9, "row {i}");
    }
    let md = String::from_utf8(d.read("results/TAILS.md")).unwrap();
    assert!(md.contains("truck part") && md.contains("expected, Extreme-I"), "{md}");
    let page = crate::common::pages(&d.path().join("figures"), "tails").first().cloned().expect("a page of the figure");
    let (w, h, ink) = crate::common::inspect::inspect(&std::fs::read(page).unwrap()).unwrap();
    assert!(w > 0 && h > 0 && ink > 0.01);
    assert!(crate::common::assert_print_ready(&d.path().join("figures")) > 0);
    let largest = im.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let o = d.run(&["simulate", "results/tails/largest.toml", "--out", "sim"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let line: serde_json::Value = serde_json::from_str(o.stdout().lines().last().unwrap()).unwrap();
    assert!((line["im"].as_f64().unwrap() - largest).abs() < 1e-9, "{line} against {largest}");
}

/// `[response] kind`: another response runs the crossings again in the `response` stage; the
/// paper's leaves that stage idle and the impact factors as `coupled` gives them.
#[test]
fn another_response_runs_the_response_stage_and_moves_the_impact_factors() {
    let base = Dir::new(SMALL);
    assert_eq!(base.run(&["run", "impact"]).code(), 0);
    let strain = Dir::new(&format!("{SMALL}\n[response]\nkind = \"bottom-strain\"\n"));
    let o = strain.run(&["run", "impact"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let read = |d: &Dir| repro::engine::Table::from_parquet(&d.read("results/impact_factors.parquet")).unwrap();
    let (a, b) = (read(&base), read(&strain));
    assert_eq!(a.height(), b.height());
    let (ia, ib) = (a.f64s("im").unwrap(), b.f64s("im").unwrap());
    assert!(ia.iter().zip(ib).any(|(x, y)| (x - y).abs() > 1e-6), "the strain's IMs differ from the deflection's");
    let rs = b.f64s("rs_m").unwrap();
    assert!(rs.iter().all(|&v| v > 1e-7 && v < 1e-3), "strains, not metres: {rs:?}");
    let bad = Dir::new(&format!("{SMALL}\n[response]\nkind = \"moment\"\n"));
    let o = bad.run(&["run", "impact"]);
    assert!(o.code() == 2 && o.stderr().contains("response.kind") && o.stderr().contains("bottom-strain"), "{}", o.all());
}

#[test]
fn figures_are_valid_pngs_of_the_stated_size_identical_on_every_run() {
    let (a, b) = (Dir::new(SMALL), Dir::new(SMALL));
    assert_eq!(a.run(&["run", "figures"]).code(), 0);
    assert_eq!(b.run(&["--jobs", "1", "run", "figures"]).code(), 0);
    let want = [
        "fig06_static_lc1.png",
        "fig07_im_speed_lc1.png",
        "fig08_histograms_lc1.png",
        "fig12_im_parameters.png",
        "mode_shapes.png",
        "profiles_sample.png",
        "crossing_sample.png",
    ];
    for f in want {
        let bytes = a.read(&format!("figures/{f}"));
        let (w, h, ink) = crate::common::inspect::inspect(&bytes).unwrap_or_else(|e| panic!("{f}: {e}"));
        // 600 dpi at the width the grid prints it at, and the drawing's proportions.
        let stem = repro::stage_figures::GRID.iter().map(|g| g.0).find(|g| !g.is_empty() && f.starts_with(g)).unwrap();
        let (_, _, print) = repro::stage_figures::grid(stem);
        assert_eq!(w, (print.mm() / 25.4 * repro::plot::DPI).round() as u32, "{f}");
        assert!(ink > 0.01, "{f} is blank: {ink}");
        assert_eq!(bytes, b.read(&format!("figures/{f}")), "{f} differs between runs");
        // The SVG beside it, from the same drawing, byte-stable, its text as text, printed at
        // the same width and height.
        let svg = f.replace(".png", ".svg");
        let text = String::from_utf8(a.read(&format!("figures/{svg}"))).unwrap();
        let h_mm = print.mm() * h as f64 / w as f64;
        let head = format!("<svg width=\"{}mm\" height=\"", print.mm());
        let printed_h: f64 = text.strip_prefix(&head).and_then(|r| r.split("mm").next()).and_then(|v| v.parse().ok()).unwrap_or(f64::NAN);
        assert!((printed_h - h_mm).abs() < 0.1, "{svg}: printed {printed_h} mm tall, the PNG's proportions {h_mm:.2} mm: {}", &text[..80]);
        assert!(text.contains("<text") && text.contains("font-family=\"DejaVu Sans, sans-serif\""), "{svg}: its text is text, in the font");
        assert_eq!(a.read(&format!("figures/{svg}")), b.read(&format!("figures/{svg}")), "{svg} differs between runs");
    }
    // Every figure of the run meets the artwork rules.
    assert!(crate::common::assert_print_ready(&a.path().join("figures")) >= 7);
    assert!(!a.path().join("figures/fig09_static_lc2.png").exists(), "no Load Case II in this design");
}

/// The charts of the paper run's figures (on the SMALL design), as the figures stage draws them.
fn paper_figures(d: &Dir) -> Vec<(&'static str, Vec<repro::plot::Chart>)> {
    use repro::stage_figures::*;
    assert_eq!(d.run(&["run", "all"]).code(), 0);
    let plan = repro::plan::Plan::parse(SMALL, std::path::Path::new("pipeline.toml")).unwrap();
    let p = Params::of(&plan);
    let t = |f: &str| repro::engine::Table::from_parquet(&d.read(&format!("results/{f}.parquet"))).unwrap();
    let (stat, means, ims, chi, rel) = (t("static"), t("im_means"), t("impact_factors"), t("chi_square"), t("reliability"));
    let boot = t("bootstrap");
    vec![
        ("fig06", vec![fig_static(&stat, 1, &[1], p.response).unwrap()]),
        ("fig07", fig_im_speed(&p, &means, 1).unwrap()),
        ("fig08", fig_histograms(&p, &ims, &chi, 1).unwrap()),
        ("fig12", fig_parameters(&p, &boot).unwrap()),
        ("reliability", fig_reliability(&p, &rel, 3.5).unwrap()),
        ("profiles_", fig_profiles(&t("profiles_sample")).unwrap()),
        ("crossing_", vec![fig_crossing(&t("crossing_sample"), "b1-lc1-v30-good-r1").unwrap()]),
    ]
}

/// Every legend of every figure stands clear of the data: checked from the layout the plotting
/// code computed (the legend's box against every data pixel), not by eye.
#[test]
fn no_legend_covers_data_in_any_figure() {
    use repro::stage_figures::*;
    let d = Dir::new(SMALL);
    let figures = paper_figures(&d);
    let mut legends = 0;
    for (name, charts) in &figures {
        let (cols, cell, print) = grid(name);
        for l in repro::plot::layouts(charts, cols, cell, print).unwrap() {
            let Some(r) = l.legend else { continue };
            legends += 1;
            let covered: Vec<&(i32, i32)> = l.data.iter().filter(|q| q.0 >= r.0 && q.0 <= r.2 && q.1 >= r.1 && q.1 <= r.3).collect();
            assert!(covered.is_empty(), "{name} / {}: the legend {r:?} covers {} data pixels", l.title, covered.len());
            assert!(r.0 >= l.plot.0 && r.2 <= l.plot.2 && r.1 >= l.plot.1 && r.3 <= l.plot.3, "{name}: legend outside the plot");
            assert!(!l.data.is_empty());
        }
    }
    // Fig. 8's two classes, Figs. 7 and 12's key panels aside: the static, crossing and
    // reliability legends (the reliability figure's second panel has none: one per figure; the
    // profiles have a panel per class and no legend). A legend that fits no corner is drawn at
    // the upper left with its box recorded, so the check above names what it covers.
    assert!(legends >= 5, "{legends} legends checked");
    // Every title and key row inside its own panel (so never over a neighbour's), clear of the
    // legend and of each other.
    let mut labels = 0;
    for (name, charts) in &figures {
        let (cols, cell, print) = grid(name);
        for l in repro::plot::layouts(charts, cols, cell, print).unwrap() {
            for (k, r) in l.labels.iter().enumerate() {
                labels += 1;
                let a = l.area;
                assert!(r.0 >= a.0 && r.2 <= a.2 && r.1 >= a.1 && r.3 <= a.3, "{name} / {}: the label {r:?} leaves its panel {a:?}", l.title);
                let meets = |q: &(i32, i32, i32, i32)| r.0 < q.2 && q.0 < r.2 && r.1 < q.3 && q.1 < r.3;
                assert!(l.legend.as_ref().is_none_or(|g| !meets(g)), "{name} / {}: a label under the legend", l.title);
                assert!(l.labels[k + 1..].iter().all(|q| !meets(q)), "{name} / {}: two labels overlap", l.title);
            }
        }
    }
    assert!(labels >= 15, "{labels} labels checked");
}

/// Every text a figure draws is in words and typeset (issue 34): no internal id or snake_case
/// name, no figure number (the captions carry them), symbols as symbols (β, ≥, ×, 10⁻³, the
/// true minus), and every panel of a multi-panel figure labelled (a), (b), ... in order.
#[test]
fn every_figure_speaks_in_display_names_with_typeset_symbols_and_panel_labels() {
    let d = Dir::new(SMALL);
    let forbidden = ["_", "Fig. ", ">=", "<=", "beta", "1e-", "e-0", " x 1", "m3", "m2", "lc1", "-r1", "extreme-i"];
    let mut texts = 0;
    for (name, charts) in paper_figures(&d) {
        for c in &charts {
            let mut all: Vec<&str> = vec![&c.title, &c.x_label, &c.y_label];
            all.extend(c.series.iter().map(|s| s.label.as_str()));
            all.extend(c.bars.iter().map(|b| b.label.as_str()));
            all.extend(c.x_categories.iter().flatten().map(String::as_str));
            all.extend(c.colorbar.as_deref());
            for t in all {
                texts += 1;
                for f in forbidden {
                    assert!(!t.contains(f), "{name}: {t:?} holds {f:?}");
                }
            }
        }
        let panels: Vec<&repro::plot::Chart> = charts.iter().filter(|c| !c.legend_only).collect();
        if panels.len() > 1 {
            for (k, c) in panels.iter().enumerate() {
                let label = format!("({}) ", (b'a' + k as u8) as char);
                assert!(c.title.starts_with(&label), "{name}: panel {k} is titled {:?}", c.title);
            }
        }
        for c in charts.iter().filter(|c| c.legend_only) {
            assert_eq!(c.title, "key", "{name}");
        }
    }
    assert!(texts >= 60, "{texts} texts checked");
    // Greyscale: in every panel, series that differ in colour differ in marker, line style or
    // luminance too; and a class looks the same in every figure.
    let mut looks: std::collections::BTreeMap<String, String> = Default::default();
    for (name, charts) in paper_figures(&d) {
        let grey = repro::plot::check::grey_defects(&charts);
        assert!(grey.is_empty(), "{name}: {grey:#?}");
        for s in charts.iter().flat_map(|c| c.series.iter()) {
            if ["very good", "good", "average", "poor", "very poor"].contains(&s.label.as_str()) {
                let look = format!("{:?}", s.style());
                let first = looks.entry(s.label.clone()).or_insert_with(|| look.clone());
                assert_eq!(*first, look, "{name}: {} drawn two ways", s.label);
            }
        }
    }
    assert!(looks.len() >= 2, "{looks:?}");
    // A tick label prints the true minus sign.
    assert_eq!(repro::plot::axis_tick(-0.25), "\u{2212}0.25");
}

/// A beam with a moving force or a sprung mass on a smooth road reads nothing of --config.
#[test]
fn a_beam_case_runs_without_a_config() {
    let d = Dir::new(SMALL);
    std::fs::remove_file(d.path().join("pipeline.toml")).unwrap();
    let case = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/beam_moving_force.toml")).unwrap();
    d.write("force.toml", &case);
    let o = d.run(&["simulate", "force.toml", "--out", "f"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let j: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    let pl3 = 1e5 * 20f64.powi(3) / (48.0 * 1.05e10);
    assert!((j["rs_m"].as_f64().unwrap() / pl3 - 1.0).abs() < 1e-6, "{j}");
    let sprung = case.replace(
        "kind = \"moving_force\"\nforce_n = 100000.0",
        "kind = \"sprung_mass\"\nmass_kg = 20000.0\nstiffness_n_per_m = 2.0e6\ndamping_ns_per_m = 1.0e4",
    );
    d.write("sprung.toml", &sprung);
    let o = d.run(&["simulate", "sprung.toml", "--out", "s"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    // A rough road needs the PSD settings of --config: a clear exit 2, not a crash.
    d.write("rough.toml", &sprung.replace("road_class = \"smooth\"", "road_class = \"poor\""));
    let o = d.run(&["simulate", "rough.toml"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("needs --config") && o.stderr().contains("pipeline.toml"), "{}", o.all());
}

/// Thirty malformed case files: each exits 2 before any work, naming its key.
#[test]
fn malformed_case_files_name_their_key() {
    let d = Dir::new(SMALL);
    let beam = "[bridge]\nkind = \"beam\"\nspan_m = 20.0\nei_n_m2 = 1.05e10\nmass_kg_per_m = 9000.0\ndamping_ratio = 0.02\nn_modes = 5\n";
    let force = "[vehicle]\nkind = \"moving_force\"\nforce_n = 100000.0\n";
    let sprung = "[vehicle]\nkind = \"sprung_mass\"\nmass_kg = 20000.0\nstiffness_n_per_m = 2.0e6\ndamping_ns_per_m = 1.0e4\n";
    let run = "[run]\nspeed_m_s = 25.0\nroad_class = \"smooth\"\n";
    let ok = format!("{beam}{force}{run}");
    let cases: Vec<(String, &str)> = vec![
        (ok.replace("span_m = 20.0", "span_m = 0.0"), "bridge.span_m"),
        (ok.replace("span_m = 20.0", "span_m = -3"), "bridge.span_m"),
        (ok.replace("span_m = 20.0", "span_m = \"long\""), "bridge.span_m"),
        (ok.replace("span_m = 20.0\n", ""), "bridge.span_m"),
        (ok.replace("ei_n_m2 = 1.05e10", "ei_n_m2 = 0"), "bridge.ei_n_m2"),
        (ok.replace("ei_n_m2 = 1.05e10", "ei_n_m2 = inf"), "bridge.ei_n_m2"),
        (ok.replace("mass_kg_per_m = 9000.0", "mass_kg_per_m = nan"), "bridge.mass_kg_per_m"),
        (ok.replace("damping_ratio = 0.02", "damping_ratio = 1.5"), "bridge.damping_ratio"),
        (ok.replace("n_modes = 5", "n_modes = 0"), "bridge.n_modes"),
        (ok.replace("n_modes = 5", "n_modes = 2.5"), "bridge.n_modes"),
        (ok.replace("n_modes = 5", "n_modes = 100000"), "bridge.n_modes"),
        (ok.replace("kind = \"beam\"", "kind = \"arch\""), "bridge.kind"),
        (ok.replace("n_modes = 5", "n_modes = 5\nlength = 3"), "bridge.length"),
        (ok.replace("force_n = 100000.0", "force_n = 0"), "vehicle.force_n"),
        (ok.replace("force_n = 100000.0", "force_n = -1e5"), "vehicle.force_n"),
        (ok.replace("force_n = 100000.0\n", ""), "vehicle.force_n"),
        (ok.replace(force, &sprung.replace("mass_kg = 20000.0", "mass_kg = 0")), "vehicle.mass_kg"),
        (ok.replace(force, &sprung.replace("stiffness_n_per_m = 2.0e6", "stiffness_n_per_m = 0")), "vehicle.stiffness_n_per_m"),
        (ok.replace(force, &sprung.replace("damping_ns_per_m = 1.0e4", "damping_ns_per_m = -5")), "vehicle.damping_ns_per_m"),
        (ok.replace(force, "[vehicle]\nkind = \"bicycle\"\n"), "vehicle.kind"),
        (ok.replace("speed_m_s = 25.0", "speed_m_s = 0"), "run.speed_m_s"),
        (ok.replace("speed_m_s = 25.0", "speed_kmh = 400"), "run.speed_kmh"),
        (ok.replace("speed_m_s = 25.0", "speed_m_s = 25.0\nspeed_kmh = 90"), "run.speed_m_s"),
        (ok.replace("speed_m_s = 25.0\n", ""), "run.speed_kmh"),
        (ok.replace("road_class = \"smooth\"", "road_class = \"bumpy\""), "run.road_class"),
        (format!("{ok}load_case = 3\n"), "run.load_case"),
        (format!("{ok}approach_m = -10\n"), "run.approach_m"),
        (format!("{ok}dt_s = 0\n"), "run.dt_s"),
        (format!("{ok}integrator = \"euler\"\n"), "run.integrator"),
        (format!("{ok}replicate = 0\n"), "run.replicate"),
        (format!("{ok}dt_s = 1e-9\n"), "run.dt_s"),
        (format!("{ok}dt_s = 0.05\n"), "run.dt_s"),
        (format!("{ok}static_correction = 1\n"), "run.static_correction"),
        (format!("{ok}colour = \"red\"\n"), "run.colour"),
        (format!("{beam}{run}"), "vehicle"),
    ];
    assert!(cases.len() >= 30);
    for (i, (text, key)) in cases.iter().enumerate() {
        let name = format!("bad{i}.toml");
        d.write(&name, text);
        let o = d.run(&["simulate", &name, "--out", &format!("out{i}")]);
        assert_eq!(o.code(), 2, "case {i} ({key}): {}", o.all());
        assert!(
            o.stderr().contains(&format!("`{key}`")) || (*key == "run.dt_s" && o.stderr().contains("run.dt_s")),
            "case {i}: the message must name `{key}`: {}",
            o.all()
        );
        assert!(!o.stderr().contains("panicked"), "case {i}: {}", o.all());
        assert!(!d.path().join(format!("out{i}")).exists(), "case {i}: nothing is written");
    }
}
#[test]
fn simulate_reads_a_road_file_from_the_entry_support() {
    let d = Dir::new(SMALL);
    let case = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/beam_sprung_mass.toml")).unwrap();
    let with = |road: &str| case.replace("road_class = \"good\"", road);
    let json = |o: &Out| -> serde_json::Value { serde_json::from_str(o.stdout().trim()).unwrap_or_else(|e| panic!("{e}: {}", o.all())) };
    d.write("smooth.toml", &with("road_class = \"smooth\""));
    let smooth = d.run(&["simulate", "smooth.toml", "--out", "s0"]);
    assert_eq!(smooth.code(), 0, "{}", smooth.all());
    // A file of zeros, and a bump beyond the crossing's reach (zero inside it): the smooth road, bit for bit.
    std::fs::create_dir(d.path().join("roads")).unwrap();
    d.write("roads/zero.csv", "x_m,elevation_m\n-100,0\n200,0\n");
    d.write("roads/far.csv", "x_m,elevation_m\n500,0\n500.5,0.05\n501,0\n");
    // A 20 mm bump 10 m after the entry support (path relative to the case file).
    d.write("roads/bump.csv", "x_m,elevation_m\n9.5,0\n10,0.02\n10.5,0\n");
    for (name, file, same) in [("zero", "zero.csv", true), ("far", "far.csv", true), ("bump", "bump.csv", false)] {
        d.write(&format!("roads/{name}.toml"), &with(&format!("road_file = \"{file}\"")));
        let o = d.run(&["simulate", &format!("roads/{name}.toml"), "--out", name]);
        assert_eq!(o.code(), 0, "{}", o.all());
        let (a, b) = (json(&o), json(&smooth));
        assert_eq!(a["rd_m"] == b["rd_m"] && a["min_tyre_force_n"] == b["min_tyre_force_n"], same, "{name}: {a} vs {b}");
    }
    // Both, neither, a bad file: exit 2 naming the key or the line.
    d.write("both.toml", &with("road_class = \"good\"\nroad_file = \"roads/bump.csv\""));
    let o = d.run(&["simulate", "both.toml"]);
    assert!(o.code() == 2 && o.stderr().contains("exactly one of run.road_class and run.road_file"), "{}", o.all());
    d.write("roads/bad.csv", "x_m,elevation_m\n0,0\n1,0\n0.5,0\n");
    d.write("badfile.toml", &with("road_file = \"roads/bad.csv\""));
    let o = d.run(&["simulate", "badfile.toml"]);
    assert!(o.code() == 2 && o.stderr().contains("bad.csv: line 4: distance 0.5 m does not increase"), "{}", o.all());
    d.write("missing.toml", &with("road_file = \"nothere.csv\""));
    assert_eq!(d.run(&["simulate", "missing.toml"]).code(), 2);
}

#[test]
fn road_summarises_a_measured_profile() {
    let d = Dir::new(SMALL);
    d.write("road.csv", &repro::road::sample::csv());
    let o = d.run(&["road", "road.csv", "--span-m", "20", "--out", "fig"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let j: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    assert_eq!(j["iso_class"]["class"], "D", "{j}");
    // omega-table: phi(1/(2 pi)) of a class D road is about 404e-6, above very poor's 256e-6.
    assert_eq!(j["paper_class"]["placement"]["class"], "very_poor", "{j}");
    assert_eq!(j["rsi"], 6.0);
    assert!((j["proposed_im"].as_f64().unwrap() - 6.0 * 0.33).abs() < 1e-12, "{j}");
    assert_eq!(j["iri"]["segments"].as_array().unwrap().len(), 6, "{j}");
    assert_eq!(j["config"], "pipeline.toml", "{j}");
    // A bare CSV in a folder without a configuration: the paper's conventions, said.
    let bare = Dir::new("");
    std::fs::remove_file(bare.path().join("pipeline.toml")).unwrap();
    bare.write("road.csv", &repro::road::sample::csv());
    let o = bare.run(&["road", "road.csv", "--span-m", "20", "--out", "fig"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let b: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    assert_eq!(b["config"], "built-in defaults", "{b}");
    assert_eq!(b["paper_class"], j["paper_class"], "the built-in conventions are the paper's");
    assert_eq!(b["proposed_im"], j["proposed_im"]);
    // An explicit --config that is missing is still an error, not the defaults.
    let o = bare.run(&["--config", "pipeline.toml", "road", "road.csv"]);
    assert!(o.code() == 2 && o.stderr().contains("pipeline.toml"), "{}", o.all());
    assert!(j["iri"]["overall_m_per_km"].as_f64().unwrap() > 1.0);
    let (w, h, ink) = crate::common::inspect::inspect(&d.read("fig/road.png")).unwrap();
    assert!(w > 0 && h > 0 && ink > 0.02, "{w} {h} {ink}");
    assert!(crate::common::assert_print_ready(&d.path().join("fig")) > 0);
    // The same profile as ERD (two channels, mm, scale factor 0.001 on integer micrometres).
    let text = repro::road::sample::csv();
    let z: Vec<i64> = text.lines().skip(4).map(|l| (l.split(',').nth(1).unwrap().parse::<f64>().unwrap() * 1e3).round() as i64).collect();
    let mut erd = format!("ERDFILEV2.00\n      2, {:6},     -1,      1,      5,       0.0500,     -1,\nTITLE   sample\nUNITSNAMmm      mm\nSCALFACT0.001   0.001\nXUNITS  m\nEND\n", z.len());
    for v in &z {
        erd.push_str(&format!("{v} {v}\n"));
    }
    d.write("road.erd", &erd);
    let e = d.run(&["road", "road.erd", "--span-m", "20", "--track", "2", "--out", "fig2"]);
    assert_eq!(e.code(), 0, "{}", e.all());
    let k: serde_json::Value = serde_json::from_str(e.stdout().trim()).unwrap();
    assert_eq!(k["iso_class"]["class"], j["iso_class"]["class"]);
    assert!((k["psd"]["gd_n0_m3"].as_f64().unwrap() / j["psd"]["gd_n0_m3"].as_f64().unwrap() - 1.0).abs() < 1e-9);
    assert!((k["iri"]["overall_m_per_km"].as_f64().unwrap() - j["iri"]["overall_m_per_km"].as_f64().unwrap()).abs() < 1e-9);
    // Bad arguments and files: exit 2 with the reason.
    for (args, want) in [
        (vec!["road", "road.csv", "--span-m=-3"], "--span-m -3"),
        (vec!["road", "road.csv", "--track", "2"], "--track 2"),
        (vec!["road", "nothere.csv"], "cannot read"),
        (vec!["road", "road.erd", "--format", "csv"], "line 1"),
    ] {
        let o = d.run(&args);
        assert!(o.code() == 2 && o.stderr().contains(want), "{args:?}: {}", o.all());
    }
}

/// data/measured_class_d.csv is what `repro::road::sample::csv()` generates, byte for byte.
/// `REPRO_REGENERATE=1 cargo test --release --test cli sample_profile` rewrites it.
#[test]
fn sample_profile_is_regenerated_byte_for_byte() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/measured_class_d.csv");
    let text = repro::road::sample::csv();
    if std::env::var_os("REPRO_REGENERATE").is_some() {
        std::fs::write(path, &text).unwrap();
    }
    let committed = std::fs::read_to_string(path).unwrap_or_default();
    assert!(committed == text, "{path} differs from repro::road::sample::csv(): regenerate with REPRO_REGENERATE=1");
}

/// Values valid in type but absurd in size: each is refused before any work, exit 2, by the
/// key or the line that drives its cost.
#[test]
fn absurd_sizes_are_refused_before_any_work_naming_their_key_or_line() {
    let paper = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("pipeline.toml")).unwrap();
    let refused = |d: &Dir, args: &[&str], want: &[&str]| {
        let o = d.run(args);
        assert_eq!(o.code(), 2, "{args:?}: {}", o.all());
        for w in want {
            assert!(o.stderr().contains(w), "{args:?}: expected {w:?} in {}", o.all());
        }
        assert!(!d.path().join("cache").exists() && !d.path().join("results").exists() && !d.path().join("out").exists(), "{args:?} wrote");
    };
    // The configuration.
    for (from, to, want) in [
        ("spacing_m = 0.05", "spacing_m = 1e-9", vec!["`road.spacing_m` = 1e-9: too fine", "limits.max_profile_points"]),
        (
            "free_vibration_periods = 1.0",
            "free_vibration_periods = 100.0",
            vec!["`road.run_out_m` = 40: must exceed", "coupled.free_vibration_periods = 100"],
        ),
        ("gravity_m_s2 = 9.81", "gravity_m_s2 = 0", vec!["`vehicle.gravity_m_s2` = 0: must be a finite number in [1, 100]"]),
        ("dt_s = 0.002", "dt_s = 2.221441469079183e-22", vec!["`coupled.dt_s` = 2.221441469079183e-22"]),
    ] {
        let d = Dir::new(&paper.replacen(from, to, 1));
        refused(&d, &["run", "all"], &want);
    }
    let d = Dir::new(&paper);
    d.write("c.toml", "unset = [\"design.validation_bridges\"]\nseed = 1\n");
    refused(&d, &["--config", "c.toml", "run", "all"], &["`unset` = [\"design.validation_bridges\"]: needs a `base`"]);
    refused(&d, &["--jobs", "100000", "run", "all", "--dry-run"], &["--jobs 100000: must be in [1, "]);
    // Case files of `repro simulate`.
    let beam = |span: &str, ei: &str, mass: &str, run: &str| {
        format!("[bridge]\nkind = \"beam\"\nspan_m = {span}\nei_n_m2 = {ei}\nmass_kg_per_m = {mass}\n[vehicle]\nkind = \"sprung_mass\"\nmass_kg = 1000.0\nstiffness_n_per_m = 1e6\n[run]\nroad_class = \"smooth\"\n{run}\n")
    };
    for (case, want) in [
        (beam("500", "1e-6", "1e6", "speed_kmh = 60"), "`bridge.ei_n_m2` = 1e-6: the crossing would take"),
        (beam("20", "1", "1000", "speed_kmh = 60\nfree_vibration_periods = 100"), "`run.free_vibration_periods` = 100: the crossing would take"),
        (beam("20", "1e3", "1000", "speed_kmh = 60\nfree_vibration_periods = 100\ndt_s = 0.0005"), "`run.free_vibration_periods` = 100"),
        (beam("20", "1e9", "1000", "speed_m_s = 1e-9"), "`run.speed_m_s` = 1e-9: the crossing would take"),
        (beam("20", "1e9", "1000", "speed_kmh = 60\ngravity_m_s2 = 0"), "`run.gravity_m_s2` = 0: must be a finite number in [1, 100]"),
    ] {
        d.write("case.toml", &case);
        refused(&d, &["simulate", "case.toml", "--out", "out"], &[want]);
    }
    // Profiles of `repro road`: the line, and no figure drawn.
    for (csv, want) in [
        ("x_m,elevation_m\n0,0\n1e-300,0\n2e-300,0\n", "line 3: distance 1e-300 m is 1e-300 m after the previous sample"),
        ("x_km,elevation_m\n0,0\n1e306,0\n", "line 3: distance 1e306 is inf m: beyond any road"),
        ("x_m,elevation_m\n0,0\n1,1e160\n2,-1e160\n", "line 3: elevation 1e160 is 1e160 m: beyond any road"),
    ] {
        d.write("p.csv", csv);
        refused(&d, &["road", "p.csv", "--out", "out"], &[want]);
    }
    // Millimetres in a metre column: an IRI no road has.
    let mm: String =
        (0..4000).fold("x_m,elevation_m\n".to_string(), |s, j| format!("{s}{:.2},{:.1}\n", j as f64 * 0.05, 5.0 * ((j as f64) * 0.7).sin()));
    d.write("mm.csv", &mm);
    refused(&d, &["road", "mm.csv", "--out", "out"], &["beyond any road (at most 1000 m/km", "is the elevation column's unit right"]);
}

/// The shipped sweeps (the sensitivity study and the cause study): every variant is a valid
/// plan, so `repro sweep` runs each of them.
#[test]
fn the_shipped_sweeps_check() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for sweep in ["configs/sensitivity.toml", "configs/causes.toml"] {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_repro")).current_dir(root).args(["sweep", sweep, "--check"]).output().unwrap();
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        assert_eq!(o.status.code(), Some(0), "{sweep}: {out}{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.lines().count() >= 20 && out.lines().all(|l| l.starts_with("ok ")), "{sweep}: {out}");
    }
}

#[test]
fn bench_coupled_shows_where_the_time_goes_and_refuses_a_batch_of_none() {
    let d = Dir::new(SMALL);
    for lanes in ["1", "100"] {
        let o = d.run(&["bench", "coupled", "--repeat", "1", "--lanes", lanes]);
        assert_eq!(o.code(), 0, "{}", o.all());
        assert!(o.stdout().contains(&format!("batches of up to {lanes}")), "{}", o.all());
        assert!(o.stdout().contains("steps before the bridge at") && o.stdout().contains("with the bridge at"), "{}", o.all());
    }
    let o = d.run(&["bench", "coupled", "--lanes", "0"]);
    assert_eq!(o.code(), 2, "{}", o.all());
    assert!(o.stderr().contains("--lanes"), "{}", o.all());
}

#[test]
fn rate_rates_a_bridge_on_a_class_and_on_a_measured_profile() {
    let d = Dir::new(SMALL);
    d.write("road.csv", &repro::road::sample::csv());
    let o = d.run(&["rate", "--bridge", "1", "--class", "poor"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let j: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    let lc = &j["load_cases"][0];
    let r = lc["ratings"].as_array().unwrap();
    assert_eq!(r.len(), 3, "{j}");
    // Designed with 0.33 and rated with 0.33: exactly 1 at inventory, 1.75 / 1.35 at operating.
    assert_eq!(r[0]["im"], "aashto-lrfd");
    assert!((r[0]["inventory"].as_f64().unwrap() - 1.0).abs() < 1e-9 && (r[0]["operating"].as_f64().unwrap() - 1.75 / 1.35).abs() < 1e-9, "{j}");
    // Eq. (11) on a poor road (RSI 3): 3 x (0.33 + 0.01 (16.76 - 9.14)), a larger LL + IM, so RF < 1.
    assert!((r[2]["value"].as_f64().unwrap() - 3.0 * (0.33 + 0.01 * (16.76 - 9.14))).abs() < 1e-12, "{j}");
    assert!(r[2]["inventory"].as_f64().unwrap() < 1.0);
    // A profile goes through the class estimate: the sample is very poor under omega-table.
    let o = d.run(&["rate", "--bridge", "1", "--profile", "road.csv", "--share", "aashto"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    let k: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    assert_eq!(k["road"]["class"], "very_poor", "{k}");
    assert_eq!(k["road"]["from"], "profile");
    assert_eq!(k["share"], "aashto");
    // A given capacity is rated as given.
    let c = Dir::new(&SMALL.replacen("span_m = 9.14", "span_m = 9.14\nmoment_capacity_knm = 2000.0", 1));
    let o = c.run(&["rate", "--bridge", "1", "--class", "good", "--share", "aashto"]);
    let g: serde_json::Value = serde_json::from_str(o.stdout().trim()).unwrap();
    assert_eq!(g["load_cases"][0]["rn_knm"], 2000.0, "{g}");
    assert_eq!(g["load_cases"][0]["capacity_from"], "given");
    // Bad arguments: exit 2 naming the argument.
    for (args, want) in [
        (vec!["rate", "--bridge", "9", "--class", "poor"], "--bridge 9"),
        (vec!["rate", "--bridge", "1", "--class", "smooth"], "--class \"smooth\""),
        (vec!["rate", "--bridge", "1", "--class", "poor", "--load-case", "2"], "--load-case 2"),
        (vec!["rate", "--bridge", "1"], "--class"),
        (vec!["rate", "--bridge", "1", "--class", "poor", "--profile", "road.csv"], "cannot be used with"),
        (vec!["rate", "--bridge", "1", "--profile", "nothere.csv"], "cannot read"),
    ] {
        let o = d.run(&args);
        assert!(o.code() == 2 && o.stderr().contains(want), "{args:?}: {}", o.all());
    }
}
