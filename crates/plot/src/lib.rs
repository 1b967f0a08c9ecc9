//! Pictures: charts laid out with plotters into an SVG drawing, then turned by resvg into the
//! published SVG (its text shaped by the font's own advances and kerning and written as
//! outlines, so it reads the same in any browser, offline) and the PNG rasterised from it. One
//! drawing, two files, both byte-stable.
//!
//! Text uses only the DejaVu Sans font embedded in the binary (`crates/plot/src/fonts`), for plotters'
//! layout estimates (`ab_glyph`) and for resvg's shaping alike, never the host's fonts, so a
//! figure is byte-identical on every host and can be cached by content like every other
//! artifact. Tick labels carry no needless ".0" and never "-0" ([`tick`]); a legend goes to the
//! first corner of its plot that holds no data, or above the data when none does ([`Layout`]
//! records where, for the tests). No file is written here; stages and the CLI do that.

pub mod tornado;

use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{register_font, FontStyle};

/// A colour of a series (plotters' own type, so the charts need no plotters of their own).
pub use plotters::style::RGBColor;

const FONT: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");
static INIT: Once = Once::new();

fn init() {
    INIT.call_once(|| {
        if register_font("sans-serif", FontStyle::Normal, FONT).is_err() {
            panic!("the embedded font is a valid TTF");
        }
    });
}

/// A palette that survives greyscale printing reasonably.
pub const COLORS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(120, 120, 120),
];

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub dashed: bool,
    pub markers: bool,
    /// Markers only, no line between them (a scatter).
    pub points_only: bool,
    /// An interval (lo, hi) at each point (a bootstrap interval, say): a shaded band about a
    /// line, error bars on a scatter; empty for none.
    pub band: Vec<(f64, f64)>,
}

impl Series {
    pub fn line(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series { label: label.to_string(), points, color, dashed: false, markers: false, points_only: false, band: Vec::new() }
    }
    /// A scatter: a small marker at every point, no line.
    pub fn points(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series { label: label.to_string(), points, color, dashed: false, markers: true, points_only: true, band: Vec::new() }
    }
    pub fn with_markers(mut self) -> Self {
        self.markers = true;
        self
    }
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// The interval (lo, hi) at each point, in the points' order.
    pub fn with_band(mut self, band: Vec<(f64, f64)>) -> Self {
        debug_assert_eq!(band.len(), self.points.len(), "one interval per point");
        self.band = band;
        self
    }
    /// The band's edges as (x, lo) and (x, hi) points.
    fn band_edges(&self) -> impl DoubleEndedIterator<Item = ((f64, f64), (f64, f64))> + '_ {
        self.points.iter().zip(&self.band).map(|(p, b)| ((p.0, b.0), (p.0, b.1)))
    }
}

/// Bars of a histogram: (left edge, right edge, height).
#[derive(Debug, Clone)]
pub struct Bars {
    pub label: String,
    pub bins: Vec<(f64, f64, f64)>,
    pub color: RGBColor,
}

#[derive(Debug, Clone, Default)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    pub bars: Vec<Bars>,
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    /// Category names for an x axis of integer positions 0, 1, ...
    pub x_categories: Option<Vec<String>>,
    /// Filled cells (x0, x1, y0, y1, value) coloured blue (negative) to red (positive) by
    /// value / max |value|: a field on a grid, e.g. a mode shape on the deck.
    pub cells: Vec<(f64, f64, f64, f64, f64)>,
    /// Ticks on the x axis exactly here (the simulated speeds, the girders), instead of
    /// plotters' round numbers.
    pub x_ticks: Option<Vec<f64>>,
    /// A panel that is only the figure's one legend (its series are drawn nowhere).
    pub legend_only: bool,
    /// A colour bar for `cells`, right of the plot, with this label above it.
    pub colorbar: Option<String>,
}

/// Diverging colour for v in [-1, 1].
pub fn diverging(v: f64) -> RGBColor {
    let v = v.clamp(-1.0, 1.0);
    let (r, g, b) = if v >= 0.0 { (1.0, 1.0 - v, 1.0 - v) } else { (1.0 + v, 1.0 + v, 1.0) };
    RGBColor((r * 255.0) as u8, (g * 255.0 * 0.9 + 20.0 * (1.0 - v.abs())) as u8, (b * 255.0) as u8)
}

