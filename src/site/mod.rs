//! `results/index.html`: the run as one page a reviewer opens in a browser, offline.
//!
//! The page is made from the published files and nothing else, after they are published: the
//! report (`REPORT.md`, rendered, so the two cannot disagree), every figure of the manifest
//! (the PNG beside the page, shown, its SVG linked), the studies written beside the run when they are
//! there (`SENSITIVITY.md`, `CAUSES.md`, `TAILS.md`, `GSA.md` with their figures), the runs of other
//! configurations kept in sub-directories of the results (the measured-road study), the open
//! points (`docs/OPEN_POINTS.md`) and how to cite (`CITATION.cff`). It holds no script.
//!
//! It is never cached: `repro run`, `repro verify`, `repro sweep` and `repro tails` write it anew
//! after they publish, in well under a second. It records the content hash of the manifest and
//! of every study it embeds, so `repro status` tells a page made from other files (a kill
//! between a publish and the page) from the page of this set: [`check`].

pub mod markdown;
mod summary;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;

use crate::engine::key::content_hash;
use crate::engine::publish::{Destinations, Manifest};
use crate::engine::store::write_atomic;
use crate::stage_statistics::catalogue::FIGURES;
use markdown::{escape, slug, to_html, to_html_folding};

/// The page's file name, in the results directory.
pub const INDEX: &str = "index.html";

/// How to cite the software and the study (the top-level CITATION.cff, read at build time).
const CITATION: &str = include_str!("../../CITATION.cff");
/// What the reproduction has not settled (read at build time; the README links it).
const OPEN_POINTS: &str = include_str!("../../docs/OPEN_POINTS.md");

/// The studies another command writes beside the run: (file, figure, anchor, what writes it).
const STUDIES: [(&str, &str, &str, &str); 4] = [
    ("SENSITIVITY.md", "sensitivity.png", "sensitivity", "repro sweep configs/sensitivity.toml"),
    ("CAUSES.md", "causes.png", "causes", "repro sweep configs/causes.toml"),
    ("TAILS.md", "tails.png", "tails", "repro tails"),
    ("GSA.md", "gsa_morris.png", "gsa", "repro study configs/gsa.toml"),
];

const STYLE: &str = include_str!("style.css");

/// The report's long sections, folded on the page (a link into one opens it): every check, the
/// formula checks, the calibration, the fits and the choices.
const FOLDED: [&str; 5] = ["Reproduction checks", "Formula checks", "Calibration", "What was fitted", "Choices this run used"];

/// Writes `results/index.html` for the published set in `results` and `figures`, and returns its
/// path; `None` when no report is published there. A mixed set is refused: its page would hold
/// files of two runs.
pub fn write(results: &Path, figures: &Path) -> anyhow::Result<Option<PathBuf>> {
    let Some(page) = page(results, figures)? else { return Ok(None) };
    let path = results.join(INDEX);
    write_atomic(&path, page.as_bytes()).map_err(|e| anyhow::anyhow!("results I/O at {}: {e}", path.display()))?;
    Ok(Some(path))
}

/// The files a page is made from besides the run's own: the studies beside it and the manifest
/// of every run in a sub-directory, by their names relative to `results`, in a fixed order.
fn sources_now(results: &Path) -> Vec<String> {
    let mut now: Vec<String> = vec!["manifest.json".into()];
    now.extend(STUDIES.iter().map(|s| s.0.to_string()).filter(|f| results.join(f).exists()));
    now.extend(run_dirs(results).iter().filter_map(|d| d.file_name()).map(|n| format!("{}/manifest.json", n.to_string_lossy())));
    now
}

/// The hash a page records of a file it is made from. A manifest names its files by the path
/// they were published under (absolute for a cluster's run): it is hashed with each record
/// named by its file name alone, so the same set published elsewhere gives the same page.
fn source_hash(name: &str, bytes: &[u8]) -> String {
    if !name.ends_with("manifest.json") {
        return content_hash(bytes);
    }
    match serde_json::from_slice::<Manifest>(bytes) {
        Ok(m) => {
            let by_file: BTreeMap<String, &crate::engine::publish::FileRecord> =
                m.files.iter().map(|(k, r)| (Path::new(k).file_name().map_or(k.clone(), |f| f.to_string_lossy().into_owned()), r)).collect();
            content_hash(&serde_json::to_vec(&by_file).unwrap_or_default())
        }
        Err(_) => content_hash(bytes),
    }
}

