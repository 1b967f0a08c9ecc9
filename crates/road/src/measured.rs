//! Measured longitudinal profiles: the CSV and ERD readers, unit conversion, spacing checks,
//! resampling to a uniform grid, and the profile a crossing sees from a file.
//!
//! Pure: the readers parse text (the caller reads the file), and every error names the line
//! (1-based) and the reason.
//!
//! ## CSV
//! A header row, then one row per sample, comma-separated; blank lines and lines starting with
//! `#` are skipped. The first column is the distance, named `x_<unit>`; the next one or two
//! columns are elevations of the wheel tracks, named `<name>_<unit>` (e.g. `elevation_m`,
//! `left_mm`, `right_mm`). Units: `m`, `mm`, `cm`, `km` (distance only), `in`, `ft`, `mi`
//! (distance only). Values are converted to metres once, here.
//!
//! ## ERD (RoadRuf reference manual, appendix A; UMTRI's "ERD file format")
//! What is implemented, from the public description of the format:
//! - line 1 starts with `ERDFILEV2.00` (the format's identifier);
//! - line 2 is a comma-separated list of seven numbers; the 1st is the number of channels
//!   (one per wheel track), the 2nd the number of samples per channel, the 6th the sample
//!   interval of the independent variable (in `XUNITS`);
//! - keyword lines follow, a keyword in the first 8 columns and its value after it:
//!   `UNITSNAM` (one unit per channel, 8-column fields), `SCALFACT` (one scale factor per
//!   channel: stored value x factor = value in `UNITSNAM`), `XUNITS` (units of distance),
//!   `TITLE`, `SHORTNAM`, `LONGNAME` and any other keyword are read or skipped;
//! - the line `END` closes the header; then the data in text form, sample after sample, every
//!   channel of a sample before the next sample, separated by spaces, commas or line breaks
//!   (as in LTPP's published ERD files, whose data lines hold one sample of every channel).
//!
//! What is a guess (the manual itself could not be consulted here): the meaning of the 3rd,
//! 4th, 5th and 7th numbers of line 2 (read and ignored; the 3rd is taken as "no channel holds
//! the independent variable" when it is -1, the only case accepted); that distance starts at 0
//! at the first sample; that a missing `SCALFACT` means factors of 1 and a missing `UNITSNAM`
//! means metres. Binary ERD data (a separate `.bin` file) is not read.
//!
//! ## Spacing
//! Distances must increase strictly. Spacing is uniform when every step is within 1e-6 of the
//! median step (relatively); otherwise [`Measured::uniform`] resamples to the median step by
//! linear interpolation, and steps longer than 1.5 x the median are reported as gaps.

use digits::show;
use thiserror::Error;

use super::synth::Profile;

#[derive(Debug, Error, PartialEq)]
pub enum ReadError {
    #[error("line {line}: {reason}")]
    Line { line: usize, reason: String },
    #[error("the file holds {0} sample(s); a profile needs at least 2")]
    TooShort(usize),
    #[error("resampling to the median spacing {spacing_m} m would make {points} points from {samples} samples (at most 4 x as many are allowed): the spacing is too irregular")]
    Resample { spacing_m: f64, points: f64, samples: usize },
}

fn at(line: usize, reason: impl Into<String>) -> ReadError {
    ReadError::Line { line, reason: reason.into() }
}

/// The input formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Csv,
    Erd,
}

impl Format {
    /// `erd` for a `.erd` file name (any case), `csv` otherwise.
    pub fn guess(name: &str) -> Format {
        if name.to_ascii_lowercase().ends_with(".erd") {
            Format::Erd
        } else {
            Format::Csv
        }
    }
}

/// One wheel track's elevations, m.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    pub name: String,
    pub elevation_m: Vec<f64>,
}

/// A measured profile as read: distances (m, strictly increasing) and one or more tracks.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    pub x_m: Vec<f64>,
    pub tracks: Vec<Track>,
}

/// A step of the file longer than 1.5 x the median spacing.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Gap {
    pub from_m: f64,
    pub to_m: f64,
}

