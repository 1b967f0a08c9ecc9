//! The harness the integration tests share: the real `repro` binary in a temporary directory.
#![allow(dead_code)] // each test binary uses its own part of it

pub mod cdp;
pub mod inspect;
pub mod studies;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A temporary project directory with a `pipeline.toml`.
pub struct Dir {
    tmp: tempfile::TempDir,
}

impl Dir {
    pub fn new(config: &str) -> Self {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::write(tmp.path().join("pipeline.toml"), config).unwrap();
        Dir { tmp }
    }
    pub fn path(&self) -> &Path {
        self.tmp.path()
    }
    /// `repro ARGS` in the directory (never with the publishing test hook set).
    pub fn cmd(&self, args: &[&str]) -> Command {
        let mut c = Command::new(env!("CARGO_BIN_EXE_repro"));
        c.args(args).current_dir(self.path()).env_remove("REPRO_TEST_PUBLISH_ABORT_AFTER");
        c
    }
    pub fn run(&self, args: &[&str]) -> Out {
        Out(self.cmd(args).output().unwrap())
    }
    pub fn write(&self, name: &str, text: &str) {
        std::fs::write(self.path().join(name), text).unwrap();
    }
    pub fn read(&self, rel: &str) -> Vec<u8> {
        std::fs::read(self.path().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
    }
}

/// What a run printed and returned.
pub struct Out(pub Output);

impl Out {
    pub fn code(&self) -> i32 {
        self.0.status.code().unwrap_or(-1)
    }
    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.0.stdout).to_string()
    }
    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.0.stderr).to_string()
    }
    pub fn all(&self) -> String {
        format!("--- stdout\n{}--- stderr\n{}", self.stdout(), self.stderr())
    }
}

/// Every file under `dir`, sorted.
pub fn files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            if e.path().is_dir() {
                stack.push(e.path());
            } else {
                out.push(e.path());
            }
        }
    }
    out.sort();
    out
}

/// `cargo metadata --format-version 1 --no-deps` of this workspace (what the build script reads).
pub fn metadata() -> serde_json::Value {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = Command::new(cargo)
        .args(["metadata", "--format-version", "1", "--no-deps", "--offline", "--manifest-path"])
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

/// The largest figure file a commit may hold.
pub const LARGEST_FIGURE_BYTES: usize = 2_000_000;

/// Every figure under `dir` (its SVGs and PNGs, at any depth) meets the publisher's artwork rules
/// (`repro::plot::check`): text of 7 pt and lines of 0.25 pt at least at the declared width, a
/// column's or the text's width, at most a page tall, text kept as text; each PNG at 600 dpi at
/// that width, and no file over 2 MB. Returns how many figures it checked.
pub fn assert_print_ready(dir: &Path) -> usize {
    let mut n = 0;
    for f in files(dir) {
        let ext = f.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext != "svg" && ext != "png" {
            continue;
        }
        let bytes = std::fs::read(&f).unwrap();
        assert!(bytes.len() <= LARGEST_FIGURE_BYTES, "{}: {} bytes, over 2 MB", f.display(), bytes.len());
        if ext == "svg" {
            let defects = repro::plot::check::print_defects(&bytes);
            assert!(defects.is_empty(), "{}: {defects:#?}", f.display());
            n += 1;
        } else {
            let (w, dpi) = repro::plot::check::png_resolution(&bytes).unwrap_or_else(|| panic!("{}: no resolution in the PNG", f.display()));
            assert!((dpi - repro::plot::DPI).abs() < 0.5, "{}: {dpi} dpi", f.display());
            let widths = [repro::plot::Print::Single, repro::plot::Print::Double].map(|p| (p.mm() / 25.4 * repro::plot::DPI).round() as u32);
            assert!(widths.contains(&w), "{}: {w} px wide, not 600 dpi at a column's or the text's width", f.display());
        }
    }
    n
}

/// The PNG pages of the figure `stem` in `dir`: `stem.png`, or `stem_p1.png`, `stem_p2.png`, ...
pub fn pages(dir: &Path, stem: &str) -> Vec<PathBuf> {
    let one = dir.join(format!("{stem}.png"));
    if one.exists() {
        return vec![one];
    }
    (1..).map(|k| dir.join(format!("{stem}_p{k}.png"))).take_while(|p| p.exists()).collect()
}
