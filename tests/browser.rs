//! Pages in a real browser: headless Chromium driven over the DevTools protocol
//! (tests/common/cdp.rs). The committed `results/index.html` loads without an error, shows every
//! figure, and its tables say what `verification.parquet` says; and the client itself sees a
//! page's errors, its scripts' values and its looks (so that a clean page means something).
//!
//! Runs only where Chromium is installed (CI installs it: `.ci/install-chromium.sh`); elsewhere
//! it says so and passes, unless REPRO_REQUIRE_CHROMIUM is set.

use std::path::{Path, PathBuf};
use std::time::Instant;

use base64::Engine as _;

use crate::common::cdp::{self, Browser};

/// The Chromium to use, or None when the test should skip (after saying so).
fn chromium_or_skip() -> Option<PathBuf> {
    let exe = cdp::chromium();
    if exe.is_none() {
        assert!(
            std::env::var_os("REPRO_REQUIRE_CHROMIUM").is_none(),
            "REPRO_REQUIRE_CHROMIUM is set and Chromium is not installed (no /usr/bin/chromium, no chromium or chromium-browser on PATH)"
        );
        println!("SKIPPED: Chromium is not installed; `.ci/install-chromium.sh` installs it (REPRO_REQUIRE_CHROMIUM=1 makes this a failure)");
    }
    exe
}

/// A 3 x 2 red PNG, as the data URI an <img> can carry inline.
fn png_data_uri() -> String {
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, 3, 2);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header().unwrap().write_image_data(&[255, 0, 0].repeat(6)).unwrap();
    format!("data:image/png;base64,{}", base64::engine::general_purpose::STANDARD.encode(&bytes))
}

fn file_url(path: &Path) -> String {
    format!("file://{}", path.display())
}

#[test]
fn cdp_client_sees_console_errors_broken_images_and_takes_a_screenshot() {
    let Some(exe) = chromium_or_skip() else { return };
    let start = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let broken_page = dir.path().join("broken.html");
    let html = format!(
        r#"<!doctype html>
<html><head><meta charset="utf-8"><title>broken</title></head><body>
<table id="t"><tr><th>bridge</th><th>impact factor</th></tr><tr><td>2</td><td id="im">0.27</td></tr></table>
<img id="good" src="{}">
<img id="missing" src="missing.png">
<script>console.error("boom");</script>
</body></html>"#,
        png_data_uri()
    );
    std::fs::write(&broken_page, html).unwrap();
    let clean_page = dir.path().join("clean.html");
    std::fs::write(&clean_page, "<!doctype html><html><head><meta charset=\"utf-8\"><title>clean</title></head><body><p>fine</p></body></html>")
        .unwrap();

    let mut b = Browser::launch(&exe).unwrap_or_else(|e| panic!("{e}"));
    b.open(&file_url(&broken_page), 800, 600).unwrap_or_else(|e| panic!("{e}"));
    let errors = b.errors();
    println!("errors reported: {errors:#?}");
    assert!(errors.iter().any(|e| e.contains("console.error: boom")), "no console.error(\"boom\") in {errors:?}");
    // Chromium logs a file:// image that is not there as a network error of the log (not as an
    // exception): "Failed to load resource: net::ERR_FILE_NOT_FOUND", with the image's URL.
    assert!(
        errors.iter().any(|e| e.starts_with("log network:") && e.contains("ERR_FILE_NOT_FOUND") && e.contains("missing.png")),
        "no load failure of missing.png in {errors:?}"
    );
    assert_eq!(errors.len(), 2, "{errors:?}");
    let good = b.eval("document.getElementById('good').naturalWidth").unwrap();
    let missing = b.eval("document.getElementById('missing').naturalWidth").unwrap();
    assert_eq!((good.as_u64(), missing.as_u64()), (Some(3), Some(0)), "naturalWidth of the data-URI image and of the missing one");
    assert_eq!(b.eval("document.getElementById('im').textContent").unwrap(), "0.27");
    assert_eq!(b.eval("document.querySelectorAll('#t td').length").unwrap(), 2);
    let e = b.eval("null.x").unwrap_err();
    assert!(e.contains("TypeError"), "{e}");
    assert_eq!(b.eval("new Promise(r => setTimeout(() => r(6 * 7), 10))").unwrap(), 42);

    let shot = dir.path().join("broken.png");
    b.screenshot(&shot).unwrap_or_else(|e| panic!("{e}"));
    let bytes = std::fs::read(&shot).unwrap();
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "not a PNG: {} bytes", bytes.len());
    let info = png::Decoder::new(std::io::Cursor::new(&bytes)).read_info().unwrap().info().clone();
    assert!(info.width > 0 && info.height > 0, "{} x {}", info.width, info.height);
    assert_eq!(info.width, 800, "the page is as wide as the viewport");

    b.open(&file_url(&clean_page), 800, 600).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.errors(), Vec::<String>::new(), "a page without errors");
    assert_eq!(b.eval("document.title").unwrap(), "clean");
    drop(b);
    println!("browser test took {:.1} s", start.elapsed().as_secs_f64());
}