/// One track on a uniform grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Uniform {
    pub x0_m: f64,
    pub spacing_m: f64,
    pub elevation_m: Vec<f64>,
    /// True when the file's spacing was not uniform and the track was resampled.
    pub resampled: bool,
    pub gaps: Vec<Gap>,
}

impl Uniform {
    pub fn length_m(&self) -> f64 {
        self.spacing_m * (self.elevation_m.len().saturating_sub(1)) as f64
    }
}

/// Metres per unit, for a distance (`distance = true`) or an elevation.
fn unit_scale(unit: &str, distance: bool) -> Option<f64> {
    Some(match unit.trim().to_ascii_lowercase().as_str() {
        "m" => 1.0,
        "mm" => 1e-3,
        "cm" => 1e-2,
        "in" => 0.0254,
        "ft" => 0.3048,
        "km" if distance => 1e3,
        "mi" if distance => 1609.344,
        _ => return None,
    })
}

fn number(tok: &str, line: usize, what: &str) -> Result<f64, ReadError> {
    let v: f64 = tok.trim().parse().map_err(|_| at(line, format!("{what} {:?} is not a number", tok.trim())))?;
    if !v.is_finite() {
        return Err(at(line, format!("{what} {} is not finite", show(v))));
    }
    Ok(v)
}

/// What no road profile holds, refused with the line: a sample step finer than 0.1 mm (no
/// profiler samples so finely: is the distance column's unit right?), a profile longer than
/// 10 000 km, an elevation beyond 10 km of its datum. Inside these, a profile far from any road
/// still reads, with a warning ([`Measured::warnings`]).
pub const MIN_STEP_M: f64 = 1e-4;
pub const MAX_LENGTH_M: f64 = 1e7;
pub const MAX_ELEVATION_M: f64 = 1e4;

/// A distance in metres, from a value in the file's unit: finite, and within [`MAX_LENGTH_M`].
fn distance_m(v: f64, scale: f64, line: usize) -> Result<f64, ReadError> {
    let x = v * scale;
    if !(x.abs() <= MAX_LENGTH_M) {
        return Err(at(line, format!("distance {} is {} m: beyond any road (at most {MAX_LENGTH_M:e} m)", show(v), show(x))));
    }
    Ok(x)
}

/// An elevation in metres, from a value in the file's unit: within [`MAX_ELEVATION_M`].
fn elevation_m(v: f64, scale: f64, line: usize) -> Result<f64, ReadError> {
    let z = v * scale;
    if !(z.abs() <= MAX_ELEVATION_M) {
        return Err(at(
            line,
            format!("elevation {} is {} m: beyond any road (at most {MAX_ELEVATION_M:e} m from the datum; is the unit right?)", show(v), show(z)),
        ));
    }
    Ok(z)
}

/// Reads a CSV profile (see the module docs).
pub fn read_csv(text: &str) -> Result<Measured, ReadError> {
    let mut rows = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim())).filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let Some((hline, header)) = rows.next() else { return Err(ReadError::TooShort(0)) };
    let cols: Vec<&str> = header.split(',').map(str::trim).collect();
    if !(2..=3).contains(&cols.len()) {
        return Err(at(
            hline,
            format!("header has {} column(s): expected x_<unit> and one or two elevation columns (e.g. x_m,elevation_m)", cols.len()),
        ));
    }
    let split_unit = |c: &str| c.rsplit_once('_').map(|(n, u)| (n.to_string(), u.to_string()));
    let xs = match split_unit(cols[0]) {
        Some((n, u)) if n == "x" => {
            unit_scale(&u, true).ok_or_else(|| at(hline, format!("column {:?}: unknown distance unit {u:?} (m, mm, cm, km, in, ft, mi)", cols[0])))?
        }
        _ => return Err(at(hline, format!("first column {:?}: expected x_<unit>, e.g. x_m", cols[0]))),
    };
    let mut tracks = Vec::new();
    let mut scales = Vec::new();
    for c in &cols[1..] {
        let Some((n, u)) = split_unit(c).filter(|(n, _)| !n.is_empty()) else {
            return Err(at(hline, format!("column {c:?}: expected <name>_<unit>, e.g. elevation_m")));
        };
        scales.push(unit_scale(&u, false).ok_or_else(|| at(hline, format!("column {c:?}: unknown elevation unit {u:?} (m, mm, cm, in, ft)")))?);
        tracks.push(Track { name: n, elevation_m: Vec::new() });
    }
    let mut x_m = Vec::new();
    let mut lines = Vec::new();
    for (line, row) in rows {
        let f: Vec<&str> = row.split(',').collect();
        if f.len() != cols.len() {
            return Err(at(line, format!("{} field(s), the header has {}", f.len(), cols.len())));
        }
        x_m.push(distance_m(number(f[0], line, "distance")?, xs, line)?);
        for (k, t) in tracks.iter_mut().enumerate() {
            t.elevation_m.push(elevation_m(number(f[k + 1], line, "elevation")?, scales[k], line)?);
        }
        lines.push(line);
    }
    check_x(&x_m, &lines)?;
    Ok(Measured { x_m, tracks })
}