fn extent(c: &Chart) -> ((f64, f64), (f64, f64)) {
    let xs = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .chain(c.bars.iter().flat_map(|b| b.bins.iter().flat_map(|b| [b.0, b.1])))
        .chain(c.cells.iter().flat_map(|q| [q.0, q.1]));
    let ys = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1).chain(s.band.iter().flat_map(|b| [b.0, b.1])))
        .chain(c.bars.iter().flat_map(|b| b.bins.iter().map(|b| b.2)))
        .chain(c.cells.iter().flat_map(|q| [q.2, q.3]))
        .chain(if c.cells.is_empty() { Some(0.0) } else { None });
    let mm =
        |it: &mut dyn Iterator<Item = f64>| it.filter(|v| v.is_finite()).fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(v), b.max(v)));
    let (mut x, mut y) = (mm(&mut xs.into_iter()), mm(&mut ys.into_iter()));
    if !x.0.is_finite() {
        x = (0.0, 1.0);
    }
    if x.0 == x.1 {
        x = (x.0 - 0.5, x.1 + 0.5);
    }
    if !y.0.is_finite() || y.0 == y.1 {
        y = (y.0.min(0.0), y.1.max(1.0));
    }
    let pad = if c.cells.is_empty() { 0.05 * (y.1 - y.0) } else { 0.0 };
    (c.x_range.unwrap_or(x), c.y_range.unwrap_or((y.0 - if y.0 < 0.0 { pad } else { 0.0 }, y.1 + pad)))
}

/// A tick label: the value to six decimals with trailing zeros cut, so round numbers carry no
/// ".0", float noise (0.30000000000000004) none of its digits, and -0 reads 0.
pub fn tick(v: f64) -> String {
    let s = format!("{v:.6}");
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

/// A tick label as a figure prints it: [`tick`] with the true minus sign (U+2212) for a hyphen.
pub fn axis_tick(v: f64) -> String {
    tick(v).replace('-', "\u{2212}")
}

/// Why a picture could not be made or read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("drawing: {0}")]
    Draw(String),
    #[error("PNG encoding: {0}")]
    Encode(String),
}

/// A pixel rectangle (left, top, right, bottom).
pub type Rect = (i32, i32, i32, i32);

/// Where a chart's legend went, and the pixels its data covers: what the layout test checks.
#[derive(Debug, Clone, Default)]
pub struct Layout {
    pub title: String,
    /// The whole panel, in the root's pixels.
    pub area: Rect,
    /// The boxes of the panel's own text: its title, and in a key panel every row.
    pub labels: Vec<Rect>,
    pub plot: Rect,
    pub legend: Option<Rect>,
    /// Every data point, and points every few pixels along each line and bar top.
    pub data: Vec<(i32, i32)>,
}

fn inside(r: Rect, p: (i32, i32)) -> bool {
    p.0 >= r.0 && p.0 <= r.2 && p.1 >= r.1 && p.1 <= r.3
}

/// Legend font size, and the legend's rows and width estimated from the font's advances.
const LEGEND_FONT: f64 = 12.0;

fn legend_size<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, c: &Chart) -> Option<(i32, i32)> {
    let labels: Vec<&str> =
        c.bars.iter().map(|b| b.label.as_str()).chain(c.series.iter().map(|s| s.label.as_str())).filter(|l| !l.is_empty()).collect();
    if labels.is_empty() {
        return None;
    }
    let font: TextStyle = ("sans-serif", LEGEND_FONT).into();
    let w = labels.iter().map(|l| area.estimate_text_size(l, &font).map_or(8 * l.len() as u32, |s| s.0)).max().unwrap_or(0) as i32;
    // plotters' legend: a 20 px marker column, 10 px margins, rows of the font's height + 5 px.
    Some((w + 20 + 30, labels.len() as i32 * (LEGEND_FONT as i32 + 5) + 12))
}

/// The pixels the data covers, in the chart's mapping.
fn data_pixels(c: &Chart, map: &dyn Fn(f64, f64) -> (i32, i32)) -> Vec<(i32, i32)> {
    let mut out = Vec::new();
    let mut segment = |a: (f64, f64), b: (f64, f64)| {
        if !(a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite()) {
            return;
        }
        let (pa, pb) = (map(a.0, a.1), map(b.0, b.1));
        let n = ((pb.0 - pa.0).abs().max((pb.1 - pa.1).abs()) / 3).max(1);
        for k in 0..=n {
            let t = k as f64 / n as f64;
            out.push(((pa.0 as f64 + t * (pb.0 - pa.0) as f64) as i32, (pa.1 as f64 + t * (pb.1 - pa.1) as f64) as i32));
        }
    };
    for s in &c.series {
        if s.points_only {
            s.points.iter().for_each(|p| segment(*p, *p));
            s.band_edges().for_each(|(lo, hi)| segment(lo, hi));
        } else {
            s.points.windows(2).for_each(|w| segment(w[0], w[1]));
            s.points.iter().for_each(|p| segment(*p, *p));
            let edges: Vec<_> = s.band_edges().collect();
            edges.windows(2).for_each(|w| {
                segment(w[0].0, w[1].0);
                segment(w[0].1, w[1].1);
            });
            edges.iter().for_each(|(lo, hi)| segment(*lo, *hi));
        }
    }
    for b in &c.bars {
        for &(l, r, h) in &b.bins {
            segment((l, h), (r, h));
        }
    }
    out
}

