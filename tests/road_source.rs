//! The study on a measured road (`[road] source = "file" | "matched"`): windows of the file,
//! matched synthesis, the keys, and the errors. Reduced designs: seconds.

use std::path::PathBuf;

use crate::common::Dir;
use repro::plan::Plan;
use repro::road::classify::{self, ISO_N0};
use repro::road::measured::{self, Format};
use repro::road::psd::PAPER_W;
use repro::road::{Convention, ProfileSpec, Psd, RoadClass};
use repro::study::{cells, class_spec, profile_of, spec_of, RoadSpec};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// pipeline.toml with a small design (bridge 1 or the given bridges, LC I, one speed), a
/// coarse mesh, a 30 m approach and the given `[road]` lines added; the file is
/// `data/measured_class_d.csv` as seen from `dir`.
fn config(source: &str, file: &str, extra_road: &str, replicates: u32) -> String {
    let text = std::fs::read_to_string(root().join("pipeline.toml")).unwrap();
    let road = if source == "synthetic" { String::new() } else { format!("source = \"{source}\"\nfile = \"{file}\"\n{extra_road}") };
    let classes = if source == "synthetic" { "road_classes = [\"poor\"]" } else { "" };
    text.replace("main_bridges = [1, 2, 3, 4, 5]", "main_bridges = [1]")
        .replace("validation_bridges = [6, 7]", "validation_bridges = []")
        .replace("load_cases = [1, 2]", "load_cases = [1]")
        // One replicate needs a second speed: a distribution fit takes two values.
        .replace("speeds_kmh = [30, 45, 60, 75, 90, 105, 120]", if replicates == 1 { "speeds_kmh = [60, 90]" } else { "speeds_kmh = [60]" })
        .replace("road_classes = [\"very_good\", \"good\", \"average\", \"poor\", \"very_poor\"]  # [paper]", classes)
        .replace("replicates = 20", &format!("replicates = {replicates}"))
        .replace("approach_m = 200.0", "approach_m = 30.0")
        .replace("convention = \"omega-table\"", &format!("convention = \"iso8608\"\n{road}"))
        .replace("history_case = \"b2-lc1-v60-poor-r1\"", "history_case = \"b1-lc1-v60-poor-r1\"")
        .replace("element_length_m = 0.75", "element_length_m = 1.5")
        .replace("element_width_m = 0.55", "element_width_m = 1.1")
        .replace("mode_shapes_bridge = 2", "mode_shapes_bridge = 1")
}

fn plan(source: &str, extra_road: &str, replicates: u32) -> Plan {
    Plan::parse(&config(source, "data/measured_class_d.csv", extra_road, replicates), &root().join("test.toml")).unwrap()
}

fn sample() -> measured::Uniform {
    let text = std::fs::read_to_string(root().join("data/measured_class_d.csv")).unwrap();
    measured::read(&text, Format::Csv).unwrap().uniform(0).unwrap()
}

