//! The page's first screen: how many of the paper's numbers the run reproduces, as a bar of the
//! reproduction checks' verdicts with their counts, the formula checks and the calibration
//! beside it, and a link to the departures. Counted from `verification.parquet`, the same rows
//! the report's tables show.

use std::collections::BTreeMap;

use super::markdown::{escape, slug};
use crate::engine::Table;
use crate::stage_statistics::check::Verdict;

/// The report's section that lists the departures (its heading).
pub const DEPARTURES: &str = "Where the reproduction departs from the paper, and why";

/// The report's section of every check (its heading).
const CHECKS: &str = "Reproduction checks";

/// The reproduction checks' verdicts, in the bar's order: the verdict, its word after a count,
/// and what it means.
const REPRODUCTION: [(Verdict, &str, &str); 4] = [
    (Verdict::Agrees, "agree", "agree with the paper"),
    (Verdict::Consistent, "consistent", "consistent in verdict only"),
    (Verdict::Inconclusive, "inconclusive", "inconclusive (our interval holds both outcomes)"),
    (Verdict::Differs, "differ", "differ from the paper"),
];

/// The summary block: the verdict bar, and the report's departures one line each (from the
/// table under its departures heading in `report`, the markdown the page renders), each linked to
/// its evidence (`anchors`: a study's file to its section on the page).
pub fn html(verification: &Table, report: &str, anchors: &BTreeMap<String, String>) -> anyhow::Result<String> {
    let departures = slug("report-", DEPARTURES);
    let verdicts = verification.strs("verdict").map_err(|e| anyhow::anyhow!("verification.parquet: {e}"))?;
    // Counted by the verdicts' own names, as verification.parquet writes them.
    let count = |v: Verdict| verdicts.iter().filter(|x| *x == v.name()).count();
    let total: usize = REPRODUCTION.iter().map(|(v, ..)| count(*v)).sum();
    let mut s = String::from("<section id=\"summary\">\n");
    s += &format!("<p class=\"summary-line\"><strong>{} of {total} reproduction checks agree with the paper.</strong> ", count(Verdict::Agrees));
    s += &format!(
        "Formula checks (the paper's equations transcribed): {} pass, {} fail. Calibration: {} values shown, never counted as agreement. <a href=\"#{}\">The departures, and why</a> · <a href=\"#{}\">every check</a></p>\n",
        count(Verdict::Pass),
        count(Verdict::Fail),
        count(Verdict::Shown),
        escape(&departures),
        escape(&slug("report-", CHECKS))
    );
    s += "<div class=\"verdict-bar\" role=\"img\" aria-label=\"the reproduction checks by verdict\">\n";
    for (verdict, word, meaning) in REPRODUCTION {
        let (n, v) = (count(verdict), verdict.name());
        if n > 0 {
            s += &format!(
                "<span class=\"{}\" data-verdict=\"{v}\" data-count=\"{n}\" style=\"flex: {n}\" title=\"{n} {}\">{n} {}</span>\n",
                verdict.css_class(),
                escape(meaning),
                escape(word)
            );
        }
    }
    s += "</div>\n";
    if let Some((head, rows)) = super::markdown::table_under(report, DEPARTURES) {
        let col = |name: &str| head.iter().position(|h| h == name);
        if let (Some(what), Some(paper), Some(ours), Some(verdict), Some(by)) =
            (col("departure"), col("the paper"), col("this run [interval]"), col("verdict"), col("causes studied in"))
        {
            s += "<ul class=\"departures\">\n";
            for r in &rows {
                let cell = |k: usize| r.get(k).map_or("", String::as_str);
                let v = cell(verdict);
                let verdict_html = match super::markdown::verdict_class(v) {
                    Some(c) => format!(" <span class=\"{c}\">{}</span>", escape(v)),
                    None => String::new(),
                };
                let evidence = match anchors.get(cell(by)) {
                    Some(a) => format!(" \u{b7} <a href=\"#{}\">{}</a>", escape(a), escape(cell(by))),
                    None => String::new(),
                };
                s += &format!(
                    "<li><strong>{}</strong>: the paper {}, this run {}{verdict_html}{evidence}</li>\n",
                    escape(cell(what)),
                    escape(cell(paper)),
                    escape(cell(ours))
                );
            }
            s += "</ul>\n";
        }
    }
    s += "</section>\n";
    Ok(s)
}