/// The chart's y range with `headroom` (a share of its height) added above, where a legend
/// that finds no free corner goes.
fn with_headroom(y: (f64, f64), headroom: f64) -> (f64, f64) {
    (y.0, y.1 + headroom * (y.1 - y.0))
}

/// Places the legend: the first corner of the plot area (upper left, upper right, lower left,
/// lower right) whose box holds no data pixel; failing all four, the y range grows (a quarter of
/// its height at a time) until an upper corner is free. Returns the headroom and the legend's box
/// relative to the plotting area's top left.
fn place_legend(c: &Chart, w: u32, h: u32) -> Result<(f64, Option<Rect>), PlotError> {
    for headroom in [0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0] {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let l = draw_at(&root, c, headroom, None)?;
        let Some((lw, lh)) = legend_size(&root, c) else { return Ok((0.0, None)) };
        let p = l.plot;
        let m = 6;
        let corners = [
            (p.0 + m, p.1 + m, p.0 + m + lw, p.1 + m + lh),
            (p.2 - m - lw, p.1 + m, p.2 - m, p.1 + m + lh),
            (p.0 + m, p.3 - m - lh, p.0 + m + lw, p.3 - m),
            (p.2 - m - lw, p.3 - m - lh, p.2 - m, p.3 - m),
        ];
        for r in corners {
            if r.0 >= p.0 && r.2 <= p.2 && r.1 >= p.1 && r.3 <= p.3 && !l.data.iter().any(|d| inside(r, *d)) {
                // Relative to the plotting area: the measuring drawing has its own origin.
                return Ok((headroom, Some((r.0 - p.0, r.1 - p.1, r.2 - p.0, r.3 - p.1))));
            }
        }
    }
    Ok((2.0, None))
}

/// A panel holding only the figure's legend: one row per labelled series, centred.
fn draw_legend_panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, c: &Chart) -> Result<Layout, PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let (w, h) = area.dim_in_pixel();
    let rows: Vec<&Series> = c.series.iter().filter(|s| !s.label.is_empty()).collect();
    let (lw, lh) = legend_size(area, c).unwrap_or((0, 0));
    let (x0, y0) = ((w as i32 - lw) / 2, (h as i32 - lh) / 2);
    let style = TextStyle::from(("sans-serif", LEGEND_FONT + 2.0)).color(&BLACK);
    for (k, s) in rows.iter().enumerate() {
        let y = y0 + 8 + k as i32 * (LEGEND_FONT as i32 + 9);
        let st = ShapeStyle { color: s.color.to_rgba(), filled: false, stroke_width: 2 };
        if s.points_only {
            area.draw(&Circle::new((x0 + 10, y), 3, s.color.filled())).map_err(|x| e(&x))?;
        } else if !s.band.is_empty() && s.points.iter().all(|p| !p.1.is_finite()) {
            // A key's swatch for the bands.
            area.draw(&Rectangle::new([(x0, y - 5), (x0 + 20, y + 5)], s.color.mix(0.3).filled())).map_err(|x| e(&x))?;
        } else if s.dashed {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 7, y)], st)).map_err(|x| e(&x))?;
            area.draw(&PathElement::new(vec![(x0 + 12, y), (x0 + 20, y)], st)).map_err(|x| e(&x))?;
        } else {
            area.draw(&PathElement::new(vec![(x0, y), (x0 + 20, y)], st)).map_err(|x| e(&x))?;
        }
        area.draw(&Text::new(s.label.clone(), (x0 + 28, y - LEGEND_FONT as i32 / 2 - 1), style.clone())).map_err(|x| e(&x))?;
    }
    let base = area.get_base_pixel();
    let font: TextStyle = ("sans-serif", LEGEND_FONT + 2.0).into();
    let labels = rows
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let y = base.1 + y0 + 8 + k as i32 * (LEGEND_FONT as i32 + 9);
            let tw = area.estimate_text_size(&s.label, &font).map_or(8 * s.label.len() as u32, |t| t.0) as i32;
            (base.0 + x0, y - LEGEND_FONT as i32 / 2 - 1, base.0 + x0 + 28 + tw, y + LEGEND_FONT as i32 / 2 + 2)
        })
        .collect();
    let whole = (base.0, base.1, base.0 + w as i32, base.1 + h as i32);
    Ok(Layout { title: c.title.clone(), area: whole, labels, plot: whole, legend: None, data: Vec::new() })
}