/// Why the page in `results` is not the page of the files beside it, if it is not: it is
/// missing where a report is published, or was made from another manifest, study file or
/// sub-directory run (or from one that is gone).
pub fn check(results: &Path) -> Option<String> {
    let index = results.join(INDEX);
    let Ok(page) = std::fs::read_to_string(&index) else {
        let reported = std::fs::read_to_string(results.join("manifest.json")).is_ok_and(|m| m.contains("REPORT.md\""));
        return reported.then(|| format!("{}: missing beside a published report (`repro run` writes it)", index.display()));
    };
    let mut built: Vec<(String, String)> = Vec::new();
    for line in page.lines().take_while(|l| !l.starts_with("<body")) {
        if let Some(rest) = line.strip_prefix("<meta name=\"repro-source\" content=\"") {
            if let Some((file, hash)) = rest.trim_end_matches("\">").split_once('=') {
                built.push((file.to_string(), hash.to_string()));
            }
        }
    }
    if !built.iter().any(|(f, _)| f == "manifest.json") {
        return Some(format!("{}: records no manifest.json it was made from (not written by this repro?)", index.display()));
    }
    let now = sources_now(results);
    for f in &now {
        if !built.iter().any(|(b, _)| b == f) {
            return Some(format!("{}: made before {f} was written: a mixed set (`repro run` writes it anew)", index.display()));
        }
    }
    for (file, hash) in &built {
        match std::fs::read(results.join(file)) {
            Ok(b) if source_hash(file, &b) == *hash => {}
            Ok(_) => {
                return Some(format!(
                    "{}: made from another {file} than the one beside it: a mixed set (`repro run` writes it anew)",
                    index.display()
                ))
            }
            Err(_) => return Some(format!("{}: made from {file}, which is gone: a mixed set", index.display())),
        }
    }
    None
}

/// The file published under `name` (as the manifest records it), from the results or figures
/// directory, with its record.
fn published<'m>(manifest: &'m Manifest, results: &Path, figures: &Path, name: &str) -> Option<(&'m crate::engine::publish::FileRecord, Vec<u8>)> {
    let (key, rec) = manifest.files.iter().find(|(k, _)| Path::new(k).file_name().is_some_and(|f| f == name))?;
    let file = Path::new(key).file_name()?;
    let bytes = [results.join(file), figures.join(file)].into_iter().find_map(|p| std::fs::read(p).ok())?;
    Some((rec, bytes))
}