#[test]
fn a_file_window_is_the_file_at_its_offset_and_offsets_follow_the_stream() {
    let p = plan("file", "", 3);
    let m = p.road.measured.as_ref().unwrap();
    // The estimated class is the cells' class: ISO D is "poor" under iso8608.
    assert_eq!((m.iso_class, m.class), ('D', RoadClass::Poor));
    assert_eq!(p.design.road_classes, [RoadClass::Poor]);
    let u = sample();
    let span = p.bridge(1).unwrap().span_m;
    let mut starts = Vec::new();
    for c in cells(&p.design) {
        let RoadSpec::Window(w) = spec_of(&p.road, &c, span, p.seed) else { panic!("a file road gives windows") };
        let prof = profile_of(&RoadSpec::Window(w.clone()), p.seed, &c.id());
        // The grid is the synthetic one: from -(approach + lead) to span + run-out on road.spacing_m.
        assert_eq!((prof.x0_m, prof.spacing_m, prof.elevation_m.len()), (-45.0, 0.05, repro::plan::profile_points(&p.road, span)));
        // Window values are the file's samples at the offset, bit for bit (the grids coincide).
        let i0 = ((w.start_m - u.x0_m) / u.spacing_m).round() as usize;
        assert!((w.start_m - (u.x0_m + i0 as f64 * u.spacing_m)).abs() < 1e-12);
        assert!(prof.elevation_m.iter().enumerate().all(|(j, z)| z.to_bits() == u.elevation_m[i0 + j].to_bits()), "{}", c.id());
        // The slope: the centred difference of the samples.
        let j = 100;
        assert!((prof.slope[j] - (u.elevation_m[i0 + j + 1] - u.elevation_m[i0 + j - 1]) / 0.1).abs() < 1e-12);
        // The same seed gives the same window; the window stays inside the file.
        assert_eq!(spec_of(&p.road, &c, span, p.seed), RoadSpec::Window(w.clone()));
        assert!(w.start_m >= -300.0 && w.start_m + (prof.elevation_m.len() - 1) as f64 * 0.05 <= 300.0 + 1e-9);
        starts.push(w.start_m);
    }
    // Different replicates, different offsets; another seed, other offsets.
    assert!(starts[0] != starts[1] && starts[1] != starts[2] && starts[0] != starts[2], "{starts:?}");
    let c = cells(&p.design)[0];
    let other = match spec_of(&p.road, &c, span, p.seed + 1) {
        RoadSpec::Window(w) => w.start_m,
        _ => unreachable!(),
    };
    assert_ne!(other, starts[0]);
    // Aligned: the file's x = 0 at the entry support, whatever the seed.
    let a = plan("file", "window = \"aligned\"", 1);
    let c = cells(&a.design)[0];
    let RoadSpec::Window(w) = spec_of(&a.road, &c, span, 1) else { panic!() };
    assert_eq!(w.start_m, -45.0);
    let prof = profile_of(&RoadSpec::Window(w), 1, &c.id());
    let i0 = ((-45.0 - u.x0_m) / 0.05f64).round() as usize;
    assert_eq!(prof.elevation_m[0], u.elevation_m[i0]);
    // The joint step (12 mm at x = 0) is at the entry support: grid point 45 / 0.05 = 900.
    assert!((prof.elevation_m[900] - prof.elevation_m[899] - 0.012).abs() < 0.003, "{} {}", prof.elevation_m[899], prof.elevation_m[900]);
}

/// Matched profiles have the fitted PSD: 40 matched profiles of 600 m, each classified as the
/// file was, recover Gd(0.1) and w; the mean error must be below half the spread of one
/// profile's estimate and below 4 standard errors of the mean.
#[test]
fn matched_profiles_recover_the_fitted_psd() {
    let p = plan("matched", "", 2);
    let m = p.road.measured.as_ref().unwrap();
    let c = cells(&p.design)[0];
    let RoadSpec::Synthetic(s) = spec_of(&p.road, &c, 9.14, p.seed) else { panic!("matched profiles are synthesised") };
    assert_eq!(s.psd, m.matched_psd(0.01, 3.0, 1000));
    assert!(s.psd.w != PAPER_W && (s.psd.w - m.fit.w).abs() < 1e-15);
    // The level at the paper's n0 is the fit carried along its own waviness.
    assert!((s.psd.phi_n0 / m.fit.at(repro::road::psd::N0) - 1.0).abs() < 1e-12);
    let spec = ProfileSpec { psd: s.psd, x0_m: -300.0, spacing_m: 0.05, points: 12001 };
    let method = m.fit_method;
    let k = 40;
    let (mut lg, mut w) = (Vec::new(), Vec::new());
    for r in 0..k {
        let prof = profile_of(&RoadSpec::Synthetic(spec), p.seed, &format!("matched-test-{r}"));
        let (cl, _, _) = classify::classify(&prof.elevation_m, 0.05, method, &[]).unwrap();
        lg.push(cl.fit.gd_n0_m3.log2());
        w.push(cl.fit.w);
    }
    let stats = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt();
        (mean, sd)
    };
    let ((lg_mean, lg_sd), (w_mean, w_sd)) = (stats(&lg), stats(&w));
    let (lg_err, w_err) = (lg_mean - m.fit.gd_n0_m3.log2(), w_mean - m.fit.w);
    let se = |sd: f64| sd / (k as f64).sqrt();
    eprintln!(
        "matched: log2 Gd error {lg_err:+.4} (spread {lg_sd:.4}, se {:.4}); w error {w_err:+.4} (spread {w_sd:.4}, se {:.4})",
        se(lg_sd),
        se(w_sd)
    );
    assert!(lg_err.abs() < 0.5 * lg_sd && lg_err.abs() < 4.0 * se(lg_sd), "log2 Gd: {lg_err} vs spread {lg_sd}");
    assert!(w_err.abs() < 0.5 * w_sd && w_err.abs() < 4.0 * se(w_sd), "w: {w_err} vs spread {w_sd}");
}

