//! A configuration built on another: `base = "../pipeline.toml"` at the top of a file takes every
//! value of the base (itself possibly built on another) and lays the file's own over it.
//!
//! ```toml
//! base = "../pipeline.toml"            # relative to this file
//! unset = ["design.road_classes"]      # keys of the base removed (dotted; "*" or an index in arrays)
//! [coupled]
//! contact = "linear"                   # tables merge key by key; any other value replaces
//! ```
//!
//! Tables merge key by key, recursively; a value that is not a table (a number, a string, an
//! array, an array of tables such as `[[bridges]]`) replaces the base's whole. `unset` is applied
//! to the base before the file's own values. A relative `road.file` is resolved against the
//! folder of the file that names it. A chain of bases is at most [`MAX_DEPTH`] long and may not
//! return to a file it came from. The composed text is what [`super::Plan`] checks, so a bad
//! value is reported by its key as usual (without a line number: the line would be of the
//! composed text, not of a file).

use std::path::{Path, PathBuf};

use super::{parse, ConfigError};

/// Files in a chain of bases, the first included.
pub const MAX_DEPTH: usize = 8;

/// The file's text with its chain of bases applied, or `None` when it names no base (then the
/// text is checked as it is, with line numbers in errors).
pub fn compose(text: &str, path: &Path) -> Result<Option<String>, ConfigError> {
    // Syntax errors are the parser's to report, with their line: let it see the text.
    let Ok(doc) = text.parse::<toml::Table>() else { return Ok(None) };
    if !doc.contains_key("base") {
        // `unset` removes keys of a base: without one it is a mistake, said as such.
        return match doc.get("unset") {
            Some(u) => Err(invalid(path, "unset", u, "needs a `base` to remove keys from (base = \"../pipeline.toml\", say)")),
            None => Ok(None),
        };
    }
    let merged = layered(doc, path, &mut Vec::new())?;
    toml::to_string(&merged)
        .map(Some)
        .map_err(|e| ConfigError::Parse { path: path.to_path_buf(), message: format!("cannot compose with the base: {e}") })
}

fn invalid(path: &Path, key: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { path: path.to_path_buf(), key: key.to_string(), value: value.to_string(), allowed: allowed.into() }
}

/// `doc` (read from `path`) over its chain of bases; `seen` holds the files above it.
fn layered(mut doc: toml::Table, path: &Path, seen: &mut Vec<PathBuf>) -> Result<toml::Table, ConfigError> {
    let here = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
    if seen.contains(&here) {
        let chain: Vec<String> = seen.iter().chain([&here]).map(|p| p.display().to_string()).collect();
        return Err(invalid(path, "base", quoted(path), format!("a chain of bases may not return to a file: {}", chain.join(" -> "))));
    }
    if seen.len() >= MAX_DEPTH {
        return Err(invalid(path, "base", quoted(path), format!("a chain of bases is at most {MAX_DEPTH} files long")));
    }
    seen.push(here);
    absolute_road_file(&mut doc, path);
    let unset = match doc.remove("unset") {
        None => Vec::new(),
        Some(toml::Value::Array(a)) => a
            .into_iter()
            .map(|v| v.as_str().map(str::to_string).ok_or_else(|| invalid(path, "unset", &v, "must be an array of dotted keys (strings)")))
            .collect::<Result<_, _>>()?,
        Some(v) => return Err(invalid(path, "unset", v, "must be an array of dotted keys (strings)")),
    };
    let base = match doc.remove("base") {
        None if unset.is_empty() => return Ok(doc),
        None => return Err(invalid(path, "unset", format!("{unset:?}"), "needs a `base` to remove keys from")),
        Some(toml::Value::String(s)) => path.parent().unwrap_or(Path::new("")).join(s),
        Some(v) => return Err(invalid(path, "base", v, "must be the path of the base configuration (a string, relative to this file)")),
    };
    let text = parse::read(&base).map_err(|e| invalid(path, "base", quoted(&base), format!("cannot be read: {e}")))?;
    let base_doc: toml::Table = text.parse().map_err(|e: toml::de::Error| ConfigError::Parse { path: base.clone(), message: e.to_string() })?;
    let mut merged = toml::Value::Table(layered(base_doc, &base, seen)?);
    for key in &unset {
        at_path(&mut merged, key, &mut |t, last| t.remove(last).map(drop).ok_or_else(|| format!("`{key}`: the base has no `{last}` here")))
            .map_err(|why| invalid(path, "unset", quoted(key), why))?;
    }
    let toml::Value::Table(mut merged) = merged else { unreachable!("a table stays a table") };
    merge(&mut merged, doc);
    Ok(merged)
}

fn quoted(v: impl std::fmt::Debug) -> String {
    format!("{v:?}")
}

