//! No mutation of `pipeline.toml` and no random TOML makes the configuration checker panic:
//! every input is either a plan or an error that names a key.

use std::path::Path;

use proptest::prelude::*;
use repro::plan::{ConfigError, Plan};

const PAPER: &str = include_str!("../pipeline.toml");

/// Values that a careless or hostile edit may put anywhere.
const NASTY: &[&str] = &[
    "0",
    "-1",
    "1",
    "2",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "0.0",
    "-0.0",
    "18446744073709551615",
    "-9223372036854775808",
    "\"\"",
    "\"x\"",
    "\"very_poor\"",
    "[]",
    "[1, 1]",
    "[0]",
    "[-5.0]",
    "[\"a\"]",
    "true",
    "false",
    "{}",
    "{ a = 1 }",
    "1979-05-27",
    "[[1]]",
];

fn lines() -> Vec<&'static str> {
    PAPER.lines().collect()
}

/// Parses; an `Ok` plan must also give every stage's parameter slice without panicking.
fn check(text: &str) -> Result<(), String> {
    match Plan::parse(text, Path::new("mutated.toml")) {
        Ok(plan) => {
            let pipeline = repro::stages::pipeline();
            for id in pipeline.ids() {
                pipeline.stage(id).unwrap().params_value(&plan).map_err(|e| format!("{id}: {e}"))?;
            }
            let _ = repro::study::cells(&plan.design);
            Ok(())
        }
        Err(ConfigError::Invalid { key, .. }) if key.is_empty() => Err("an Invalid error without a key".into()),
        Err(_) => Ok(()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, failure_persistence: None, ..ProptestConfig::default() })]

    /// One line's value replaced by a nasty one.
    #[test]
    fn a_replaced_value(line in 0usize..200, v in 0usize..NASTY.len()) {
        let ls = lines();
        let i = line % ls.len();
        let mut out: Vec<String> = ls.iter().map(|s| s.to_string()).collect();
        if let Some((k, _)) = ls[i].split_once('=') {
            out[i] = format!("{k}= {}", NASTY[v]);
        }
        prop_assert!(check(&out.join("\n")).is_ok());
    }

    /// A line deleted, duplicated, or the file cut short.
    #[test]
    fn a_deleted_duplicated_or_truncated_file(line in 0usize..200, op in 0u8..3, cut in 0usize..10_000) {
        let ls = lines();
        let i = line % ls.len();
        let text = match op {
            0 => ls.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, l)| *l).collect::<Vec<_>>().join("\n"),
            1 => ls.iter().enumerate().flat_map(|(j, l)| if j == i { vec![*l, *l] } else { vec![*l] }).collect::<Vec<_>>().join("\n"),
            _ => PAPER.chars().take(cut % PAPER.len()).collect(),
        };
        prop_assert!(check(&text).is_ok());
    }

    /// Two values replaced at once (interactions between checks).
    #[test]
    fn two_replaced_values(a in 0usize..200, b in 0usize..200, va in 0usize..NASTY.len(), vb in 0usize..NASTY.len()) {
        let ls = lines();
        let mut out: Vec<String> = ls.iter().map(|s| s.to_string()).collect();
        for (line, v) in [(a, va), (b, vb)] {
            let i = line % ls.len();
            if let Some((k, _)) = ls[i].split_once('=') {
                out[i] = format!("{k}= {}", NASTY[v]);
            }
        }
        prop_assert!(check(&out.join("\n")).is_ok());
    }

    /// Random text, and random TOML-looking text.
    #[test]
    fn random_text(s in "\\PC{0,400}", t in "([a-z_\\[\\]=. 0-9\"\n]){0,300}") {
        prop_assert!(check(&s).is_ok());
        prop_assert!(check(&t).is_ok());
    }
}

/// The paper's own file is a plan (the mutations start from something valid).
#[test]
fn the_paper_configuration_is_valid() {
    assert!(Plan::parse(PAPER, Path::new("pipeline.toml")).is_ok());
}

/// Every configuration shipped under configs/ is a plan (most are built on pipeline.toml with
/// `base`, so this also checks that their overrides still name keys the base has), and each
/// differs from the paper's plan (an override that no longer changes anything is stale).
#[test]
fn every_shipped_configuration_is_valid_and_differs_from_the_paper() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let paper = serde_json::to_string(&Plan::load(&root.join("pipeline.toml")).unwrap()).unwrap();
    let (mut seen, mut sweeps) = (0, 0);
    let mut files: Vec<std::path::PathBuf> = Vec::new();
    for dir in [root.join("configs"), root.join("configs/causes")] {
        files.extend(std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().path()));
    }
    for path in files {
        if path.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        // A sweep file (a `[[variant]]` list: sensitivity.toml, causes.toml) or a study file (a
        // `[[factor]]` list: gsa.toml) is not a plan: its variants or ranges are checked as
        // `repro sweep --check` and `repro study --check` check them, by the CLI's tests.
        let text = std::fs::read_to_string(&path).unwrap();
        if text.parse::<toml::Table>().is_ok_and(|t| t.contains_key("variant") || t.contains_key("factor")) {
            sweeps += 1;
            continue;
        }
        let plan = Plan::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_ne!(serde_json::to_string(&plan).unwrap(), paper, "{} is the paper's plan", path.display());
        seen += 1;
    }
    assert!(seen >= 30 && sweeps == 3, "{seen} configurations, {sweeps} sweep and study files");
}
