//! Markdown into the page's HTML (pulldown-cmark), with what a reviewer's page adds: each
//! heading an anchor, each verdict cell its colour, each row of a check table the anchor of its
//! `verification.parquet` row, and the links to the figures and studies the page embeds pointed
//! at their place in the page.

use std::collections::BTreeMap;

use pulldown_cmark::{html, CowStr, Event, Options, Parser, Tag};

use crate::stage_statistics::check::Verdict;

/// The class of a cell that is a verdict ("agrees") or ends in one after a comma ("9.32 [3.11,
/// 11.48], agrees"), if any; a sentence that merely ends in the word ("across 18.48:
/// inconclusive") is not a verdict.
pub fn verdict_class(text: &str) -> Option<&'static str> {
    let t = text.trim();
    let last = t.rsplit_once(", ").map_or(t, |(_, v)| v);
    Verdict::from_name(last).map(Verdict::css_class)
}

/// Whether a link may stay a link: a page anchor, a web or mail address, or a relative path
/// `exists` finds; any other scheme (`javascript:` ...) or a file that is not there is text.
fn keeps(url: &str, exists: &dyn Fn(&str) -> bool) -> bool {
    if url.starts_with('#') {
        return true;
    }
    match url.split_once(':') {
        Some((scheme, _)) if !scheme.contains('/') => ["http", "https", "mailto"].contains(&scheme),
        _ => exists(url.split('#').next().unwrap_or(url)),
    }
}

/// A heading's anchor: its words in lower case joined by '-', with a prefix that keeps the
/// anchors of two documents on one page apart.
pub fn slug(prefix: &str, text: &str) -> String {
    let words: Vec<String> = text.split(|c: char| !c.is_alphanumeric()).filter(|w| !w.is_empty()).map(|w| w.to_lowercase()).collect();
    format!("{prefix}{}", words.join("-"))
}

/// Escapes text for HTML (element content and attribute values).
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// The HTML of `md`. `prefix` starts every heading anchor; a link whose target's file name is a
/// key of `anchors` goes to that anchor instead, and a link `keeps` refuses is its text alone.
/// Markdown's own HTML is shown as text: nothing of a document runs in the page. The first
/// heading level is shifted by `shift` (a study's "#" title becomes an "h2" under the page's).
pub fn to_html(md: &str, prefix: &str, anchors: &BTreeMap<String, String>, shift: u8, exists: &dyn Fn(&str) -> bool) -> String {
    to_html_folding(md, prefix, anchors, shift, exists, &|_| false)
}

/// `to_html`, with every section under an `h2` whose text `fold` accepts collapsed into a
/// `<details>` (its heading the summary): closed until opened, or until a link to an anchor
/// inside it is followed (the browser opens it).
pub fn to_html_folding(
    md: &str,
    prefix: &str,
    anchors: &BTreeMap<String, String>,
    shift: u8,
    exists: &dyn Fn(&str) -> bool,
    fold: &dyn Fn(&str) -> bool,
) -> String {
    let mut kept: Vec<bool> = Vec::new();
    let events: Vec<Event> = Parser::new_ext(md, Options::ENABLE_TABLES)
        .filter_map(|e| match e {
            Event::Html(s) | Event::InlineHtml(s) => Some(Event::Text(s)),
            Event::Start(Tag::Link { link_type, dest_url, title, id }) => {
                let dest_url = retarget(&dest_url, anchors).map_or(dest_url, CowStr::from);
                let keep = keeps(&dest_url, exists);
                kept.push(keep);
                keep.then_some(Event::Start(Tag::Link { link_type, dest_url, title, id }))
            }
            Event::End(pulldown_cmark::TagEnd::Link) => kept.pop().unwrap_or(true).then_some(e),
            e => Some(e),
        })
        .collect();
    let mut out = String::new();
    let mut folded = false;
    let mut i = 0;
    while i < events.len() {
        match &events[i] {
            Event::Start(Tag::Heading { level, .. }) => {
                let end = close(&events, i);
                let inner = &events[i + 1..end];
                let n = (*level as u8 + shift).min(6);
                let id = slug(prefix, &plain(inner));
                let h = format!("<h{n} id=\"{}\">{}</h{n}>\n", escape(&id), render(inner));
                if folded && n <= 2 {
                    out += "</details>\n";
                    folded = false;
                }
                if n == 2 && fold(&plain(inner)) {
                    out += &format!("<details class=\"section\"><summary>{h}</summary>\n");
                    folded = true;
                } else {
                    out += &h;
                }
                i = end + 1;
            }
            Event::Start(Tag::Table(_)) => {
                let end = close(&events, i);
                out += &table(&events[i + 1..end]);
                i = end + 1;
            }
            _ => {
                let start = i;
                while i < events.len() && !matches!(events[i], Event::Start(Tag::Heading { .. }) | Event::Start(Tag::Table(_))) {
                    i += 1;
                }
                out += &render(&events[start..i]);
            }
        }
    }
    if folded {
        out += "</details>\n";
    }
    out
}

