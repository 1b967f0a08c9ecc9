//! A figure of several pages on disk: each page's SVG and PNG under `stem` (one page) or
//! `stem_p1`, `stem_p2`, ... (`plot::page_stems`), written atomically, and the pages an earlier
//! run of the same figure left that this one does not have removed, so that the directory never
//! holds pages of two runs.

use std::path::{Path, PathBuf};

use crate::plot::Picture;

/// Writes `pictures` as the pages of the figure `stem` in `figures`; returns the paths written.
pub fn write(figures: &Path, stem: &str, pictures: &[Picture]) -> anyhow::Result<Vec<PathBuf>> {
    let stems = crate::plot::page_stems(stem, pictures.len());
    let mut out = Vec::new();
    for (name, pic) in stems.iter().zip(pictures) {
        for (ext, bytes) in [("svg", &pic.svg), ("png", &pic.png)] {
            let path = figures.join(format!("{name}.{ext}"));
            crate::engine::store::write_atomic(&path, bytes).map_err(|e| anyhow::anyhow!("results I/O at {}: {e}", path.display()))?;
            out.push(path);
        }
    }
    for e in std::fs::read_dir(figures).into_iter().flatten().flatten() {
        let p = e.path();
        let (Some(file), Some(ext)) = (p.file_stem().and_then(|s| s.to_str()), p.extension().and_then(|s| s.to_str())) else { continue };
        if (ext == "png" || ext == "svg") && crate::plot::is_page_of(file, stem) && !stems.iter().any(|s| s == file) {
            std::fs::remove_file(&p).map_err(|e| anyhow::anyhow!("removing the stale page {}: {e}", p.display()))?;
        }
    }
    Ok(out)
}
