//! Hashes every source file under `src/` so each stage's cache key can carry a fingerprint of
//! exactly the code it depends on (see `src/pipeline/fingerprint.rs`), and records the rustc
//! version for the provenance manifest.

use std::fs;
use std::path::Path;

fn collect(dir: &Path, out: &mut Vec<(String, String)>) {
    let mut entries: Vec<_> = fs::read_dir(dir).expect("src is readable").flatten().map(|e| e.path()).collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            let text = fs::read(&p).expect("source is readable");
            let rel = p.to_string_lossy().replace('\\', "/");
            out.push((rel, blake3::hash(&text).to_hex().to_string()));
        }
    }
}

fn main() {
    println!("cargo:rerun-if-changed=src");
    let mut files = Vec::new();
    collect(Path::new("src"), &mut files);
    let mut code = String::from("/// (path, blake3 of contents) for every source file, sorted by path.\npub const SOURCE_HASHES: &[(&str, &str)] = &[\n");
    for (p, h) in &files {
        code.push_str(&format!("    ({p:?}, {h:?}),\n"));
    }
    code.push_str("];\n");
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    fs::write(Path::new(&out).join("source_hashes.rs"), code).expect("OUT_DIR is writable");

    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let version = std::process::Command::new(rustc)
        .arg("--version")
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .unwrap_or_default();
    println!("cargo:rustc-env=REPRO_RUSTC_VERSION={}", version.trim());
}
