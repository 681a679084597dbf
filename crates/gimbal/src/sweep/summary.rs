//! The summary and plots of a whole sweep, computed from `points.csv` alone.
//!
//! Points are grouped by every setting except c2 (one group per curve); within a group the points
//! are ordered by c2 and the paper's statement "a smaller c2 gives a bigger gain and a higher
//! bandwidth" is checked pair by pair over the consecutive feasible points: every place where it
//! does not hold is listed.
//!
//! Files: `summary.json`, `c2-bandwidth.svg` (rate bandwidth against c2), `c2-gain.svg` (rate
//! gains against c2), `c2-coupling.svg` (coupling IAE against c2, with experiments) and
//! `feasibility-alpha-c2.svg` (feasible and infeasible points in the (alpha, c2) plane, when both
//! vary).

use crate::error::{Error, Result};
use crate::float::parse_f64;
use crate::report::plot::Dash;
use crate::report::{Figure, Legend, PALETTE, Panel, Series};
use crate::shard::{Manifest, Table};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One place where the trade-off does not hold.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Break {
    /// The group (settings other than c2).
    pub group: String,
    /// Which figure: `gain` or `bandwidth_pitch` / `bandwidth_yaw`.
    pub figure: String,
    /// The smaller c2 of the pair.
    pub c2_low: f64,
    /// The larger c2 of the pair.
    pub c2_high: f64,
    /// The figure at `c2_low`.
    pub value_low: f64,
    /// The figure at `c2_high` (larger than at `c2_low`: the trade-off breaks).
    pub value_high: f64,
}

/// One curve of a sweep: the points of one group, ordered by c2.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupSummary {
    /// The group's settings, e.g. `alpha=0.2 T=13 ...`.
    pub group: String,
    /// Number of points.
    pub points: usize,
    /// Feasible points.
    pub feasible: usize,
    /// The smallest feasible c2 of the group (NaN: none).
    pub c2_min_feasible: f64,
    /// The largest infeasible c2 of the group (NaN: none).
    pub c2_max_infeasible: f64,
    /// Rate bandwidths (pitch, yaw) at the smallest feasible c2, Hz.
    pub bandwidth_at_min_c2: [f64; 2],
    /// Rate bandwidths (pitch, yaw) at the largest feasible c2, Hz.
    pub bandwidth_at_max_c2: [f64; 2],
    /// Largest `||K_j||` at the smallest and the largest feasible c2.
    pub gain_norm_range: [f64; 2],
    /// Whether the gain is non-increasing in c2 over the feasible points.
    pub monotone_gain: bool,
    /// Whether both bandwidths are non-increasing in c2 over the feasible points.
    pub monotone_bandwidth: bool,
    /// The smallest c2 at which the trade-off (gain or either bandwidth) first breaks: the
    /// statement holds on the feasible points below it (NaN: it never breaks).
    pub first_break_c2: f64,
}

/// The summary of a whole sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SweepSummary {
    /// The gimbal(s) of the sweep's points (names, space-separated).
    pub gimbal: String,
    /// Their [`crate::model::GimbalParams::param_hash`]es.
    pub gimbal_hash: String,
    /// The controller of every point.
    pub controller: String,
    /// The closed-loop experiments run (empty without `experiments = true`).
    pub scenario: String,
    /// Points.
    pub points: usize,
    /// Count per status.
    pub status: BTreeMap<String, usize>,
    /// One entry per group.
    pub groups: Vec<GroupSummary>,
    /// Every break of the trade-off (relative tolerance 1e-9).
    pub breaks: Vec<Break>,
}

/// The kind written in the manifests of sweeps.
pub const KIND_SWEEP: &str = "sweep";

/// The summary's file name.
pub(crate) const SUMMARY_JSON: &str = "summary.json";

struct Row {
    c2: f64,
    alpha: f64,
    feasible: bool,
    gain: f64,
    bw: [f64; 2],
    coupling: [f64; 2],
}

const GROUP_COLUMNS: [&str; 11] = [
    "c1",
    "alpha",
    "T",
    "d",
    "omega_ax0",
    "omega_ay0",
    "theta_min_deg",
    "theta_max_deg",
    "mode",
    "form",
    "scheduling",
];

