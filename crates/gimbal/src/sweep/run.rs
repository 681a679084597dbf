//! `gimbal sweep`: every point of a sweep file through the synthesis, the certificate, the
//! frozen-vertex figures and, optionally, the paper's closed-loop experiments; one CSV row per
//! point, sharded, and summarised with plots from the CSV alone (so a merge of shards gives the
//! same summary as a single run).
//!
//! `points.csv` columns (SI units; angles in deg where the name says so):
//!
//! * the resolved settings: `index, c1, c2, alpha, T, d, omega_ax0, omega_ay0, theta_min_deg,
//!   theta_max_deg, mode, form, scheduling`;
//! * `status`: `feasible` (certified: the vertex LMIs and their independent check hold, and over
//!   a theta range also the grid check of `gimbal verify`, as `gimbal design` requires),
//!   `infeasible` (the LMIs have no solution), `numerical` (solver or certificate failure, or a
//!   grid check that fails: `not certified: ... the grid check of gimbal verify fails at N of M
//!   points`), `error` (anything else), and `message` for the latter three;
//! * the design: `c2_certified` (the c2 the certificate holds with: the configured one, or the
//!   optimised one in `min-c2` mode), `c2_lmi` (the smallest c2 that (41) admits with the
//!   certificate's lambdas), `c2_lyapunov` (the bound the Lyapunov certificate proves directly), `alpha_used`, `min_margin`, `gain_norm_max` (largest
//!   `||K_j||_2`), `k_pitch_rate_mean`, `k_yaw_rate_mean` (mean over the vertices of `-K_j[0][1]`
//!   and `-K_j[1][3]`, the rate gains, N m s/rad);
//! * the frozen-vertex figures (worst vertex for each, see `super::figures`):
//!   `bandwidth_pitch_hz`, `bandwidth_yaw_hz` (smallest), `rejection_db` (largest), `min_damping`,
//!   `max_real`, `settling_pitch_s`, `settling_yaw_s` (largest);
//! * with `figures.experiments = true`, the paper's experiments (paper-pitch, paper-yaw, the full
//!   plant with Coulomb friction and cable, base motion p = q = r = 3 sin(6 pi t) deg/s):
//!   `iae_pitch, ise_pitch` (pitch tracking), `iae_yaw, ise_yaw` (yaw tracking),
//!   `coupling_iae_yaw, coupling_ise_yaw` (yaw error while pitch tracks),
//!   `coupling_iae_pitch, coupling_ise_pitch` (pitch error while yaw tracks), rad and rad^2/s.

use super::figures::{Figures, figures};
use crate::config::design::{DesignFile, DesignSetup};
use crate::config::sweep::Sweep;
use crate::error::{Error, Result};
use crate::float::fmt_f64;
use crate::shard::{Manifest, Shard, Table, TableInfo, config_hash, par_map_indexed};
use crate::synthesis::result::Design;
use nalgebra::{Matrix2x4, Matrix4, Matrix4x2};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The point table's file name.
pub(crate) const POINTS_CSV: &str = "points.csv";
/// The kind written in manifests.
pub(crate) const KIND: &str = super::summary::KIND_SWEEP;

const SETTINGS_COLUMNS: &str = "index,c1,c2,alpha,T,d,omega_ax0,omega_ay0,theta_min_deg,theta_max_deg,mode,form,scheduling,status,message";
const DESIGN_COLUMNS: &str = "c2_certified,c2_lmi,c2_lyapunov,alpha_used,min_margin,gain_norm_max,k_pitch_rate_mean,\
k_yaw_rate_mean,bandwidth_pitch_hz,bandwidth_yaw_hz,rejection_db,min_damping,max_real,settling_pitch_s,settling_yaw_s";
const EXPERIMENT_COLUMNS: &str = "iae_pitch,ise_pitch,iae_yaw,ise_yaw,coupling_iae_yaw,coupling_ise_yaw,\
coupling_iae_pitch,coupling_ise_pitch";

/// The header of `points.csv` for a sweep with or without experiments.
pub(crate) fn header(experiments: bool) -> String {
    let mut h = format!("{SETTINGS_COLUMNS},{DESIGN_COLUMNS}");
    if experiments {
        h.push(',');
        h.push_str(EXPERIMENT_COLUMNS);
    }
    h
}