fn draw<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, c: &Chart) -> Result<Layout, PlotError> {
    if c.legend_only {
        return draw_legend_panel(area, c);
    }
    let (w, h) = area.dim_in_pixel();
    let (headroom, legend) = place_legend(c, w, h)?;
    draw_at(area, c, headroom, Some(legend))
}

/// Draws a chart with `headroom` above its data; `legend`: None measures only (nothing of the
/// legend drawn), Some(at) draws it there (Some(None): where plotters puts it).
fn draw_at<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    c: &Chart,
    headroom: f64,
    legend: Option<Option<Rect>>,
) -> Result<Layout, PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let ((x0, x1), y) = extent(c);
    let (y0, y1) = with_headroom(y, headroom);
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", 17))
        .margin(8)
        .margin_right(if c.colorbar.is_some() { 64 } else { 8 })
        .x_label_area_size(38)
        .y_label_area_size(58)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    let cats = c.x_categories.clone();
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .label_style(("sans-serif", 13))
        .axis_desc_style(("sans-serif", 14))
        .light_line_style(RGBColor(235, 235, 235));
    let num = |v: &f64| axis_tick(*v);
    mesh.y_label_formatter(&num).max_light_lines(1);
    if c.x_categories.is_none() {
        mesh.x_label_formatter(&num);
    }
    let fmt = move |v: &f64| match &cats {
        Some(names) => {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
                names[i as usize].clone()
            } else {
                String::new()
            }
        }
        None => axis_tick(*v),
    };
    if c.x_categories.is_some() {
        mesh.x_labels(c.x_categories.as_ref().map_or(5, |n| n.len() * 2 + 1)).x_label_formatter(&fmt);
    }
    if c.x_ticks.is_some() {
        mesh.x_labels(0).disable_x_mesh();
    }
    mesh.draw().map_err(|x| e(&x))?;
    if let Some(ticks) = &c.x_ticks {
        // Each tick: its grid line, its mark below the axis and its label.
        let grid = ShapeStyle { color: RGBColor(200, 200, 200).to_rgba(), filled: false, stroke_width: 1 };
        chart.draw_series(ticks.iter().map(|&t| PathElement::new(vec![(t, y0), (t, y1)], grid))).map_err(|x| e(&x))?;
        let base = area.get_base_pixel();
        let style = TextStyle::from(("sans-serif", 13))
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Top));
        for &t in ticks {
            let (px, py) = chart.backend_coord(&(t, y0));
            let (px, py) = (px - base.0, py - base.1);
            area.draw(&PathElement::new(vec![(px, py), (px, py + 5)], ShapeStyle { color: BLACK.to_rgba(), filled: false, stroke_width: 1 }))
                .map_err(|x| e(&x))?;
            area.draw(&Text::new(axis_tick(t), (px, py + 7), style.clone())).map_err(|x| e(&x))?;
        }
    }
    let vmax = c.cells.iter().fold(0.0f64, |m, q| m.max(q.4.abs())).max(1e-300);
    chart
        .draw_series(c.cells.iter().map(|&(x0, x1, y0, y1, v)| Rectangle::new([(x0, y0), (x1, y1)], diverging(v / vmax).filled())))
        .map_err(|x| e(&x))?;
    for b in &c.bars {
        let color = b.color;
        let anno =
            chart.draw_series(b.bins.iter().map(|&(l, r, h)| Rectangle::new([(l, 0.0), (r, h)], color.mix(0.35).filled()))).map_err(|x| e(&x))?;
        if !b.label.is_empty() {
            anno.label(b.label.as_str()).legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 16, y + 5)], color.mix(0.35).filled()));
        }
    }
    // Bands first, beneath every line.
    for s in c.series.iter().filter(|s| !s.band.is_empty() && !s.points_only) {
        // One polygon per run of finite intervals: a gap in the data is a gap in the band.
        let edges: Vec<_> = s.band_edges().collect();
        for run in edges.split(|(lo, hi)| !(lo.0.is_finite() && lo.1.is_finite() && hi.1.is_finite())).filter(|r| r.len() > 1) {
            let outline: Vec<(f64, f64)> = run.iter().map(|e| e.1).chain(run.iter().rev().map(|e| e.0)).collect();
            chart.draw_series(std::iter::once(Polygon::new(outline, s.color.mix(0.18).filled()))).map_err(|x| e(&x))?;
        }
    }
    for s in &c.series {
        let color = s.color;
        let style = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 };
        if s.points_only {
            // Error bars, with caps a few pixels wide.
            let thin = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 1 };
            for (lo, hi) in s.band_edges().filter(|(lo, hi)| lo.0.is_finite() && lo.1.is_finite() && hi.1.is_finite()) {
                chart.draw_series(std::iter::once(PathElement::new(vec![lo, hi], thin))).map_err(|x| e(&x))?;
                for end in [lo, hi] {
                    let (px, py) = chart.backend_coord(&end);
                    let base = area.get_base_pixel();
                    let (px, py) = (px - base.0, py - base.1);
                    area.draw(&PathElement::new(vec![(px - 4, py), (px + 4, py)], thin)).map_err(|x| e(&x))?;
                }
            }
            let anno = chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 2, color.mix(0.6).filled()))).map_err(|x| e(&x))?;
            // An unlabelled series has no row in the legend.
            if !s.label.is_empty() {
                anno.label(s.label.as_str()).legend(move |(x, y)| Circle::new((x + 8, y), 3, color.filled()));
            }
            continue;
        }
        let anno = if s.dashed {
            chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), 6, 4, style)).map_err(|x| e(&x))?
        } else {
            chart.draw_series(LineSeries::new(s.points.iter().copied(), style)).map_err(|x| e(&x))?
        };
        if !s.label.is_empty() {
            // A dashed series' row shows a dash, a gap and a dash; a solid one, one line.
            let gap = if s.dashed { 4 } else { 0 };
            anno.label(s.label.as_str()).legend(move |(x, y)| {
                let st = ShapeStyle { color: color.to_rgba(), filled: false, stroke_width: 2 };
                EmptyElement::at((x, y))
                    + PathElement::new(vec![(0, 0), (8 - gap / 2, 0)], st)
                    + PathElement::new(vec![(8 + gap / 2, 0), (16, 0)], st)
            });
        }
        if s.markers {
            chart.draw_series(s.points.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(|x| e(&x))?;
        }
    }
    let (px, py) = chart.plotting_area().get_pixel_range();
    let plot = (px.start, py.start, px.end, py.end);
    if let Some(label) = &c.colorbar {
        colorbar(area, plot, label)?;
    }
    let map = |x: f64, y: f64| chart.backend_coord(&(x, y));
    let data = data_pixels(c, &map);
    let labelled = c.series.iter().any(|s| !s.label.is_empty()) || c.bars.iter().any(|b| !b.label.is_empty());
    let mut placed = None;
    if let (Some(at), true) = (legend, labelled) {
        let position = match at {
            Some(r) => {
                placed = Some((r.0 + plot.0, r.1 + plot.1, r.2 + plot.0, r.3 + plot.1));
                // plotters places a legend in the plotting area's own pixels.
                SeriesLabelPosition::Coordinate(r.0, r.1)
            }
            None => SeriesLabelPosition::UpperLeft,
        };
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", LEGEND_FONT))
            .position(position)
            .draw()
            .map_err(|x| e(&x))?;
    }
    // The title's box, as plotters centres the caption in the panel below its margin.
    let (w, h) = area.dim_in_pixel();
    let base = area.get_base_pixel();
    let font: TextStyle = ("sans-serif", 17).into();
    let (tw, th) = area.estimate_text_size(&c.title, &font).map_or((8 * c.title.len() as u32, 17), |t| t);
    let x = base.0 + (w as i32 - tw as i32) / 2;
    let labels = if c.title.is_empty() { Vec::new() } else { vec![(x, base.1 + 8, x + tw as i32, base.1 + 8 + th as i32)] };
    Ok(Layout { title: c.title.clone(), area: (base.0, base.1, base.0 + w as i32, base.1 + h as i32), labels, plot, legend: placed, data })
}

