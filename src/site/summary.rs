//! The page's first screen: how many of the paper's numbers the run reproduces, as a bar of the
//! reproduction checks' verdicts with their counts, the formula checks and the calibration
//! beside it, and a link to the departures. Counted from `verification.parquet`, the same rows
//! the report's tables show.

use super::markdown::{escape, slug};
use crate::engine::Table;

/// The report's section that lists the departures (its heading).
pub const DEPARTURES: &str = "Where the reproduction departs from the paper, and why";

/// The report's section of every check (its heading).
const CHECKS: &str = "Reproduction checks";

/// The reproduction checks' verdicts, in the bar's order, with what each means in a word.
const REPRODUCTION: [(&str, &str); 4] = [
    ("agrees", "agree"),
    ("consistent", "consistent in verdict only"),
    ("inconclusive", "inconclusive (our interval holds both outcomes)"),
    ("differs", "differ"),
];

/// The summary block; `departures` is the anchor of the report's departures section.
pub fn html(verification: &Table, departures: &str) -> anyhow::Result<String> {
    let verdicts = verification.strs("verdict").map_err(|e| anyhow::anyhow!("verification.parquet: {e}"))?;
    let count = |v: &str| verdicts.iter().filter(|x| *x == v).count();
    let total: usize = REPRODUCTION.iter().map(|(v, _)| count(v)).sum();
    let mut s = String::from("<section id=\"summary\">\n");
    s += &format!("<p class=\"summary-line\"><strong>{} of {total} reproduction checks agree with the paper.</strong> ", count("agrees"));
    s += &format!(
        "Formula checks (the paper's equations transcribed): {} pass, {} fail. Calibration: {} values shown, never counted as agreement. <a href=\"#{}\">The departures, and why</a> · <a href=\"#{}\">every check</a></p>\n",
        count("pass"),
        count("fail"),
        count("shown"),
        escape(departures),
        escape(&slug("report-", CHECKS))
    );
    s += "<div class=\"verdict-bar\" role=\"img\" aria-label=\"the reproduction checks by verdict\">\n";
    for (v, words) in REPRODUCTION {
        let n = count(v);
        if n > 0 {
            s += &format!(
                "<span class=\"v-{v}\" data-verdict=\"{v}\" data-count=\"{n}\" style=\"flex: {n}\" title=\"{n} {}\">{n} {}</span>\n",
                escape(words),
                escape(v)
            );
        }
    }
    s += "</div>\n</section>\n";
    Ok(s)
}
