//! `gimbal verify`: the grid check and the Monte-Carlo runs of a design, sharded, written as CSV
//! tables with a manifest, and summarised (from the tables alone, so that a merge of shards gives
//! the same summary as a single run).
//!
//! Output directory:
//!
//! * `grid.csv`: one row per grid point of the scheduling box: `index, omega_ax, omega_ay,
//!   theta_deg, lmi_margin, max_real, lmi_holds, hurwitz`;
//! * `runs.csv`: one row per Monte-Carlo run: `index, run_seed, kind, plant, theta0_deg, x0_rx,
//!   energy_injected, energy_total, peak_w, max_xrx, ratio, t_at_max, theta_excursion_deg, covered,
//!   diverged, violation, description` (`ratio = max_t x'Rx / c2^2`);
//! * `manifest.json`: kind `verify`, the configuration hash, the shard, the tables, the settings;
//! * for a whole run (or a merge): `summary.json`, `ratio-histogram.svg`, `report.html`.

use super::grid::{GridResult, GridSettings, check_point, fixed_conditions, grid_points};
use super::monte_carlo::{LANES, McSettings, Prepared, RunResult};
use super::summary::{Summary, summarize};
use crate::error::{Error, Result};
use crate::float::fmt_f64;
use crate::shard::{Manifest, Shard, Table, TableInfo, config_hash, par_map_indexed};
use crate::synthesis::FtbDesign;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The grid table's file name.
pub(crate) const GRID_CSV: &str = "grid.csv";
/// The run table's file name.
pub(crate) const RUNS_CSV: &str = "runs.csv";
/// The summary's file name.
pub(crate) const SUMMARY_JSON: &str = "summary.json";
/// The kind written in manifests.
pub const KIND: &str = "verify";

/// Everything a verification is configured with besides the design.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VerifySettings {
    /// The Monte-Carlo settings.
    pub mc: McSettings,
    /// The grid density.
    pub grid: GridSettings,
}

/// The most Monte-Carlo runs one verification may ask for.
pub(crate) const MAX_RUNS: usize = 10_000_000;
/// The most grid points per side of the scheduling box (and of the theta range).
pub(crate) const MAX_GRID: usize = 1001;