/// The width a figure is printed at: a journal's single column or its full text width.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Print {
    /// About 85 mm.
    Single,
    /// About 175 mm.
    Double,
}

impl Print {
    pub fn mm(self) -> f64 {
        match self {
            Print::Single => 85.0,
            Print::Double => 175.0,
        }
    }
}

/// The smallest text the charts draw (the legend's), in drawing units.
pub const SMALLEST_FONT: f64 = LEGEND_FONT;
/// The smallest text a printed figure may have: 6 pt (2.12 mm).
pub const SMALLEST_PRINTED_MM: f64 = 6.0 * 25.4 / 72.0;

/// The drawing's scale: a figure `w` pixels wide, printed at `print`, is drawn on a canvas `scale`
/// times smaller and rasterised `scale` times larger, so that its smallest text prints at 6 pt
/// (never below 1: a small picture is not blown up).
pub fn scale(w: u32, print: Print) -> f64 {
    (w as f64 * SMALLEST_PRINTED_MM / (SMALLEST_FONT * print.mm())).max(1.0)
}

/// The canvas a grid of `cols` columns of `cell` pixels is drawn on, in drawing units, with the
/// picture's size in pixels and the scale between them.
pub(crate) fn canvas(n: usize, cols: usize, cell: (u32, u32), print: Print) -> ((u32, u32), (u32, u32), usize, usize, f64) {
    let cols = cols.clamp(1, n.max(1));
    let rows = n.div_ceil(cols).max(1);
    let (w, h) = (cell.0 * cols as u32, cell.1 * rows as u32);
    let s = scale(w, print);
    // Down, so that the smallest text is never below its size by rounding.
    (((w as f64 / s).floor() as u32, (h as f64 / s).floor() as u32), (w, h), rows, cols, s)
}