fn col(t: &Table, name: &str) -> Result<usize> {
    t.column(name).ok_or_else(|| Error::Numerical(format!("points.csv has no `{name}` column")))
}

/// Summarises the table and writes `summary.json` and the plots into `dir`.
pub fn finish(dir: &Path, manifest: &Manifest, points: &Table) -> Result<SweepSummary> {
    let (mut summary, groups) = summarize(points)?;
    let text = |k: &str| manifest.settings.get(k).cloned().unwrap_or_default();
    (summary.gimbal, summary.gimbal_hash) = (text("gimbal"), text("gimbal_hash"));
    (summary.controller, summary.scenario) = (text("controller"), text("scenario"));
    let mut json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Numerical(format!("cannot serialise the summary: {e}")))?;
    json.push('\n');
    crate::io::write_atomic(&dir.join(SUMMARY_JSON), json.as_bytes())?;
    write_plots(dir, &groups)?;
    Ok(summary)
}

type Groups = Vec<(String, Vec<Row>)>;

fn summarize(points: &Table) -> Result<(SweepSummary, Groups)> {
    let gcols: Vec<usize> = GROUP_COLUMNS.iter().map(|c| col(points, c)).collect::<Result<_>>()?;
    let (c_c2, c_alpha, c_status, c_gain, c_bp, c_by) = (
        col(points, "c2")?,
        col(points, "alpha")?,
        col(points, "status")?,
        col(points, "gain_norm_max")?,
        col(points, "bandwidth_pitch_hz")?,
        col(points, "bandwidth_yaw_hz")?,
    );
    let c_cy = points.column("coupling_iae_yaw");
    let c_cp = points.column("coupling_iae_pitch");
    let num = |f: &[&str], k: usize| f.get(k).and_then(|s| parse_f64(s)).unwrap_or(f64::NAN);
    let mut status: BTreeMap<String, usize> = BTreeMap::new();
    let mut groups: BTreeMap<String, Vec<Row>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for (_, f) in points.records() {
        let st = f.get(c_status).copied().unwrap_or("");
        *status.entry(st.to_string()).or_default() += 1;
        let key = GROUP_COLUMNS
            .iter()
            .zip(&gcols)
            .map(|(n, &k)| format!("{n}={}", f.get(k).copied().unwrap_or("")))
            .collect::<Vec<_>>()
            .join(" ");
        if !groups.contains_key(&key) {
            order.push(key.clone());
        }
        groups.entry(key).or_default().push(Row {
            c2: num(&f, c_c2),
            alpha: num(&f, c_alpha),
            feasible: st == "feasible",
            gain: num(&f, c_gain),
            bw: [num(&f, c_bp), num(&f, c_by)],
            coupling: [
                c_cy.map(|k| num(&f, k)).unwrap_or(f64::NAN),
                c_cp.map(|k| num(&f, k)).unwrap_or(f64::NAN),
            ],
        });
    }
    let mut out_groups = Vec::new();
    let mut breaks = Vec::new();
    let mut ordered: Groups = Vec::new();
    for key in order {
        let mut rows = groups.remove(&key).unwrap_or_default();
        rows.sort_by(|a, b| a.c2.total_cmp(&b.c2));
        let feas: Vec<&Row> = rows.iter().filter(|r| r.feasible).collect();
        let breaks_before = breaks.len();
        let mut monotone_gain = true;
        let mut monotone_bw = true;
        let worse = |lo: f64, hi: f64| hi > lo * (1.0 + 1e-9) + 1e-300;
        for w in feas.windows(2) {
            let (a, b) = (w[0], w[1]);
            if worse(a.gain, b.gain) {
                monotone_gain = false;
                breaks.push(Break {
                    group: key.clone(),
                    figure: "gain".into(),
                    c2_low: a.c2,
                    c2_high: b.c2,
                    value_low: a.gain,
                    value_high: b.gain,
                });
            }
            for (ch, name) in [(0, "bandwidth_pitch"), (1, "bandwidth_yaw")] {
                if worse(a.bw[ch], b.bw[ch]) {
                    monotone_bw = false;
                    breaks.push(Break {
                        group: key.clone(),
                        figure: name.into(),
                        c2_low: a.c2,
                        c2_high: b.c2,
                        value_low: a.bw[ch],
                        value_high: b.bw[ch],
                    });
                }
            }
        }
        let c2_min_feasible = feas.first().map(|r| r.c2).unwrap_or(f64::NAN);
        let first_break_c2 = breaks[breaks_before..].iter().map(|b| b.c2_low).fold(f64::NAN, f64::min);
        out_groups.push(GroupSummary {
            group: key.clone(),
            points: rows.len(),
            feasible: feas.len(),
            c2_min_feasible,
            c2_max_infeasible: rows.iter().filter(|r| !r.feasible).map(|r| r.c2).fold(f64::NAN, f64::max),
            bandwidth_at_min_c2: feas.first().map(|r| r.bw).unwrap_or([f64::NAN; 2]),
            bandwidth_at_max_c2: feas.last().map(|r| r.bw).unwrap_or([f64::NAN; 2]),
            gain_norm_range: [
                feas.first().map(|r| r.gain).unwrap_or(f64::NAN),
                feas.last().map(|r| r.gain).unwrap_or(f64::NAN),
            ],
            monotone_gain,
            monotone_bandwidth: monotone_bw,
            first_break_c2,
        });
        ordered.push((key, rows));
    }
    let summary = SweepSummary {
        gimbal: String::new(),
        gimbal_hash: String::new(),
        controller: String::new(),
        scenario: String::new(),
        points: points.rows.len(),
        status,
        groups: out_groups,
        breaks,
    };
    Ok((summary, ordered))
}