/// Lays `top` over `base`: tables key by key, anything else replaced.
fn merge(base: &mut toml::Table, top: toml::Table) {
    for (k, v) in top {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => merge(b, t),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// A relative `road.file` made absolute against the folder of the file that names it.
fn absolute_road_file(doc: &mut toml::Table, path: &Path) {
    let Some(toml::Value::Table(road)) = doc.get_mut("road") else { return };
    if let Some(toml::Value::String(f)) = road.get_mut("file") {
        if Path::new(f.as_str()).is_relative() {
            let folder = path.parent().unwrap_or(Path::new(""));
            let folder = folder.canonicalize().unwrap_or_else(|_| folder.to_path_buf());
            *f = folder.join(&*f).display().to_string();
        }
    }
}

/// Applies `f` to every table a dotted path's parent names ("*" and integers index arrays);
/// `f` gets the table and the last segment.
pub fn at_path(root: &mut toml::Value, path: &str, f: &mut dyn FnMut(&mut toml::Table, &str) -> Result<(), String>) -> Result<(), String> {
    let segs: Vec<&str> = path.split('.').collect();
    if segs.iter().any(|s| s.is_empty()) {
        return Err(format!("`{path}`: empty segment in a dotted key"));
    }
    fn walk(v: &mut toml::Value, segs: &[&str], path: &str, f: &mut dyn FnMut(&mut toml::Table, &str) -> Result<(), String>) -> Result<(), String> {
        match (v, segs) {
            (toml::Value::Table(t), [last]) => f(t, last),
            (toml::Value::Table(t), [head, rest @ ..]) => match t.get_mut(*head) {
                Some(next) => walk(next, rest, path, f),
                None => Err(format!("`{path}`: the base has no `{head}` here")),
            },
            (toml::Value::Array(a), [head, rest @ ..]) => {
                if *head == "*" {
                    a.iter_mut().try_for_each(|x| walk(x, rest, path, f))
                } else {
                    let i: usize = head.parse().map_err(|_| format!("`{path}`: `{head}` indexes an array: an integer or *"))?;
                    let n = a.len();
                    walk(a.get_mut(i).ok_or_else(|| format!("`{path}`: index {i} of an array of {n}"))?, rest, path, f)
                }
            }
            _ => Err(format!("`{path}`: does not name a key of the base")),
        }
    }
    walk(root, &segs, path, f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn tables_merge_key_by_key_and_other_values_replace() {
        let d = tempfile::tempdir().unwrap();
        write(d.path(), "a.toml", "seed = 1\n[road]\nbands = 10\nn2 = 3.0\nlist = [1, 2]\n[[bridges]]\nid = 1\n[[bridges]]\nid = 2\n");
        let b = write(d.path(), "b.toml", "base = \"a.toml\"\nunset = [\"road.n2\"]\n[road]\nbands = 20\nlist = [3]\n[[bridges]]\nid = 9\n");
        let text = compose(&std::fs::read_to_string(&b).unwrap(), &b).unwrap().unwrap();
        let t: toml::Table = text.parse().unwrap();
        assert_eq!(t["seed"].as_integer(), Some(1));
        assert_eq!(t["road"]["bands"].as_integer(), Some(20));
        assert!(t["road"].get("n2").is_none());
        assert_eq!(t["road"]["list"].as_array().unwrap().len(), 1);
        assert_eq!(t["bridges"].as_array().unwrap().len(), 1);
        assert!(t.get("base").is_none() && t.get("unset").is_none());
    }

    #[test]
    fn chains_compose_and_cycles_bad_bases_and_unsets_are_refused() {
        let d = tempfile::tempdir().unwrap();
        write(d.path(), "a.toml", "seed = 1\nx = 1\n");
        write(d.path(), "b.toml", "base = \"a.toml\"\nx = 2\n");
        let c = write(d.path(), "c.toml", "base = \"b.toml\"\ny = 3\n");
        let t: toml::Table = compose(&std::fs::read_to_string(&c).unwrap(), &c).unwrap().unwrap().parse().unwrap();
        assert_eq!((t["seed"].as_integer(), t["x"].as_integer(), t["y"].as_integer()), (Some(1), Some(2), Some(3)));
        let e = write(d.path(), "e.toml", "base = \"f.toml\"\n");
        write(d.path(), "f.toml", "base = \"e.toml\"\n");
        let msg = compose("base = \"f.toml\"\n", &e).unwrap_err().to_string();
        assert!(msg.contains("`base`") && msg.contains("may not return"), "{msg}");
        let msg = compose("base = 3\n", &c).unwrap_err().to_string();
        assert!(msg.contains("`base` = 3") && msg.contains("must be the path"), "{msg}");
        let msg = compose("base = \"missing.toml\"\n", &c).unwrap_err().to_string();
        assert!(msg.contains("missing.toml"), "{msg}");
        let alone = compose("unset = [\"road.bands\"]\nseed = 1\n", &c).unwrap_err().to_string();
        assert!(alone.contains("`unset` = [\"road.bands\"]: needs a `base`"), "{alone}");
        let msg = compose("base = \"a.toml\"\nunset = [\"road.bands\"]\n", &c).unwrap_err().to_string();
        assert!(msg.contains("`unset`") && msg.contains("road.bands"), "{msg}");
        assert_eq!(compose("seed = 1\n", &c).unwrap(), None);
        // A device or a FIFO would block or never end: refused unread.
        let msg = compose("base = \"/dev/zero\"\n", &c).unwrap_err().to_string();
        assert!(msg.contains("`base`") && msg.contains("not a regular file"), "{msg}");
    }

    #[test]
    fn a_relative_road_file_is_found_beside_the_file_that_names_it() {
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("sub")).unwrap();
        write(d.path(), "a.toml", "[road]\nfile = \"data/r.csv\"\n");
        let b = write(&d.path().join("sub"), "b.toml", "base = \"../a.toml\"\n");
        let t: toml::Table = compose(&std::fs::read_to_string(&b).unwrap(), &b).unwrap().unwrap().parse().unwrap();
        let f = t["road"]["file"].as_str().unwrap();
        assert_eq!(Path::new(f), d.path().canonicalize().unwrap().join("data/r.csv"));
    }
}