/// The colour bar of `cells`' diverging scale, right of the plot `plot` (in the root's pixels):
/// -1 (blue) to +1 (red), with its ticks and `label` above.
fn colorbar<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, plot: Rect, label: &str) -> Result<(), PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let base = area.get_base_pixel();
    let (x0, top, bottom) = (plot.2 - base.0 + 12, plot.1 - base.1 + 14, plot.3 - base.1);
    let n = 40;
    for k in 0..n {
        let (ya, yb) = (top + (bottom - top) * k / n, top + (bottom - top) * (k + 1) / n);
        let v = 1.0 - 2.0 * (k as f64 + 0.5) / n as f64;
        area.draw(&Rectangle::new([(x0, ya), (x0 + 12, yb)], diverging(v).filled())).map_err(|x| e(&x))?;
    }
    area.draw(&Rectangle::new(
        [(x0, top), (x0 + 12, bottom)],
        ShapeStyle { color: RGBColor(120, 120, 120).to_rgba(), filled: false, stroke_width: 1 },
    ))
    .map_err(|x| e(&x))?;
    let style = TextStyle::from(("sans-serif", LEGEND_FONT))
        .color(&BLACK)
        .pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Left, plotters::style::text_anchor::VPos::Center));
    for (t, y) in [("1", top), ("0", (top + bottom) / 2), ("\u{2212}1", bottom)] {
        area.draw(&Text::new(t, (x0 + 16, y), style.clone())).map_err(|x| e(&x))?;
    }
    let above = TextStyle::from(("sans-serif", LEGEND_FONT))
        .color(&BLACK)
        .pos(plotters::style::text_anchor::Pos::new(plotters::style::text_anchor::HPos::Center, plotters::style::text_anchor::VPos::Bottom));
    area.draw(&Text::new(label.to_string(), (x0 + 6, top - 3), above)).map_err(|x| e(&x))?;
    Ok(())
}

/// The layout of every chart as `picture_at` draws it (the legend boxes, the data pixels), in
/// drawing units.
pub fn layouts(charts: &[Chart], cols: usize, cell: (u32, u32), print: Print) -> Result<Vec<Layout>, PlotError> {
    init();
    let ((w, h), _, rows, cols, _) = canvas(charts.len(), cols, cell, print);
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
    let areas = root.split_evenly((rows, cols));
    areas.iter().zip(charts).map(|(a, c)| draw(a, c)).collect()
}

/// A figure twice from one drawing: SVG (its text as outlines of the embedded font, so it looks
/// the same anywhere, offline) and the PNG rasterised from that SVG.
pub struct Picture {
    pub svg: Vec<u8>,
    pub png: Vec<u8>,
}

/// Charts laid out in a grid of `cols` columns, each `cell` pixels; PNG bytes.
pub fn png(charts: &[Chart], cols: usize, cell: (u32, u32)) -> Result<Vec<u8>, PlotError> {
    Ok(picture(charts, cols, cell)?.png)
}

/// Charts laid out in a grid of `cols` columns, each `cell` pixels, as SVG and PNG, for the
/// full text width.
pub fn picture(charts: &[Chart], cols: usize, cell: (u32, u32)) -> Result<Picture, PlotError> {
    picture_at(charts, cols, cell, Print::Double)
}

/// Charts laid out in a grid of `cols` columns, each `cell` pixels (the PNG's size), as SVG and
/// PNG, with text that prints at 6 pt or more at the width `print` (`scale`).
pub fn picture_at(charts: &[Chart], cols: usize, cell: (u32, u32), print: Print) -> Result<Picture, PlotError> {
    init();
    let ((w, h), px, rows, cols, _) = canvas(charts.len(), cols, cell, print);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| PlotError::Draw(e.to_string()))?;
        let areas = root.split_evenly((rows, cols));
        for (a, c) in areas.iter().zip(charts) {
            draw(a, c)?;
        }
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    render_at(&svg, (w, h), px, print)
}