/// The page of the published set in `results` and `figures` (what `write` writes); `None` when
/// no report is published there.
pub fn page(results: &Path, figures: &Path) -> anyhow::Result<Option<String>> {
    let Ok(manifest_bytes) = std::fs::read(results.join("manifest.json")) else { return Ok(None) };
    let manifest: Manifest =
        serde_json::from_slice(&manifest_bytes).map_err(|e| anyhow::anyhow!("{}: {e}", results.join("manifest.json").display()))?;
    let Some((report_rec, report)) = published(&manifest, results, figures, "REPORT.md") else { return Ok(None) };
    let bad = Destinations { results: results.to_path_buf(), figures: figures.to_path_buf(), run_log: None }.check();
    if !bad.is_empty() {
        anyhow::bail!("{} not written: the published files are a mixed set ({})", results.join(INDEX).display(), bad.join("; "));
    }
    let report = String::from_utf8_lossy(&report).into_owned();
    let to_figures = relative(results, figures);

    // The figures: the manifest's, in the report's order, then the studies'.
    let mut shown: Vec<(String, String, Vec<u8>)> = Vec::new(); // (file, caption, png)
    for (file, caption) in FIGURES {
        if let Some((_, png)) = published(&manifest, results, figures, file) {
            shown.push((file.to_string(), caption.to_string(), png));
        }
    }
    let studies: Vec<(&str, &str, &str, &str, String)> = STUDIES
        .iter()
        .filter_map(|&(md, png, anchor, by)| std::fs::read_to_string(results.join(md)).ok().map(|t| (md, png, anchor, by, t)))
        .collect();
    let mut anchors: BTreeMap<String, String> = shown.iter().map(|(f, _, _)| (f.clone(), figure_anchor(f))).collect();
    for (md, png, anchor, _, _) in &studies {
        anchors.insert(md.to_string(), anchor.to_string());
        for (k, page) in pages(figures, png).iter().enumerate() {
            anchors.insert(page.clone(), format!("{anchor}-figure{}", if k == 0 { String::new() } else { format!("-{}", k + 1) }));
        }
        // A link to the one-page name reaches the first page.
        if !pages(figures, png).is_empty() {
            anchors.entry(png.to_string()).or_insert_with(|| format!("{anchor}-figure"));
        }
    }

    let sources: Vec<(String, String)> = sources_now(results)
        .into_iter()
        .map(|f| (source_hash(&f, &std::fs::read(results.join(&f)).unwrap_or_default()), f))
        .map(|(h, f)| (f, h))
        .collect();
    let params = &report_rec.params;
    let seed = params.get("seed").map_or("-".into(), Value::to_string);
    let title = report.lines().next().unwrap_or("").trim_start_matches("# ").to_string();

    let mut s = String::new();
    s += "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n";
    for (f, h) in &sources {
        s += &format!("<meta name=\"repro-source\" content=\"{}={h}\">\n", escape(f));
    }
    s += &format!("<title>{}</title>\n<style>\n{STYLE}</style>\n</head>\n", escape(&title));
    s += "<body>\n<header>\n";
    s += &format!("<h1>{}</h1>\n", escape(&title));
    if let Some((_, bytes)) = published(&manifest, results, figures, "verification.parquet") {
        let table = crate::engine::Table::from_parquet(&bytes).map_err(|e| anyhow::anyhow!("verification.parquet: {e}"))?;
        s += &summary::html(&table, &report, &anchors)?;
    }
    s += &format!(
        "<details class=\"provenance\"><summary>Provenance</summary><p>repro {} · seed {} · stage <code>report</code>, key <code>{}</code> · manifest <code>{}</code></p></details>\n",
        escape(&report_rec.crate_version),
        escape(&seed),
        &report_rec.key[..report_rec.key.len().min(16)],
        &sources[0].1[..16],
    );
    s += "</header>\n<nav><ul>\n<li><a href=\"#report\">The run against the paper</a></li>\n<li><a href=\"#figures\">Figures</a></li>\n";
    for (_, _, anchor, _, text) in &studies {
        let t = text.lines().next().unwrap_or(anchor).trim_start_matches("# ");
        s += &format!("<li><a href=\"#{anchor}\">{}</a></li>\n", escape(t));
    }
    let runs = measured_runs(results);
    if !runs.is_empty() {
        s += "<li><a href=\"#measured\">The measured-road study</a></li>\n";
    }
    s += "<li><a href=\"#open-points\">Open points</a></li>\n<li><a href=\"#cite\">How to cite</a></li>\n</ul></nav>\n<main>\n";

    s += "<section id=\"report\">\n";
    let exists = |url: &str| results.join(url).exists();
    s += &to_html_folding(report.split_once('\n').map_or("", |(_, rest)| rest), "report-", &anchors, 0, &exists, &|h| {
        FOLDED.iter().any(|f| h.starts_with(f))
    });
    s += "</section>\n";

    s += "<section id=\"figures\">\n<h2>Figures</h2>\n";
    for (file, caption, png) in &shown {
        s += &figure(&figure_anchor(file), caption, png, &format!("{to_figures}{file}"));
    }
    s += "</section>\n";

    for (_, png, anchor, by, text) in &studies {
        s += &format!("<section id=\"{anchor}\">\n<p class=\"written-by\">Written by <code>{}</code>.</p>\n", escape(by));
        // A study is long: its body folds under its title.
        s += &to_html_folding(text, &format!("{anchor}-"), &anchors, 1, &exists, &|_| true);
        for (k, page) in pages(figures, png).iter().enumerate() {
            if let Ok(bytes) = std::fs::read(figures.join(page)) {
                let id = format!("{anchor}-figure{}", if k == 0 { String::new() } else { format!("-{}", k + 1) });
                s += &figure(&id, &format!("figures/{page}"), &bytes, &format!("{to_figures}{page}"));
            }
        }
        s += "</section>\n";
    }

    if !runs.is_empty() {
        s += "<section id=\"measured\">\n<h2>The measured-road study</h2>\n<p>The whole pipeline on a measured profile (README, \"A study on a measured road\"): each run below is another configuration, published in its own directory with its own page.</p>\n";
        s += "<div class=\"table\"><table>\n<thead><tr><th>run</th><th>road</th><th>bridges</th><th>class</th><th>the run against the paper</th></tr></thead>\n<tbody>\n";
        for r in &runs {
            s += &format!(
                "<tr><td><a href=\"{0}/{INDEX}\">{0}</a></td><td>{1}</td><td>{2}</td><td>{3}</td><td>{4}</td></tr>\n",
                escape(&r.name),
                escape(&r.road),
                escape(&r.bridges),
                escape(&r.class),
                to_html(&r.summary, "", &BTreeMap::new(), 0, &|_| false).trim().trim_start_matches("<p>").trim_end_matches("</p>")
            );
        }
        s += "</tbody></table></div>\n</section>\n";
    }

    s += "<section id=\"open-points\">\n";
    s += &to_html(OPEN_POINTS, "open-", &anchors, 1, &exists);
    s += "</section>\n";
    s += &format!(
        "<section id=\"cite\">\n<h2>How to cite</h2>\n<p>From <code>CITATION.cff</code>: {}</p>\n<pre>{}</pre>\n</section>\n",
        escape(&citation_line()),
        escape(CITATION)
    );
    s += "</main>\n</body>\n</html>\n";
    Ok(Some(s))
}