/// With w = 2 a matched PSD takes the paper's arithmetic: a fit of Gd(0.1) = the ISO class's
/// level and w = 2 synthesises the class's synthetic profile bit for bit.
#[test]
fn w_two_matched_synthesis_is_the_synthetic_class_profile() {
    let p = plan("matched", "", 1);
    let c = cells(&p.design)[0];
    let class = class_spec(&p.road, RoadClass::Poor, 9.14);
    assert_eq!(class.psd.phi_n0, Convention::Iso8608.phi_n0(RoadClass::Poor));
    let gd = 1024e-6; // ISO 8608 class D's geometric mean
    let matched = Psd { phi_n0: Psd::phi_n0_from_iso(gd, ISO_N0, 2.0), w: 2.0, ..class.psd };
    assert_eq!(matched.phi_n0.to_bits(), class.psd.phi_n0.to_bits());
    let a = profile_of(&RoadSpec::Synthetic(class), p.seed, &c.id());
    let b = profile_of(&RoadSpec::Synthetic(ProfileSpec { psd: matched, ..class }), p.seed, &c.id());
    assert!(a.elevation_m.iter().zip(&b.elevation_m).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.slope.iter().zip(&b.slope).all(|(x, y)| x.to_bits() == y.to_bits()));
    // And the class profile is the synthetic source's (the study layer's one function).
    let s = Plan::parse(&config("synthetic", "", "", 1), &root().join("t.toml")).unwrap();
    assert!(s.road.measured.is_none());
    assert_eq!(spec_of(&s.road, &c, 9.14, s.seed), RoadSpec::Synthetic(class));
}

fn status(d: &Dir) -> String {
    let o = d.run(&["status"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    o.stdout()
}

/// The keys hold the file's content hash, never its path: a copy under another name in
/// another folder recomputes nothing; one changed value on the bridge recomputes the profiles
/// and the crossing (an aligned window: the file's x = 0 at the entry support, one replicate).
#[test]
fn the_key_is_the_files_content_not_its_path() {
    let text = std::fs::read_to_string(root().join("data/measured_class_d.csv")).unwrap();
    // Two speeds: the statistics stages fit over the speeds of a cell, and need two values.
    let cfg = |file: &str| config("file", file, "window = \"aligned\"", 1);
    let d = Dir::new(&cfg("road.csv"));
    d.write("road.csv", &text);
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stdout().contains("(2 of 2 cases computed"), "{}", o.all());
    std::fs::create_dir_all(d.path().join("elsewhere")).unwrap();
    d.write("elsewhere/renamed.csv", &text);
    std::fs::remove_file(d.path().join("road.csv")).unwrap();
    d.write("pipeline.toml", &cfg("elsewhere/renamed.csv"));
    let s = status(&d);
    assert!(s.lines().filter(|l| !l.trim().is_empty()).all(|l| l.contains("fresh")), "{s}");
    // One value changed: the sample at x = 5 m, on the deck.
    let changed: String =
        text.lines().map(|l| if l.starts_with("5.00,") { "5.00,99.000".to_string() } else { l.to_string() }).collect::<Vec<_>>().join("\n") + "\n";
    assert_ne!(changed, text);
    d.write("elsewhere/renamed.csv", &changed);
    let s = status(&d);
    assert!(s.contains("profiles      stale: parameter road.measured.file_blake3"), "{s}");
    let o = d.run(&["explain", "profiles"]);
    assert!(o.stdout().contains("road.measured.file_blake3"), "{}", o.all());
    let o = d.run(&["run", "all"]);
    assert_eq!(o.code(), 0, "{}", o.all());
    assert!(o.stdout().contains("(2 of 2 cases computed"), "{}", o.all());
}

#[test]
fn a_matched_and_a_file_study_run_and_report() {
    for source in ["matched", "file"] {
        let d = Dir::new(&config(source, "road.csv", "", 2));
        d.write("road.csv", &std::fs::read_to_string(root().join("data/measured_class_d.csv")).unwrap());
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 0, "{source}: {}", o.all());
        let stats = repro::engine::Table::from_parquet(&d.read("results/profiles_stats.parquet")).unwrap();
        let (t, m) = (stats.f64s("target_variance_m2").unwrap()[0], stats.f64s("measured_variance_m2").unwrap()[0]);
        assert!(t > 0.0 && m > 0.0 && (m / t).ln().abs() < 1.0, "{source}: variance {m} vs {t}");
        // `repro simulate` with the pipeline's bridge builds the crossing's road with the same
        // function: it reproduces the row of coupled.parquet bit for bit.
        d.write("case.toml", "[bridge]\nkind = \"pipeline\"\nid = 1\n[vehicle]\nkind = \"hs20\"\n[run]\nspeed_kmh = 60\nload_case = 1\nroad_class = \"poor\"\nreplicate = 2\n");
        let o = d.run(&["simulate", "case.toml", "--out", "sim"]);
        assert_eq!(o.code(), 0, "{source}: {}", o.all());
        let line: serde_json::Value = serde_json::from_str(o.stdout().lines().last().unwrap()).unwrap();
        let g = line["girder"].as_i64().unwrap();
        let c = repro::engine::Table::from_parquet(&d.read("results/coupled.parquet")).unwrap();
        let (rep, gir, rd) = (c.i64s("replicate").unwrap(), c.i64s("girder").unwrap(), c.f64s("rd_m").unwrap());
        let row = (0..rd.len()).find(|&i| rep[i] == 2 && gir[i] == g).unwrap();
        assert_eq!(line["rd_m"].as_f64().unwrap().to_bits(), rd[row].to_bits(), "{source}: {line}");
        // Another class than the file's is refused.
        d.write("case.toml", "[bridge]\nkind = \"pipeline\"\nid = 1\n[vehicle]\nkind = \"hs20\"\n[run]\nspeed_kmh = 60\nroad_class = \"good\"\n");
        let o = d.run(&["simulate", "case.toml", "--out", "sim"]);
        assert!(o.code() == 2 && o.stderr().contains("run.road_class = \"good\""), "{source}: {}", o.all());
    }
}

