//! The words a figure prints for the design's internal names: one table, so that no snake_case
//! name or internal id reaches a figure (issue 34). Figure numbers are not here: they belong to
//! the captions (`stage_statistics::catalogue::FIGURES`, shown by the report and the page).

/// A road class ("very_poor" -> "very poor").
pub fn class(name: &str) -> String {
    name.replace('_', " ")
}

/// A distribution family ("extreme-i" -> "Extreme-I").
pub fn family(name: &str) -> String {
    match name {
        "extreme-i" => "Extreme-I".into(),
        other => other.to_string(),
    }
}

/// A load case (1 -> "Load Case I").
pub fn load_case(lc: u8) -> String {
    match lc {
        1 => "Load Case I".into(),
        2 => "Load Case II".into(),
        n => format!("Load Case {n}"),
    }
}

/// A crossing's id in words ("b2-lc1-v60-poor-r1" -> "Bridge 2, Load Case I, 60 km/h, poor
/// road, replicate 1"); an id of another form is shown as it is.
pub fn case(id: &str) -> String {
    let parts: Vec<&str> = id.splitn(4, '-').collect();
    let parsed = (|| {
        let (b, lc, v, rest) =
            (parts.first()?.strip_prefix('b')?, parts.get(1)?.strip_prefix("lc")?, parts.get(2)?.strip_prefix('v')?, parts.get(3)?);
        let (class_name, r) = rest.rsplit_once("-r")?;
        let lc: u8 = lc.parse().ok()?;
        Some(format!("Bridge {b}, {}, {v} km/h, {} road, replicate {r}", load_case(lc), class(class_name)))
    })();
    parsed.unwrap_or_else(|| id.to_string())
}

/// A metric's name as a figure prints it: its class names, distribution families and symbols in
/// words ("extreme-i passes" -> "Extreme-I passes", "mean IM, very_good" -> "mean IM, very good",
/// "beta designed with ..." -> "β designed with ...").
pub fn metric(name: &str) -> String {
    let s = name.replace("extreme-i", "Extreme-I").replace('_', " ");
    match s.strip_prefix("beta ") {
        Some(rest) => format!("\u{3b2} {rest}"),
        None => s,
    }
}

/// The label of panel `i` (from 0) of a multi-panel figure: "(a)", "(b)", ...
pub fn panel(i: usize) -> String {
    let letters = "abcdefghijklmnopqrstuvwxyz";
    let c = letters.chars().nth(i % 26).unwrap_or('a');
    if i < 26 {
        format!("({c})")
    } else {
        format!("({c}{})", i / 26)
    }
}

/// Labels every panel but the figure's key panels "(a) title", "(b) title", ... in order (a
/// figure of one panel keeps its title as it is).
pub fn label_panels(charts: &mut [plot::Chart]) {
    if charts.iter().filter(|c| !c.legend_only).count() < 2 {
        return;
    }
    for (k, c) in charts.iter_mut().filter(|c| !c.legend_only).enumerate() {
        c.title = format!("{} {}", panel(k), c.title);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn internal_names_read_as_words() {
        assert_eq!(case("b2-lc1-v60-poor-r1"), "Bridge 2, Load Case I, 60 km/h, poor road, replicate 1");
        assert_eq!(case("b10-lc2-v120-very_poor-r20"), "Bridge 10, Load Case II, 120 km/h, very poor road, replicate 20");
        assert_eq!(case("other"), "other");
        assert_eq!(class("very_good"), "very good");
        assert_eq!(family("extreme-i"), "Extreme-I");
        assert_eq!(metric("extreme-i passes (of 10)"), "Extreme-I passes (of 10)");
        assert_eq!(metric("mean IM, very_poor"), "mean IM, very poor");
        assert_eq!(metric("beta designed with Eq. (11): lowest"), "\u{3b2} designed with Eq. (11): lowest");
        assert_eq!((panel(0), panel(4), panel(27)), ("(a)".to_string(), "(e)".to_string(), "(b1)".to_string()));
    }
}
