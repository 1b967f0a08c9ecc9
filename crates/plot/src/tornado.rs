//! Tornado charts: for each factor (a row), the range of a metric over the factor's variants
//! against the base value (a vertical line); rows sorted by the width of their range.

use plotters::prelude::*;

use super::PlotError;

/// One panel: a metric, its base value and, per factor, (name, lowest, highest value).
#[derive(Debug, Clone)]
pub struct Panel {
    pub title: String,
    /// The metric's axis label, with its unit.
    pub x_label: String,
    /// A count: ticks at integers only, and no axis below zero.
    pub integer: bool,
    pub base: f64,
    pub rows: Vec<(String, f64, f64)>,
}

fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, p: &Panel) -> Result<(), PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let mut rows: Vec<(String, f64, f64)> = p.rows.iter().filter(|r| r.1.is_finite() && r.2.is_finite()).cloned().collect();
    rows.sort_by(|a, b| (a.2 - a.1).total_cmp(&(b.2 - b.1)).then_with(|| a.0.cmp(&b.0)));
    // The widest ranges only, the widest at the top.
    let rows: Vec<(String, f64, f64)> = rows.split_off(rows.len().saturating_sub(MOST_ROWS));
    let (mut x0, mut x1) = rows.iter().fold((p.base, p.base), |(a, b), r| (a.min(r.1), b.max(r.2)));
    if !x0.is_finite() || !x1.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    let pad = if x1 > x0 { 0.08 * (x1 - x0) } else { 0.5_f64.max(0.1 * x0.abs()) };
    let (mut lo, mut hi) = (x0 - pad, x1 + pad);
    if p.integer {
        // Whole counts: at least one unit either side, never below zero.
        (lo, hi) = ((x0 - pad.max(1.0)).max(if x0 >= 0.0 { -0.3 } else { f64::NEG_INFINITY }), x1 + pad.max(1.0));
    }
    let n = rows.len().max(1);
    let font: TextStyle = ("sans-serif", 12).into();
    let names_width = rows.iter().map(|r| area.estimate_text_size(&r.0, &font).map_or(8 * r.0.len() as u32, |t| t.0)).max().unwrap_or(0) as i32 + 12;
    let mut chart = ChartBuilder::on(area)
        .caption(&p.title, ("sans-serif", 12))
        .margin(8)
        .x_label_area_size(32)
        .y_label_area_size(names_width)
        .build_cartesian_2d(lo..hi, -0.5..(n as f64 - 0.5))
        .map_err(|x| e(&x))?;
    let names: Vec<String> = rows.iter().map(|r| r.0.clone()).collect();
    let fmt = move |v: &f64| {
        let i = v.round();
        if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
            names[i as usize].clone()
        } else {
            String::new()
        }
    };
    let integer = p.integer;
    let span = hi - lo;
    let xfmt = move |v: &f64| if integer && (v - v.round()).abs() > 1e-9 { String::new() } else { super::axis_tick(*v) };
    let mut mesh = chart.configure_mesh();
    mesh.label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 12))
        .x_desc(p.x_label.as_str())
        .y_labels(2 * n + 1)
        .y_label_formatter(&fmt)
        .x_label_formatter(&xfmt)
        .max_light_lines(1)
        .light_line_style(RGBColor(235, 235, 235));
    if integer {
        // One label per unit (at most 10): plotters' round steps would fall between counts.
        mesh.x_labels((span.ceil() as usize + 1).min(11));
    } else {
        // Five or so: more crowd the 7 pt labels into each other.
        mesh.x_labels(5);
    }
    mesh.draw().map_err(|x| e(&x))?;
    let (lo_c, hi_c) = (super::COLORS[0], super::COLORS[1]);
    for (i, (_, lo, hi)) in rows.iter().enumerate() {
        let y = i as f64;
        if *lo < p.base {
            chart
                .draw_series(std::iter::once(Rectangle::new([(*lo, y - 0.35), (p.base.min(*hi), y + 0.35)], lo_c.mix(0.6).filled())))
                .map_err(|x| e(&x))?;
        }
        if *hi > p.base {
            chart
                .draw_series(std::iter::once(Rectangle::new([(p.base.max(*lo), y - 0.35), (*hi, y + 0.35)], hi_c.mix(0.6).filled())))
                .map_err(|x| e(&x))?;
        }
        if lo == hi {
            chart.draw_series(std::iter::once(Circle::new((*lo, y), 3, BLACK.filled()))).map_err(|x| e(&x))?;
        }
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(p.base, -0.5), (p.base, n as f64 - 0.5)],
            ShapeStyle { color: BLACK.to_rgba(), filled: false, stroke_width: 2 },
        )))
        .map_err(|x| e(&x))?;
    Ok(())
}

/// Panels in a grid of `cols` columns, each `cell` pixels; PNG bytes.
pub fn png(panels: &[Panel], cols: usize, cell: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    Ok(picture(panels, cols, cell)?.png)
}