fn check_x(x: &[f64], lines: &[usize]) -> Result<(), ReadError> {
    if x.len() < 2 {
        return Err(ReadError::TooShort(x.len()));
    }
    for i in 1..x.len() {
        if x[i] <= x[i - 1] {
            return Err(at(lines[i], format!("distance {} m does not increase (previous sample {} m)", show(x[i]), show(x[i - 1]))));
        }
        if x[i] - x[i - 1] < MIN_STEP_M {
            return Err(at(
                lines[i],
                format!("distance {} m is {} m after the previous sample: finer than {MIN_STEP_M:e} m, which no profiler samples (is the distance unit right?)", show(x[i]), show(x[i] - x[i - 1])),
            ));
        }
    }
    Ok(())
}

/// Reads an ERD profile with text data (see the module docs for what is implemented).
pub fn read_erd(text: &str) -> Result<Measured, ReadError> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
    match lines.next() {
        Some((_, l)) if l.trim_start().starts_with("ERDFILEV2.00") => {}
        _ => return Err(at(1, "not an ERD file: the first line must start with ERDFILEV2.00")),
    }
    let Some((l2, fmt)) = lines.next() else { return Err(at(2, "missing the format line (channels, samples, ..., interval, ...)")) };
    let f: Vec<&str> = fmt.split(',').map(str::trim).filter(|s| !s.is_empty()).collect();
    if f.len() < 6 {
        return Err(at(l2, format!("format line has {} field(s): expected 7 (channels, samples, key, ..., interval, ...)", f.len())));
    }
    let int = |s: &str, what: &str| -> Result<i64, ReadError> { s.parse::<i64>().map_err(|_| at(l2, format!("{what} {s:?} is not an integer"))) };
    let nchan = int(f[0], "number of channels")?;
    let npts = int(f[1], "number of samples")?;
    let key = int(f[2], "third field")?;
    let dx = number(f[5], l2, "sample interval")?;
    if !(1..=2).contains(&nchan) {
        return Err(at(l2, format!("{nchan} channel(s): one or two wheel tracks are supported")));
    }
    if npts < 2 {
        return Err(ReadError::TooShort(npts.max(0) as usize));
    }
    if key != -1 {
        return Err(at(l2, format!("third field {key}: only -1 (no channel holds the distance) is supported")));
    }
    if dx <= 0.0 {
        return Err(at(l2, format!("sample interval {dx}: must be positive")));
    }
    let declared_m = dx * (npts - 1) as f64;
    let (nchan, npts) = (nchan as usize, npts as usize);
    let (mut units, mut scale, mut xunit, mut names) = (vec!["m".to_string(); nchan], vec![1.0; nchan], "m".to_string(), Vec::new());
    let mut end = None;
    for (line, l) in lines.by_ref() {
        let kw = l.get(..8.min(l.len())).unwrap_or("").trim();
        let rest = l.get(8..).unwrap_or("");
        match kw {
            "END" => {
                end = Some(line);
                break;
            }
            "UNITSNAM" | "SCALFACT" | "SHORTNAM" => {
                let v: Vec<&str> = rest.split_whitespace().collect();
                if v.len() != nchan {
                    return Err(at(line, format!("{kw} has {} value(s) for {nchan} channel(s)", v.len())));
                }
                match kw {
                    "UNITSNAM" => units = v.iter().map(|s| s.to_string()).collect(),
                    "SCALFACT" => {
                        scale = v.iter().map(|s| number(s, line, "scale factor")).collect::<Result<_, _>>()?;
                    }
                    _ => names = v.iter().map(|s| s.to_string()).collect(),
                }
            }
            "XUNITS" => xunit = rest.trim().to_string(),
            _ => {}
        }
    }
    let Some(end) = end else { return Err(at(text.lines().count().max(1), "no END line closes the header")) };
    let xs = unit_scale(&xunit, true).ok_or_else(|| at(end, format!("XUNITS {xunit:?}: unknown distance unit (m, mm, cm, km, in, ft, mi)")))?;
    let step_m = dx * xs;
    if !(step_m >= MIN_STEP_M) {
        return Err(at(
            l2,
            format!("sample interval {} ({} m): finer than {MIN_STEP_M:e} m, which no profiler samples (is XUNITS right?)", show(dx), show(step_m)),
        ));
    }
    if !(declared_m * xs <= MAX_LENGTH_M) {
        return Err(at(l2, format!("{npts} samples every {step_m:e} m make {:e} m: beyond any road (at most {MAX_LENGTH_M:e} m)", declared_m * xs)));
    }
    let mut factor = Vec::new();
    for (k, u) in units.iter().enumerate() {
        let s = unit_scale(u, false)
            .ok_or_else(|| at(end, format!("UNITSNAM {u:?} of channel {}: unknown elevation unit (m, mm, cm, in, ft)", k + 1)))?;
        factor.push(s * scale[k]);
    }
    let mut tracks: Vec<Track> = (0..nchan)
        .map(|k| Track {
            name: names.get(k).cloned().unwrap_or_else(|| format!("track{}", k + 1)),
            elevation_m: Vec::with_capacity(npts.min(1 << 20)),
        })
        .collect();
    let mut count = 0usize;
    let mut last_line = end;
    for (line, l) in lines {
        last_line = line;
        for tok in l.split(|c: char| c.is_whitespace() || c == ',').filter(|s| !s.is_empty()) {
            if count >= nchan * npts {
                return Err(at(line, format!("more data than the {npts} samples x {nchan} channel(s) the format line declares")));
            }
            let k = count % nchan;
            tracks[k].elevation_m.push(elevation_m(number(tok, line, "value")?, factor[k], line)?);
            count += 1;
        }
    }
    if count != nchan * npts {
        return Err(at(last_line, format!("{count} value(s) where the format line declares {npts} samples x {nchan} channel(s)")));
    }
    let x_m = (0..npts).map(|j| j as f64 * dx * xs).collect();
    Ok(Measured { x_m, tracks })
}

