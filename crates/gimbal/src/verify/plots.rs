//! The histogram and the HTML report of a whole verification.

use super::summary::Summary;
use crate::error::{Error, Result};
use crate::float::{fmt_f64, parse_f64};
use crate::report::{Figure, Histogram, PALETTE, Report, Text};
use crate::shard::{Manifest, Table};
use std::path::Path;

/// The histogram's file name.
pub(crate) const HISTOGRAM_SVG: &str = "ratio-histogram.svg";
/// The report's file name.
pub(crate) const REPORT_HTML: &str = "report.html";

/// Writes `ratio-histogram.svg` (the distribution of `log10(max_t x'Rx / c2^2)` over the runs, the
/// bound at 0) and `report.html`.
pub(crate) fn write_verify_plots(dir: &Path, manifest: &Manifest, s: &Summary, runs: &Table) -> Result<()> {
    let c = runs.column("ratio").ok_or_else(|| Error::Numerical("runs.csv has no `ratio` column".into()))?;
    let logs: Vec<f64> = runs
        .records()
        .map(|(_, f)| f.get(c).and_then(|v| parse_f64(v)).unwrap_or(f64::NAN))
        .map(|r| if r > 0.0 { r.log10() } else { f64::NAN })
        .collect();
    let hist = Histogram::new(&logs, 40);
    let (panel, notes) = hist.panel(
        "",
        "log10( max over [0, T] of x'Rx / c2^2 )   (violation: > 0)",
        format!("{} runs", logs.len()),
        PALETTE[0],
    );
    let panel = panel.vline(0.0, "bound x'Rx = c2^2", PALETTE[1]);
    let fig = Figure::stacked(
        "Monte-Carlo runs on the nonlinear plant: peak x'Rx against the FTB bound",
        vec![panel],
    );
    let svg = fig.to_svg().map_err(|e| Error::Numerical(format!("histogram: {}", e.0)))?;
    crate::io::write_atomic(&dir.join(HISTOGRAM_SVG), svg.markup.as_bytes())?;

    let mut r = Report::new("FTB design verification");
    r.subtitle(Text::plain(format!(
        "verdict: {} | claimed c2 = {}, certified c2 (41) = {} | {} grid points, {} runs ({} covered)",
        s.verdict,
        fmt_f64(s.c2),
        fmt_f64(s.c2_certified),
        s.grid_points,
        s.runs,
        s.covered_runs
    )));
    r.section("Verdict");
    if s.reasons.is_empty() {
        r.para(Text::plain(
            "pass: (39)-(41) hold, Theta(p) < 0 at every grid point, no covered run exceeds c2^2.",
        ));
    } else {
        r.list(s.reasons.iter().map(|x| Text::plain(x.clone())));
    }
    r.section("Settings");
    r.list(manifest.settings.iter().map(|(k, v)| Text::plain(format!("{k} = {v}"))));
    r.section("Grid check");
    r.para(Text::plain(format!(
        "{} points; Theta(p) < 0 fails at {}; worst margin {} at omega_ax = {} rad/s, omega_ay = {} rad/s, theta = {} \
         deg; unstable frozen loops at {} points (largest real part {} 1/s).",
        s.grid_points,
        s.grid_lmi_failures,
        fmt_f64(s.grid_worst_margin),
        fmt_f64(s.grid_worst_point[0]),
        fmt_f64(s.grid_worst_point[1]),
        fmt_f64(s.grid_worst_point[2]),
        s.grid_hurwitz_failures,
        fmt_f64(s.grid_max_real)
    )));
    r.section("Monte-Carlo");
    let st = &s.ratio_all;
    r.para(Text::plain(format!(
        "max x'Rx / c2^2 over {} runs: min {}, median {}, p95 {}, p99 {}, max {}; largest sqrt(x'Rx) = {}. \
         Violations: {} covered, {} not covered.",
        st.count,
        fmt_f64(st.min),
        fmt_f64(st.median),
        fmt_f64(st.p95),
        fmt_f64(st.p99),
        fmt_f64(st.max),
        fmt_f64(s.max_state_norm),
        s.violations_covered,
        s.violations_uncovered
    )));
    let caption =
        if notes.is_empty() { Text::plain("Histogram of the runs.") } else { Text::plain(notes.join("; ")) };
    r.figure_svg(svg, caption, Some("histogram"));
    if !s.violations.is_empty() {
        r.section("Violations");
        r.list(s.violations.iter().take(200).map(|v| {
            Text::plain(format!(
                "run {} (seed {}), {}: ratio {}{}",
                v.index,
                v.run_seed,
                v.kind,
                fmt_f64(v.ratio),
                if v.covered { "" } else { " (not covered)" }
            ))
        }));
    }
    r.write(&dir.join(REPORT_HTML))
}
