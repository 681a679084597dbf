//! The summary of a whole verification, from its grid and run tables (and a manifest's settings):
//! the verdict, the fixed conditions, the grid's failures and the distribution of the runs.

use crate::error::{Error, Result};
use crate::float::fmt_f64;
use crate::shard::{Manifest, Table};
use serde::Serialize;

/// Distribution figures of a sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Stats {
    /// Number of samples.
    pub count: usize,
    /// Smallest.
    pub min: f64,
    /// Median.
    pub median: f64,
    /// 95th percentile (nearest rank).
    pub p95: f64,
    /// 99th percentile (nearest rank).
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Stats {
    /// The figures of `v` (NaN for an empty sample; infinities count as the largest values).
    pub(crate) fn of(v: &[f64]) -> Stats {
        let mut s: Vec<f64> = v.iter().copied().filter(|x| !x.is_nan()).collect();
        s.sort_by(f64::total_cmp);
        let q = |p: f64| -> f64 {
            if s.is_empty() {
                f64::NAN
            } else {
                let k = ((p * s.len() as f64).ceil() as usize).clamp(1, s.len());
                s[k - 1]
            }
        };
        Stats {
            count: s.len(),
            min: s.first().copied().unwrap_or(f64::NAN),
            median: q(0.5),
            p95: q(0.95),
            p99: q(0.99),
            max: s.last().copied().unwrap_or(f64::NAN),
        }
    }
}

/// One violating run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Violation {
    /// Global run index (replay it alone with `gimbal verify ... --only INDEX` and the same seed).
    pub index: usize,
    /// The run's 64-bit seed.
    pub run_seed: u64,
    /// Disturbance kind.
    pub kind: String,
    /// `max x'Rx / c2^2` (inf: diverged).
    pub ratio: f64,
    /// Whether the run is in the class the theory covers.
    pub covered: bool,
}

/// The summary of a whole verification.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The gimbal of the design (its name), the plant of every run.
    pub gimbal: String,
    /// [`crate::model::GimbalParams::param_hash`] of that gimbal.
    pub gimbal_hash: String,
    /// The controller verified.
    pub controller: String,
    /// The scenario of the runs.
    pub scenario: String,
    /// `pass` when the grid check, (39)-(41) and every covered run hold; `fail` otherwise.
    pub verdict: String,
    /// Why it failed, for a person.
    pub reasons: Vec<String>,
    /// The claimed c2.
    pub c2: f64,
    /// The smallest c2 (41) admits with the certificate's lambdas.
    pub c2_certified: f64,
    /// (39)-(41): name and margin.
    pub fixed_conditions: Vec<(String, f64)>,
    /// Grid points checked.
    pub grid_points: usize,
    /// Grid points where `Theta(p) < 0` fails.
    pub grid_lmi_failures: usize,
    /// Grid points with an unstable frozen closed loop.
    pub grid_hurwitz_failures: usize,
    /// The worst grid point for the LMI: `[omega_ax, omega_ay, theta_deg]` and margin.
    pub grid_worst_point: [f64; 3],
    /// Its margin `-lambda_max(Theta(p))`.
    pub grid_worst_margin: f64,
    /// The largest real part of a frozen closed-loop pole on the grid, 1/s.
    pub grid_max_real: f64,
    /// Monte-Carlo runs.
    pub runs: usize,
    /// Runs in the covered class.
    pub covered_runs: usize,
    /// `max x'Rx / c2^2` over the covered runs.
    pub ratio_covered: Stats,
    /// `max x'Rx / c2^2` over all runs.
    pub ratio_all: Stats,
    /// `sqrt(max x'Rx)` over all runs: the largest state norm reached (R metric).
    pub max_state_norm: f64,
    /// Violations among the covered runs.
    pub violations_covered: usize,
    /// Violations among the runs the theory does not cover.
    pub violations_uncovered: usize,
    /// Every violation (first 10,000).
    pub violations: Vec<Violation>,
}

impl Summary {
    /// One line about a summary.
    pub fn describe(&self) -> String {
        let s = self;
        format!(
            "verdict {}: grid {} points, {} LMI failures (worst margin {}), {} unstable; {} runs ({} covered), \
             max x'Rx/c2^2 = {} (median {}), {} covered and {} uncovered violations",
            s.verdict,
            s.grid_points,
            s.grid_lmi_failures,
            crate::report::num(s.grid_worst_margin),
            s.grid_hurwitz_failures,
            s.runs,
            s.covered_runs,
            crate::report::num(s.ratio_all.max),
            crate::report::num(s.ratio_all.median),
            s.violations_covered,
            s.violations_uncovered
        )
    }

    /// Exit status of a verdict: `fail` is a numerical failure (exit 3).
    pub fn verdict(&self) -> Result<()> {
        let s = self;
        if s.verdict == "pass" {
            Ok(())
        } else {
            Err(Error::Numerical(format!("verification failed: {}", s.reasons.join("; "))))
        }
    }
}

fn col(t: &Table, name: &str) -> Result<usize> {
    t.column(name).ok_or_else(|| Error::Numerical(format!("table without a `{name}` column")))
}

