//! How each thing a figure draws looks: one colour (Okabe-Ito), one marker and one line style
//! per road class, load case, code line and numbered series, so that a class looks the same in
//! every figure of every run and every series survives greyscale print (issue 34).

use ::plot::{Dash, Marker, RGBColor, Style, COLORS};

/// A road class by its name: the same in every figure and run, whatever the design's classes.
pub fn class(name: &str) -> Style {
    let (color, marker, dash) = match name {
        "smooth" => (COLORS[7], Marker::None, Dash::Solid),
        "very_good" => (COLORS[0], Marker::Circle, Dash::Solid),
        "good" => (COLORS[1], Marker::Square, Dash::Dashed),
        "average" => (COLORS[2], Marker::Triangle, Dash::Dotted),
        "poor" => (COLORS[3], Marker::Diamond, Dash::LongDash),
        "very_poor" => (COLORS[4], Marker::Cross, Dash::Solid),
        _ => (COLORS[6], Marker::None, Dash::Dotted),
    };
    Style { color, marker, dash }
}

/// A load case (Fig. 12's (a)-(c)): colours none of the classes has.
pub fn load_case(lc: u8) -> Style {
    match lc {
        1 => Style { color: RGBColor(86, 180, 233), marker: Marker::Square, dash: Dash::Solid },
        _ => Style { color: RGBColor(90, 40, 110), marker: Marker::Triangle, dash: Dash::Dashed },
    }
}

/// AASHTO LRFD's 0.33: black, dashed, no marker.
pub const LRFD: Style = Style { color: COLORS[6], marker: Marker::None, dash: Dash::Dashed };
/// AASHTO's Eq. (10): grey, dotted, no marker.
pub const EQ10: Style = Style { color: COLORS[7], marker: Marker::None, dash: Dash::Dotted };
/// A target or a threshold: grey, long dashes.
pub const TARGET: Style = Style { color: COLORS[7], marker: Marker::None, dash: Dash::LongDash };

/// The k-th of a figure's numbered series (bridges, designs): colour, marker and line style all
/// change from one to the next.
pub fn nth(k: usize) -> Style {
    const MARKERS: [Marker; 5] = [Marker::Circle, Marker::Square, Marker::Triangle, Marker::Diamond, Marker::Cross];
    const DASHES: [Dash; 4] = [Dash::Solid, Dash::Dashed, Dash::Dotted, Dash::LongDash];
    Style { color: COLORS[k % 6], marker: MARKERS[k % MARKERS.len()], dash: DASHES[k % DASHES.len()] }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_class_and_load_case_differs_from_every_other_in_print() {
        let all: Vec<(String, Style)> = ["very_good", "good", "average", "poor", "very_poor"]
            .iter()
            .map(|c| (c.to_string(), class(c)))
            .chain([1, 2].map(|lc| (format!("load case {lc}"), load_case(lc))))
            .chain([("LRFD".into(), LRFD), ("Eq. (10)".into(), EQ10)])
            .collect();
        for (i, a) in all.iter().enumerate() {
            for b in &all[i + 1..] {
                assert!(a.1.color != b.1.color || a.1.dash != b.1.dash, "{} and {} share a colour and a line", a.0, b.0);
                assert!(::plot::glyph::distinct_in_grey(&a.1, &b.1, 40.0), "{} and {} look alike in grey", a.0, b.0);
            }
        }
        // A class's marker is its own among the classes.
        let markers: std::collections::BTreeSet<_> =
            ["very_good", "good", "average", "poor", "very_poor"].iter().map(|c| format!("{:?}", class(c).marker)).collect();
        assert_eq!(markers.len(), 5);
    }
}
