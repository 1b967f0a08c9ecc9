//! The publisher's artwork rules, checked on a published SVG as a production desk would: every
//! text at least 7 pt and every line at least 0.25 pt at the declared print width, the width a
//! column's or the text's, the height at most a page's, and text kept as text. The tests of
//! every figure the tool writes call [`print_defects`].

use super::{Print, PAGE_HEIGHT_MM, SMALLEST_PRINTED_MM, THINNEST_PRINTED_MM};

/// The value of attribute `name` in each element of `svg` that has it.
fn attributes<'a>(svg: &'a str, name: &str) -> Vec<&'a str> {
    let key = format!(" {name}=\"");
    svg.match_indices(&key).filter_map(|(i, _)| svg[i + key.len()..].split('"').next()).collect()
}

fn mm(v: &str) -> Option<f64> {
    v.strip_suffix("mm")?.parse().ok()
}

/// Every way the SVG `svg` breaks the artwork rules, in words (empty: it meets them).
pub fn print_defects(svg: &[u8]) -> Vec<String> {
    let Ok(svg) = std::str::from_utf8(svg) else { return vec!["not UTF-8 text".into()] };
    let mut out = Vec::new();
    let head = svg.split('>').next().unwrap_or("");
    let (w_mm, h_mm) = (attributes(head, "width").first().and_then(|v| mm(v)), attributes(head, "height").first().and_then(|v| mm(v)));
    let view: Vec<f64> = attributes(head, "viewBox").first().map_or(Vec::new(), |v| v.split(' ').filter_map(|x| x.parse().ok()).collect());
    let (Some(w_mm), Some(h_mm), [_, _, vw, vh]) = (w_mm, h_mm, view.as_slice()) else {
        return vec![format!("no printed size in millimetres and viewBox in {head:?}")];
    };
    if ![Print::Single.mm(), Print::Double.mm()].contains(&w_mm) {
        out.push(format!("printed {w_mm} mm wide: neither a column (85 mm) nor the text width (175 mm)"));
    }
    if h_mm > PAGE_HEIGHT_MM + 0.05 {
        out.push(format!("printed {h_mm} mm tall: over the page's {PAGE_HEIGHT_MM} mm"));
    }
    // A viewer fits the viewBox into the printed box keeping its proportions: the smaller scale.
    let per_unit = (w_mm / vw).min(h_mm / vh);
    let pt = |units: f64| units * per_unit * 72.0 / 25.4;
    let texts = attributes(svg, "font-size");
    if texts.is_empty() {
        out.push("no text as text (font-size) at all".into());
    }
    for v in texts {
        match v.parse::<f64>() {
            Ok(u) if u * per_unit + 1e-9 >= SMALLEST_PRINTED_MM => {}
            Ok(u) => out.push(format!("text at {:.2} pt (font-size {v}), under 7 pt", pt(u))),
            Err(_) => out.push(format!("font-size {v:?} is not a number")),
        }
    }
    // Every stroked element's line: its stroke-width, or SVG's default of 1 unit.
    for tag in svg.split('<').skip(1).map(|t| t.split('>').next().unwrap_or("")) {
        let stroked = attributes(tag, "stroke").first().is_some_and(|v| *v != "none");
        let width = attributes(tag, "stroke-width").first().map_or(if stroked { "1" } else { "0" }, |v| *v);
        match width.parse::<f64>() {
            Ok(u) if u == 0.0 || u * per_unit + 1e-9 >= THINNEST_PRINTED_MM => {}
            Ok(u) => out.push(format!("a line of {:.3} pt (stroke-width {width}), under 0.25 pt", pt(u))),
            Err(_) => out.push(format!("stroke-width {width:?} is not a number")),
        }
        // Sizes this check does not read are refused rather than passed unread.
        if tag.contains(" style=\"") || tag.contains(" transform=\"scale") {
            out.push(format!(
                "a size set by style or a scale transform, which this check does not read: <{}>",
                tag.chars().take(80).collect::<String>()
            ));
        }
        if tag.starts_with("text ") && attributes(tag, "font-size").is_empty() {
            out.push("a text without a font-size".into());
        }
    }
    out.sort();
    out.dedup();
    out
}

/// The smallest luminance difference (on 0-255) that tells two series of one marker and line
/// style apart in greyscale print.
pub const GREY_STEP: f64 = 40.0;

/// Every pair of series in a panel of `charts` that only their colour tells apart: in greyscale
/// they have the same marker, the same line style and luminances closer than [`GREY_STEP`].
/// Series of one style are one thing drawn twice (a line and its points), and a key's headings
/// draw nothing.
pub fn grey_defects(charts: &[super::Chart]) -> Vec<String> {
    let mut out = Vec::new();
    for c in charts {
        let drawn: Vec<&super::Series> =
            c.series.iter().filter(|s| !s.heading && (c.legend_only || s.points.iter().any(|p| p.0.is_finite() && p.1.is_finite()))).collect();
        for (i, a) in drawn.iter().enumerate() {
            for b in &drawn[i + 1..] {
                let (sa, sb) = (a.style(), b.style());
                // A band's swatch is a filled box: no line or marker looks like it.
                let swatch = a.is_swatch() != b.is_swatch();
                if sa != sb && !swatch && !super::glyph::distinct_in_grey(&sa, &sb, GREY_STEP) {
                    out.push(format!("{:?}: {:?} and {:?} differ only in colour", c.title, a.label, b.label));
                }
            }
        }
    }
    out
}

/// The PNG's width in pixels and its declared resolution (pHYs) in dots per inch, if any.
pub fn png_resolution(png_bytes: &[u8]) -> Option<(u32, f64)> {
    let r = png::Decoder::new(std::io::Cursor::new(png_bytes)).read_info().ok()?;
    let info = r.info();
    let d = info.pixel_dims?;
    (d.unit == png::Unit::Meter).then_some((info.width, d.xppu as f64 * 0.0254))
}