/// Resolves every point of a sweep into a design problem, once, before any work: an invalid point
/// is an error naming its index and settings.
pub(crate) fn resolve_points(sweep: &Sweep) -> Result<Vec<DesignSetup>> {
    (0..sweep.points.len())
        .map(|g| {
            let table = sweep.design_table(g);
            // Only [base] can hold an unknown or mistyped key (the axes are typed): say so, with
            // the did-you-mean of the other input files.
            let file: DesignFile =
                toml::Value::Table(table).try_into().map_err(|e: toml::de::Error| Error::Parse {
                    file: sweep.source.clone().unwrap_or_else(|| "sweep".into()),
                    message: crate::config::describe_value_error("base", e.message()),
                })?;
            file.resolve(sweep.source.as_deref(), Some(&sweep.base_dir)).map_err(|e| match e {
                Error::Input { file, field, reason } => Error::Input {
                    file,
                    field: format!("point {g} ({}): {field}", sweep.points[g].describe()),
                    reason,
                },
                other => other,
            })
        })
        .collect()
}

/// `||K||_2` of a 2 x 4 gain: the square root of the largest eigenvalue of the 2 x 2 `K K'`.
pub(crate) fn spectral_norm(k: &Matrix2x4<f64>) -> f64 {
    let m = k * k.transpose();
    let (a, b, d) = (m[(0, 0)], m[(0, 1)], m[(1, 1)]);
    (0.5 * (a + d) + (0.25 * (a - d) * (a - d) + b * b).sqrt()).max(0.0).sqrt()
}

fn clean(msg: &str) -> String {
    msg.replace([',', '\n', '\r'], " ")
}

fn rows_to<const R: usize, const C: usize>(rows: &[Vec<f64>]) -> nalgebra::SMatrix<f64, R, C> {
    nalgebra::SMatrix::<f64, R, C>::from_fn(|i, j| {
        rows.get(i).and_then(|r| r.get(j)).copied().unwrap_or(f64::NAN)
    })
}

/// The worst-vertex aggregate of the frozen-vertex figures of a design.
pub(crate) fn design_figures(d: &Design, rejection_hz: f64) -> Figures {
    let mut agg = Figures {
        bandwidth_pitch_hz: f64::INFINITY,
        bandwidth_yaw_hz: f64::INFINITY,
        rejection_db: f64::NEG_INFINITY,
        min_damping: f64::INFINITY,
        max_real: f64::NEG_INFINITY,
        settling_pitch_s: f64::NEG_INFINITY,
        settling_yaw_s: f64::NEG_INFINITY,
    };
    let nan_min = |a: f64, b: f64| if a.is_nan() || b.is_nan() { f64::NAN } else { a.min(b) };
    let nan_max = |a: f64, b: f64| if a.is_nan() || b.is_nan() { f64::NAN } else { a.max(b) };
    for (v, k) in d.vertices.iter().zip(&d.gains) {
        let a: Matrix4<f64> = rows_to(&v.a);
        let b: Matrix4x2<f64> = rows_to(&v.b);
        let g: Matrix4x2<f64> = rows_to(&v.g);
        let k: Matrix2x4<f64> = rows_to(k);
        let f = figures(&a, &b, &g, &k, rejection_hz);
        agg.bandwidth_pitch_hz = nan_min(agg.bandwidth_pitch_hz, f.bandwidth_pitch_hz);
        agg.bandwidth_yaw_hz = nan_min(agg.bandwidth_yaw_hz, f.bandwidth_yaw_hz);
        agg.rejection_db = nan_max(agg.rejection_db, f.rejection_db);
        agg.min_damping = nan_min(agg.min_damping, f.min_damping);
        agg.max_real = nan_max(agg.max_real, f.max_real);
        agg.settling_pitch_s = nan_max(agg.settling_pitch_s, f.settling_pitch_s);
        agg.settling_yaw_s = nan_max(agg.settling_yaw_s, f.settling_yaw_s);
    }
    agg
}

