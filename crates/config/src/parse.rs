//! TOML text -> raw tables, with errors that name the key path (`road.bands`), the parser's
//! message (the value and the type allowed) and the line. Generic over the raw type: the
//! tables are `plan.rs`'s business.

use std::path::Path;

use serde::de::DeserializeOwned;

use super::checker::{quote, ONE_OF};
use super::ConfigError;

/// A configuration file larger than this is refused before it is parsed.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// A measured profile file larger than this is refused before it is read (100 km at 2.5 cm in
/// CSV is about 80 MB).
pub const MAX_PROFILE_BYTES: u64 = 1 << 30;

/// Why a user's file was not read.
#[derive(Debug)]
pub enum ReadError {
    Io(std::io::Error),
    /// A FIFO, a device (/dev/zero) or a directory: reading could block or never end.
    NotAFile,
    TooLarge {
        size: u64,
        max: u64,
    },
}

impl std::fmt::Display for ReadError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ReadError::Io(e) => write!(f, "{e}"),
            ReadError::NotAFile => write!(f, "not a regular file"),
            ReadError::TooLarge { size, max } => write!(f, "{size} bytes: at most {max} are read"),
        }
    }
}

/// The bytes of a user's file: refused unread unless it is a regular file of at most
/// `max_bytes` (the one way `repro` reads configurations, case files and profiles).
pub fn read_bounded(path: &Path, max_bytes: u64) -> Result<Vec<u8>, ReadError> {
    let meta = std::fs::metadata(path).map_err(ReadError::Io)?;
    if !meta.is_file() {
        return Err(ReadError::NotAFile);
    }
    if meta.len() > max_bytes {
        return Err(ReadError::TooLarge { size: meta.len(), max: max_bytes });
    }
    std::fs::read(path).map_err(ReadError::Io)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, ReadError> {
    String::from_utf8(read_bounded(path, max_bytes)?).map_err(|e| {
        ReadError::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())))
    })
}

/// The text of a configuration file, refused unread when larger than [`MAX_FILE_BYTES`] or
/// not a regular file.
pub fn read(path: &Path) -> Result<String, ConfigError> {
    read_text(path, MAX_FILE_BYTES).map_err(|e| match e {
        ReadError::Io(source) => ConfigError::Read { path: path.to_path_buf(), source },
        ReadError::TooLarge { size, .. } => ConfigError::Invalid {
            path: path.to_path_buf(),
            key: "(file)".into(),
            value: format!("{size} bytes"),
            allowed: format!("a configuration file is at most {MAX_FILE_BYTES} bytes"),
        },
        ReadError::NotAFile => ConfigError::Invalid {
            path: path.to_path_buf(),
            key: "(file)".into(),
            value: "(not a regular file)".into(),
            allowed: "a configuration must be a regular file".into(),
        },
    })
}

/// Parses the TOML into the raw tables. A string outside a string enum's spellings is
/// reported as a checked value, "`key` = "value": must be one of ..."; every other error as
/// "`key`: message (line n)".
pub fn parse_raw<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, ConfigError> {
    parse_raw_lines(text, path, true)
}

/// [`parse_raw`] of a configuration composed with its bases (`compose.rs`): errors name the
/// key, but no line (it would be a line of the composed text, not of a file).
pub fn parse_raw_composed<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, ConfigError> {
    parse_raw_lines(text, path, false)
}

fn parse_raw_lines<T: DeserializeOwned>(text: &str, path: &Path, lines: bool) -> Result<T, ConfigError> {
    let parse = |message: String| ConfigError::Parse { path: path.to_path_buf(), message };
    let de = toml::Deserializer::parse(text).map_err(|e| {
        // A syntax error: name the key of the line it is on, when there is one.
        let key = e.span().and_then(|s| key_at(text, s.start)).map(|k| format!("`{k}`: ")).unwrap_or_default();
        parse(format!("{key}{}", quote_lines(&e.to_string())))
    })?;
    serde_path_to_error::deserialize::<_, T>(de).map_err(|e| {
        let inner = e.inner();
        let mut key = e.path().to_string();
        let message = readable(inner.message());
        // "missing field `x`" is reported at the table; name the field itself.
        if let Some(field) = message.strip_prefix("missing field `").and_then(|s| s.split('`').next()) {
            key = if key == "." { field.to_string() } else { format!("{key}.{field}") };
        }
        if key == "." {
            key = "(top level)".to_string();
        }
        let line =
            inner.span().filter(|_| lines).map(|s| format!(" (line {})", text[..s.start.min(text.len())].lines().count().max(1))).unwrap_or_default();
        if let Some((value, allowed)) = not_one_of(&message) {
            return ConfigError::Invalid { path: path.to_path_buf(), key, value: quote(value), allowed: format!("must be {allowed}{line}") };
        }
        parse(format!("`{key}`: {}{line}", quote_lines(&message)))
    })
}

