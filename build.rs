//! Derives every workspace package's code fingerprint entries from what cargo knows (see
//! `crates/fingerprint`): `cargo metadata --no-deps` for the workspace graph, `Cargo.lock` for
//! the external crates, `rustc -vV` and the build's settings. `src/fingerprints.rs` includes
//! the table; a stage's fingerprint is its package's entries folded.

use std::path::Path;
use std::process::Command;

fn run(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run {cmd:?}: {e}"));
    assert!(out.status.success(), "{cmd:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

fn main() {
    for p in ["Cargo.lock", "Cargo.toml", "src", "crates", "build.rs"] {
        println!("cargo:rerun-if-changed={p}");
    }
    for v in ["RUSTFLAGS", "CARGO_ENCODED_RUSTFLAGS"] {
        println!("cargo:rerun-if-env-changed={v}");
    }
    let env = |k: &str| std::env::var(k).unwrap_or_default();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = Path::new(&env("CARGO_MANIFEST_DIR")).join("Cargo.toml");
    let metadata = run(Command::new(cargo).args(["metadata", "--format-version", "1", "--no-deps", "--offline", "--manifest-path"]).arg(&manifest));
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".into());
    let compiler = run(Command::new(rustc).arg("-vV"));
    let build = ["PROFILE", "OPT_LEVEL", "DEBUG", "TARGET", "CARGO_CFG_TARGET_FEATURE", "CARGO_ENCODED_RUSTFLAGS"]
        .iter()
        .map(|k| format!("{k}={}", env(k).replace('\x1f', " ")))
        .collect::<Vec<_>>()
        .join("\n");
    // Files outside src/ that a package includes: their edits must rerun this script too.
    let meta: serde_json::Value = serde_json::from_str(&metadata).expect("cargo metadata prints JSON");
    for pkg in meta["packages"].as_array().into_iter().flatten() {
        let dir = Path::new(pkg["manifest_path"].as_str().unwrap_or("")).parent().unwrap_or(Path::new("")).to_path_buf();
        for f in pkg["metadata"]["fingerprint"]["include"].as_array().into_iter().flatten().filter_map(|f| f.as_str()) {
            println!("cargo:rerun-if-changed={}", dir.join(f).display());
        }
    }
    let facts = repro_fingerprint::Facts {
        metadata: meta,
        lock: std::fs::read_to_string(Path::new(&env("CARGO_MANIFEST_DIR")).join("Cargo.lock")).expect("Cargo.lock is readable"),
        compiler,
        build,
    };
    let table = repro_fingerprint::derive(&facts, &|p| std::fs::read(p)).unwrap_or_else(|e| panic!("code fingerprints: {e}"));
    let out = Path::new(&env("OUT_DIR")).join("fingerprints.rs");
    std::fs::write(out, repro_fingerprint::render(&table)).expect("OUT_DIR is writable");
}
