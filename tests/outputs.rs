//! The README's table of outputs is the committed tables' schemas: every Parquet file of the
//! paper run is a row, and each row names exactly its file's columns.

use std::collections::BTreeSet;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The cell without its parenthesised remarks (nested), so only the column names' backticks
/// are left.
fn without_remarks(cell: &str) -> String {
    let (mut depth, mut out) = (0usize, String::new());
    for c in cell.chars() {
        match c {
            '(' => depth += 1,
            ')' => depth = depth.saturating_sub(1),
            c if depth == 0 => out.push(c),
            _ => {}
        }
    }
    out
}

/// The backticked names of a cell, outside its remarks.
fn names(cell: &str) -> Vec<String> {
    without_remarks(cell).split('`').skip(1).step_by(2).map(str::to_string).collect()
}

/// Whether a documented name covers a column: the name itself, or a template whose `<...>` parts
/// stand for any text (`tyre_c<i>_n`, `alpha_<R, DC1, ...>`).
fn covers(doc: &str, column: &str) -> bool {
    let parts: Vec<&str> = doc.split('<').map(|p| p.split_once('>').map_or(p, |(_, rest)| rest)).collect();
    if parts.len() == 1 {
        return doc == column;
    }
    let mut at = 0;
    for (i, p) in parts.iter().enumerate() {
        match column[at..].find(p) {
            Some(k) if i > 0 || k == 0 => at += k + p.len(),
            _ => return false,
        }
    }
    parts.last().is_some_and(|p| p.is_empty() || column.ends_with(p))
}

/// The rows of the README's "Outputs" table: (files of the first cell, the second cell).
fn rows() -> Vec<(Vec<String>, String)> {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    let section = readme.split("\n## Outputs\n").nth(1).expect("README has ## Outputs").split("\n## ").next().unwrap();
    section
        .lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').splitn(2, " | ").collect();
            let files = names(cells[0]).into_iter().filter(|f| f.ends_with(".parquet")).collect();
            (files, cells.get(1).unwrap_or(&"").trim_end_matches(" |").to_string())
        })
        .collect()
}

#[test]
fn the_readme_names_every_column_of_every_committed_table() {
    let rows = rows();
    let mut documented = BTreeSet::new();
    let mut bad = Vec::new();
    for (files, cell) in &rows {
        let doc = names(cell);
        for f in files {
            documented.insert(f.clone());
            let path = root().join("results").join(f);
            let Ok(bytes) = std::fs::read(&path) else {
                bad.push(format!("{f}: no such committed file"));
                continue;
            };
            let table = repro::engine::Table::from_parquet(&bytes).unwrap();
            let columns = table.names();
            for c in &columns {
                if !doc.iter().any(|d| covers(d, c)) {
                    bad.push(format!("{f}: column {c} is not in the README"));
                }
            }
            for d in &doc {
                if !columns.iter().any(|c| covers(d, c)) {
                    bad.push(format!("{f}: the README names {d}, which is not a column"));
                }
            }
        }
    }
    let mut committed: Vec<String> = std::fs::read_dir(root().join("results"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|f| f.ends_with(".parquet"))
        .collect();
    committed.sort();
    for f in committed.iter().filter(|f| !documented.contains(*f)) {
        bad.push(format!("{f}: committed but not in the README's table"));
    }
    assert!(committed.len() >= 20, "{committed:?}");
    assert!(bad.is_empty(), "the README's outputs against the tables: {bad:#?}");
    // The check sees a miss: a column left out, a name that is no column.
    assert!(covers("tyre_c<i>_n", "tyre_c3_n") && !covers("tyre_c<i>_n", "tyre_c3_m") && !covers("bridge", "bridges"));
    assert_eq!(names("`a` (`x`, `y`), `b`"), ["a", "b"]);
}
