//! The SVG plots of the report toolkit: valid-looking SVG with the series names, decimation that
//! keeps extremes, non-finite values skipped and reported, histograms.

use crate::report::histogram::Histogram;
use crate::report::plot::{Dash, Figure, PALETTE, Panel, Range, Rgb, Series, decimate, finite_runs};

fn sine(n: usize, dt: f64) -> (Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let y = t.iter().map(|t| (2.0 * std::f64::consts::PI * 3.0 * t).sin()).collect();
    (t, y)
}

#[test]
fn a_figure_renders_svg_with_its_series_names_and_labels() {
    let (t, y) = sine(2000, 1e-3);
    let fig = Figure::new("Step & <response>", "time (s)", "rate (deg/s)")
        .series(Series::new("PI <18(s+25)/s>", t.clone(), y.clone()))
        .series(Series::new("FTB", t, y.iter().map(|v| 0.5 * v).collect()).dash(Dash::Dashed));
    let svg = fig.to_svg().unwrap();
    assert!(svg.markup.starts_with("<svg"), "{}", &svg.markup[..80]);
    assert!(svg.markup.trim_end().ends_with("</svg>"));
    assert!(svg.markup.contains("viewBox"));
    // Text is escaped by the SVG backend.
    assert!(svg.markup.contains("PI &lt;18(s+25)/s&gt;"));
    assert!(svg.markup.contains("FTB"));
    assert!(svg.markup.contains("time (s)"));
    assert!(svg.markup.contains("rate (deg/s)"));
    assert!(svg.markup.contains("Step &amp; &lt;response&gt;"));
    assert!(svg.notes.is_empty(), "{:?}", svg.notes);
    // No floating-point noise in tick labels.
    assert!(!svg.markup.contains("0000000"), "tick label noise");
}

#[test]
fn stacked_panels_render_each_panel() {
    let (t, y) = sine(500, 1e-2);
    let a = Panel::new("(a) pitch channel", "time (s)", "error (deg/s)")
        .series(Series::new("pitch PI", t.clone(), y.clone()))
        .y_range(Range::Symmetric);
    let b = Panel::new("(b) yaw channel", "time (s)", "error (deg/s)")
        .series(Series::new("yaw FTB", t, y))
        .hline(0.2, "paper max 0.2 deg/s", Rgb(90, 90, 90));
    let svg = Figure::stacked("", vec![a, b]).share_x().to_svg().unwrap();
    for s in ["(a) pitch channel", "(b) yaw channel", "pitch PI", "yaw FTB", "paper max 0.2 deg/s"] {
        assert!(svg.markup.contains(s), "missing {s}");
    }
    // Shared x: the x label is drawn once, under the bottom panel.
    assert_eq!(svg.markup.matches("time (s)").count(), 1);
    assert_eq!(svg.height, 2 * 340);
}

#[test]
fn decimation_keeps_extremes_and_bounds_the_size() {
    // 13 s at 1e-4 s with two one-sample spikes.
    let n = 130_001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let mut y: Vec<f64> = t.iter().map(|t| 0.1 * (2.0 * std::f64::consts::PI * 3.0 * t).sin()).collect();
    y[54_321] = 0.8;
    y[99_999] = -0.6;
    let (xd, yd) = decimate(&t, &y, 4000);
    assert!(xd.len() <= 4000 && xd.len() >= 2000, "{}", xd.len());
    assert_eq!(xd.len(), yd.len());
    let max = yd.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    let min = yd.iter().cloned().fold(f64::INFINITY, f64::min);
    assert_eq!(max, 0.8);
    assert_eq!(min, -0.6);
    assert!(xd.contains(&t[54_321]) && xd.contains(&t[99_999]));
    assert_eq!((xd[0], *xd.last().unwrap()), (t[0], t[n - 1]), "end points kept");
    assert!(xd.windows(2).all(|w| w[0] < w[1]), "order kept");
    // Short series are left alone.
    let (xs, ys) = decimate(&t[..100], &y[..100], 4000);
    assert_eq!((xs.as_slice(), ys.as_slice()), (&t[..100], &y[..100]));
}