/// The quoted value and the list of a string enum's error (`checker::one_of`).
fn not_one_of(message: &str) -> Option<(&str, &str)> {
    let rest = message.strip_prefix("invalid value: string ")?;
    let (value, _) = rest.rsplit_once(&format!(", expected {ONE_OF}"))?;
    Some((value, &rest[value.len() + ", expected ".len()..]))
}

/// The dotted key path of the `key = value` line holding byte `offset`: the last table header
/// above it (`[road]`, `[[bridges]]` counted into an index) and the key before the `=`.
fn key_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[start..].lines().next().unwrap_or("");
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('#') && !k.starts_with('['))?;
    let mut table = String::new();
    let mut arrays: std::collections::BTreeMap<String, usize> = Default::default();
    for l in text[..start].lines().map(str::trim) {
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split("]]").next()) {
            let n = arrays.entry(name.trim().to_string()).and_modify(|n| *n += 1).or_insert(0);
            table = format!("{}[{n}]", name.trim());
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split(']').next()) {
            table = name.trim().to_string();
        }
    }
    Some(if table.is_empty() { key } else { format!("{table}.{key}") })
}

/// The parser's type names in words a user reads.
fn readable(message: &str) -> String {
    let mut m = message.to_string();
    for (ty, words) in [
        ("u8", "an integer in [0, 255]"),
        ("u32", "an integer in [0, 4294967295]"),
        ("u64", "an integer in [0, 18446744073709551615]"),
        ("i64", "an integer"),
        ("f64", "a number"),
        ("a boolean", "true or false"),
    ] {
        m = m.replace(&format!("expected {ty}"), &format!("expected {words}"));
    }
    m
}

/// Parser messages quote source lines and values; cut each line to a few hundred characters.
fn quote_lines(m: &str) -> String {
    m.lines()
        .map(|l| {
            let n = l.chars().count();
            if n <= 400 {
                l.to_string()
            } else {
                format!("{}... ({n} characters)", l.chars().take(400).collect::<String>())
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {

    #[test]
    fn only_regular_files_within_the_limit_are_read() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("a.toml");
        std::fs::write(&f, "seed = 1\n").unwrap();
        assert_eq!(read_bounded(&f, 9).unwrap(), b"seed = 1\n");
        assert!(matches!(read_bounded(&f, 8), Err(ReadError::TooLarge { size: 9, max: 8 })));
        assert!(matches!(read_bounded(d.path(), 1 << 20), Err(ReadError::NotAFile)));
        assert!(matches!(read_bounded(Path::new("/dev/zero"), 1 << 20), Err(ReadError::NotAFile)));
        assert!(matches!(read_bounded(&d.path().join("missing"), 1 << 20), Err(ReadError::Io(_))));
    }
    use super::*;

    #[test]
    fn a_syntax_error_is_placed_at_its_key() {
        let text = "seed = 1\n[road]\nbands = 2\nspacing_m = 0.05.1\n[[bridges]]\nid = 1\n[[bridges]]\nid = 2\nspan_m = 1..2\n";
        assert_eq!(key_at(text, text.find("0.05.1").unwrap()).as_deref(), Some("road.spacing_m"));
        assert_eq!(key_at(text, text.find("1..2").unwrap()).as_deref(), Some("bridges[1].span_m"));
        assert_eq!(key_at(text, 2).as_deref(), Some("seed"));
        assert_eq!(key_at(text, text.find("[road]").unwrap() + 1), None);
    }

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct T {
        n: u32,
        list: Vec<f64>,
    }

    fn err(text: &str) -> String {
        parse_raw::<T>(text, Path::new("t.toml")).unwrap_err().to_string()
    }

    #[test]
    fn a_type_error_names_the_key_path_in_words_and_the_line() {
        assert_eq!(err("n = 1\nlist = [1.0, \"x\"]"), "t.toml: `list[1]`: invalid type: string \"x\", expected a number (line 2)");
        assert_eq!(err("n = -1\nlist = []"), "t.toml: `n`: invalid value: integer `-1`, expected an integer in [0, 4294967295] (line 1)");
        assert_eq!(err("list = []"), "t.toml: `n`: missing field `n` (line 1)");
        assert!(err("n = 1\nlist = []\nm = 2").starts_with("t.toml: `m`: unknown field `m`"), "{}", err("n = 1\nlist = []\nm = 2"));
        assert!(err("n = 1.\n").starts_with("t.toml: `n`: TOML parse error at line 1"), "{}", err("n = 1.\n"));
    }

    #[test]
    fn a_string_enum_error_becomes_a_checked_value() {
        assert_eq!(not_one_of("invalid value: string \"c\", expected one of \"a\", \"b\""), Some(("\"c\"", "one of \"a\", \"b\"")));
        // The value may itself hold the separator: the list is the last one.
        assert_eq!(
            not_one_of("invalid value: string \"x, expected one of \", expected one of \"a\""),
            Some(("\"x, expected one of \"", "one of \"a\""))
        );
        assert_eq!(not_one_of("invalid value: integer `-1`, expected u32"), None);
        assert_eq!(not_one_of("invalid value: string \"c\", expected something"), None);
    }
}