/// Whether c2 spans more than a decade (then plotted as log10 c2).
fn log_axis(groups: &Groups) -> bool {
    let (lo, hi) = groups
        .iter()
        .flat_map(|(_, r)| r.iter().map(|r| r.c2))
        .filter(|v| *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    hi > 10.0 * lo
}

fn short(group: &str, groups: &Groups) -> String {
    // Only the settings that differ between groups.
    if groups.len() <= 1 {
        return "feasible points".into();
    }
    let parts: Vec<&str> = group.split(' ').collect();
    let varying: Vec<usize> = (0..parts.len())
        .filter(|&i| groups.iter().any(|(g, _)| g.split(' ').nth(i) != Some(parts[i])))
        .collect();
    varying.iter().map(|&i| parts[i]).collect::<Vec<_>>().join(" ")
}

fn write_svg(dir: &Path, name: &str, fig: &Figure) -> Result<()> {
    let svg = fig.to_svg().map_err(|e| Error::Numerical(format!("plot {name}: {}", e.0)))?;
    crate::io::write_atomic(&dir.join(name), svg.markup.as_bytes())
}

fn write_plots(dir: &Path, groups: &Groups) -> Result<()> {
    let log = log_axis(groups);
    let xs =
        |rows: &[Row]| -> Vec<f64> { rows.iter().map(|r| if log { r.c2.log10() } else { r.c2 }).collect() };
    let x_label = if log { "log10 c2" } else { "c2" };
    let feasible_only = |rows: &[Row], f: &dyn Fn(&Row) -> f64| -> Vec<f64> {
        rows.iter().map(|r| if r.feasible { f(r) } else { f64::NAN }).collect()
    };
    let mut pitch = Panel::new("(a) pitch", x_label, "rate bandwidth (Hz)").legend(Legend::Above);
    let mut yaw = Panel::new("(b) yaw", x_label, "rate bandwidth (Hz)").legend(Legend::Above);
    let mut gain = Panel::new("", x_label, "largest ||K_j|| (N m s/rad)").legend(Legend::Above);
    let mut cy =
        Panel::new("(a) yaw coupling while pitch tracks", x_label, "IAE (rad)").legend(Legend::Above);
    let mut cp =
        Panel::new("(b) pitch coupling while yaw tracks", x_label, "IAE (rad)").legend(Legend::Above);
    let mut any_coupling = false;
    for (i, (key, rows)) in groups.iter().enumerate() {
        let name = short(key, groups);
        let color = PALETTE[i % PALETTE.len()];
        let x = xs(rows);
        pitch = pitch
            .series(Series::new(name.clone(), x.clone(), feasible_only(rows, &|r| r.bw[0])).color(color));
        yaw =
            yaw.series(Series::new(name.clone(), x.clone(), feasible_only(rows, &|r| r.bw[1])).color(color));
        gain =
            gain.series(Series::new(name.clone(), x.clone(), feasible_only(rows, &|r| r.gain)).color(color));
        if rows.iter().any(|r| r.coupling[0].is_finite()) {
            any_coupling = true;
            cy = cy.series(
                Series::new(name.clone(), x.clone(), feasible_only(rows, &|r| r.coupling[0])).color(color),
            );
            cp = cp.series(
                Series::new(name.clone(), x.clone(), feasible_only(rows, &|r| r.coupling[1])).color(color),
            );
        }
    }
    write_svg(
        dir,
        "c2-bandwidth.svg",
        &Figure::stacked("Rate bandwidth against c2 (worst vertex; gaps: infeasible)", vec![pitch, yaw])
            .share_x(),
    )?;
    write_svg(dir, "c2-gain.svg", &Figure::stacked("Largest vertex gain against c2", vec![gain]))?;
    if any_coupling {
        write_svg(
            dir,
            "c2-coupling.svg",
            &Figure::stacked("Coupling IAE of the paper's experiments against c2", vec![cy, cp]).share_x(),
        )?;
    }
    let alphas: Vec<f64> = {
        let mut v: Vec<f64> = groups.iter().flat_map(|(_, r)| r.iter().map(|r| r.alpha)).collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    if alphas.len() > 1 {
        let pts: Vec<(f64, f64, bool)> = groups
            .iter()
            .flat_map(|(_, r)| r.iter().map(|r| (r.alpha, if log { r.c2.log10() } else { r.c2 }, r.feasible)))
            .collect();
        let svg = feasibility_map(&pts, x_label)?;
        crate::io::write_atomic(&dir.join("feasibility-alpha-c2.svg"), svg.as_bytes())?;
    }
    Ok(())
}

/// A scatter of feasible (filled green) and infeasible (open red) points in the (alpha, c2) plane,
/// drawn by the report's plot toolkit.
pub(crate) fn feasibility_map(pts: &[(f64, f64, bool)], y_label: &str) -> Result<String> {
    let pick = |ok: bool| -> (Vec<f64>, Vec<f64>) {
        pts.iter().filter(|p| p.2 == ok && p.0.is_finite() && p.1.is_finite()).map(|p| (p.0, p.1)).unzip()
    };
    let (fx, fy) = pick(true);
    let (ix, iy) = pick(false);
    let fig = Figure::new("Feasible region in (alpha, c2)", "alpha (1/s)", y_label)
        .series(Series::new("feasible", fx, fy).color(PALETTE[2]).dash(Dash::Markers))
        .series(Series::new("infeasible", ix, iy).color(PALETTE[1]).dash(Dash::OpenMarkers));
    let svg =
        fig.to_svg().map_err(|e| Error::Numerical(format!("plot feasibility-alpha-c2.svg: {}", e.0)))?;
    Ok(svg.markup)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: &[(f64, &str, f64, f64)]) -> Table {
        let header = "index,c1,c2,alpha,T,d,omega_ax0,omega_ay0,theta_min_deg,theta_max_deg,mode,form,scheduling,status,\
                      gain_norm_max,bandwidth_pitch_hz,bandwidth_yaw_hz";
        let rows = rows
            .iter()
            .enumerate()
            .map(|(i, (c2, st, g, bw))| {
                (i, format!("{i},1,{c2},0.2,13,1,0.5,0.5,20,20,feasibility,paper,exact,{st},{g},{bw},{bw}"))
            })
            .collect();
        Table { header: header.into(), rows }
    }

    #[test]
    fn breaks_and_boundary_are_found() {
        let t = table(&[
            (2.0, "infeasible", f64::NAN, f64::NAN),
            (4.0, "feasible", 50.0, 20.0),
            (8.0, "feasible", 5.0, 2.0),
            (16.0, "feasible", 2.0, 0.5),
            (32.0, "feasible", 4.0, 0.4),
        ]);
        let (s, _) = summarize(&t).unwrap();
        let g = &s.groups[0];
        assert_eq!(g.c2_min_feasible, 4.0);
        assert_eq!(g.c2_max_infeasible, 2.0);
        assert!(!g.monotone_gain && g.monotone_bandwidth);
        assert_eq!(g.first_break_c2, 16.0);
        assert_eq!(s.breaks.len(), 1);
        assert_eq!(s.status["feasible"], 4);
    }
}