/// The anchor a link goes to in the page, if its file is embedded there.
fn retarget(url: &str, anchors: &BTreeMap<String, String>) -> Option<String> {
    let name = url.rsplit('/').next()?;
    anchors.get(name).map(|a| format!("#{a}"))
}

/// The index of the event that closes the one opened at `open`.
fn close(events: &[Event], open: usize) -> usize {
    let mut depth = 0usize;
    for (j, e) in events.iter().enumerate().skip(open) {
        match e {
            Event::Start(_) => depth += 1,
            Event::End(_) => {
                depth -= 1;
                if depth == 0 {
                    return j;
                }
            }
            _ => {}
        }
    }
    events.len() - 1
}

fn render(events: &[Event]) -> String {
    let mut s = String::new();
    html::push_html(&mut s, events.iter().cloned());
    s
}

/// The text of some events, without markup.
fn plain(events: &[Event]) -> String {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Text(t) | Event::Code(t) => Some(t.as_ref()),
            Event::SoftBreak | Event::HardBreak => Some(" "),
            _ => None,
        })
        .collect()
}

/// The first table under the heading `heading` of `md`, as plain text: its header and its rows.
pub fn table_under(md: &str, heading: &str) -> Option<(Vec<String>, Vec<Vec<String>>)> {
    let events: Vec<Event> = Parser::new_ext(md, Options::ENABLE_TABLES).collect();
    let mut i = 0;
    let mut under = false;
    while i < events.len() {
        match &events[i] {
            Event::Start(Tag::Heading { .. }) => {
                let end = close(&events, i);
                under = plain(&events[i + 1..end]) == heading;
                i = end + 1;
            }
            Event::Start(Tag::Table(_)) if under => {
                let end = close(&events, i);
                let (mut head, mut rows) = (Vec::new(), Vec::new());
                let mut j = i + 1;
                while j < end {
                    if let Event::Start(t @ (Tag::TableHead | Tag::TableRow)) = &events[j] {
                        let close_at = close(&events, j);
                        let c: Vec<String> = cells(&events[j + 1..close_at]).into_iter().map(|c| c.0).collect();
                        if matches!(t, Tag::TableHead) {
                            head = c;
                        } else {
                            rows.push(c);
                        }
                        j = close_at + 1;
                    } else {
                        j += 1;
                    }
                }
                return Some((head, rows));
            }
            _ => i += 1,
        }
    }
    None
}

/// A table's cells, each as (plain text, HTML).
fn cells(events: &[Event]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < events.len() {
        if let Event::Start(Tag::TableCell) = events[i] {
            let end = close(events, i);
            let inner = &events[i + 1..end];
            out.push((plain(inner), render(inner)));
            i = end + 1;
        } else {
            i += 1;
        }
    }
    out
}