impl VerifySettings {
    /// The settings of a request (`gimbal verify`'s flags, the Python package's arguments), each
    /// checked with an error naming its flag: `runs` in `1..=MAX_RUNS`, grid sides in
    /// `1..=MAX_GRID`, known disturbance kinds. The other Monte-Carlo settings are the defaults.
    #[allow(clippy::too_many_arguments)]
    pub fn checked(
        runs: usize,
        seed: u64,
        dt: f64,
        per_side: usize,
        theta_points: usize,
        plant: super::PlantSet,
        initial: super::InitialSet,
        kinds: &[String],
    ) -> Result<VerifySettings> {
        if runs == 0 || runs > MAX_RUNS {
            return Err(Error::input(None, "--runs", format!("must be in 1..={MAX_RUNS}, got {runs}")));
        }
        for (flag, n) in [("--grid", per_side), ("--theta-grid", theta_points)] {
            if n == 0 || n > MAX_GRID {
                return Err(Error::input(
                    None,
                    flag,
                    format!("must be in 1..={MAX_GRID} points per side, got {n}"),
                ));
            }
        }
        let kinds = kinds
            .iter()
            .map(|k| {
                super::DisturbanceKind::from_name(k.trim()).ok_or_else(|| {
                    Error::input(
                        None,
                        "--kinds",
                        format!("unknown kind `{k}` (sine, step, pulse, noise, worst-case)"),
                    )
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(VerifySettings {
            mc: McSettings { runs, seed, dt, initial, kinds, plant, ..McSettings::default() },
            grid: GridSettings { per_side, theta_points },
        })
    }
}

/// The header of `grid.csv`.
pub(crate) const GRID_HEADER: &str =
    "index,omega_ax,omega_ay,theta_deg,lmi_margin,max_real,lmi_holds,hurwitz";
/// The header of `runs.csv`.
pub const RUNS_HEADER: &str = "index,run_seed,kind,plant,theta0_deg,x0_rx,energy_injected,energy_total,peak_w,max_xrx,\
ratio,t_at_max,theta_excursion_deg,covered,diverged,violation,description";

fn b(v: bool) -> &'static str {
    if v { "1" } else { "0" }
}

/// The CSV row of a grid point.
pub(crate) fn grid_row(g: usize, r: &GridResult) -> String {
    format!(
        "{g},{},{},{},{},{},{},{}",
        fmt_f64(r.point.omega_ax),
        fmt_f64(r.point.omega_ay),
        fmt_f64(r.point.theta.to_degrees()),
        fmt_f64(r.lmi_margin),
        fmt_f64(r.max_real),
        b(r.lmi_margin > 0.0),
        b(r.max_real < 0.0)
    )
}

/// The CSV row of a run.
pub fn run_row(r: &RunResult, plant: &str) -> String {
    format!(
        "{},{},{},{plant},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        r.index,
        r.run_seed,
        r.kind.name(),
        fmt_f64(r.theta0.to_degrees()),
        fmt_f64(r.x0_rx),
        fmt_f64(r.energy_injected),
        fmt_f64(r.energy_total),
        fmt_f64(r.peak_w),
        fmt_f64(r.max_xrx),
        fmt_f64(r.ratio),
        fmt_f64(r.t_at_max),
        fmt_f64(r.theta_excursion.to_degrees()),
        b(r.covered),
        b(r.diverged),
        b(r.violation()),
        r.description.replace([',', '\n'], " ")
    )
}

fn mat_text(out: &mut String, name: &str, m: impl Iterator<Item = f64>) {
    let _ = write!(out, "{name}=");
    for v in m {
        out.push_str(&fmt_f64(v));
        out.push(' ');
    }
    out.push('\n');
}

/// The canonical text of a verification's configuration (hashed into the manifest): every number
/// of the target and the settings with [`fmt_f64`].
pub(crate) fn canonical(t: &FtbDesign, s: &VerifySettings) -> Result<String> {
    let cert = t.lyapunov()?;
    let mut c = String::new();
    let _ = writeln!(c, "form={:?} blend={:?}", t.model.form, t.scheduling);
    let _ = writeln!(c, "params={:?}", t.model.params);
    let bx = t.polytope.bounds;
    for v in [bx.omega_ax0, bx.omega_ay0, bx.theta.min, bx.theta.max, t.c1, t.c2, t.t, t.d, cert.alpha] {
        c.push_str(&fmt_f64(v));
        c.push(' ');
    }
    c.push('\n');
    for (j, k) in t.gains.iter().enumerate() {
        mat_text(&mut c, &format!("K{j}"), k.iter().copied());
    }
    mat_text(&mut c, "R", t.r.iter().copied());
    mat_text(&mut c, "Q1", cert.q1.iter().copied());
    mat_text(&mut c, "Q2", cert.q2.iter().copied());
    mat_text(&mut c, "lambdas", cert.lambdas.iter().copied());
    let m = &s.mc;
    let _ = writeln!(
        c,
        "runs={} seed={} dt={} initial={:?} kinds={:?} plant={:?} dist={:?} grid={:?}",
        m.runs,
        m.seed,
        fmt_f64(m.dt),
        m.initial,
        m.kinds,
        m.plant,
        m.disturbance,
        s.grid
    );
    Ok(c)
}

/// Every file a verification (or a shard of one) writes into its output directory.
pub fn output_plan(shard: Shard) -> crate::io::OutputPlan {
    let mut plan = crate::io::OutputPlan::new();
    let mut names = vec![GRID_CSV, RUNS_CSV, crate::shard::MANIFEST];
    if shard.is_whole() {
        names.extend([SUMMARY_JSON, super::plots::HISTOGRAM_SVG, super::plots::REPORT_HTML]);
    }
    for n in names {
        plan.add(n, format!("the verification's {n}")).expect("fixed names are distinct and valid");
    }
    plan
}

/// Memory of one grid point at the peak (its point, its row as text, the row in the table and in
/// the written CSV), bytes; measured: docs/robustness.md, "Resource estimates".
const GRID_POINT_BYTES: f64 = 400.0;
/// Memory of one Monte-Carlo run's row at the peak, bytes (as [`GRID_POINT_BYTES`]).
const RUN_ROW_BYTES: f64 = 700.0;
/// Memory of one integration step of one run in flight (its sampled disturbance, two f64, and
/// the lockstep copies), bytes.
const STEP_BYTES: f64 = 40.0;

/// The resource estimate of a verification (see [`crate::limits::Estimate`]): grid points,
/// Monte-Carlo rows and the runs in flight on `threads` threads, each of [`LANES`] runs of
/// `T / dt` steps.
pub fn estimate(
    target: &FtbDesign,
    s: &VerifySettings,
    shard: Shard,
    threads: usize,
) -> Result<crate::limits::Estimate> {
    use crate::limits::{Estimate, MAX_GRID_POINTS, MAX_MEMORY_BYTES};
    let [ax, ay, th] = target.polytope.bounds.sides();
    let n = |side: (f64, f64), k: usize| if side.1 > side.0 { k as f64 } else { 1.0 };
    let mut flags = Vec::new();
    let mut per_side_sides = 0;
    for (side, flag, k) in [
        (ax, "--grid", s.grid.per_side),
        (ay, "--grid", s.grid.per_side),
        (th, "--theta-grid", s.grid.theta_points),
    ] {
        if side.1 > side.0 {
            flags.push(format!("{flag} {k}"));
            if flag == "--grid" {
                per_side_sides += 1;
            }
        }
    }
    let points = n(ax, s.grid.per_side) * n(ay, s.grid.per_side) * n(th, s.grid.theta_points);
    let shard_share = |total: f64| (total / shard.count as f64).ceil();
    let theta_n = n(th, s.grid.theta_points);
    let fits_grid = if per_side_sides > 0 {
        let side = (MAX_GRID_POINTS / theta_n).powf(1.0 / per_side_sides as f64).floor();
        format!("--grid {side} fits with --theta-grid {}", s.grid.theta_points)
    } else {
        format!("--theta-grid {MAX_GRID_POINTS} fits")
    };
    let steps = (target.t / s.mc.dt).round().max(1.0);
    let in_flight = threads.max(1) as f64 * super::monte_carlo::LANES as f64;
    let run_rows = shard_share(s.mc.runs as f64);
    let step_budget = MAX_MEMORY_BYTES / 2.0 / (in_flight * STEP_BYTES);
    let min_dt = target.t / step_budget;
    let est = Estimate::new()
        .part(
            "grid points",
            if flags.is_empty() { "--grid".to_string() } else { flags.join(" x ") },
            points,
            (MAX_GRID_POINTS, "MAX_GRID_POINTS"),
            GRID_POINT_BYTES / shard.count as f64,
            fits_grid,
        )
        .part(
            "Monte-Carlo rows",
            format!("--runs {}", s.mc.runs),
            run_rows,
            (f64::INFINITY, "MAX_MEMORY_BYTES"),
            RUN_ROW_BYTES,
            format!(
                "at most {} runs fit (or split them with --shard I/N)",
                ((MAX_MEMORY_BYTES / 2.0) / RUN_ROW_BYTES).floor()
            ),
        )
        .part(
            "integration steps in memory",
            format!(
                "--dt {} with T = {} s on {} thread(s) of {} runs each",
                crate::float::fmt_f64(s.mc.dt),
                crate::float::fmt_f64(target.t),
                threads.max(1),
                super::monte_carlo::LANES
            ),
            in_flight * steps,
            (f64::INFINITY, "MAX_MEMORY_BYTES"),
            STEP_BYTES,
            format!(
                "--dt >= {} s fits (or fewer --threads)",
                crate::float::fmt_f64(crate::limits::round_up_3(min_dt))
            ),
        );
    Ok(est)
}

/// What a verification (or a shard of one) computed.
#[derive(Debug, Clone)]
pub struct VerifyOutput {
    /// The manifest written.
    pub manifest: Manifest,
    /// The grid table (this shard's rows).
    pub grid: Table,
    /// The run table (this shard's rows).
    pub runs: Table,
    /// The summary, for a whole run.
    pub summary: Option<Summary>,
}

/// Runs the grid check and the Monte-Carlo runs of `shard` and writes them into `out_dir` (which
/// must exist). A whole run (`1/1`) also writes the summary, the histogram and the report.
/// `label` turns on the progress bar (on a terminal).
pub fn run_verify(
    target: &FtbDesign,
    settings: &VerifySettings,
    shard: Shard,
    out_dir: &Path,
    label: Option<&str>,
) -> Result<VerifyOutput> {
    let prepared = Prepared::new(target, &settings.mc)?;
    let points = grid_points(target, &settings.grid);
    let grid_idx = shard.indices(points.len());
    let grid_results: Vec<Result<String>> = par_map_indexed(&grid_idx, label.map(|_| "grid"), |g| {
        Ok(grid_row(g, &check_point(target, &points[g])?))
    });
    let grid_rows =
        grid_idx.iter().copied().zip(grid_results).map(|(g, r)| r.map(|s| (g, s))).collect::<Result<_>>()?;
    let run_idx = shard.indices(settings.mc.runs);
    let plant = settings.mc.plant.name();
    let run_results: Vec<Result<String>> = run_rows_batched(&prepared, &run_idx, label, plant);
    let run_rows =
        run_idx.iter().copied().zip(run_results).map(|(g, r)| r.map(|s| (g, s))).collect::<Result<_>>()?;
    let grid = Table { header: GRID_HEADER.into(), rows: grid_rows };
    let runs = Table { header: RUNS_HEADER.into(), rows: run_rows };

    let mut manifest = Manifest::new(
        KIND,
        config_hash(KIND, &canonical(target, settings)?),
        shard,
        vec![
            TableInfo { file: GRID_CSV.into(), total: points.len() },
            TableInfo { file: RUNS_CSV.into(), total: settings.mc.runs },
        ],
    );
    manifest.settings = manifest_settings(target, settings)?;
    manifest.write_with_tables(out_dir, &[&grid, &runs])?;
    let summary = if shard.is_whole() { Some(finish(out_dir, &manifest, &grid, &runs)?) } else { None };
    Ok(VerifyOutput { manifest, grid, runs, summary })
}

/// The run rows of `indices`, in their order: batches of [`LANES`] runs in lockstep
/// ([`Prepared::run_batch`], bit-identical to one run at a time), the batches in parallel.
fn run_rows_batched(
    prepared: &Prepared,
    indices: &[usize],
    label: Option<&str>,
    plant: &str,
) -> Vec<Result<String>> {
    use rayon::prelude::*;
    let bar = crate::progress::bar(indices.len() as u64, label);
    let rows = indices
        .par_chunks(LANES)
        .flat_map_iter(|gs| {
            if crate::progress::check_cancel().is_err() {
                return gs.iter().map(|_| Err(crate::error::Error::Interrupted)).collect();
            }
            let rows: Vec<Result<String>> =
                prepared.run_batch(gs).into_iter().map(|r| r.map(|r| run_row(&r, plant))).collect();
            if let Some(b) = &bar {
                b.inc(gs.len() as u64);
            }
            rows
        })
        .collect();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    rows
}

fn manifest_settings(t: &FtbDesign, s: &VerifySettings) -> Result<BTreeMap<String, String>> {
    let mut m = BTreeMap::new();
    let fixed = fixed_conditions(t)?;
    m.insert("c1".into(), fmt_f64(t.c1));
    m.insert("c2".into(), fmt_f64(t.c2));
    m.insert("T".into(), fmt_f64(t.t));
    m.insert("d".into(), fmt_f64(t.d));
    m.insert("alpha".into(), fmt_f64(t.lyapunov()?.alpha));
    m.insert("c2_certified".into(), fmt_f64(fixed.c2_certified));
    for (k, (name, margin)) in fixed.margins.iter().enumerate() {
        m.insert(format!("fixed{k}"), format!("{name}|{}", fmt_f64(*margin)));
    }
    m.insert("form".into(), format!("{:?}", t.model.form).to_lowercase());
    m.insert("blend".into(), t.scheduling.name().into());
    m.insert("vertices".into(), t.polytope.len().to_string());
    m.insert("gimbal".into(), t.model.params.name.clone());
    m.insert("gimbal_hash".into(), t.model.params.param_hash());
    m.insert("controller".into(), "ftb (the design's gains, scheduled)".into());
    m.insert("scenario".into(), format!("monte-carlo on the {} plant", s.mc.plant.name()));
    m.insert("runs".into(), s.mc.runs.to_string());
    m.insert("seed".into(), s.mc.seed.to_string());
    m.insert("dt".into(), fmt_f64(s.mc.dt));
    m.insert("plant".into(), s.mc.plant.name().into());
    m.insert("initial".into(), format!("{:?}", s.mc.initial).to_lowercase());
    m.insert("kinds".into(), s.mc.kinds.iter().map(|k| k.name()).collect::<Vec<_>>().join(" "));
    m.insert("grid".into(), format!("{}x{}x{}", s.grid.per_side, s.grid.per_side, s.grid.theta_points));
    Ok(m)
}

/// Summarises the tables of a whole verification and writes `summary.json`, the histogram and the
/// report into `dir`.
pub fn finish(dir: &Path, manifest: &Manifest, grid: &Table, runs: &Table) -> Result<Summary> {
    let summary = summarize(manifest, grid, runs)?;
    let mut json = serde_json::to_string_pretty(&summary)
        .map_err(|e| Error::Numerical(format!("cannot serialise the summary: {e}")))?;
    json.push('\n');
    crate::io::write_atomic(&dir.join(SUMMARY_JSON), json.as_bytes())?;
    super::plots::write_verify_plots(dir, manifest, &summary, runs)?;
    Ok(summary)
}
