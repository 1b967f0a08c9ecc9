//! Markdown into the page's HTML (pulldown-cmark), with what a reviewer's page adds: each
//! heading an anchor, each verdict cell its colour, each row of a check table the anchor of its
//! `verification.parquet` row, and the links to the figures and studies the page embeds pointed
//! at their place in the page.

use std::collections::BTreeMap;

use pulldown_cmark::{html, CowStr, Event, Options, Parser, Tag};

/// The verdicts of `verification.parquet`, each with the class that colours its cell.
pub const VERDICTS: [(&str, &str); 7] = [
    ("agrees", "v-agrees"),
    ("consistent", "v-consistent"),
    ("inconclusive", "v-inconclusive"),
    ("differs", "v-differs"),
    ("pass", "v-pass"),
    ("FAIL", "v-fail"),
    ("shown", "v-shown"),
];

/// The class of a cell whose text ends in a verdict ("9.32 [3.11, 11.48], agrees"), if any.
pub fn verdict_class(text: &str) -> Option<&'static str> {
    let last = text.trim().rsplit([' ', ',']).next().unwrap_or("");
    VERDICTS.iter().find(|(v, _)| *v == last).map(|(_, c)| *c)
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
/// key of `anchors` goes to that anchor instead. Markdown's own HTML is shown as text: nothing
/// of a document runs in the page. The first heading level is shifted by `shift` (a study's
/// "#" title becomes an "h2" under the page's).
pub fn to_html(md: &str, prefix: &str, anchors: &BTreeMap<String, String>, shift: u8) -> String {
    let events: Vec<Event> = Parser::new_ext(md, Options::ENABLE_TABLES)
        .map(|e| match e {
            Event::Html(s) | Event::InlineHtml(s) => Event::Text(s),
            Event::Start(Tag::Link { link_type, dest_url, title, id }) => {
                let dest_url = retarget(&dest_url, anchors).map_or(dest_url, CowStr::from);
                Event::Start(Tag::Link { link_type, dest_url, title, id })
            }
            e => e,
        })
        .collect();
    let mut out = String::new();
    let mut i = 0;
    while i < events.len() {
        match &events[i] {
            Event::Start(Tag::Heading { level, .. }) => {
                let end = close(&events, i);
                let inner = &events[i + 1..end];
                let n = (*level as u8 + shift).min(6);
                let id = slug(prefix, &plain(inner));
                out += &format!("<h{n} id=\"{}\">{}</h{n}>\n", escape(&id), render(inner));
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
        for (text, h) in &r {
            match verdict_class(text) {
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
        let h = to_html(md, "r-", &anchors, 1);
        assert!(h.contains("<h2 id=\"r-title-one\">Title one</h2>"), "{h}");
        assert!(h.contains("href=\"#fig-fig08\""), "{h}");
        assert!(h.contains("href=\"other.md\""), "{h}");
        assert!(h.contains("<tr id=\"check-3\">"), "{h}");
        assert!(h.contains("<td class=\"v-agrees\">9.3 [1, 2], agrees</td>"), "{h}");
        assert!(h.contains("<td class=\"v-fail\">FAIL</td>"), "{h}");
        // The document's own HTML is text, not markup.
        assert!(h.contains("a &lt;b&gt;"), "{h}");
        // A table without a `row` column has no anchors; "disagrees" is no verdict.
        let t = to_html("| a | b |\n|---|---|\n| 1 | disagrees |\n", "", &BTreeMap::new(), 0);
        assert!(!t.contains("id=\"check-") && !t.contains("class=\"v-"), "{t}");
    }
}