/// A figure, the PNG beside the page at `src` (relative), with its caption and its SVG linked.
/// The PNG's bytes give its size, so the page does not reflow as images load.
fn figure(id: &str, caption: &str, png: &[u8], src: &str) -> String {
    let (w, h) = png_size(png).unwrap_or((0, 0));
    let svg = src.strip_suffix(".png").map_or(String::new(), |s| format!(" · <a href=\"{}.svg\">SVG</a>", escape(s)));
    format!(
        "<figure id=\"{}\">\n<a href=\"{1}\"><img src=\"{1}\" width=\"{w}\" height=\"{h}\" alt=\"{2}\"></a>\n<figcaption>{2}{svg}</figcaption>\n</figure>\n",
        escape(id),
        escape(src),
        escape(caption),
    )
}

/// The pages of the study figure `png` in `figures`: itself, or `stem_p1.png`, `stem_p2.png`, ...
/// (`plot::page_stems`); empty when there is none.
fn pages(figures: &Path, png: &str) -> Vec<String> {
    let stem = png.trim_end_matches(".png");
    if figures.join(png).exists() {
        return vec![png.to_string()];
    }
    (1..).map(|k| format!("{stem}_p{k}.png")).take_while(|p| figures.join(p).exists()).collect()
}

fn figure_anchor(file: &str) -> String {
    slug("fig-", file.trim_end_matches(".png"))
}

/// Width and height of a PNG, from its header.
fn png_size(png: &[u8]) -> Option<(u32, u32)> {
    let d = png::Decoder::new(std::io::Cursor::new(png)).read_info().ok()?;
    Some((d.info().width, d.info().height))
}

/// The path from directory `from` to directory `to`, with a trailing '/' ("" when the same).
fn relative(from: &Path, to: &Path) -> String {
    let (Ok(a), Ok(b)) = (from.canonicalize(), to.canonicalize()) else { return String::new() };
    let common = a.components().zip(b.components()).take_while(|(x, y)| x == y).count();
    let mut s = String::new();
    for _ in a.components().skip(common) {
        s += "../";
    }
    for c in b.components().skip(common) {
        s += &format!("{}/", c.as_os_str().to_string_lossy());
    }
    s
}

/// One published run of another configuration, in a sub-directory of the results.
struct Run {
    name: String,
    road: String,
    bridges: String,
    class: String,
    summary: String,
}

/// The sub-directories of `results` that hold a published run (its manifest and report), sorted.
fn run_dirs(results: &Path) -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(results)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.join("REPORT.md").is_file() && p.join("manifest.json").is_file())
        .collect();
    dirs.sort();
    dirs
}