/// The paper's two experiments with a design's scheduled controller: `[iae_pitch, ise_pitch,
/// iae_yaw, ise_yaw, coupling_iae_yaw, coupling_ise_yaw, coupling_iae_pitch, coupling_ise_pitch]`.
pub(crate) fn experiment_metrics(d: &Design) -> Result<[f64; 8]> {
    use crate::control::{Channel, ScheduledStateFeedback};
    let ctrl = ScheduledStateFeedback::new("ftb", d.gain_matrices(), d.polytope()?, d.settings.scheduling)?;
    let theta_mid = 0.5 * (d.settings.theta_min + d.settings.theta_max);
    let mut out = [f64::NAN; 8];
    for (k, ch) in [Channel::Pitch, Channel::Yaw].into_iter().enumerate() {
        let mut exp = crate::sim::experiments::paper_experiment(ch);
        // the paper's command, base motion and sensors, on the gimbal the design was made for
        exp.scenario.gimbal.params = d.settings.gimbal_params.clone();
        exp.scenario.initial[crate::model::THETA] = theta_mid;
        exp.certificate = None;
        // only the metrics are used, and they see every step whatever the stride: the trajectory
        // keeps its first and last rows, not 13,000
        let t = exp.scenario.timing;
        exp.scenario.timing = crate::sim::Timing::new(t.duration(), t.dt(), t.steps())?;
        let run = crate::sim::closed_loop::run_experiment(&exp, &ctrl)?;
        let m = &run.metrics;
        let tr = m.channel(ch);
        let co = m.channel(ch.other());
        out[2 * k] = tr.iae;
        out[2 * k + 1] = tr.ise;
        out[4 + 2 * k] = co.iae;
        out[4 + 2 * k + 1] = co.ise;
    }
    Ok(out)
}

/// Evaluates point `g` and returns its CSV row.
pub(crate) fn point_row(g: usize, setup: &DesignSetup, sweep: &Sweep) -> String {
    let s = &setup.spec;
    let b = &setup.bounds;
    let mut row = String::new();
    let _ = write!(row, "{g}");
    for v in [
        s.c1,
        s.c2,
        s.alpha,
        s.t,
        s.d,
        b.omega_ax0,
        b.omega_ay0,
        b.theta.min.to_degrees(),
        b.theta.max.to_degrees(),
    ] {
        row.push(',');
        row.push_str(&fmt_f64(v));
    }
    let _ = write!(
        row,
        ",{},{},{}",
        setup.options.mode.name(),
        format!("{:?}", setup.form).to_lowercase(),
        setup.options.scheduling.name()
    );
    let n_design = DESIGN_COLUMNS.split(',').count();
    let n_exp = if sweep.figures.experiments { EXPERIMENT_COLUMNS.split(',').count() } else { 0 };
    let empty = |row: &mut String, n: usize| {
        for _ in 0..n {
            row.push(',');
        }
    };
    // One verdict with `gimbal design` and `gimbal verify`: over a theta range a design is
    // certified only if the grid check of `gimbal verify` passes too (else `numerical`, saying so).
    let designed =
        crate::synthesis::design(setup).and_then(|d| crate::verify::grid::confirm_certificate(&d).map(|_| d));
    match designed {
        Ok(d) => {
            row.push_str(",feasible,");
            let c = &d.certificate;
            let gains = d.gain_matrices();
            let gmax = gains.iter().map(spectral_norm).fold(0.0, f64::max);
            let n = gains.len().max(1) as f64;
            let kp = gains.iter().map(|k| -k[(0, 1)]).sum::<f64>() / n;
            let ky = gains.iter().map(|k| -k[(1, 3)]).sum::<f64>() / n;
            let f = design_figures(&d, sweep.figures.rejection_hz);
            for v in [
                c.c2,
                c.c2_lmi,
                c.c2_lyapunov,
                d.settings.alpha,
                c.min_margin,
                gmax,
                kp,
                ky,
                f.bandwidth_pitch_hz,
                f.bandwidth_yaw_hz,
                f.rejection_db,
                f.min_damping,
                f.max_real,
                f.settling_pitch_s,
                f.settling_yaw_s,
            ] {
                row.push(',');
                row.push_str(&fmt_f64(v));
            }
            if sweep.figures.experiments {
                match experiment_metrics(&d) {
                    Ok(m) => {
                        for v in m {
                            row.push(',');
                            row.push_str(&fmt_f64(v));
                        }
                    }
                    Err(_) => empty(&mut row, n_exp),
                }
            }
        }
        Err(e) => {
            let status = match &e {
                Error::Infeasible(_) => "infeasible",
                Error::Numerical(_) => "numerical",
                _ => "error",
            };
            let _ = write!(row, ",{status},{}", clean(&e.to_string()));
            empty(&mut row, n_design + n_exp);
        }
    }
    row
}

