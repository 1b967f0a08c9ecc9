//! The figures the `figures` stage writes, with what each shows: one list, read by the figures
//! stage (which draws them), the report (which links them) and the page (which shows them).

/// (file, what it shows).
pub const FIGURES: [(&str, &str); 11] = [
    ("fig06_static_lc1.png", "Fig. 6, maximum static mid-span deflections, Load Case I"),
    ("fig07_im_speed_lc1.png", "Fig. 7, mean IM against speed, Load Case I"),
    ("fig08_histograms_lc1.png", "Fig. 8, IM histograms and Extreme-I fits, Load Case I"),
    ("fig09_static_lc2.png", "Fig. 9, maximum static mid-span deflections, Load Case II"),
    ("fig10_im_speed_lc2.png", "Fig. 10, mean IM against speed, Load Case II"),
    ("fig11_histograms_lc2.png", "Fig. 11, IM histograms and Extreme-I fits, Load Case II"),
    ("fig12_im_parameters.png", "Fig. 12, mean IM against span, speed and road class"),
    ("mode_shapes.png", "the first mode shapes of the bridge named by figures.mode_shapes_bridge"),
    ("profiles_sample.png", "a sample road profile per class"),
    ("crossing_sample.png", "one crossing's mid-span deflection, dynamic and static"),
    ("reliability.png", "the reliability index against road class per design IM, with the LRFD target"),
];

/// The file of the figure whose name starts with `stem` ("fig08").
pub fn file(stem: &str) -> Option<&'static str> {
    FIGURES.iter().find(|(f, _)| f.starts_with(stem)).map(|(f, _)| *f)
}