/// The runs published in sub-directories of `results`.
fn measured_runs(results: &Path) -> Vec<Run> {
    run_dirs(results)
        .iter()
        .filter_map(|d| {
            let manifest: Manifest = serde_json::from_slice(&std::fs::read(d.join("manifest.json")).ok()?).ok()?;
            let rec = manifest.files.iter().find(|(k, _)| k.ends_with("REPORT.md"))?.1;
            let report = std::fs::read_to_string(d.join("REPORT.md")).ok()?;
            let p = &rec.params;
            let road = &p["road"];
            let m = &road["measured"];
            let road = match m["source"].as_str() {
                Some(src) => {
                    format!("{src}, window {}, fitted w {:.2}", m["window"].as_str().unwrap_or("-"), m["fit"]["w"].as_f64().unwrap_or(f64::NAN))
                }
                None => "synthetic (Eq. 3)".into(),
            };
            let list = |v: &Value| {
                v.as_array().map_or("-".into(), |a| a.iter().map(|x| x.to_string().trim_matches('"').to_string()).collect::<Vec<_>>().join(", "))
            };
            Some(Run {
                name: d.file_name()?.to_string_lossy().into_owned(),
                road,
                bridges: list(&p["design"]["main_bridges"]),
                class: list(&p["design"]["road_classes"]).replace('_', " "),
                summary: report.split("\n\n").find(|para| para.starts_with("**Reproduction checks")).unwrap_or("").to_string(),
            })
        })
        .collect()
}

/// "Authors (year). Title. Journal volume, start-end." of CITATION.cff's preferred citation, and
/// the software's title and version.
fn citation_line() -> String {
    let field = |block: &str, key: &str| {
        block.lines().find_map(|l| l.trim().strip_prefix(&format!("{key}:")).map(|v| v.trim().trim_matches('"').to_string())).unwrap_or_default()
    };
    let (software, paper) = CITATION.split_once("preferred-citation:").unwrap_or((CITATION, ""));
    let families: Vec<String> = paper.lines().filter_map(|l| l.trim().strip_prefix("- family-names:").map(|v| v.trim().to_string())).collect();
    format!(
        "{} ({}). {}. {} {}, {}-{}. Software: {}, version {}.",
        families.join(" & "),
        field(paper, "year"),
        field(paper, "title"),
        field(paper, "journal"),
        field(paper, "volume"),
        field(paper, "start"),
        field(paper, "end"),
        field(software, "title"),
        field(software, "version")
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_citation_names_the_paper_and_this_version() {
        let c = citation_line();
        assert!(c.starts_with("Deng & Cai (2010). Development of dynamic impact factor"), "{c}");
        assert!(c.contains("Engineering Structures 32, 21-31"), "{c}");
        // CITATION.cff's version is the package's: one of them was not bumped otherwise.
        assert!(c.ends_with(&format!("version {}.", env!("CARGO_PKG_VERSION"))), "{c}");
    }

    #[test]
    fn a_manifest_is_hashed_by_its_files_not_where_they_were_published() {
        let m = |prefix: &str, hash: &str| {
            format!("{{\"files\":{{\"{prefix}results/a.parquet\":{{\"stage\":\"s\",\"key\":\"k\",\"hash\":\"{hash}\",\"params\":null,\"crate_version\":\"0.1.0\"}}}}}}")
        };
        let here = source_hash("manifest.json", m("", "h1").as_bytes());
        assert_eq!(here, source_hash("manifest.json", m("/tmp/cluster/run/", "h1").as_bytes()), "the same set published elsewhere");
        assert_ne!(here, source_hash("manifest.json", m("", "h2").as_bytes()), "another file's content");
        assert_ne!(here, content_hash(m("", "h1").as_bytes()), "a manifest is read, not hashed as bytes");
    }

    #[test]
    fn relative_paths_between_the_results_and_the_figures() {
        let t = tempfile::tempdir().unwrap();
        let (r, f, sub) = (t.path().join("results"), t.path().join("figures"), t.path().join("results/run/figures"));
        for d in [&r, &f, &sub] {
            std::fs::create_dir_all(d).unwrap();
        }
        assert_eq!(relative(&r, &f), "../figures/");
        assert_eq!(relative(&r.join("run"), &sub), "figures/");
        assert_eq!(relative(&r, &r), "");
    }
}
