//! What every table's check shares: the error of one key (`Invalid`, placed in its file by
//! `plan.rs`), the range check of a number, the no-duplicates check of a list, and string
//! enums spelled as in the TOML. Imports no other file of `config`, so every table can use it.

use std::fmt::Display;
use std::path::Path;

use serde::{Deserialize, Deserializer};

use super::ConfigError;

/// Values quoted in a message are cut to this many characters.
const QUOTE_CHARS: usize = 60;

/// One key's value that is not allowed, before it is placed in a file: `plan.rs` turns it into
/// [`ConfigError::Invalid`] with the file's path.
#[derive(Debug, Clone, PartialEq)]
pub struct Invalid {
    pub key: String,
    pub value: String,
    pub allowed: String,
}

impl Invalid {
    /// The error of the file at `path`.
    pub fn at(self, path: &Path) -> ConfigError {
        ConfigError::Invalid { path: path.to_path_buf(), key: self.key, value: self.value, allowed: self.allowed }
    }
}

impl Display for Invalid {
    /// As [`ConfigError::Invalid`] shows it, without the path.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` = {}: {}", self.key, self.value, self.allowed)
    }
}

/// `key` = `value` (quoted, cut when long) is not allowed: `allowed` says what is.
pub fn invalid(key: &str, value: impl Display, allowed: &str) -> Invalid {
    Invalid { key: key.to_string(), value: quote(&value.to_string()), allowed: allowed.to_string() }
}

/// `v` for a message: long values are cut, with their length said.
pub fn quote(v: &str) -> String {
    let n = v.chars().count();
    if n <= QUOTE_CHARS {
        v.to_string()
    } else {
        format!("{}... ({n} characters)", v.chars().take(QUOTE_CHARS).collect::<String>())
    }
}

/// A finite number inside (lo, hi] (`lo_open`) or [lo, hi].
pub fn num(key: &str, v: f64, lo: f64, hi: f64, lo_open: bool) -> Result<f64, Invalid> {
    let ok = v.is_finite() && (if lo_open { v > lo } else { v >= lo }) && v <= hi;
    if ok {
        Ok(v)
    } else {
        let b = if lo_open { "(" } else { "[" };
        Err(invalid(key, show(v), &format!("must be a finite number in {b}{}, {}]", show(lo), show(hi))))
    }
}

pub use digits::{show, sig};

/// No value twice in one list.
pub fn unique<T: PartialEq + Display>(key: &str, list: &[T]) -> Result<(), Invalid> {
    for (j, v) in list.iter().enumerate() {
        if let Some(i) = list[..j].iter().position(|u| u == v) {
            return Err(invalid(
                key,
                v,
                &format!("appears twice (positions {i} and {j}); each value may appear once, or its crossings would be counted twice"),
            ));
        }
    }
    Ok(())
}

/// The start of what a string enum's "invalid value" error says is allowed; `parse.rs` turns
/// such an error into "`key` = "value": must be one of ...".
pub const ONE_OF: &str = "one of ";

/// A string enum of the TOML: a string, one of `table`'s spellings. Anything else is an
/// `invalid value` error that lists them (a non-string: serde's `invalid type`).
pub fn one_of<'de, D: Deserializer<'de>, T: Copy>(d: D, table: &[(&str, T)]) -> Result<T, D::Error> {
    let s = String::deserialize(d)?;
    match table.iter().find(|(name, _)| *name == s) {
        Some((_, v)) => Ok(*v),
        None => {
            let names: Vec<String> = table.iter().map(|(n, _)| format!("{n:?}")).collect();
            let expected = format!("{ONE_OF}{}", names.join(", "));
            Err(serde::de::Error::invalid_value(serde::de::Unexpected::Str(&s), &expected.as_str()))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_number_out_of_range_reads_as_written() {
        assert_eq!(num("a.b", 1e-300, 0.0, 1e15, true).map(|_| ()), Ok(()));
        assert_eq!(num("a.b", -1e-300, 0.0, 1e15, true).unwrap_err().to_string(), "`a.b` = -1e-300: must be a finite number in (0, 1e15]");
    }

    #[test]
    fn long_values_are_cut_with_their_length() {
        assert_eq!(quote("abc"), "abc");
        let q = quote(&"y".repeat(10_000));
        assert!(q.len() < 100 && q.ends_with("(10000 characters)"), "{q}");
        assert_eq!(invalid("k", "y".repeat(61), "no").value.chars().count(), 60 + "... (61 characters)".len());
    }

    #[test]
    fn ranges_name_the_key_and_the_interval() {
        assert_eq!(num("a.b", 1.0, 0.0, 1.0, true), Ok(1.0));
        assert_eq!(num("a.b", 0.0, 0.0, 1.0, false), Ok(0.0));
        let e = num("a.b", 0.0, 0.0, 1.0, true).unwrap_err();
        assert_eq!(e.to_string(), "`a.b` = 0: must be a finite number in (0, 1]");
        for bad in [f64::NAN, f64::INFINITY, 1.5, -0.1] {
            assert!(num("a.b", bad, 0.0, 1.0, false).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_repeat_is_named_with_both_positions() {
        assert!(unique("l", &[1, 2, 3]).is_ok());
        assert_eq!(
            unique("l", &[1, 2, 1]).unwrap_err().to_string(),
            "`l` = 1: appears twice (positions 0 and 2); each value may appear once, or its crossings would be counted twice"
        );
    }

    #[derive(Debug, Clone, Copy, PartialEq)]
    enum Ab {
        A,
        B,
    }
    #[derive(Debug, Deserialize)]
    struct T {
        #[serde(deserialize_with = "ab")]
        x: Ab,
    }
    fn ab<'de, D: Deserializer<'de>>(d: D) -> Result<Ab, D::Error> {
        one_of(d, &[("a", Ab::A), ("b-b", Ab::B)])
    }

    #[test]
    fn a_string_enum_reads_its_spellings_and_lists_them() {
        assert_eq!(toml::from_str::<T>("x = \"a\"").unwrap().x, Ab::A);
        assert_eq!(toml::from_str::<T>("x = \"b-b\"").unwrap().x, Ab::B);
        let e = toml::from_str::<T>("x = \"c\"").unwrap_err().message().to_string();
        assert_eq!(e, "invalid value: string \"c\", expected one of \"a\", \"b-b\"");
        let e = toml::from_str::<T>("x = 1").unwrap_err().message().to_string();
        assert!(e.contains("invalid type: integer `1`, expected a string"), "{e}");
    }
}