fn canonical(sweep: &Sweep, setups: &[DesignSetup]) -> String {
    let mut c = String::new();
    let _ = writeln!(
        c,
        "figures={:?} rejection={}",
        sweep.figures.experiments,
        fmt_f64(sweep.figures.rejection_hz)
    );
    for s in setups {
        let _ = writeln!(c, "{:?}|{:?}|{:?}|{:?}|{:?}", s.params, s.form, s.bounds, s.spec, s.options);
    }
    c
}

/// What a sweep (or a shard) computed.
#[derive(Debug, Clone)]
pub struct SweepOutput {
    /// The manifest written.
    pub manifest: Manifest,
    /// This shard's rows.
    pub points: Table,
    /// The summary of a whole sweep.
    pub summary: Option<super::summary::SweepSummary>,
}

/// Every file a sweep (or a shard of one) may write into its output directory (the figures only
/// for a whole sweep, some only when the points ask for them).
pub fn output_plan(shard: Shard) -> crate::io::OutputPlan {
    let mut plan = crate::io::OutputPlan::new();
    let mut names = vec![POINTS_CSV, crate::shard::MANIFEST];
    if shard.is_whole() {
        names.extend([
            super::summary::SUMMARY_JSON,
            "c2-bandwidth.svg",
            "c2-gain.svg",
            "c2-coupling.svg",
            "feasibility-alpha-c2.svg",
        ]);
    }
    for n in names {
        plan.add(n, format!("the sweep's {n}")).expect("fixed names are distinct and valid");
    }
    plan
}

/// Runs the points of `shard` and writes `points.csv` and the manifest into `out_dir` (which
/// must exist); a whole sweep also writes the summary and the plots.
pub fn run_sweep(sweep: &Sweep, shard: Shard, out_dir: &Path, label: Option<&str>) -> Result<SweepOutput> {
    let setups = resolve_points(sweep)?;
    let idx = shard.indices(setups.len());
    let rows = par_map_indexed(&idx, label, |g| point_row(g, &setups[g], sweep));
    let points =
        Table { header: header(sweep.figures.experiments), rows: idx.iter().copied().zip(rows).collect() };
    let mut manifest = Manifest::new(
        KIND,
        config_hash(KIND, &canonical(sweep, &setups)),
        shard,
        vec![TableInfo { file: POINTS_CSV.into(), total: setups.len() }],
    );
    let mut settings = BTreeMap::new();
    settings.insert("name".to_string(), sweep.name.clone());
    settings.insert("points".to_string(), setups.len().to_string());
    settings.insert(
        "grid".to_string(),
        sweep.grid_axes.iter().map(|(n, k)| format!("{n}:{k}")).collect::<Vec<_>>().join(" "),
    );
    settings.insert("rejection_hz".to_string(), fmt_f64(sweep.figures.rejection_hz));
    settings.insert("experiments".to_string(), sweep.figures.experiments.to_string());
    let mut gimbals: Vec<&crate::model::GimbalParams> = Vec::new();
    for s in &setups {
        if !gimbals.iter().any(|g| g.same_plant(&s.params) && g.name == s.params.name) {
            gimbals.push(&s.params);
        }
    }
    settings
        .insert("gimbal".to_string(), gimbals.iter().map(|g| g.name.as_str()).collect::<Vec<_>>().join(" "));
    settings.insert(
        "gimbal_hash".to_string(),
        gimbals.iter().map(|g| g.param_hash()).collect::<Vec<_>>().join(" "),
    );
    settings.insert("controller".to_string(), "ftb (each point's design, scheduled)".to_string());
    if sweep.figures.experiments {
        settings.insert("scenario".to_string(), "paper-pitch paper-yaw (on the sweep's gimbal)".to_string());
    }
    manifest.settings = settings;
    manifest.write_with_tables(out_dir, &[&points])?;
    let summary =
        if shard.is_whole() { Some(super::summary::finish(out_dir, &manifest, &points)?) } else { None };
    Ok(SweepOutput { manifest, points, summary })
}
