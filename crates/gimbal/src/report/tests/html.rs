//! The HTML side of the report toolkit: escaping, structure, self-containment, atomic writing.
//!
//! `GIMBAL_REPORT_SAMPLE=/path/sample.html cargo test -p gimbal --test report_html` also writes a
//! sample report there, to look at in a browser.

use crate::report::html::{Block, Cell, Mark, NoteKind, Report, Table, Text, escape};
use crate::report::plot::{Dash, Figure, GREY, Legend, PALETTE, Panel, Range, Rgb, Series};
use crate::report::{Histogram, sig};
use std::fs;

use crate::io::scratch as tmpdir;

#[test]
fn escaping_covers_text_attributes_and_every_block() {
    assert_eq!(escape(r#"<a href="x">&'</a>"#), "&lt;a href=&quot;x&quot;&gt;&amp;&#39;&lt;/a&gt;");
    let evil = "<script>alert('x')</script> & \"q\"";
    let mut r = Report::new(evil);
    r.subtitle(evil);
    r.section(evil);
    r.para(evil);
    r.list([evil]);
    r.definitions([(evil, evil)]);
    r.table(Table::new(evil).columns(&[evil]).row(vec![Cell::text(evil)]).note(evil));
    r.note(NoteKind::Warning, evil, vec![Text::from(evil)]);
    r.pre(evil);
    r.para(Text::new().link(evil, evil).code(evil).strong(evil));
    r.footer(evil);
    let html = r.to_html();
    assert!(!html.contains("<script"), "unescaped markup");
    assert!(!html.contains("'x'"), "unescaped quote");
    assert!(html.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt; &amp; &quot;q&quot;"));
}

#[test]
fn a_report_is_one_self_contained_document() {
    let (t, y): (Vec<f64>, Vec<f64>) = (0..100).map(|i| (i as f64, (i as f64).sin())).unzip();
    let mut r = Report::new("A note");
    r.section("Setup");
    r.para("The gain `K_1`.");
    r.definitions([("c2", "165")]);
    r.section("Results");
    r.table(
        Table::new("Errors")
            .header(vec![Cell::head(""), Cell::head("Pitch").span(2)])
            .columns(&["", "PI", "FTB"])
            .row(vec![Cell::head("IAE"), Cell::num(0.01881), Cell::num(0.01417).mark(Mark::Good)]),
    );
    r.figure(&Figure::new("", "t (s)", "y").series(Series::new("sine", t, y)), "A sine.", Some("fig-sine"))
        .unwrap();
    r.note(NoteKind::Danger, "Outside the assumptions", vec!["The certificate promises nothing.".into()]);
    let html = r.to_html();
    assert!(html.starts_with("<!DOCTYPE html>"));
    assert!(html.contains("<meta charset=\"utf-8\">"));
    assert!(html.contains("<style>"));
    // Self-contained: nothing loaded from elsewhere.
    for bad in ["<link", "<script", "src=", "@import", "url(", "http://", "https://"] {
        let outside_svg_ns = html.replace("xmlns=\"http://www.w3.org/2000/svg\"", "");
        assert!(!outside_svg_ns.contains(bad), "found {bad}");
    }
    assert!(html.contains("<h2 id=\"setup\"><span class=\"secno\">1</span> Setup</h2>"));
    assert!(html.contains("<a href=\"#results\">Results</a>"), "table of contents");
    assert!(html.contains("<th colspan=\"2\">Pitch</th>"));
    assert!(html.contains("<td class=\"num\" title=\"1.881e-2\">0.01881</td>"));
    assert!(html.contains("class=\"num good\""));
    assert!(html.contains("<span class=\"label\">Table 1.</span> Errors"));
    assert!(html.contains("<figure id=\"fig-sine\">"));
    assert!(html.contains("<svg role=\"img\" aria-label=\"Figure 1. A sine.\""));
    assert!(html.contains("<span class=\"label\">Figure 1.</span> A sine."));
    assert!(html.contains("<aside class=\"note danger\" role=\"alert\">"));
    assert!(html.contains("<code>K_1</code>"));
    assert!(html.trim_end().ends_with("</html>"));
}

#[test]
fn figure_notes_appear_under_the_caption() {
    let mut r = Report::new("n");
    r.figure(
        &Figure::new("", "t", "y").series(Series::new("s", vec![0.0, 1.0, 2.0], vec![0.0, f64::NAN, 1.0])),
        "Cap.",
        None,
    )
    .unwrap();
    let html = r.to_html();
    assert!(html.contains("Plot note: series \u{201c}s\u{201d}: 1 non-finite point skipped"), "{html}");
}

#[test]
fn a_report_file_is_written_atomically() {
    let dir = tmpdir("atomic");
    let path = dir.join("report.html");
    let mut r = Report::new("first");
    r.write(&path).unwrap();
    assert!(fs::read_to_string(&path).unwrap().contains("<title>first</title>"));
    r.title = "second".into();
    r.write(&path).unwrap();
    assert!(fs::read_to_string(&path).unwrap().contains("<title>second</title>"));
    let names: Vec<_> = fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names, vec![std::ffi::OsString::from("report.html")], "no temporary file left");
    // A directory in the way fails without leaving anything behind.
    let blocked = dir.join("blocked");
    fs::create_dir(&blocked).unwrap();
    assert!(r.write(&blocked).is_err());
    assert_eq!(fs::read_dir(&dir).unwrap().count(), 2);
    assert!(r.write(&dir.join("missing-dir/report.html")).is_err());
    fs::remove_dir_all(&dir).unwrap();
}

/// A sample in the manner of the paper's sec. 4, to look at: stacked panels, a long series, a
/// histogram, tables, notes.
fn sample() -> Report {
    let dt = 1e-4;
    let n = 130_001;
    let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
    let trapezoid = |t: f64| {
        let p = t % 4.0;
        6.0 * if p < 1.0 {
            p
        } else if p < 2.0 {
            1.0
        } else if p < 3.0 {
            3.0 - p - 1.0 + 0.0
        } else {
            -(p - 3.0)
        }
        .clamp(-1.0, 1.0)
    };
    let rate: Vec<f64> = t.iter().map(|&t| trapezoid(t)).collect();
    let mut angle = vec![0.0; n];
    for i in 1..n {
        angle[i] = angle[i - 1] + rate[i] * dt;
    }
    let w = 6.0 * std::f64::consts::PI;
    let e_pi: Vec<f64> =
        t.iter().map(|&t| 0.2 * (w * t).sin() * (-0.05 * t).exp() + 0.01 * (50.0 * t).sin()).collect();
    let mut e_ftb: Vec<f64> = t.iter().map(|&t| 0.12 * (w * t + 0.4).sin() * (-0.05 * t).exp()).collect();
    e_ftb[80_000] = f64::NAN;

    let mut r = Report::new("Sample report: LOS stabilization, PI against FTB");
    r.subtitle("Toolkit sample with synthetic data; the numbers mean nothing.");
    r.section("Setup");
    r.para("The experiment follows sec. 4 of the paper: a trapezoidal rate command of `6 deg/s` on the pitch axis, base rates `p = q = r = 3 sin(6 pi t)` deg/s.");
    r.definitions([
        ("c1, c2", "1, 165"),
        ("T", "13 s"),
        ("d", "1 (bound on the integral of w'w)"),
        ("alpha", "0 (not stated by the paper; chosen here)"),
        ("Sensors", "two rate gyros, constant drift 15 deg/h"),
    ]);
    r.note(NoteKind::Info, "Unstated choices", vec!["The paper does not give alpha, the integration step or the friction model. This report states what was used.".into()]);
    r.section("Results");
    r.table(
        Table::new("Error integrals of the tracking error (paper's Table 2), rad/s units as in eq 56.")
            .header(vec![
                Cell::head("").rows(2),
                Cell::head("Pitch channel error").span(3),
                Cell::head("Yaw channel error").span(3),
            ])
            .header(
                ["PI", "FTB", "FTB/PI", "PI", "FTB", "FTB/PI"].iter().map(|l| Cell::head_num(*l)).collect(),
            )
            .row(vec![
                Cell::head("IAE (paper)"),
                Cell::num(0.01881).mark(Mark::Muted),
                Cell::num(0.01417).mark(Mark::Muted),
                Cell::num_sig(0.01417 / 0.01881, 3).mark(Mark::Muted),
                Cell::num(0.02393).mark(Mark::Muted),
                Cell::num(0.01086).mark(Mark::Muted),
                Cell::num_sig(0.01086 / 0.02393, 3).mark(Mark::Muted),
            ])
            .row(vec![
                Cell::head("IAE (this run)"),
                Cell::num(0.0201),
                Cell::num(0.0122).mark(Mark::Good),
                Cell::num_sig(0.607, 3),
                Cell::num(0.0311),
                Cell::num(0.0402).mark(Mark::Bad),
                Cell::num_sig(1.29, 3),
            ])
            .row(vec![
                Cell::head("ISE (paper)"),
                Cell::num(3.507e-5).mark(Mark::Muted),
                Cell::num(2.304e-5).mark(Mark::Muted),
                Cell::num_sig(2.304 / 3.507, 3).mark(Mark::Muted),
                Cell::num(5.9e-5).mark(Mark::Muted),
                Cell::num(1.321e-5).mark(Mark::Muted),
                Cell::num_sig(1.321 / 5.9, 3).mark(Mark::Muted),
            ])
            .note("Grey: the paper's values. Ratios below one favour FTB."),
    );
    let rate_panel = Panel::new("(a) command rate", "time (s)", "rate (deg/s)")
        .series(Series::new("command", t.clone(), rate).color(PALETTE[0]))
        .legend(Legend::Hidden);
    let angle_panel = Panel::new("(b) framework angle", "time (s)", "angle (deg)")
        .series(Series::new("angle", t.clone(), angle).color(PALETTE[2]))
        .legend(Legend::Hidden);
    r.figure(
        &Figure::stacked("", vec![rate_panel, angle_panel]).share_x(),
        "Command: rate input and the corresponding framework angle (cf. the paper's Fig. 3).",
        Some("fig-command"),
    )
    .unwrap();
    let err_a = Panel::new("(a) pitch tracking error", "time (s)", "error (deg/s)")
        .series(Series::new("PI", t.clone(), e_pi.clone()).color(PALETTE[1]))
        .series(Series::new("FTB", t.clone(), e_ftb.clone()).color(PALETTE[0]))
        .series(
            Series::new("PI matched", t.clone(), e_pi.iter().map(|v| 0.7 * v).collect())
                .color(PALETTE[2])
                .dash(Dash::Dashed),
        )
        .hline(0.2, "paper: max 0.2 deg/s", GREY)
        .y_range(Range::Symmetric);
    let err_b = Panel::new("(b) yaw coupling error", "time (s)", "error (deg/s)")
        .series(Series::new("PI", t.clone(), e_pi.iter().map(|v| 3.0 * v).collect()).color(PALETTE[1]))
        .series(Series::new("FTB", t.clone(), e_ftb).color(PALETTE[0]))
        .y_range(Range::Symmetric);
    r.figure(
        &Figure::stacked("", vec![err_a, err_b]).share_x(),
        "Pitch experiment: tracking and coupling errors, PI against FTB (cf. the paper's Fig. 4).",
        None,
    )
    .unwrap();
    let samples: Vec<f64> = (0..500).map(|i| 0.1 + 0.05 * ((i * 7919) % 500) as f64 / 500.0).collect();
    let (hp, notes) =
        Histogram::new(&samples, 25).panel("", "max |e| (deg/s)", "Monte-Carlo runs", PALETTE[5]);
    let hp = hp.vline(0.2, "paper's max", Rgb(180, 30, 30));
    r.figure(
        &Figure::stacked("", vec![hp]).size(960, 320),
        format!("Histogram sample. {}", notes.join(" ")),
        None,
    )
    .unwrap();
    r.section("Discussion");
    r.note(
        NoteKind::Warning,
        "Outside the design's assumptions",
        vec!["The integral of w'w over the run is 7.3, above d^2 = 1: the certificate promises nothing for this run.".into()],
    );
    r.para(format!("Number formats: {} {} {}.", sig(3.507e-5, 4), sig(0.01881, 4), sig(132.5956, 4)));
    r.blocks.push(Block::Pre("gimbal reproduce --out out/".into()));
    r.footer("gimbal 0.1.0, toolkit sample");
    r
}

#[test]
fn the_sample_report_renders() {
    let r = sample();
    let html = r.to_html();
    assert!(html.len() < 2_000_000, "{} bytes", html.len());
    assert_eq!(html.matches("<svg").count(), 3);
    if let Ok(p) = std::env::var("GIMBAL_REPORT_SAMPLE") {
        r.write(std::path::Path::new(&p)).unwrap();
        eprintln!("sample report written to {p}");
    }
}

#[test]
fn tables_render_as_aligned_text() {
    let t = Table::new("Table 2 of the paper")
        .header(vec![
            Cell::head("").rows(2),
            Cell::head("Pitch").span(2),
            Cell::head("Yaw channel error").span(2),
        ])
        .header(vec![
            Cell::head_num("PI"),
            Cell::head_num("FTB"),
            Cell::head_num("PI"),
            Cell::head_num("FTB"),
        ])
        .row(vec![
            Cell::head("IAE"),
            Cell::num(0.01881),
            Cell::num(0.01417),
            Cell::num(0.02393),
            Cell::num(0.01086),
        ])
        .row(vec![
            Cell::head("ISE"),
            Cell::num(3.507e-5),
            Cell::num(2.304e-5),
            Cell::num(5.9e-5),
            Cell::num(1.321e-5),
        ])
        .note("rad/s units");
    let text = t.to_text();
    // Columns line up: every number ends in the same column as its header.
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines[0], "Table 2 of the paper");
    let header_ends: Vec<usize> = ["PI", "FTB"].iter().map(|h| lines[2].find(h).unwrap() + h.len()).collect();
    let iae_end = lines[4].find("0.01881").unwrap() + "0.01881".len();
    let ise_end = lines[5].find("3.507e-5").unwrap() + "3.507e-5".len();
    assert_eq!(iae_end, ise_end);
    assert_eq!(header_ends[0], iae_end);
    assert!(lines[3].chars().all(|c| c == '-'));
    assert!(lines[1].contains("Pitch") && lines[1].contains("Yaw channel error"));
    assert_eq!(lines.last(), Some(&"rad/s units"));
    eprintln!("{text}");
}