/// A number as the report prints it, with the half-width of its last printed digit: "9.32" is
/// 9.32 +- 0.005, "9.402e30" is +- 0.0005e30, "inf" is infinity exactly.
fn printed(s: &str) -> Option<(f64, f64)> {
    let s = s.trim().trim_end_matches('%').trim();
    let v: f64 = s.parse().ok()?;
    if !v.is_finite() {
        return Some((v, 0.0));
    }
    let (mantissa, exp) = match s.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().ok()?),
        None => (s, 0),
    };
    let decimals = mantissa.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    Some((v, 0.5 * 10f64.powi(exp - decimals) * 1.000001))
}

/// `x`, or `x [lo, hi]`, as printed: the three numbers (lo = hi = x without an interval).
fn with_interval(s: &str) -> Option<[(f64, f64); 3]> {
    match s.split_once(" [") {
        Some((x, rest)) => {
            let (lo, hi) = rest.trim_end_matches(']').split_once(", ")?;
            Some([printed(x)?, printed(lo)?, printed(hi)?])
        }
        None => {
            let x = printed(s)?;
            Some([x, x, x])
        }
    }
}

fn near(what: &str, printed: (f64, f64), exact: f64) {
    let ok = if printed.0.is_nan() || exact.is_nan() {
        printed.0.is_nan() && exact.is_nan()
    } else if printed.0.is_infinite() || exact.is_infinite() {
        printed.0 == exact
    } else {
        (printed.0 - exact).abs() <= printed.1
    };
    assert!(ok, "{what}: the page prints {} (+- {:e}), verification.parquet holds {exact}", printed.0, printed.1);
}