/// The fonts text is laid out with: the embedded DejaVu Sans only, never the host's.
fn fonts() -> resvg::usvg::FontdbResolver {
    resvg::usvg::FontdbResolver::new(|| {
        let mut db = resvg::usvg::fontdb::Database::new();
        db.load_font_data(FONT.to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        db
    })
}

/// An SVG drawing: its text shaped by the font's own advances and kerning and turned into
/// outlines (the published SVG), then rasterised on white (the PNG).
pub fn render(svg: &str, w: u32, h: u32) -> Result<Picture, PlotError> {
    render_at(svg, (w, h), (w, h), Print::Double)
}

/// `render` of a drawing of `canvas` units into a PNG of `px` pixels; the SVG says its printed
/// size: `print`'s width, in millimetres, and the height in proportion.
pub(crate) fn render_at(svg: &str, canvas: (u32, u32), px: (u32, u32), print: Print) -> Result<Picture, PlotError> {
    let fonts = fonts();
    let resolvers = resvg::usvg::Resolvers { font: &fonts, ..Default::default() };
    let opt = resvg::usvg::Options { font_family: "DejaVu Sans".into(), ..Default::default() };
    let tree = resvg::usvg::Tree::from_str(svg, &opt, &resolvers).map_err(|e| PlotError::Draw(format!("SVG: {e}")))?;
    let out = tree.to_string(&resvg::usvg::WriteOptions::default());
    let (w_mm, h_mm) = (print.mm(), print.mm() * canvas.1 as f64 / canvas.0 as f64);
    let sized = format!("width=\"{w_mm}mm\" height=\"{h_mm:.1}mm\" viewBox=\"0 0 {} {}\"", canvas.0, canvas.1);
    let out = out.replacen(&format!("<svg width=\"{}\" height=\"{}\"", canvas.0, canvas.1), &format!("<svg {sized}"), 1);
    let (w, h) = px;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(|| PlotError::Draw(format!("a {w} x {h} picture")))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    let t = resvg::tiny_skia::Transform::from_scale(w as f32 / canvas.0 as f32, h as f32 / canvas.1 as f32);
    resvg::render(&tree, t, &mut pixmap.as_mut());
    let rgb: Vec<u8> = pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    Ok(Picture { svg: out.into_bytes(), png: encode(&rgb, w, h)? })
}

/// RGB pixels as PNG bytes (best compression, deterministic).
fn encode(rgb: &[u8], w: u32, h: u32) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Best);
        enc.set_adaptive_filter(png::AdaptiveFilterType::Adaptive);
        let mut wr = enc.write_header().map_err(|e| PlotError::Encode(e.to_string()))?;
        wr.write_image_data(rgb).map_err(|e| PlotError::Encode(e.to_string()))?;
    }
    Ok(out)
}

/// The tests' PNG reader, shared with the integration tests.
#[cfg(test)]
#[path = "../../../tests/common/inspect.rs"]
pub(crate) mod inspect;

#[cfg(test)]
mod tests {
    use super::inspect::inspect;
    use super::*;

    /// The columns of a rendered PNG that carry ink (any channel below 128).
    fn ink_columns(png_bytes: &[u8]) -> Vec<bool> {
        let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
        let mut r = dec.read_info().unwrap();
        let mut buf = vec![0; r.output_buffer_size()];
        let info = r.next_frame(&mut buf).unwrap();
        let (w, h, ch) = (info.width as usize, info.height as usize, info.color_type.samples());
        (0..w).map(|x| (0..h).any(|y| buf[(y * w + x) * ch..(y * w + x) * ch + 3].iter().any(|&v| v < 128))).collect()
    }

