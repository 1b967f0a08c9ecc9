//! Pictures: charts laid out with plotters into an SVG drawing, which is the published SVG
//! (its text kept as text, in DejaVu Sans, sized in millimetres at its print width), and the
//! PNG rasterised from it by resvg at 600 dpi. One drawing, two files, both byte-stable.
//!
//! Text uses only the DejaVu Sans font embedded in the binary (`crates/plot/src/fonts`), for plotters'
//! layout estimates (`ab_glyph`) and for resvg's shaping alike, never the host's fonts, so a
//! figure is byte-identical on every host and can be cached by content like every other
//! artifact. Tick labels carry no needless ".0" and never "-0" ([`tick`]); a legend goes to the
//! first corner of its plot that holds no data, or above the data when none does ([`Layout`]
//! records where, for the tests). [`check`] holds a figure to a journal's artwork rules. No
//! file is written here; stages and the CLI do that.

pub mod check;
pub mod glyph;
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

/// A marker shape drawn at every point of a series and in its key row: with the line style, what
/// tells series apart in greyscale print (issue 34).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Marker {
    None,
    Circle,
    Square,
    Triangle,
    Diamond,
    Cross,
}

/// A line style: solid, or a dash pattern (dash, gap) in drawing units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Dash {
    Solid,
    Dashed,
    Dotted,
    LongDash,
}

impl Dash {
    /// The (dash, gap) lengths, in drawing units; None for a solid line.
    pub fn pattern(self) -> Option<(u32, u32)> {
        match self {
            Dash::Solid => None,
            Dash::Dashed => Some((6, 4)),
            Dash::Dotted => Some((2, 3)),
            Dash::LongDash => Some((13, 4)),
        }
    }
}

/// How a series looks: its colour, marker and line style, one value per class, load case or
/// named line, so that it looks the same in every figure of every run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    pub color: RGBColor,
    pub marker: Marker,
    pub dash: Dash,
}

/// A colour's luminance (Rec. 709 weights on the 0-255 channels): what it prints as in greyscale.
pub fn luminance(c: RGBColor) -> f64 {
    0.2126 * c.0 as f64 + 0.7152 * c.1 as f64 + 0.0722 * c.2 as f64
}

#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub dash: Dash,
    pub marker: Marker,
    /// Markers only, no line between them (a scatter).
    pub points_only: bool,
    /// An interval (lo, hi) at each point (a bootstrap interval, say): a shaded band about a
    /// line, error bars on a scatter; empty for none.
    pub band: Vec<(f64, f64)>,
    /// A key panel's heading row: its label and no symbol (it groups the rows below it).
    pub heading: bool,
}

impl Series {
    /// A key row for a shaded band: a series whose one interval is unset draws as a swatch.
    pub fn is_swatch(&self) -> bool {
        !self.band.is_empty() && self.points.iter().all(|p| !p.1.is_finite())
    }
}

