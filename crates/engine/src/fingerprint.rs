//! Code fingerprints: what a stage's code is made of, folded into one hash.
//!
//! The application derives, at build time, each workspace package's entries from what cargo
//! knows (the `repro-fingerprint` crate, run by its build script): every source file of the
//! workspace packages in the package's closure, the `Cargo.lock` entry of every external crate
//! it reaches, the compiler (`rustc -vV`) and the build's settings. The engine only folds them
//! ([`Code::fold`]) and keeps them in the key's pre-image, so `repro explain` names the file,
//! the crate and its versions, or the compiler that changed. The engine knows nothing of how
//! the entries were found.

use std::collections::BTreeMap;

/// A code fingerprint: the folded hash, and the entries it folds (for `explain`).
#[derive(Debug, Clone, PartialEq)]
pub struct Code {
    pub hash: String,
    pub sources: BTreeMap<String, String>,
}

impl Code {
    /// A fingerprint that stands for itself (test stages).
    pub fn fixed(hash: &str) -> Code {
        Code { hash: hash.to_string(), sources: BTreeMap::new() }
    }

    /// The fold of `(entry, value)` pairs, in entry order.
    pub fn fold<'a>(entries: impl IntoIterator<Item = (&'a str, &'a str)>) -> Code {
        let mut sources = BTreeMap::new();
        for (k, v) in entries {
            sources.insert(k.to_string(), v.to_string());
        }
        let mut h = blake3::Hasher::new_derive_key("repro 2026 code fingerprint v2");
        for (k, v) in &sources {
            h.update(&(k.len() as u64).to_le_bytes());
            h.update(k.as_bytes());
            h.update(&(v.len() as u64).to_le_bytes());
            h.update(v.as_bytes());
        }
        Code { hash: h.finalize().to_hex().to_string(), sources }
    }
}

/// Every package's code fingerprint, by package name.
#[derive(Debug, Clone, Default)]
pub struct Fingerprints(BTreeMap<String, Code>);

impl Fingerprints {
    pub fn new(codes: impl IntoIterator<Item = (String, Code)>) -> Self {
        Fingerprints(codes.into_iter().collect())
    }

    pub fn get(&self, package: &str) -> Option<&Code> {
        self.0.get(package)
    }

    pub fn packages(&self) -> impl Iterator<Item = (&String, &Code)> {
        self.0.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::Code;

    #[test]
    fn the_fold_follows_every_entry_and_no_order() {
        let a = Code::fold([("file a.rs", "1"), ("crate x 1.0", "c")]);
        assert_eq!(a, Code::fold([("crate x 1.0", "c"), ("file a.rs", "1")]));
        assert_ne!(a.hash, Code::fold([("file a.rs", "2"), ("crate x 1.0", "c")]).hash);
        assert_ne!(a.hash, Code::fold([("file a.rs", "1")]).hash);
        // Lengths are framed: moving a byte from a name to its value is another fingerprint.
        assert_ne!(Code::fold([("ab", "c")]).hash, Code::fold([("a", "bc")]).hash);
    }
}