    #[test]
    fn text_is_laid_out_by_the_fonts_own_advances_and_kerning() {
        let face = ttf_parser::Face::parse(FONT, 0).unwrap();
        let size = 40.0;
        let scale = size / face.units_per_em() as f64;
        let kern = |a: ttf_parser::GlyphId, b: ttf_parser::GlyphId| -> f64 {
            face.tables()
                .kern
                .map_or(0.0, |k| k.subtables.into_iter().filter(|s| s.horizontal).find_map(|s| s.glyphs_kerning(a, b)).unwrap_or(0) as f64)
        };
        let space = face.glyph_hor_advance(face.glyph_index(' ').unwrap()).unwrap() as f64 * scale;
        for text in ["AASHTO", "24.38", "maximum", "Load Case II", "Fig. 10", "30.0"] {
            // The ink's extent from the font's metrics: advances and kerning pairs summed, from
            // the first glyph's left edge to the last one's right edge.
            let g: Vec<ttf_parser::GlyphId> = text.chars().map(|c| face.glyph_index(c).unwrap()).collect();
            let (mut x, mut left, mut right) = (0.0, None, 0.0);
            for (i, id) in g.iter().enumerate() {
                if let Some(bb) = face.glyph_bounding_box(*id) {
                    left.get_or_insert(x + bb.x_min as f64 * scale);
                    right = x + bb.x_max as f64 * scale;
                }
                x += face.glyph_hor_advance(*id).unwrap() as f64 * scale;
                if i + 1 < g.len() {
                    x += kern(*id, g[i + 1]) * scale;
                }
            }
            let expected = right - left.unwrap();
            let svg = format!("<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"600\" height=\"80\"><text x=\"10\" y=\"55\" font-family=\"sans-serif\" font-size=\"{size}\">{text}</text></svg>");
            let cols = ink_columns(&render(&svg, 600, 80).unwrap().png);
            let first = cols.iter().position(|c| *c).unwrap();
            let last = cols.iter().rposition(|c| *c).unwrap();
            let rendered = (last - first + 1) as f64;
            assert!((rendered - expected).abs() <= 1.5, "{text}: rendered {rendered} px, the font's metrics {expected:.1} px");
            // No gap inside a word as wide as the font's space ("m aximum", "AASH TO", "24 .38").
            let mut gap = 0;
            let mut widest = 0;
            for c in &cols[first..=last] {
                gap = if *c { 0 } else { gap + 1 };
                widest = widest.max(gap);
            }
            if !text.contains(' ') {
                assert!((widest as f64) < space, "{text}: a gap of {widest} px, the space is {space:.1} px");
            }
        }
    }

    #[test]
    fn no_text_is_drawn_smaller_than_the_smallest_font_the_print_size_is_made_for() {
        // `scale` makes SMALLEST_FONT print at 6 pt: a smaller literal size would print smaller.
        let mut sizes = 0;
        for (file, src) in [("lib.rs", include_str!("lib.rs")), ("tornado.rs", include_str!("tornado.rs"))] {
            for (i, _) in src.match_indices("(\"sans-serif\", ") {
                let rest = &src[i + "(\"sans-serif\", ".len()..];
                let size = rest.split(')').next().unwrap().trim();
                if size.starts_with("FontStyle") {
                    continue; // the font's registration, not a size
                }
                // A literal, or the legend's constant plus what is added to it.
                let v: f64 =
                    size.split('+').map(str::trim).map(|t| if t == "LEGEND_FONT" { LEGEND_FONT } else { t.parse().unwrap_or(f64::NAN) }).sum();
                sizes += 1;
                assert!(
                    v >= SMALLEST_FONT,
                    "{file}: text drawn at {size} = {v}, below SMALLEST_FONT {SMALLEST_FONT} (or a size this test cannot read)"
                );
            }
        }
        assert!(sizes >= 10, "{sizes} text sizes found");
    }

    #[test]
    fn tick_labels_carry_no_needless_zero_and_no_negative_zero() {
        for (v, want) in
            [(14.0, "14"), (120.0, "120"), (-0.0, "0"), (-1e-9, "0"), (0.30000000000000004, "0.3"), (2.5, "2.5"), (-0.25, "-0.25"), (1e-4, "0.0001")]
        {
            assert_eq!(tick(v), want, "{v}");
        }
    }

    #[test]
    fn a_chart_renders_to_the_same_png_every_time() {
        let c = Chart {
            title: "Test figure".into(),
            x_label: "x (m)".into(),
            y_label: "y (mm)".into(),
            series: vec![Series::line("sin", (0..100).map(|i| (i as f64 / 10.0, (i as f64 / 10.0).sin())).collect(), COLORS[0]).with_markers()],
            bars: vec![Bars { label: "bars".into(), bins: vec![(0.0, 1.0, 0.5), (1.0, 2.0, 0.8)], color: COLORS[1] }],
            ..Default::default()
        };
        let a = png(&[c.clone(), c.clone()], 2, (400, 300)).unwrap();
        let b = png(&[c.clone(), c], 2, (400, 300)).unwrap();
        assert_eq!(a, b);
        let (w, h, ink) = inspect(&a).unwrap();
        assert_eq!((w, h), (800, 300));
        assert!(ink > 0.02 && ink < 0.6, "ink {ink}");
    }
}