impl Series {
    /// A key panel's heading: words over the rows that follow, without a symbol.
    pub fn heading(label: &str) -> Self {
        Series { heading: true, ..Series::line(label, Vec::new(), RGBColor(255, 255, 255)) }
    }
    pub fn line(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.to_string(),
            points,
            color,
            dash: Dash::Solid,
            marker: Marker::None,
            points_only: false,
            band: Vec::new(),
            heading: false,
        }
    }
    /// A scatter: a small marker at every point, no line.
    pub fn points(label: &str, points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Series {
            label: label.to_string(),
            points,
            color,
            dash: Dash::Solid,
            marker: Marker::Circle,
            points_only: true,
            band: Vec::new(),
            heading: false,
        }
    }
    /// Circles at the points, unless the series has a marker already.
    pub fn with_markers(mut self) -> Self {
        if self.marker == Marker::None {
            self.marker = Marker::Circle;
        }
        self
    }
    pub fn dashed(mut self) -> Self {
        self.dash = Dash::Dashed;
        self
    }
    /// The colour, marker and line style of `style` (a scatter keeps no line, so its dash is moot).
    pub fn styled(mut self, style: Style) -> Self {
        self.color = style.color;
        self.marker = style.marker;
        self.dash = style.dash;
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
    /// How it prints: colour, marker and line style.
    pub fn style(&self) -> Style {
        Style { color: self.color, marker: self.marker, dash: if self.points_only { Dash::Solid } else { self.dash } }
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
    /// Category names for a y axis of integer positions 0, 1, ... (rows of a dot plot; set
    /// `y_range` to (-0.5, n - 0.5)).
    pub y_categories: Option<Vec<String>>,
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
    /// The y scale is the figure's, shared with its other `same_y` panels: they get one
    /// headroom for their legends, the largest any of them needs.
    pub same_y: bool,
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
    let (x, y) = (c.x_range.unwrap_or(x), c.y_range.unwrap_or((y.0 - if y.0 < 0.0 { pad } else { 0.0 }, y.1 + pad)));
    // A range of no width (every value the same, or a caller's degenerate range) gets one.
    let widen = |r: (f64, f64)| {
        if r.1 > r.0 && (r.1 - r.0).is_finite() {
            r
        } else if r.0.is_finite() {
            (r.0 - 0.5, r.0 + 0.5)
        } else {
            (0.0, 1.0)
        }
    };
    (widen(x), widen(y))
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
/// A panel's title.
const TITLE_FONT: f64 = 14.0;
/// Tick labels and axis labels.
const AXIS_FONT: f64 = 12.0;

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
/// lower right) whose box holds no data pixel; failing all four, the y range grows (a tenth of
/// its height at a time) until an upper corner is free. Returns the headroom and the legend's box
/// relative to the plotting area's top left.
fn place_legend(c: &Chart, w: u32, h: u32, least: f64) -> Result<(f64, Option<Rect>), PlotError> {
    // In steps of a tenth of the data's height, so that the axis holds the data and the
    // legend's own room and no more.
    for headroom in (0..=20).map(|k| k as f64 / 10.0).filter(|h| *h >= least) {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        let l = draw_at(&root, c, headroom, None)?;
        // No legend: the headroom its figure's shared scale asks for, no box.
        let Some((lw, lh)) = legend_size(&root, c) else { return Ok((least, None)) };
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
    // No corner holds it even with the data squeezed to a third of the height (a legend wider
    // or taller than its plot, or data everywhere): it goes to the upper left, and the layout
    // records its box, so that the layout test names the data it covers (every committed
    // figure is tested; a user's unusual design still gets its figure).
    let m = 6;
    Ok((2.0, legend_size_of(c, w, h).map(|(lw, lh)| (m, m, m + lw, m + lh))))
}

/// The legend's size for a chart drawn on a `w` x `h` panel.
fn legend_size_of(c: &Chart, w: u32, h: u32) -> Option<(i32, i32)> {
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
    legend_size(&root, c)
}

/// A panel holding only the figure's legend: one row per labelled series, centred.
fn draw_legend_panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, c: &Chart) -> Result<Layout, PlotError> {
    let e = |e: &dyn std::fmt::Display| PlotError::Draw(e.to_string());
    let (w, h) = area.dim_in_pixel();
    let rows: Vec<&Series> = c.series.iter().filter(|s| !s.label.is_empty()).collect();
    let font: TextStyle = ("sans-serif", LEGEND_FONT).into();
    let width = |t: &str| area.estimate_text_size(t, &font).map_or(8 * t.len() as u32, |t| t.0) as i32;
    let lw = rows.iter().map(|s| width(&s.label) + if s.heading { 0 } else { 28 }).max().unwrap_or(0);
    // Rows 21 units apart, closer when the panel is short, never closer than the text's height.
    let pitch = (21).min((h as i32 - 8) / rows.len().max(1) as i32);
    if pitch < LEGEND_FONT as i32 + 3 || lw > w as i32 {
        return Err(PlotError::Draw(format!(
            "the key's {} rows ({lw} units wide) do not fit its panel of {w} x {h} units: give the figure larger cells",
            rows.len()
        )));
    }
    let (x0, y0) = ((w as i32 - lw) / 2, (h as i32 - pitch * rows.len() as i32) / 2 + pitch / 2);
    let style = font.clone().color(&BLACK);
    let base = area.get_base_pixel();
    let mut labels = Vec::new();
    for (k, s) in rows.iter().enumerate() {
        let y = y0 + k as i32 * pitch;
        // A heading's words start in the symbols' column.
        let tx = if s.heading { x0 } else { x0 + 28 };
        if s.heading {
            // Words only.
        } else if s.is_swatch() {
            // A key's swatch for the bands.
            area.draw(&Rectangle::new([(x0, y - 5), (x0 + 20, y + 5)], s.color.mix(0.3).filled())).map_err(|x| e(&x))?;
        } else {
            area.draw(&glyph::key((x0, y), s.style(), s.points_only)).map_err(|x| e(&x))?;
        }
        let top = y - LEGEND_FONT as i32 / 2 - 1;
        area.draw(&Text::new(s.label.clone(), (tx, top), style.clone())).map_err(|x| e(&x))?;
        labels.push((base.0 + x0, base.1 + top, base.0 + tx + width(&s.label), base.1 + top + LEGEND_FONT as i32 + 2));
    }
    let whole = (base.0, base.1, base.0 + w as i32, base.1 + h as i32);
    Ok(Layout { title: c.title.clone(), area: whole, labels, plot: whole, legend: None, data: Vec::new() })
}

/// Draws every chart in its area: each legend where `place_legend` puts it, the `same_y`
/// charts with one headroom (the largest any of them needs), so their scales stay one.
fn draw_all<DB: DrawingBackend>(areas: &[DrawingArea<DB, plotters::coord::Shift>], charts: &[Chart]) -> Result<Vec<Layout>, PlotError> {
    let mut least = 0.0;
    let placed = loop {
        let placed: Vec<(f64, Option<Rect>)> = areas
            .iter()
            .zip(charts)
            .map(|(a, c)| {
                let (w, h) = a.dim_in_pixel();
                if c.legend_only {
                    Ok((0.0, None))
                } else {
                    place_legend(c, w, h, if c.same_y { least } else { 0.0 })
                }
            })
            .collect::<Result<_, PlotError>>()?;
        let most = placed.iter().zip(charts).filter(|(_, c)| c.same_y).map(|(p, _)| p.0).fold(0.0, f64::max);
        if most <= least {
            break placed;
        }
        least = most;
    };
    areas
        .iter()
        .zip(charts)
        .zip(placed)
        .map(|((a, c), (headroom, legend))| if c.legend_only { draw_legend_panel(a, c) } else { draw_at(a, c, headroom, Some(legend)) })
        .collect()
}

/// The name of category `v` (an integer position), or nothing between positions.
fn category(names: &[String], v: f64) -> String {
    let i = v.round();
    if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < names.len() {
        names[i as usize].clone()
    } else {
        String::new()
    }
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
    // Room for the y axis's labels: numbers, or the longest category name.
    let font: TextStyle = ("sans-serif", AXIS_FONT).into();
    let y_area = c.y_categories.as_ref().map_or(46, |names| {
        names.iter().map(|n| area.estimate_text_size(n, &font).map_or(8 * n.len() as u32, |t| t.0)).max().unwrap_or(0) as i32 + 12
    });
    let mut chart = ChartBuilder::on(area)
        .caption(&c.title, ("sans-serif", TITLE_FONT))
        .margin(8)
        // Room on the right for the last tick label's half, or for the colour bar.
        .margin_right(if c.colorbar.is_some() { 64 } else { 16 })
        .x_label_area_size(30)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(&x))?;
    let cats = c.x_categories.clone();
    let rows = c.y_categories.clone();
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(c.x_label.as_str())
        .y_desc(c.y_label.as_str())
        .label_style(("sans-serif", AXIS_FONT))
        .axis_desc_style(("sans-serif", AXIS_FONT))
        .bold_line_style(RGBColor(222, 222, 222))
        .light_line_style(RGBColor(240, 240, 240));
    let num = |v: &f64| axis_tick(*v);
    let row_name = move |v: &f64| rows.as_deref().map_or(String::new(), |names| category(names, *v));
    if let Some(names) = &c.y_categories {
        mesh.y_label_formatter(&row_name).max_light_lines(1).y_labels(names.len() * 2 + 1);
    } else {
        mesh.y_label_formatter(&num).max_light_lines(1).y_labels(6);
    }
    if c.x_categories.is_none() {
        // Five or six round ticks: more crowd a panel's 7 pt labels into each other.
        mesh.x_label_formatter(&num).x_labels(6);
    }
    let fmt = move |v: &f64| match &cats {
        Some(names) => category(names, *v),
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
        let style = TextStyle::from(("sans-serif", AXIS_FONT))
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
            let st = s.style();
            let anno = chart.draw_series(s.points.iter().map(|&p| glyph::marker(p, st, 2, 0.6))).map_err(|x| e(&x))?;
            // An unlabelled series has no row in the legend.
            if !s.label.is_empty() {
                anno.label(s.label.as_str()).legend(move |(x, y)| glyph::key((x - 2, y), st, true));
            }
            continue;
        }
        let anno = match s.dash.pattern() {
            Some((d, g)) => chart.draw_series(DashedLineSeries::new(s.points.iter().copied(), d, g, style)).map_err(|x| e(&x))?,
            None => chart.draw_series(LineSeries::new(s.points.iter().copied(), style)).map_err(|x| e(&x))?,
        };
        let st = s.style();
        if !s.label.is_empty() {
            // The row shows the series' line style with its marker in the middle.
            anno.label(s.label.as_str()).legend(move |(x, y)| glyph::key((x - 2, y), st, false));
        }
        if s.marker != Marker::None {
            chart.draw_series(s.points.iter().map(|&p| glyph::marker(p, st, 3, 1.0))).map_err(|x| e(&x))?;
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
    let font: TextStyle = ("sans-serif", TITLE_FONT).into();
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

/// The smallest text the charts draw (the legend's), as the drawing's font size in drawing
/// units: plotters writes a style's size divided by 1.24 as the SVG `font-size` (its em).
pub const SMALLEST_FONT: f64 = LEGEND_FONT / PLOTTERS_EM;
/// plotters' ratio of a text style's size to the em it draws.
pub const PLOTTERS_EM: f64 = 1.24;
/// The smallest text a printed figure may have: 7 pt (2.47 mm), the publisher's size for normal
/// text at the finished size.
pub const SMALLEST_PRINTED_MM: f64 = 7.0 * 25.4 / 72.0;
/// The thinnest line a printed figure may have: 0.25 pt.
pub const THINNEST_PRINTED_MM: f64 = 0.25 * 25.4 / 72.0;
/// The tallest figure a page holds, in millimetres.
pub const PAGE_HEIGHT_MM: f64 = 240.0;
/// The PNG's resolution at its print width, in dots per inch.
pub const DPI: f64 = 600.0;

/// The drawing's scale: a figure `w` units wide on its cells, printed at `print`, is drawn on a
/// canvas `scale` times smaller, so that its smallest text prints at 7 pt (never below 1: a
/// small picture is not blown up).
pub fn scale(w: u32, print: Print) -> f64 {
    (w as f64 * SMALLEST_PRINTED_MM / (SMALLEST_FONT * print.mm())).max(1.0)
}

/// The canvas a grid of `cols` columns of `cell` units is drawn on, in drawing units, with the
/// PNG's size in pixels (600 dpi at the print width), the grid and the scale.
pub(crate) fn canvas(n: usize, cols: usize, cell: (u32, u32), print: Print) -> ((u32, u32), (u32, u32), usize, usize, f64) {
    let cols = cols.clamp(1, n.max(1));
    grid(n.div_ceil(cols).max(1), cols, cell, print)
}

/// The canvas of a grid of `rows` x `cols` cells, whatever number of charts fills it (a figure's
/// last page keeps its columns, so its panels are the others' size).
pub(crate) fn grid(rows: usize, cols: usize, cell: (u32, u32), print: Print) -> ((u32, u32), (u32, u32), usize, usize, f64) {
    let (rows, cols) = (rows.max(1), cols.max(1));
    let (w, h) = (cell.0 * cols as u32, cell.1 * rows as u32);
    let s = scale(w, print);
    // Down, so that the smallest text is never below its size by rounding.
    let units = ((w as f64 / s).floor() as u32, (h as f64 / s).floor() as u32);
    (units, pixels(units, print), rows, cols, s)
}

/// The PNG's size for a drawing of `units`: 600 dpi at the print width, in proportion.
pub(crate) fn pixels(units: (u32, u32), print: Print) -> (u32, u32) {
    let w = (print.mm() / 25.4 * DPI).round();
    (w as u32, (w * units.1 as f64 / units.0 as f64).round() as u32)
}

/// A figure's printed size in millimetres, at its print width.
pub fn printed_mm(charts: usize, cols: usize, cell: (u32, u32), print: Print) -> (f64, f64) {
    let ((w, h), ..) = canvas(charts, cols, cell, print);
    (print.mm(), print.mm() * h as f64 / w as f64)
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
    area.draw(&Text::new(label.to_string(), (x0 + 6, top - 7), above)).map_err(|x| e(&x))?;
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
    draw_all(&areas, charts)
}

/// A figure twice from one drawing: the SVG (its text as text) and the PNG rasterised from it.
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

/// Charts laid out in a grid of `cols` columns of `cell`s (their proportions), as SVG and PNG,
/// with text that prints at 7 pt or more at the width `print` (`scale`).
pub fn picture_at(charts: &[Chart], cols: usize, cell: (u32, u32), print: Print) -> Result<Picture, PlotError> {
    let (_, _, rows, cols, _) = canvas(charts.len(), cols, cell, print);
    picture_grid(charts, rows, cols, cell, print)
}

/// Charts in a grid of `rows` x `cols` cells (empty cells where there are fewer charts).
fn picture_grid(charts: &[Chart], rows: usize, cols: usize, cell: (u32, u32), print: Print) -> Result<Picture, PlotError> {
    init();
    let ((w, h), px, rows, cols, _) = grid(rows, cols, cell, print);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| PlotError::Draw(e.to_string()))?;
        let areas = root.split_evenly((rows, cols));
        draw_all(&areas, charts)?;
        root.present().map_err(|e| PlotError::Draw(e.to_string()))?;
    }
    render_at(&svg, (w, h), px, print)
}

/// How many rows of `cell`s in `cols` columns a page holds at `print`'s width (at least one),
/// measured on the canvas as drawn (its units rounded down).
pub fn rows_per_page(cols: usize, cell: (u32, u32), print: Print) -> usize {
    let tall = |rows: usize| {
        let ((w, h), ..) = grid(rows, cols, cell, print);
        print.mm() * h as f64 / w as f64
    };
    let row_mm = print.mm() * cell.1 as f64 / (cell.0 as f64 * cols.max(1) as f64);
    let mut rows = ((PAGE_HEIGHT_MM / row_mm).floor() as usize).max(1);
    while rows > 1 && tall(rows) > PAGE_HEIGHT_MM {
        rows -= 1;
    }
    rows
}

/// Charts as `picture_at` lays them out, split into pages of whole rows, each at most a page
/// tall: one picture for a figure that fits a page. On several pages every page keeps the
/// figure's columns (its panels one size) and the figure's key panel, when its last chart is
/// one, is on every page.
pub fn pages(charts: &[Chart], cols: usize, cell: (u32, u32), print: Print) -> Result<Vec<Picture>, PlotError> {
    let cols = cols.max(1);
    let rows = rows_per_page(cols, cell, print);
    if charts.len() <= rows * cols {
        return Ok(vec![picture_at(charts, cols, cell, print)?]);
    }
    let (key, body) = match charts.split_last() {
        Some((k, rest)) if k.legend_only => (Some(k), rest),
        _ => (None, charts),
    };
    let per = (rows * cols).saturating_sub(usize::from(key.is_some())).max(1);
    body.chunks(per)
        .map(|chunk| {
            let page: Vec<Chart> = chunk.iter().chain(key).cloned().collect();
            picture_grid(&page, page.len().div_ceil(cols), cols, cell, print)
        })
        .collect()
}

/// The file stems of a figure's `n` pages: `stem` for one page, `stem_p1`, `stem_p2`, ... for more.
pub fn page_stems(stem: &str, n: usize) -> Vec<String> {
    if n == 1 {
        vec![stem.to_string()]
    } else {
        (1..=n).map(|k| format!("{stem}_p{k}")).collect()
    }
}

/// Whether the file stem `file` is the figure `stem` or one of its pages (`stem_p1`, ...).
pub fn is_page_of(file: &str, stem: &str) -> bool {
    file == stem || file.strip_prefix(stem).and_then(|r| r.strip_prefix("_p")).is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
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

/// An SVG drawing `w` x `h` units as it is published (its text as text) and rasterised on white
/// at `w` x `h` pixels, its text shaped by the embedded font's own advances and kerning.
pub fn render(svg: &str, w: u32, h: u32) -> Result<Picture, PlotError> {
    render_at(svg, (w, h), (w, h), Print::Double)
}

/// `render` of a drawing of `canvas` units into a PNG of `px` pixels. The published SVG is the
/// drawing itself, its text kept as text (searchable) in the embedded font's family, sized in
/// millimetres at `print`'s width; the PNG is rasterised from it by resvg with that font.
pub(crate) fn render_at(svg: &str, canvas: (u32, u32), px: (u32, u32), print: Print) -> Result<Picture, PlotError> {
    let fonts = fonts();
    let resolvers = resvg::usvg::Resolvers { font: &fonts, ..Default::default() };
    let opt = resvg::usvg::Options { font_family: "DejaVu Sans".into(), ..Default::default() };
    let tree = resvg::usvg::Tree::from_str(svg, &opt, &resolvers).map_err(|e| PlotError::Draw(format!("SVG: {e}")))?;
    let (w_mm, h_mm) = (print.mm(), print.mm() * canvas.1 as f64 / canvas.0 as f64);
    let sized = format!("width=\"{w_mm}mm\" height=\"{h_mm:.2}mm\"");
    let out = svg
        .replacen(&format!("<svg width=\"{}\" height=\"{}\"", canvas.0, canvas.1), &format!("<svg {sized}"), 1)
        .replace("font-family=\"sans-serif\"", "font-family=\"DejaVu Sans, sans-serif\"");
    let (w, h) = px;
    let mut pixmap = resvg::tiny_skia::Pixmap::new(w, h).ok_or_else(|| PlotError::Draw(format!("a {w} x {h} picture")))?;
    pixmap.fill(resvg::tiny_skia::Color::WHITE);
    let t = resvg::tiny_skia::Transform::from_scale(w as f32 / canvas.0 as f32, h as f32 / canvas.1 as f32);
    resvg::render(&tree, t, &mut pixmap.as_mut());
    let rgb: Vec<u8> = pixmap.data().chunks_exact(4).flat_map(|p| [p[0], p[1], p[2]]).collect();
    let dpi = w as f64 / (w_mm / 25.4);
    Ok(Picture { svg: out.into_bytes(), png: encode(&rgb, w, h, dpi)? })
}

/// RGB pixels as PNG bytes (best compression, deterministic).
fn encode(rgb: &[u8], w: u32, h: u32, dpi: f64) -> Result<Vec<u8>, PlotError> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        // The resolution at the print width, in the file (pHYs: pixels per metre).
        let ppm = (dpi / 0.0254).round() as u32;
        enc.set_pixel_dims(Some(png::PixelDimensions { xppu: ppm, yppu: ppm, unit: png::Unit::Meter }));
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Default);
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

    /// A chart of every kind of text the charts draw: a title, ticks, axis labels, a legend, a
    /// colour bar, and a key panel beside it.
    fn every_text() -> Vec<Chart> {
        let line = Series::line("a line", (0..20).map(|i| (i as f64, (i as f64 / 3.0).sin())).collect(), COLORS[0]).with_markers();
        let dashed = Series::line("a dashed line", (0..20).map(|i| (i as f64, (i as f64 / 4.0).cos())).collect(), COLORS[1]).dashed();
        let chart = Chart {
            title: "(a) a title".into(),
            x_label: "x (m)".into(),
            y_label: "y (mm)".into(),
            series: vec![line.clone(), dashed.clone()],
            cells: vec![(0.0, 1.0, -1.0, -0.5, 0.3)],
            colorbar: Some("w".into()),
            x_ticks: Some(vec![0.0, 10.0, 19.0]),
            ..Default::default()
        };
        let key = Chart { title: "key".into(), series: vec![line, dashed], legend_only: true, ..Default::default() };
        vec![chart.clone(), chart, key]
    }

    #[test]
    fn every_text_and_line_meets_the_artwork_rules_at_either_print_width() {
        for (print, cell) in [(Print::Single, (900, 520)), (Print::Double, (560, 380)), (Print::Double, (300, 200))] {
            let pic = picture_at(&every_text(), 3, cell, print).unwrap();
            let defects = check::print_defects(&pic.svg);
            assert!(defects.is_empty(), "{print:?} {cell:?}: {defects:?}");
            let (w, dpi) = check::png_resolution(&pic.png).unwrap();
            assert_eq!(w, (print.mm() / 25.4 * DPI).round() as u32);
            assert!((dpi - DPI).abs() < 0.5, "{dpi} dpi");
            // Text stays text: a tick label is found in the SVG.
            assert!(std::str::from_utf8(&pic.svg).unwrap().contains("\n19\n</text>"), "the tick label 19 as text");
        }
        // The check fails on what breaks the rules: text at 6 pt, a hairline, a page too tall.
        let svg = |w: &str, h: &str, text: f64, stroke: f64| {
            format!("<svg width=\"{w}\" height=\"{h}\" viewBox=\"0 0 175 100\"><text font-size=\"{text}\">1</text><path stroke-width=\"{stroke}\"/></svg>")
        };
        let pt = 25.4 / 72.0;
        assert!(check::print_defects(svg("175mm", "100mm", 7.0 * pt, 0.25 * pt).as_bytes()).is_empty());
        assert_eq!(check::print_defects(svg("175mm", "100mm", 6.0 * pt, 0.25 * pt).as_bytes()).len(), 1);
        assert_eq!(check::print_defects(svg("175mm", "100mm", 7.0 * pt, 0.2 * pt).as_bytes()).len(), 1);
        assert_eq!(check::print_defects(svg("175mm", "241mm", 7.0 * pt, 0.25 * pt).as_bytes()).len(), 1);
        assert!(check::print_defects(svg("120mm", "100mm", 7.0 * pt, 0.25 * pt).as_bytes()).iter().any(|d| d.contains("neither a column")));
        assert_eq!(check::print_defects(b"<svg width=\"175\" height=\"100\">").len(), 1);
        // A stroke of SVG's default width, 1 unit, on a canvas of 3000 units over 175 mm: 0.17 pt.
        let thin = "<svg width=\"175mm\" height=\"100mm\" viewBox=\"0 0 3000 1714\"><text font-size=\"80\">1</text><line stroke=\"black\"/></svg>";
        assert_eq!(check::print_defects(thin.as_bytes()).len(), 1, "{:?}", check::print_defects(thin.as_bytes()));
        let styled = svg("175mm", "100mm", 7.0 * pt, 0.25 * pt).replace("<path", "<text style=\"font-size:1px\">2</text><path");
        assert!(!check::print_defects(styled.as_bytes()).is_empty());
    }

    #[test]
    fn panels_that_share_a_scale_draw_a_value_at_one_height_with_or_without_a_legend() {
        let pts: Vec<(f64, f64)> = (0..30).map(|i| (i as f64, 1.0 + (i as f64 / 4.0).sin())).collect();
        let with = Chart {
            title: "with".into(),
            series: vec![Series::line("a legend that needs room above the data", pts.clone(), COLORS[0])],
            y_range: Some((0.0, 2.0)),
            same_y: true,
            ..Default::default()
        };
        let without = Chart { title: "without".into(), series: vec![Series::line("", pts, COLORS[1])], ..with.clone() };
        let l = layouts(&[with.clone(), without.clone()], 2, (560, 380), Print::Double).unwrap();
        assert!(l[0].legend.is_some());
        // The heights (the panels' widths may differ by a pixel of the grid's rounding).
        let rel = |k: usize| l[k].data.iter().map(|p| p.1 - l[k].plot.1).collect::<Vec<_>>();
        assert_eq!(l[0].plot.3 - l[0].plot.1, l[1].plot.3 - l[1].plot.1);
        assert_eq!(rel(0), rel(1), "one value, one height in both panels");
        // Without same_y the panel without a legend keeps its own, taller, scale.
        let free = layouts(&[Chart { same_y: false, ..with }, Chart { same_y: false, ..without }], 2, (560, 380), Print::Double).unwrap();
        let top = |l: &Layout| l.data.iter().map(|p| p.1 - l.plot.1).min().unwrap();
        assert!(top(&free[1]) < top(&free[0]), "the free panel's data reach higher");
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
        // 600 dpi at the text width, the cells' proportions.
        assert_eq!((w, h), (4134, 1551));
        assert!(ink > 0.02 && ink < 0.6, "ink {ink}");
    }
}
