//! A series' marker at a point, and its row in a key (a stretch of its line style with its marker
//! in the middle), built from plotters' own elements: a marker is one filled polygon, a key row
//! up to four dashes and that polygon.

use plotters::element::{ComposedElement, EmptyElement, PathElement, Polygon};
use plotters::prelude::*;

use super::{Marker, Style};

/// A pixel offset from an element's anchor.
type Px = (i32, i32);

/// The width of a key row's stretch of line, in drawing units.
pub const KEY_WIDTH: i32 = 20;

/// The outline of marker `m` of radius `r` about (cx, cy); empty for none.
fn outline(m: Marker, (cx, cy): Px, r: i32) -> Vec<Px> {
    let at = |pts: &[(f64, f64)]| pts.iter().map(|&(x, y)| (cx + x.round() as i32, cy + y.round() as i32)).collect();
    let r = r as f64;
    match m {
        Marker::None => Vec::new(),
        Marker::Circle => {
            let pts: Vec<(f64, f64)> = (0..12).map(|k| std::f64::consts::TAU * k as f64 / 12.0).map(|t| (r * t.cos(), r * t.sin())).collect();
            at(&pts)
        }
        Marker::Square => at(&[(-r, -r), (r, -r), (r, r), (-r, r)]),
        Marker::Triangle => at(&[(0.0, -r - 1.0), (r + 1.0, r), (-r - 1.0, r)]),
        Marker::Diamond => at(&[(0.0, -r - 1.0), (r + 1.0, 0.0), (0.0, r + 1.0), (-r - 1.0, 0.0)]),
        // An X of two bars a third of the radius thick.
        Marker::Cross => {
            let w = (r / 3.0).max(1.0);
            at(&[
                (-r, -r + w),
                (-r + w, -r),
                (0.0, -w),
                (r - w, -r),
                (r, -r + w),
                (w, 0.0),
                (r, r - w),
                (r - w, r),
                (0.0, w),
                (-r + w, r),
                (-r, r - w),
                (-w, 0.0),
            ])
        }
    }
}

/// A marker of radius `r` at the data point `at`, filled at opacity `alpha`.
pub fn marker<DB: DrawingBackend, C>(at: C, style: Style, r: i32, alpha: f64) -> ComposedElement<C, DB, Polygon<Px>, Line> {
    // (plotters names a composition of two elements, not of one: the second is an empty path.)
    EmptyElement::at(at) + Polygon::new(outline(style.marker, (0, 0), r), style.color.mix(alpha).filled()) + PathElement::new(Vec::new(), style.color)
}

type Line = PathElement<Px>;
/// Four dashes and a marker, as plotters composes them.
pub type Key<C, DB> =
    ComposedElement<C, DB, Line, ComposedElement<Px, DB, ComposedElement<Px, DB, ComposedElement<Px, DB, Line, Line>, Line>, Polygon<Px>>>;

/// A key row starting at `at`: the line style over KEY_WIDTH units (none for a scatter) with
/// the marker in its middle.
pub fn key<DB: DrawingBackend, C>(at: C, style: Style, scatter: bool) -> Key<C, DB> {
    let line = ShapeStyle { color: style.color.to_rgba(), filled: false, stroke_width: 2 };
    let mut dashes: Vec<Vec<Px>> = Vec::new();
    if !scatter {
        match style.dash.pattern() {
            None => dashes.push(vec![(0, 0), (KEY_WIDTH, 0)]),
            Some((d, g)) => {
                let (d, g) = (d as i32, g as i32);
                let mut s = 0;
                while s < KEY_WIDTH && dashes.len() < 4 {
                    dashes.push(vec![(s, 0), ((s + d).min(KEY_WIDTH), 0)]);
                    s += d + g;
                }
            }
        }
    }
    dashes.resize(4, Vec::new());
    let mut it = dashes.into_iter().map(|p| PathElement::new(p, line));
    let mut next = || it.next().unwrap_or_else(|| PathElement::new(Vec::new(), line));
    let row = EmptyElement::at(at) + next() + next() + next() + next();
    row + Polygon::new(outline(style.marker, (KEY_WIDTH / 2, 0), 3), style.color.filled())
}

/// Whether two styles can be told apart in greyscale print: by marker, by line style, or by a
/// luminance difference of at least `min_luminance` (on 0-255).
pub fn distinct_in_grey(a: &Style, b: &Style, min_luminance: f64) -> bool {
    a.marker != b.marker || a.dash != b.dash || (super::luminance(a.color) - super::luminance(b.color)).abs() >= min_luminance
}