#[test]
fn a_long_series_is_drawn_decimated_with_its_spike() {
    let n = 130_001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * 1e-4).collect();
    let mut y = vec![0.0; n];
    y[70_000] = 1.0;
    let svg = Figure::new("", "time (s)", "e").series(Series::new("spike", t, y)).to_svg().unwrap();
    // About 4000 points of one polyline, not 130 001.
    assert!(svg.markup.len() < 200_000, "{} bytes", svg.markup.len());
}

#[test]
fn non_finite_values_are_skipped_and_reported() {
    let (t, mut y) = sine(1000, 1e-3);
    y[10] = f64::NAN;
    y[500] = f64::INFINITY;
    let mut t2 = t.clone();
    t2[20] = f64::NEG_INFINITY;
    let (runs, skipped) = finite_runs(&t, &y);
    assert_eq!((runs.len(), skipped), (3, 2));
    let fig = Figure::new("", "t (s)", "y")
        .series(Series::new("broken", t.clone(), y))
        .series(Series::new("all nan", t.clone(), vec![f64::NAN; 1000]))
        .series(Series::new("bad x", t2, vec![0.0; 1000]))
        .series(Series::new("short", t, vec![1.0; 10]));
    let svg = fig.to_svg().unwrap();
    let notes = svg.notes.join("\n");
    assert!(notes.contains("\u{201c}broken\u{201d}: 2 non-finite points skipped"), "{notes}");
    assert!(notes.contains("\u{201c}all nan\u{201d}: no finite point"), "{notes}");
    assert!(notes.contains("\u{201c}bad x\u{201d}: 1 non-finite point skipped"), "{notes}");
    assert!(notes.contains("\u{201c}short\u{201d}: x has 1000 values and y 10"), "{notes}");
    assert!(svg.markup.contains("all nan"), "an empty series still has its legend entry");
    assert!(!svg.markup.contains("NaN") && !svg.markup.contains("inf"));
}

#[test]
fn empty_and_constant_data_still_render() {
    let svg = Figure::new("", "x", "y").to_svg().unwrap();
    assert!(svg.markup.starts_with("<svg"));
    let svg =
        Figure::new("", "x", "y").series(Series::new("c", vec![1.0, 2.0], vec![3.0, 3.0])).to_svg().unwrap();
    assert!(svg.markup.starts_with("<svg") && svg.notes.is_empty());
    let svg = Figure::new("", "x", "y").series(Series::new("one", vec![1.0], vec![3.0])).to_svg().unwrap();
    assert!(svg.markup.starts_with("<svg"));
}

#[test]
fn fixed_ranges_clip_and_say_so() {
    let (t, y) = sine(1000, 1e-3);
    let fig = Figure::stacked(
        "",
        vec![Panel::new("", "t", "y").series(Series::new("s", t, y)).y_range(Range::Fixed(-0.5, 0.5))],
    );
    let svg = fig.to_svg().unwrap();
    assert!(svg.notes.iter().any(|n| n.contains("beyond the fixed axis range")), "{:?}", svg.notes);
}

#[test]
fn histograms_count_and_draw() {
    let samples: Vec<f64> = (0..1000).map(|i| (i % 100) as f64 / 10.0).chain([f64::NAN]).collect();
    let h = Histogram::new(&samples, 10);
    assert_eq!(h.total(), 1000);
    assert_eq!(h.counts, vec![100; 10]);
    assert_eq!(h.non_finite, 1);
    assert_eq!(h.edges().len(), 11);
    let h2 = Histogram::with_range(&samples, 5, 2.0, 5.0);
    assert_eq!(h2.below, 200);
    assert_eq!(h2.above, 490);
    assert_eq!(h2.total(), 310, "5.0 itself falls in the last bin");
    let (panel, notes) = h2.panel("", "peak error (deg/s)", "runs", PALETTE[0]);
    assert_eq!(notes.len(), 2);
    let panel = panel.vline(4.5, "bound", Rgb(200, 0, 0));
    let svg = Figure::stacked("", vec![panel]).to_svg().unwrap();
    assert!(svg.markup.contains("<rect") && svg.markup.contains("runs") && svg.markup.contains("bound"));
}