#[test]
fn the_committed_index_html_loads_clean_shows_every_figure_and_its_tables_equal_verification_parquet() {
    let Some(exe) = chromium_or_skip() else { return };
    let start = Instant::now();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let results = root.join("results");
    // The page is the page of the files beside it (not of an earlier manifest or study).
    assert_eq!(repro::site::check(&results), None, "results/index.html is stale: `repro run all` writes it anew");
    let verification = repro::engine::Table::from_parquet(&std::fs::read(results.join("verification.parquet")).unwrap()).unwrap();

    let mut b = Browser::launch(&exe).unwrap_or_else(|e| panic!("{e}"));
    b.open(&file_url(&results.join("index.html")), 1280, 900).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(b.errors(), Vec::<String>::new(), "results/index.html reports errors");

    // The first screen (1280 x 900) holds the summary, and its counts are verification.parquet's.
    let bar = b
        .eval("[...document.querySelectorAll('#summary .verdict-bar span')].map(s => [s.dataset.verdict, Number(s.dataset.count), s.getBoundingClientRect().bottom])")
        .unwrap();
    let bar = bar.as_array().unwrap();
    let verdicts = verification.strs("verdict").unwrap();
    assert!(bar.len() >= 2, "the summary's bar: {bar:?}");
    for seg in bar {
        let v = seg[0].as_str().unwrap();
        assert_eq!(seg[1].as_u64().unwrap() as usize, verdicts.iter().filter(|x| *x == v).count(), "the summary's count of {v}");
        assert!(seg[2].as_f64().unwrap() <= 900.0, "the summary's bar ends below the first screen: {seg}");
    }
    let shown: u64 = bar.iter().map(|s| s[1].as_u64().unwrap()).sum();
    let reproduction = verdicts.iter().filter(|v| ["agrees", "consistent", "inconclusive", "differs"].contains(&v.as_str())).count();
    assert_eq!(shown as usize, reproduction, "the bar covers every reproduction check");

    // The departures, one line each, as many as the report's departures table has rows.
    let lines = b.eval("document.querySelectorAll('#summary ul.departures li').length").unwrap().as_u64().unwrap();
    let report = std::fs::read_to_string(results.join("REPORT.md")).unwrap();
    let (_, rows) =
        repro::site::markdown::table_under(&report, "Where the reproduction departs from the paper, and why").expect("the departures table");
    assert!(lines > 0 && lines as usize == rows.len(), "{lines} departure lines, {} rows in REPORT.md", rows.len());

    // Every image decoded: the figures of the run and of the studies beside it.
    let images = b.eval("[...document.images].map(i => [i.getAttribute('src'), i.complete, i.naturalWidth])").unwrap();
    let images = images.as_array().unwrap();
    assert!(
        images.len() >= repro::stage_statistics::catalogue::FIGURES.len(),
        "{} images, the run alone has {} figures",
        images.len(),
        repro::stage_statistics::catalogue::FIGURES.len()
    );
    for i in images {
        assert!(i[1] == true && i[2].as_u64().unwrap_or(0) > 0, "an image is not decoded: {i}");
    }
    // Every link inside the page lands on an anchor of the page.
    let dangling = b
        .eval("[...document.querySelectorAll('a[href^=\"#\"]')].map(a => a.getAttribute('href')).filter(h => !document.getElementById(h.slice(1)))")
        .unwrap();
    assert_eq!(dangling, serde_json::json!([]), "links to anchors the page does not have");
    // Every other link is the web, or a file that is there.
    let files = b.eval("[...document.querySelectorAll('a[href]')].map(a => a.href).filter(h => h.startsWith('file:')).map(h => decodeURIComponent(new URL(h).pathname))").unwrap();
    let files: Vec<String> = files.as_array().unwrap().iter().map(|f| f.as_str().unwrap().to_string()).collect();
    assert!(files.len() > 10, "{files:?}");
    for f in &files {
        assert!(Path::new(f).exists(), "the page links {f}, which is not there");
    }
    let schemes = b.eval("[...document.querySelectorAll('a[href]')].map(a => new URL(a.href).protocol).filter(p => !['file:', 'http:', 'https:', 'mailto:'].includes(p))").unwrap();
    assert_eq!(schemes, serde_json::json!([]), "links of another scheme (javascript: ...)");

    // The check tables: one row per row of verification.parquet, anchored at it, every number
    // within its printed precision, the same verdict.
    let rows = b
        .eval("[...document.querySelectorAll('tr[id^=\"check-\"]')].map(r => [r.id, ...[...r.cells].map(c => [c.textContent, c.className])])")
        .unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), verification.height(), "check rows in the page against rows of verification.parquet");
    let (names, paper, ours, lo, hi, verdict) = (
        verification.strs("check").unwrap(),
        verification.f64s("paper").unwrap(),
        verification.f64s("ours").unwrap(),
        verification.f64s("lo").unwrap(),
        verification.f64s("hi").unwrap(),
        verification.strs("verdict").unwrap(),
    );
    let mut seen = vec![false; verification.height()];
    for r in rows {
        let n: usize = r[0].as_str().unwrap().trim_start_matches("check-").parse().unwrap();
        let cell = |k: usize| r[k + 1][0].as_str().unwrap().to_string();
        let class = |k: usize| r[k + 1][1].as_str().unwrap().to_string();
        seen[n] = true;
        // Columns: row, check, source, paper, ours [interval], distance, rule, verdict, figure.
        assert_eq!(cell(0), n.to_string());
        assert_eq!(cell(1), names[n], "row {n}");
        near(&format!("row {n} paper"), printed(&cell(3)).unwrap(), paper[n]);
        let [o, l, h] = with_interval(&cell(4)).unwrap_or_else(|| panic!("row {n}: ours {:?}", cell(4)));
        for (what, p, x) in [("ours", o, ours[n]), ("lo", l, lo[n]), ("hi", h, hi[n])] {
            near(&format!("row {n} {what}"), p, x);
        }
        assert_eq!(cell(7), verdict[n], "row {n}");
        assert_eq!(class(6), "", "row {n}: the rule is no verdict, whatever its last word");
        assert_eq!(class(7), format!("v-{}", verdict[n].to_lowercase()), "row {n}: the verdict's colour");
    }
    assert!(seen.iter().all(|s| *s), "rows of verification.parquet missing from the page");

    // The paper's Tables 3 and 4 beside ours: each cell "paper / ours [lo, hi], verdict" says what
    // the check of that cell says.
    let tables = b.eval(
        "[...document.querySelectorAll('#report h2 ~ p')].filter(p => /^Load Case I+$/.test(p.textContent)).map(p => [p.textContent, [...p.nextElementSibling.querySelectorAll('tr')].map(r => [...r.cells].map(c => c.textContent))])",
    )
    .unwrap();
    let tables = tables.as_array().unwrap();
    assert_eq!(tables.len(), 2, "Tables 3 and 4 (Load Cases I and II): {tables:?}");
    let mut cells = 0;
    for t in tables {
        let lc = if t[0] == "Load Case I" { 1 } else { 2 };
        let rows = t[1].as_array().unwrap();
        let head: Vec<&str> = rows[0].as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
        for r in &rows[1..] {
            let r: Vec<&str> = r.as_array().unwrap().iter().map(|c| c.as_str().unwrap()).collect();
            for (k, text) in r.iter().enumerate().skip(1) {
                let name = format!("chi-square, {}, load case {lc}, {}", r[0], head[k].replace(' ', "_"));
                let n = names.iter().position(|c| *c == name).unwrap_or_else(|| panic!("no check {name}"));
                let (p, rest) = text.split_once(" / ").unwrap();
                let (numbers, v) = rest.rsplit_once(", ").unwrap();
                near(&format!("{name}: paper"), printed(p).unwrap(), paper[n]);
                let [o, l, h] = with_interval(numbers).unwrap();
                for (what, p, x) in [("ours", o, ours[n]), ("lo", l, lo[n]), ("hi", h, hi[n])] {
                    near(&format!("{name}: {what}"), p, x);
                }
                assert_eq!(v, verdict[n], "{name}");
                cells += 1;
            }
        }
    }
    assert_eq!(cells, 30, "Tables 3 and 4 have 2 x 3 distributions x 5 classes");

    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("index.png");
    b.screenshot(&shot).unwrap_or_else(|e| panic!("{e}"));
    let info = png::Decoder::new(std::io::Cursor::new(std::fs::read(&shot).unwrap())).read_info().unwrap().info().clone();
    assert!(info.width == 1280 && info.height > 5000, "a screenshot of the whole page: {} x {}", info.width, info.height);
    drop(b);
    println!(
        "screenshot of results/index.html: {} ({} x {}); the test took {:.1} s",
        shot.display(),
        info.width,
        info.height,
        start.elapsed().as_secs_f64()
    );
}