/// Reads either format.
pub fn read(text: &str, format: Format) -> Result<Measured, ReadError> {
    match format {
        Format::Csv => read_csv(text),
        Format::Erd => read_erd(text),
    }
}

impl Measured {
    /// What makes this profile unlike any road, for a warning (it is still read): elevations
    /// spanning more than 100 m, or a slope steeper than 1 in 2 between samples.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        for t in &self.tracks {
            let (lo, hi) = t.elevation_m.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(*z), b.max(*z)));
            if hi - lo > 100.0 {
                out.push(format!(
                    "track {}: elevations span {} m, more than any road's 100 m (are they in millimetres?)",
                    t.name,
                    digits::sig(hi - lo, 4)
                ));
            }
            let steep = self.x_m.windows(2).zip(t.elevation_m.windows(2)).map(|(x, z)| ((z[1] - z[0]) / (x[1] - x[0])).abs()).fold(0.0, f64::max);
            if steep > 0.5 {
                out.push(format!("track {}: a slope of {} between samples, steeper than any road's 0.5", t.name, digits::sig(steep, 4)));
            }
        }
        out
    }

    /// The median step of the file, m.
    pub fn median_spacing_m(&self) -> f64 {
        let mut d: Vec<f64> = self.x_m.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(f64::total_cmp);
        d[d.len() / 2]
    }

    /// Steps longer than 1.5 x the median spacing.
    pub fn gaps(&self) -> Vec<Gap> {
        let h = self.median_spacing_m();
        self.x_m.windows(2).filter(|w| w[1] - w[0] > 1.5 * h).map(|w| Gap { from_m: w[0], to_m: w[1] }).collect()
    }

    /// Linear interpolation of track `k` at `x`; zero outside the file's range.
    pub fn elevation_at(&self, k: usize, x: f64) -> f64 {
        let (xs, z) = (&self.x_m, &self.tracks[k].elevation_m);
        let n = xs.len();
        if !(x >= xs[0] && x <= xs[n - 1]) {
            return 0.0;
        }
        let i = xs.partition_point(|v| *v <= x).clamp(1, n - 1);
        let t = (x - xs[i - 1]) / (xs[i] - xs[i - 1]);
        z[i - 1] + t * (z[i] - z[i - 1])
    }

    /// Track `k` on a uniform grid: as read when the spacing is uniform, else resampled to the
    /// median spacing by linear interpolation (gaps reported, bridged linearly).
    pub fn uniform(&self, k: usize) -> Result<Uniform, ReadError> {
        let h = self.median_spacing_m();
        let x0 = self.x_m[0];
        let uniform = self.x_m.windows(2).all(|w| ((w[1] - w[0]) / h - 1.0).abs() < 1e-6);
        let gaps = self.gaps();
        if uniform {
            // The mean step: the file's rounding of x does not leak into the spacing.
            let h = (self.x_m[self.x_m.len() - 1] - x0) / (self.x_m.len() - 1) as f64;
            return Ok(Uniform { x0_m: x0, spacing_m: h, elevation_m: self.tracks[k].elevation_m.clone(), resampled: false, gaps });
        }
        let len = self.x_m[self.x_m.len() - 1] - x0;
        let points = (len / h + 1e-9).floor() + 1.0;
        if points > 4.0 * self.x_m.len() as f64 {
            return Err(ReadError::Resample { spacing_m: h, points, samples: self.x_m.len() });
        }
        let elevation_m = (0..points as usize).map(|j| self.elevation_at(k, x0 + j as f64 * h)).collect();
        Ok(Uniform { x0_m: x0, spacing_m: h, elevation_m, resampled: true, gaps })
    }

    /// The profile a crossing sees: track `k` on the grid x_j = x0 + j spacing (j < points), x
    /// measured from the bridge's entry support, the file's x taken as that same coordinate;
    /// elevations by linear interpolation, zero outside the file's range. The slope at a grid
    /// point is the centred difference of the samples (one-sided at the ends), so the crossing's
    /// cubic Hermite interpolation reproduces the file's straight pieces exactly and rounds its
    /// corners within one grid spacing.
    pub fn crossing_profile(&self, k: usize, x0_m: f64, spacing_m: f64, points: usize) -> Profile {
        let elevation_m: Vec<f64> = (0..points).map(|j| self.elevation_at(k, x0_m + j as f64 * spacing_m)).collect();
        let slope = centred_slope(&elevation_m, spacing_m);
        Profile { x0_m, spacing_m, elevation_m, slope }
    }
}