fn num(fields: &[&str], k: usize) -> f64 {
    fields.get(k).and_then(|s| crate::float::parse_f64(s)).unwrap_or(f64::NAN)
}

/// The summary of the tables (see [`Summary`]).
pub(crate) fn summarize(manifest: &Manifest, grid: &Table, runs: &Table) -> Result<Summary> {
    let setting =
        |k: &str| manifest.settings.get(k).and_then(|s| crate::float::parse_f64(s)).unwrap_or(f64::NAN);
    let c2 = setting("c2");
    let c2_certified = setting("c2_certified");
    let fixed_conditions: Vec<(String, f64)> = (0..)
        .map_while(|k| manifest.settings.get(&format!("fixed{k}")))
        .map(|s| {
            let (name, m) = s.rsplit_once('|').unwrap_or((s.as_str(), "NaN"));
            (name.to_string(), crate::float::parse_f64(m).unwrap_or(f64::NAN))
        })
        .collect();
    let (cm, cr, cx, cy, ct) = (col(grid, "lmi_margin")?, col(grid, "max_real")?, 1, 2, 3);
    let mut worst = ([f64::NAN; 3], f64::INFINITY);
    let (mut lmi_fail, mut hur_fail, mut max_real) = (0, 0, f64::NEG_INFINITY);
    for (_, f) in grid.records() {
        let m = num(&f, cm);
        let r = num(&f, cr);
        if m.is_nan() || m <= 0.0 {
            lmi_fail += 1;
        }
        if r.is_nan() || r >= 0.0 {
            hur_fail += 1;
        }
        max_real = max_real.max(r);
        if m < worst.1 || m.is_nan() {
            worst = ([num(&f, cx), num(&f, cy), num(&f, ct)], m);
        }
    }
    let (c_ratio, c_cov, c_seed, c_kind, c_xrx) = (
        col(runs, "ratio")?,
        col(runs, "covered")?,
        col(runs, "run_seed")?,
        col(runs, "kind")?,
        col(runs, "max_xrx")?,
    );
    let c_viol = col(runs, "violation")?;
    let (mut all, mut cov) = (Vec::new(), Vec::new());
    let mut violations = Vec::new();
    let (mut v_cov, mut v_unc) = (0, 0);
    let mut max_xrx: f64 = 0.0;
    for (g, f) in runs.records() {
        let ratio = num(&f, c_ratio);
        let covered = f.get(c_cov) == Some(&"1");
        all.push(ratio);
        max_xrx = max_xrx.max(num(&f, c_xrx));
        if covered {
            cov.push(ratio);
        }
        if f.get(c_viol) == Some(&"1") {
            if covered {
                v_cov += 1;
            } else {
                v_unc += 1;
            }
            if violations.len() < 10_000 {
                violations.push(Violation {
                    index: g,
                    run_seed: f.get(c_seed).and_then(|s| s.parse().ok()).unwrap_or(0),
                    kind: f.get(c_kind).unwrap_or(&"").to_string(),
                    ratio,
                    covered,
                });
            }
        }
    }
    let mut reasons = Vec::new();
    for (name, m) in &fixed_conditions {
        if m.is_nan() || *m <= 0.0 {
            reasons.push(format!("{name} fails (margin {})", fmt_f64(*m)));
        }
    }
    if lmi_fail > 0 {
        reasons.push(format!(
            "Theta(p) < 0 fails at {lmi_fail} of {} grid points (worst margin {} at omega_ax = {}, omega_ay = {}, \
             theta = {} deg)",
            grid.rows.len(),
            fmt_f64(worst.1),
            fmt_f64(worst.0[0]),
            fmt_f64(worst.0[1]),
            fmt_f64(worst.0[2])
        ));
    }
    if v_cov > 0 {
        reasons.push(format!("{v_cov} of {} covered runs exceed c2^2", cov.len()));
    }
    if !runs.rows.is_empty() && cov.is_empty() {
        reasons.push(format!(
            "none of the {} runs is in the class the certificate covers: the Monte-Carlo part proves nothing \
             (run them on the covered plant class)",
            runs.rows.len()
        ));
    }
    let verdict = if reasons.is_empty() { "pass" } else { "fail" }.to_string();
    let text = |k: &str| manifest.settings.get(k).cloned().unwrap_or_default();
    Ok(Summary {
        gimbal: text("gimbal"),
        gimbal_hash: text("gimbal_hash"),
        controller: text("controller"),
        scenario: text("scenario"),
        verdict,
        reasons,
        c2,
        c2_certified,
        fixed_conditions,
        grid_points: grid.rows.len(),
        grid_lmi_failures: lmi_fail,
        grid_hurwitz_failures: hur_fail,
        grid_worst_point: worst.0,
        grid_worst_margin: worst.1,
        grid_max_real: max_real,
        runs: runs.rows.len(),
        covered_runs: cov.len(),
        ratio_covered: Stats::of(&cov),
        ratio_all: Stats::of(&all),
        max_state_norm: max_xrx.sqrt(),
        violations_covered: v_cov,
        violations_uncovered: v_unc,
        violations,
    })
}
