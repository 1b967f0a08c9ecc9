//! Code fingerprints: a stage's key carries the hash of the source files it declares.
//!
//! `build.rs` hashes every file under `src/`; a stage lists the files and folders it depends
//! on, and [`of`] folds their hashes. Editing `src/road/psd.rs` therefore reruns the stages
//! that declared `src/road` and, through early cut-off, only the downstream stages whose inputs
//! really changed.

include!(concat!(env!("OUT_DIR"), "/source_hashes.rs"));

/// The fingerprint of the given files and folders (paths as `src/...`).
///
/// # Panics
/// If a path matches no source file: a stage must not silently depend on nothing.
pub fn of(paths: &[&str]) -> String {
    let mut h = blake3::Hasher::new_derive_key("repro 2026 code fingerprint");
    for p in paths {
        let prefix = format!("{}/", p.trim_end_matches('/'));
        let mut any = false;
        for (file, hash) in SOURCE_HASHES {
            if *file == *p || file.starts_with(&prefix) {
                h.update(file.as_bytes());
                h.update(hash.as_bytes());
                any = true;
            }
        }
        assert!(any, "fingerprint: `{p}` matches no file under src/");
    }
    h.finalize().to_hex().to_string()
}

#[cfg(test)]
mod tests {
    #[test]
    fn folders_and_files_fingerprint_and_differ() {
        let a = super::of(&["src/pipeline"]);
        let b = super::of(&["src/pipeline/key.rs"]);
        assert_ne!(a, b);
        assert_eq!(a, super::of(&["src/pipeline/"]));
    }

    #[test]
    #[should_panic(expected = "matches no file")]
    fn a_typo_is_caught() {
        super::of(&["src/no_such_room"]);
    }
}