/// The slope at each grid point: the centred difference of the samples (the mean of the
/// slopes of the piecewise-linear interpolant on either side), one-sided at the ends.
fn centred_slope(elevation_m: &[f64], spacing_m: f64) -> Vec<f64> {
    let points = elevation_m.len();
    (0..points)
        .map(|j| {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(points - 1));
            if a == b {
                0.0
            } else {
                (elevation_m[b] - elevation_m[a]) / ((b - a) as f64 * spacing_m)
            }
        })
        .collect()
}

impl Uniform {
    /// A window of the track: `points` grid points `spacing_m` apart from `start_m` (in the
    /// file's coordinates). Where the grid falls on the file's samples (the start on a sample,
    /// `spacing_m` a whole multiple of the file's spacing, both to 1e-9 of a sample) the
    /// window's values are the file's samples exactly; elsewhere the file is interpolated
    /// linearly (error: the file's curvature x h^2 / 8 at most, h its spacing). Zero outside the
    /// file. The slope is the centred difference of the window's values (as
    /// [`Measured::crossing_profile`]). The profile's x0 is `start_m`: the caller puts it in
    /// bridge coordinates.
    pub fn window(&self, start_m: f64, spacing_m: f64, points: usize) -> Profile {
        let (h, n) = (self.spacing_m, self.elevation_m.len());
        let s0 = (start_m - self.x0_m) / h;
        let r = spacing_m / h;
        let exact = (s0 - s0.round()).abs() < 1e-9 && (r - r.round()).abs() < 1e-9 && r.round() >= 1.0 && s0.round() >= 0.0;
        let z = &self.elevation_m;
        let elevation_m: Vec<f64> = (0..points)
            .map(|j| {
                if exact {
                    return z.get(s0.round() as usize + j * r.round() as usize).copied().unwrap_or(0.0);
                }
                let s = s0 + j as f64 * r;
                if !(s >= -1e-9 && s <= (n - 1) as f64 + 1e-9) {
                    return 0.0;
                }
                let i = (s.floor().max(0.0) as usize).min(n.saturating_sub(2));
                let t = (s - i as f64).clamp(0.0, 1.0);
                if n == 1 {
                    z[0]
                } else {
                    z[i] + t * (z[i + 1] - z[i])
                }
            })
            .collect();
        let slope = centred_slope(&elevation_m, spacing_m);
        Profile { x0_m: start_m, spacing_m, elevation_m, slope }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line_of(e: ReadError) -> usize {
        match e {
            ReadError::Line { line, .. } => line,
            other => panic!("expected a line error, got {other}"),
        }
    }

    #[test]
    fn csv_reads_units_and_two_tracks() {
        let m = read_csv("# a comment\nx_ft,left_mm,right_in\n0,1,0\n\n1,2,1\n2,3,-1\n").unwrap();
        assert_eq!(m.x_m, vec![0.0, 0.3048, 0.6096]);
        assert_eq!(m.tracks[0].name, "left");
        assert!((m.tracks[0].elevation_m[2] - 0.003).abs() < 1e-15);
        assert!((m.tracks[1].elevation_m[2] + 0.0254).abs() < 1e-15);
        let u = m.uniform(0).unwrap();
        assert!(!u.resampled && u.gaps.is_empty() && (u.spacing_m - 0.3048).abs() < 1e-12);
    }

    #[test]
    fn csv_errors_name_the_line() {
        let cases = [
            ("x_m,elevation_m\n0,0\n1,abc\n", 3, "not a number"),
            ("x_m,elevation_m\n0,0\n0,1\n", 3, "does not increase"),
            ("x_m,elevation_m\n0,0\n1,1,2\n", 3, "field(s)"),
            ("x_m,elevation_m\n0,0\n1,inf\n", 3, "not finite"),
            ("distance,elevation_m\n0,0\n", 1, "x_<unit>"),
            ("x_m,elevation_furlong\n0,0\n", 1, "unknown elevation unit"),
            ("x_m\n0\n", 1, "column"),
            ("# only\n\nx_yd,z_m\n", 3, "unknown distance unit"),
            ("x_m,elevation_m\n0,0\n2,0\n1,0\n", 4, "does not increase"),
        ];
        for (text, line, why) in cases {
            let e = read_csv(text).unwrap_err();
            assert!(e.to_string().contains(why), "{text:?}: {e}");
            assert_eq!(line_of(e), line, "{text:?}");
        }
        assert_eq!(read_csv("x_m,elevation_m\n0,0\n"), Err(ReadError::TooShort(1)));
        assert_eq!(read_csv(""), Err(ReadError::TooShort(0)));
    }

    const ERD: &str = "ERDFILEV2.00\n      2,      4,     -1,      1,      5,       0.2500,     -1,\nTITLE   a test\nSHORTNAMLeft    Right\nUNITSNAMmm      in\nSCALFACT2.0     1.0\nXUNITS  ft\nEND\n1 0.5\n2 0.5, 3\n0.5 4 0.5\n";

    #[test]
    fn erd_reads_header_scale_factors_and_interleaved_data() {
        let m = read_erd(ERD).unwrap();
        assert_eq!(m.tracks.len(), 2);
        assert_eq!(m.tracks[0].name, "Left");
        let want: Vec<f64> = (0..4).map(|j| j as f64 * 0.25 * 0.3048).collect();
        assert_eq!(m.x_m, want);
        for (j, z) in m.tracks[0].elevation_m.iter().enumerate() {
            assert!((z - 2.0 * (j + 1) as f64 * 1e-3).abs() < 1e-15, "{j}: {z}");
        }
        assert!(m.tracks[1].elevation_m.iter().all(|z| (z - 0.0127).abs() < 1e-15));
    }

    #[test]
    fn erd_errors_name_the_line() {
        let cases = [
            (ERD.replace("ERDFILEV2.00", "ERDFILE"), 1, "ERDFILEV2.00"),
            (ERD.replace("      2,      4,", "      3,      4,"), 2, "channel"),
            (ERD.replace("     -1,      1,", "      1,      1,"), 2, "third field"),
            (ERD.replace("0.2500", "-0.25"), 2, "interval"),
            (ERD.replace("      2,      4,     -1,      1,      5,       0.2500,     -1,", "2,4"), 2, "field(s)"),
            (ERD.replace("in\n", "\n"), 5, "UNITSNAM has 1 value"),
            (ERD.replace("SCALFACT2.0", "SCALFACTtwo"), 6, "not a number"),
            (ERD.replace("XUNITS  ft", "XUNITS  yd"), 8, "XUNITS"),
            (ERD.replace("END\n", "ENDS\n"), 11, "no END"),
            (ERD.replace("2 0.5, 3", "2 x, 3"), 10, "not a number"),
            (format!("{ERD}7\n"), 12, "more data"),
            (ERD.replace("0.5 4 0.5\n", "0.5 4\n"), 11, "7 value(s)"),
        ];
        for (text, line, why) in cases {
            let e = read_erd(&text).unwrap_err();
            assert!(e.to_string().contains(why), "{text:?}: {e}");
            let msg = e.to_string();
            assert_eq!(line_of(e), line, "{text:?}: {msg}");
        }
    }

    #[test]
    fn irregular_spacing_is_resampled_and_gaps_reported() {
        let m = read_csv("x_m,elevation_m\n0,0\n1,1\n2,2\n3,3\n6,6\n7,7\n8,8\n").unwrap();
        assert_eq!(m.gaps(), vec![Gap { from_m: 3.0, to_m: 6.0 }]);
        let u = m.uniform(0).unwrap();
        assert!(u.resampled);
        assert_eq!(u.elevation_m.len(), 9);
        assert!(u.elevation_m.iter().enumerate().all(|(j, z)| (z - j as f64).abs() < 1e-12));
        // A spacing so irregular that resampling would explode is refused, not attempted.
        let wild = read_csv("x_m,elevation_m\n0,0\n0.001,0\n0.002,0\n1000,0\n").unwrap();
        assert!(matches!(wild.uniform(0), Err(ReadError::Resample { .. })));
        // A declared sample count far beyond the data is an error, not an allocation.
        let huge = ERD.replace("      4,     -1,", " 999999999999,     -1,");
        let e = read_erd(&huge).unwrap_err().to_string();
        assert!(e.contains("beyond any road") || e.contains("value(s) where the format line declares"), "{e}");
        // Beyond any road: a step finer than 0.1 mm, an overflowing distance, a 10 km elevation.
        let e = read_csv("x_m,elevation_m\n0,0\n1e-300,0\n").unwrap_err().to_string();
        assert!(e.starts_with("line 3: distance 1e-300 m is 1e-300 m after the previous sample: finer than 1e-4 m"), "{e}");
        let e = read_csv("x_km,elevation_m\n0,0\n1e306,0\n").unwrap_err().to_string();
        assert!(e.starts_with("line 3: distance 1e306 is inf m: beyond any road"), "{e}");
        let e = read_csv("x_m,elevation_m\n0,0\n1,1e160\n").unwrap_err().to_string();
        assert!(e.starts_with("line 3: elevation 1e160 is 1e160 m: beyond any road"), "{e}");
        let e = read_erd(&ERD.replace("       0.2500,", " 1e-300,")).map(|_| ()).unwrap_err().to_string();
        assert!(e.starts_with("line 2: sample interval 1e-300"), "{e}");
        // Far from a road but possible: read, with warnings.
        let mm = read_csv("x_m,elevation_m\n0,0\n1,150\n2,0\n").unwrap();
        let w = mm.warnings();
        assert!(w.len() == 2 && w[0].contains("elevations span 150 m") && w[1].contains("a slope of 150"), "{w:?}");
        assert!(read_csv("x_m,elevation_m\n0,0\n1,0.01\n2,0\n").unwrap().warnings().is_empty());
    }

    #[test]
    fn crossing_profile_interpolates_linearly_and_is_zero_outside() {
        // A triangular bump 0.02 m high from x = 10 to 12 m.
        let m = read_csv("x_m,elevation_m\n10,0\n11,0.02\n12,0\n").unwrap();
        assert_eq!(m.elevation_at(0, 10.5), 0.01);
        assert_eq!(m.elevation_at(0, 9.0), 0.0);
        assert_eq!(m.elevation_at(0, 12.5), 0.0);
        let p = m.crossing_profile(0, -5.0, 0.05, 401);
        let j = |x: f64| ((x - p.x0_m) / p.spacing_m).round() as usize;
        assert!((p.elevation_m[j(10.5)] - 0.01).abs() < 1e-12);
        assert!((p.elevation_m[j(11.0)] - 0.02).abs() < 1e-12);
        assert!((p.slope[j(10.5)] - 0.02).abs() < 1e-9 && (p.slope[j(11.5)] + 0.02).abs() < 1e-9);
        assert_eq!(p.elevation_m[j(0.0)], 0.0);
    }

    #[test]
    fn a_window_is_the_file_exactly_on_its_grid_and_interpolated_off_it() {
        let m = read_csv(
            &(0..101).fold("x_m,elevation_m\n".to_string(), |s, j| format!("{s}{},{}\n", -2.5 + j as f64 * 0.05, ((j * j) % 17) as f64 * 1e-3)),
        )
        .unwrap();
        let u = m.uniform(0).unwrap();
        // On the grid: the samples themselves, bit for bit.
        let w = u.window(u.x0_m + 7.0 * u.spacing_m, 0.05, 40);
        assert!(w.elevation_m.iter().enumerate().all(|(j, z)| z.to_bits() == u.elevation_m[7 + j].to_bits()));
        assert!((w.slope[3] - (u.elevation_m[11] - u.elevation_m[9]) / 0.1).abs() < 1e-12);
        // A grid of twice the spacing takes every other sample.
        let w2 = u.window(u.x0_m, 0.1, 20);
        assert!(w2.elevation_m.iter().enumerate().all(|(j, z)| *z == u.elevation_m[2 * j]));
        // Off the grid: the linear interpolant, and zero beyond the file.
        let w3 = u.window(u.x0_m + 0.025, 0.05, 101);
        for j in 0..99 {
            let want = 0.5 * (u.elevation_m[j] + u.elevation_m[j + 1]);
            assert!((w3.elevation_m[j] - want).abs() < 1e-15, "{j}");
        }
        assert_eq!(w3.elevation_m[100], 0.0);
    }
}