/// The key drawn once above the panels, and its height in drawing units.
const KEY: [&str; 6] = [
    "black line: the base run",
    "blue bar, left of the line: the lowest value over a factor's variants",
    "orange bar, right of the line: the highest",
    "dot: a factor whose variants all give one value",
    "a bar clear of the line: every variant of that factor on one side of the base",
    "each panel: its factors of widest range (at most 12); the sweep's report lists every factor",
];
const KEY_HEIGHT: u32 = 6 * 17 + 10;

/// The most factors a panel shows: the widest ranges (the report's table has every factor).
pub const MOST_ROWS: usize = 12;

fn key<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>) -> Result<(), PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let style = TextStyle::from(("sans-serif", 12)).color(&BLACK);
    let (lo_c, hi_c) = (super::COLORS[0], super::COLORS[1]);
    for (k, text) in KEY.iter().enumerate() {
        // One row each, so that no row runs into another on a narrow figure.
        let (x, y) = (16, 12 + k as i32 * 17);
        match k {
            0 => area
                .draw(&PathElement::new(vec![(x + 6, y - 7), (x + 6, y + 7)], ShapeStyle { color: BLACK.to_rgba(), filled: false, stroke_width: 2 })),
            1 => area.draw(&Rectangle::new([(x, y - 5), (x + 14, y + 5)], lo_c.mix(0.6).filled())),
            2 => area.draw(&Rectangle::new([(x, y - 5), (x + 14, y + 5)], hi_c.mix(0.6).filled())),
            3 => area.draw(&Circle::new((x + 7, y), 3, BLACK.filled())),
            _ => Ok(()),
        }
        .map_err(|x| e(&x))?;
        area.draw(&Text::new(text.to_string(), (x + 22, y - 6), style.clone())).map_err(|x| e(&x))?;
    }
    Ok(())
}

/// Panels in a grid of `cols` columns, each `cell` pixels, under one key, as SVG and PNG whose
/// text prints at 7 pt or more at the full text width (`super::scale`).
pub fn picture(panels: &[Panel], cols: usize, cell: (u32, u32)) -> Result<super::Picture, PlotError> {
    let (_, _, rows, cols, _) = super::canvas(panels.len(), cols, cell, super::Print::Double);
    picture_grid(panels, rows, cols, cell)
}

/// Panels in a grid of `rows` x `cols` cells under the key (empty cells where there are fewer).
fn picture_grid(panels: &[Panel], rows: usize, cols: usize, cell: (u32, u32)) -> Result<super::Picture, PlotError> {
    super::init();
    let ((w, body), _, rows, cols, _) = super::grid(rows, cols, cell, super::Print::Double);
    let h = body + KEY_HEIGHT;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| PlotError::Draw(e.to_string()))?;
        let (top, rest) = root.split_vertically(KEY_HEIGHT);
        key(&top)?;
        for (a, p) in rest.split_evenly((rows, cols)).iter().zip(panels) {
            draw(a, p)?;
        }
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    super::render_at(&svg, (w, h), super::pixels((w, h), super::Print::Double), super::Print::Double)
}

/// Panels as `picture` lays them out, split into pages of whole rows under the key, each at most
/// a page tall: one picture when they fit one page.
pub fn pages(panels: &[Panel], cols: usize, cell: (u32, u32)) -> Result<Vec<super::Picture>, PlotError> {
    let print = super::Print::Double;
    let cols = cols.max(1);
    // The most rows whose canvas, as drawn (its units rounded down), with the key is a page.
    let tall = |rows: usize| {
        let ((w, body), ..) = super::grid(rows, cols, cell, print);
        print.mm() * (body + KEY_HEIGHT) as f64 / w as f64
    };
    let mut rows = 1;
    while tall(rows + 1) <= super::PAGE_HEIGHT_MM {
        rows += 1;
    }
    if panels.len() <= rows * cols {
        return Ok(vec![picture(panels, cols, cell)?]);
    }
    // Every page keeps the figure's columns, so that its panels are one size.
    panels.chunks(rows * cols).map(|p| picture_grid(p, p.len().div_ceil(cols), cols, cell)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tornado_renders_the_same_png_every_time() {
        let p = Panel {
            title: "metric".into(),
            x_label: "count".into(),
            integer: true,
            base: 1.0,
            rows: vec![("a".into(), 0.5, 1.5), ("b".into(), 1.0, 1.2), ("c".into(), 0.9, 0.9)],
        };
        let a = png(&[p.clone(), p.clone()], 2, (500, 300)).unwrap();
        assert_eq!(a, png(&[p.clone(), p], 2, (500, 300)).unwrap());
        let (w, h, ink) = crate::inspect::inspect(&a).unwrap();
        // The panels' pixels and the key's strip above them.
        assert_eq!(w, 4134);
        // The panels' 300 of 1000 and the key's six rows above them.
        assert!(h > 4134 * 300 / 1000 && h < 4134 * 500 / 1000, "{h}");
        assert!(ink > 0.02 && ink < 0.6, "ink {ink}");
    }
}