/// A table, with verdict cells coloured; in a table whose first column is `row` (the check
/// tables), each row is the anchor `check-N` of its `verification.parquet` row N.
fn table(events: &[Event]) -> String {
    let mut head = Vec::new();
    let mut rows = Vec::new();
    let mut i = 0;
    while i < events.len() {
        match events[i] {
            Event::Start(Tag::TableHead) | Event::Start(Tag::TableRow) => {
                let end = close(events, i);
                let c = cells(&events[i + 1..end]);
                if matches!(events[i], Event::Start(Tag::TableHead)) {
                    head = c;
                } else {
                    rows.push(c);
                }
                i = end + 1;
            }
            _ => i += 1,
        }
    }
    let numbered = head.first().is_some_and(|(t, _)| t == "row");
    // A table with a verdict column is coloured there only (its rule column speaks of verdicts).
    let verdict_column = head.iter().position(|(t, _)| t == "verdict");
    let mut s = String::from("<div class=\"table\"><table>\n<thead><tr>");
    for (_, h) in &head {
        s += &format!("<th>{h}</th>");
    }
    s += "</tr></thead>\n<tbody>\n";
    for r in rows {
        let id = match r.first() {
            Some((t, _)) if numbered && t.parse::<usize>().is_ok() => format!(" id=\"check-{t}\""),
            _ => String::new(),
        };
        s += &format!("<tr{id}>");
        for (k, (text, h)) in r.iter().enumerate() {
            match verdict_class(text).filter(|_| verdict_column.is_none_or(|v| v == k)) {
                Some(c) => s += &format!("<td class=\"{c}\">{h}</td>"),
                None => s += &format!("<td>{h}</td>"),
            }
        }
        s += "</tr>\n";
    }
    s + "</tbody></table></div>\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdict_cells_are_coloured_check_rows_anchored_and_links_retargeted() {
        let md = "# Title one\n\nSee [Fig. 8](../figures/fig08.png) and [x](other.md).\n\n| row | check | verdict |\n|---|---|---|\n| 3 | a <b> | 9.3 [1, 2], agrees |\n| 4 | c | FAIL |\n";
        let anchors = BTreeMap::from([("fig08.png".to_string(), "fig-fig08".to_string())]);
        let h = to_html(md, "r-", &anchors, 1, &|f| f == "other.md");
        assert!(h.contains("<h2 id=\"r-title-one\">Title one</h2>"), "{h}");
        assert!(h.contains("href=\"#fig-fig08\""), "{h}");
        assert!(h.contains("href=\"other.md\""), "{h}");
        assert!(h.contains("<tr id=\"check-3\">"), "{h}");
        assert!(h.contains("<td class=\"v-agrees\">9.3 [1, 2], agrees</td>"), "{h}");
        assert!(h.contains("<td class=\"v-fail\">FAIL</td>"), "{h}");
        // The document's own HTML is text, not markup.
        assert!(h.contains("a &lt;b&gt;"), "{h}");
        // A table without a `row` column has no anchors; "disagrees" is no verdict.
        let f = to_html_folding("# A\n\ntext\n\n## B\n\nmore\n\n# C\n\nlast\n", "x-", &BTreeMap::new(), 1, &|_| true, &|h| h == "A");
        assert_eq!(f.matches("<details").count(), 1, "{f}");
        assert!(
            f.contains("<details class=\"section\"><summary><h2 id=\"x-a\">A</h2>\n</summary>")
                && f.find("</details>").unwrap() < f.find("x-c").unwrap(),
            "{f}"
        );
        let t = to_html("| a | b |\n|---|---|\n| 1 | disagrees |\n", "", &BTreeMap::new(), 0, &|_| true);
        assert!(!t.contains("id=\"check-") && !t.contains("class=\"v-"), "{t}");
        // A rule that ends in a verdict word is no verdict; in a table with a verdict column
        // only that column is coloured.
        let t = to_html(
            "| rule | verdict |\n|---|---|\n| across 18.48: inconclusive | agrees |\n| x | inconclusive |\n",
            "",
            &BTreeMap::new(),
            0,
            &|_| true,
        );
        assert_eq!(t.matches("class=\"v-").count(), 2, "{t}");
        assert!(t.contains("<td>across 18.48: inconclusive</td>"), "{t}");
        // A script link, or a file that is not there, is text.
        let t = to_html("[a](javascript:alert(1)) [b](gone.md) [c](https://doi.org/x) [d](#top)", "", &BTreeMap::new(), 0, &|_| false);
        assert!(
            !t.contains("javascript") && !t.contains("gone.md") && t.contains("href=\"https://doi.org/x\"") && t.contains("href=\"#top\""),
            "{t}"
        );
        assert!(t.contains("a") && t.contains("b"), "the text stays: {t}");
    }
}