#[test]
fn printed_numbers_carry_their_precision() {
    assert_eq!(printed("9.32").map(|p| p.0), Some(9.32));
    assert!((printed("9.32").unwrap().1 - 0.005).abs() < 1e-8);
    assert!((printed("227").unwrap().1 - 0.5).abs() < 1e-6);
    assert!((printed("9.402e30").unwrap().1 - 0.0005e30).abs() < 1e22);
    assert_eq!(printed("inf"), Some((f64::INFINITY, 0.0)));
    assert_eq!(with_interval("3.13 [1.16, 34.54]").map(|x| x[2].0), Some(34.54));
    assert!(printed("x").is_none());
}

/// The committed pages are the pages of the committed files: a change of the page's code that is
/// not followed by `repro run all` (or a hand edit of a page) fails here, without a browser.
#[test]
fn every_committed_index_html_is_the_page_of_the_files_beside_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let results = root.join("results");
    let mut runs = vec![(results.clone(), root.join("figures"))];
    for e in std::fs::read_dir(&results).unwrap().flatten() {
        if e.path().join("index.html").exists() {
            runs.push((e.path(), e.path().join("figures")));
        }
    }
    assert!(runs.len() >= 5, "the paper run and the four measured-road runs: {runs:?}");
    for (r, f) in runs {
        let page = repro::site::page(&r, &f).unwrap().unwrap_or_else(|| panic!("{}: no report", r.display()));
        let committed = std::fs::read_to_string(r.join("index.html")).unwrap();
        assert!(committed == page, "{}: not the page of the files beside it (`repro run all` writes it)", r.join("index.html").display());
        assert_eq!(repro::site::check(&r), None);
    }
}