/// Bad values exit 2, naming the key, before anything is written.
#[test]
fn bad_road_sources_are_refused_naming_the_key() {
    let text = std::fs::read_to_string(root().join("data/measured_class_d.csv")).unwrap();
    // The first 50 m of the sample.
    let short: String = text.lines().take(4 + 1001).map(|l| format!("{l}\n")).collect();
    let cases: Vec<(String, &str)> = vec![
        (config("file", "road.csv", "", 2).replace("source = \"file\"", "source = \"measured\""), "`road.source` = \"measured\": must be one of \"synthetic\", \"file\", \"matched\""),
        (config("file", "nowhere.csv", "", 2), "`road.file` = \"nowhere.csv\": cannot read"),
        (config("file", "road.csv", "format = \"xls\"", 2), "`road.format` = \"xls\": must be one of \"csv\", \"erd\""),
        (config("file", "road.csv", "format = \"erd\"", 2), "`road.file` = \"road.csv\": read as erd: line 1: not an ERD file"),
        (config("file", "bad.csv", "", 2), "`road.file` = \"bad.csv\": read as csv: line 4: elevation \"abc\" is not a number"),
        (config("file", "short.csv", "", 2), "`road.file` = \"short.csv\": its profile is 50.00 m long (x from -300 to -250 m); bridge 1's crossing needs 94.15 m of road (road.approach_m + road.lead_m + span 9.14 m + road.run_out_m"),
        (config("file", "road.csv", "track = 2", 2), "`road.track` = 2: must be a wheel track of road.file, 1 to 1"),
        (config("file", "road.csv", "window = \"aligned\"", 2), "`design.replicates` = 2: must be 1 with road.window = \"aligned\""),
        (config("matched", "road.csv", "window = \"random\"", 2), "`road.window` = (given): is only read with road.source = \"file\""),
        (config("file", "road.csv", "", 2).replace("replicates = 2", "road_classes = [\"good\"]\nreplicates = 2"), "`design.road_classes` = [\"good\"]: with road.source = \"file\" the study has one road, road.file = \"road.csv\", estimated as class \"poor\""),
        (config("file", "road.csv", "", 2).replace("source = \"file\"\nfile = \"road.csv\"", "file = \"road.csv\""), "`road.file` = (given): is only read with road.source = \"file\" or \"matched\""),
        (config("file", "road.csv", "", 2).replace("file = \"road.csv\"", ""), "`road.file` = (missing): road.source = \"file\" needs road.file"),
    ];
    for (cfg, want) in cases {
        let d = Dir::new(&cfg);
        d.write("road.csv", &text);
        d.write("short.csv", &short);
        d.write("bad.csv", "# x\nx_m,elevation_m\n0,0\n0.05,abc\n");
        let o = d.run(&["run", "all"]);
        assert_eq!(o.code(), 2, "{want}: {}", o.all());
        assert!(o.stderr().contains(want), "{want}:\n{}", o.all());
        assert!(!d.path().join("results").exists() && !d.path().join("cache").exists(), "{want}: something was written");
    }
    // The too-short message says what to change.
    let d = Dir::new(&config("file", "short.csv", "", 2));
    d.write("short.csv", &short);
    let e = d.run(&["status"]).stderr();
    assert!(e.contains("shorten road.approach_m") && e.contains("road.source = \"matched\""), "{e}");
}
