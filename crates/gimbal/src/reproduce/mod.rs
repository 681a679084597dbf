//! `gimbal reproduce`: the paper's sec. 4 end to end.
//!
//! The pipeline: the FTB design synthesised with the built-in paper setting, then both built-in
//! experiments (`paper-pitch`, `paper-yaw`) with each controller (`pi`: eq 55; `pi-matched`:
//! eq 55 retuned to the FTB design's rate gains; `ftb`: the design, eq 46; `ftb-eq48`: the
//! paper's published gains, eq 48), on worker threads. The FTB runs are measured against their
//! design's certificate (`ftb-eq48` against the paper's settings at theta = 0). [`Reproduction`]
//! holds the results; it prints Tables 2-3 and the quoted maxima beside the paper's
//! ([`Reproduction::tables_text`]), and writes `summary.json`, `design.json`, one CSV per run and
//! a self-contained `report.html` ([`Reproduction::write`]).
//!
//! A second, smaller set of runs without Coulomb friction (`pi` and `ftb-eq48`, both
//! experiments) backs the report's discussion of why this project's errors are larger than the
//! paper's.

pub mod analysis;
pub mod design;
pub mod figures;
pub mod paper_results;
pub mod report;
pub mod summary;
pub mod tables;

use crate::control::{Channel, Controller, Pi, ScheduledStateFeedback};
use crate::error::{Error, Result};
use crate::sim::{ClosedLoopRun, Experiment, paper_experiment, run_experiment};
use crate::synthesis::FtbDesign;
use design::DesignView;
use paper_results::{Ctl, Exp, Role};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Instant;
use tables::Errors;

/// Which plant a run uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variant {
    /// The built-in experiment as it is: Table 1 in full (viscous, Coulomb, cable).
    Paper,
    /// The same without Coulomb friction (viscous and cable kept): a sensitivity check.
    NoCoulomb,
}

impl Variant {
    /// A suffix for names and files: empty, or `-no-coulomb`.
    pub(crate) fn suffix(self) -> &'static str {
        match self {
            Variant::Paper => "",
            Variant::NoCoulomb => "-no-coulomb",
        }
    }
}

/// One closed-loop run of the reproduction.
#[derive(Clone, Debug)]
pub struct Run {
    /// The experiment.
    pub exp: Exp,
    /// The controller.
    pub ctl: Ctl,
    /// The plant variant.
    pub variant: Variant,
    /// What the simulation returned.
    pub run: ClosedLoopRun,
    /// Wall time of this run, s.
    pub seconds: f64,
}

impl Run {
    /// The CSV file name, e.g. `paper-pitch-ftb.csv`.
    pub(crate) fn csv_name(&self) -> String {
        format!("{}{}-{}.csv", self.exp.name(), self.variant.suffix(), self.ctl.name())
    }

    /// Tracking or coupling error statistics.
    pub fn errors(&self, role: Role) -> Errors {
        let m = &self.run.metrics;
        let s = match role {
            Role::Tracking => m.tracking(),
            Role::Coupling => m.coupling(),
        }
        .copied()
        .unwrap_or_default();
        Errors { iae: s.iae, ise: s.ise, max_abs: s.max_abs }
    }
}

/// Wall times of the pipeline's parts, s.
#[derive(Clone, Copy, Debug, Default, serde::Serialize)]
pub struct Timing {
    /// The design step.
    pub design_s: f64,
    /// All closed-loop runs, in parallel (with their CSV files when [`Options::csv_dir`] is set).
    pub simulation_s: f64,
    /// Sum of the runs' own wall times, CSV files not included (what they would take one after
    /// another).
    pub simulation_sequential_s: f64,
    /// Threads used for the runs.
    pub threads: usize,
    /// Building the figures and the report (set by [`Reproduction::write`]).
    pub report_s: f64,
}

/// The PI gains used, N m s/rad and rad/s.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct PiGains {
    /// Proportional gains (elevation, azimuth).
    pub kp: [f64; 2],
    /// Zeros (elevation, azimuth).
    pub zero: [f64; 2],
}

/// Everything the reproduction computed.
#[derive(Clone, Debug)]
pub struct Reproduction {
    /// The FTB design.
    pub design: DesignView,
    /// The paper's PI (eq 55).
    pub pi: PiGains,
    /// The matched PI.
    pub pi_matched: PiGains,
    /// The experiments as run (the built-in ones).
    pub experiments: Vec<(Exp, Experiment)>,
    /// All runs: the main ones first, then the sensitivity runs.
    pub runs: Vec<Run>,
    /// Wall times.
    pub timing: Timing,
}

/// Options of [`reproduce`].
#[derive(Clone, Debug)]
pub struct Options {
    /// Threads for the closed-loop runs (at least 1).
    pub threads: usize,
    /// Also run the no-Coulomb sensitivity check.
    pub sensitivity: bool,
    /// Write each run's CSV into this directory as soon as the run finishes (on the worker
    /// thread, overlapping the other runs). The directory must exist.
    pub csv_dir: Option<PathBuf>,
    /// The RK4 step, s (`None`: the experiments' 1e-4 s).
    pub dt: Option<f64>,
    /// A CSV row every this many steps (`None`: every 1 ms of simulated time, 10 steps at the
    /// default dt).
    pub csv_every: Option<u64>,
    /// A progress bar over the runs on stderr (only when stderr is a terminal).
    pub progress: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            threads: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).min(4),
            sensitivity: true,
            csv_dir: None,
            dt: None,
            csv_every: None,
            progress: false,
        }
    }
}

impl Options {
    /// The built-in experiment for `exp` in the given variant, on this time grid.
    ///
    /// # Errors
    /// [`Error::Input`] naming `--dt` or `--csv-every` for a grid [`crate::sim::Timing`] refuses.
    pub fn experiment(&self, exp: Exp, variant: Variant) -> Result<Experiment> {
        let mut e = experiment(exp, variant);
        if self.dt.is_none() && self.csv_every.is_none() {
            return Ok(e);
        }
        let t = e.scenario.timing;
        let dt = self.dt.unwrap_or(t.dt());
        let every = self.csv_every.unwrap_or_else(|| ((1e-3 / dt).round() as u64).max(1));
        crate::config::check::positive(None, "--dt", dt)?;
        e.scenario.timing = crate::sim::Timing::new(t.duration(), dt, every).map_err(|err| match err {
            Error::Input { field, reason, .. } => {
                Error::input(None, if field == "output_every" { "--csv-every" } else { "--dt" }, reason)
            }
            other => other,
        })?;
        e.check()?;
        Ok(e)
    }
}

/// The built-in experiment for `exp` in the given variant.
pub fn experiment(exp: Exp, variant: Variant) -> Experiment {
    let mut e = paper_experiment(match exp {
        Exp::Pitch => Channel::Pitch,
        Exp::Yaw => Channel::Yaw,
    });
    if variant == Variant::NoCoulomb {
        e.scenario.gimbal.effects.coulomb = false;
        e.scenario.name.push_str(Variant::NoCoulomb.suffix());
    }
    e
}

/// Runs the whole pipeline (no files written).
pub fn reproduce(opts: &Options) -> Result<Reproduction> {
    let started = Instant::now();
    // the time grid is checked before any work
    let experiments =
        Exp::ALL.iter().map(|&e| Ok((e, opts.experiment(e, Variant::Paper)?))).collect::<Result<Vec<_>>>()?;
    let (design, ftb) = design::paper_design()?;
    let eq48 = ScheduledStateFeedback::from_design("ftb-eq48", &FtbDesign::paper_eq48())?;
    let design_s = started.elapsed().as_secs_f64();

    let pi = Pi::paper();
    let matched = Pi::matched_to(&ftb)?;
    let controllers: Vec<(Ctl, &dyn Controller)> =
        vec![(Ctl::Pi, &pi), (Ctl::PiMatched, &matched), (Ctl::Ftb, &ftb), (Ctl::FtbEq48, &eq48)];

    let mut jobs: Vec<(Exp, Ctl, Variant)> = Vec::new();
    for exp in Exp::ALL {
        for ctl in Ctl::ALL {
            jobs.push((exp, ctl, Variant::Paper));
        }
    }
    if opts.sensitivity {
        for exp in Exp::ALL {
            for ctl in [Ctl::Pi, Ctl::FtbEq48] {
                jobs.push((exp, ctl, Variant::NoCoulomb));
            }
        }
    }
    let sim_started = Instant::now();
    let threads = opts.threads.clamp(1, jobs.len().max(1));
    let bar = crate::progress::bar(jobs.len() as u64, opts.progress.then_some("closed-loop runs"));
    let run_job = |&(exp, ctl, variant): &(Exp, Ctl, Variant)| -> Result<Run> {
        // The certificate's quantities (x'Rx, the disturbance energy by cause) are measured in the
        // FTB runs only, each against its own design: they cost as much as the rest of the run.
        let mut x = opts.experiment(exp, variant)?;
        x.certificate = match ctl {
            Ctl::Ftb => Some(design.ftb.clone()),
            Ctl::FtbEq48 => Some(FtbDesign::paper_eq48()),
            Ctl::Pi | Ctl::PiMatched => None,
        };
        let c = controllers.iter().find(|(k, _)| *k == ctl).expect("built above").1;
        let t0 = Instant::now();
        let r = run_experiment(&x, c)
            .map(|run| Run { exp, ctl, variant, run, seconds: t0.elapsed().as_secs_f64() })
            .and_then(|run| {
                if let Some(dir) = &opts.csv_dir {
                    run.run.trajectory.write_csv(&dir.join(run.csv_name()))?;
                }
                Ok(run)
            })
            .map_err(|e| match e {
                Error::Numerical(m) => {
                    Error::Numerical(format!("{}{} with `{}`: {m}", exp.name(), variant.suffix(), ctl.name()))
                }
                other => other,
            });
        if let Some(b) = &bar {
            b.inc(1);
        }
        r
    };
    // Each run is independent; results come back in job order whatever the thread count.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Numerical(format!("cannot start {threads} worker threads: {e}")))?;
    let runs: Vec<Run> = pool.install(|| jobs.par_iter().map(run_job).collect::<Result<_>>())?;
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let simulation_s = sim_started.elapsed().as_secs_f64();
    let simulation_sequential_s = runs.iter().map(|r| r.seconds).sum();

    Ok(Reproduction {
        design,
        pi: PiGains { kp: pi.kp(), zero: pi.zero() },
        pi_matched: PiGains { kp: matched.kp(), zero: matched.zero() },
        experiments,
        runs,
        timing: Timing { design_s, simulation_s, simulation_sequential_s, threads, report_s: 0.0 },
    })
}

impl Reproduction {
    /// The run of an experiment, controller and variant.
    pub fn run(&self, exp: Exp, ctl: Ctl, variant: Variant) -> Option<&Run> {
        self.runs.iter().find(|r| r.exp == exp && r.ctl == ctl && r.variant == variant)
    }

    /// The error statistics of the main runs, for the tables.
    pub fn errors(&self, exp: Exp, ctl: Ctl, role: Role) -> Option<Errors> {
        self.run(exp, ctl, Variant::Paper).map(|r| r.errors(role))
    }

    /// The error statistics of a variant's runs.
    pub(crate) fn errors_of(&self, variant: Variant) -> impl Fn(Exp, Ctl, Role) -> Option<Errors> + '_ {
        move |exp, ctl, role| self.run(exp, ctl, variant).map(|r| r.errors(role))
    }

    /// Tables 2-3 and the maxima as plain text, for the terminal.
    pub fn tables_text(&self) -> String {
        let get = self.errors_of(Variant::Paper);
        format!(
            "{}\n{}\n{}",
            tables::table2(&get).to_text(),
            tables::table3(&get).to_text(),
            tables::maxima(&get).to_text()
        )
    }

    /// The output files [`Reproduction::write`] writes into `dir`, in writing order.
    pub fn output_files(&self, dir: &Path) -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = self.runs.iter().map(|r| dir.join(r.csv_name())).collect();
        v.extend(["design.json", "summary.json", "report.html"].map(|f| dir.join(f)));
        v
    }

    /// Writes `design.json`, `summary.json` and `report.html` into `dir` (which must exist), each
    /// atomically, and the runs' CSV files too unless `csv_written` (they were written by
    /// [`reproduce`] with [`Options::csv_dir`]). Returns every output path.
    pub fn write(&mut self, dir: &Path, csv_written: bool) -> Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        for r in &self.runs {
            let p = dir.join(r.csv_name());
            if !csv_written {
                r.run.trajectory.write_csv(&p)?;
            }
            written.push(p);
        }
        let p = dir.join("design.json");
        crate::io::write_atomic(&p, self.design.json.as_bytes())?;
        written.push(p);
        let t0 = Instant::now();
        let report = report::build(self)?;
        self.timing.report_s = t0.elapsed().as_secs_f64();
        let p = dir.join("summary.json");
        let json = serde_json::to_string_pretty(&summary::summary(self))
            .map_err(|e| Error::Numerical(format!("cannot serialise the summary: {e}")))?;
        crate::io::write_atomic(&p, format!("{json}\n").as_bytes())?;
        written.push(p);
        let p = dir.join("report.html");
        report.write(&p)?;
        written.push(p);
        Ok(written)
    }
}

/// The step-size study of docs/performance.md: every metric of every run at several dt against a
/// dt = 1e-5 s reference.
/// `cargo test --release -p gimbal --lib reproduce::convergence -- --ignored --nocapture`
#[cfg(test)]
mod convergence {
    use super::*;

    /// The reported metrics of a run, by name (counts of steps and times of maxima left out: they
    /// are grid quantities, not convergent ones).
    fn metrics(r: &Run) -> Vec<(String, f64)> {
        let m = &r.run.metrics;
        let mut v = Vec::new();
        for (axis, e) in [("pitch", &m.pitch), ("yaw", &m.yaw)] {
            v.push((format!("{axis}.iae"), e.iae));
            v.push((format!("{axis}.ise"), e.ise));
            v.push((format!("{axis}.max_abs"), e.max_abs));
        }
        v.push(("peak_torque.el".into(), m.peak_torque[0]));
        v.push(("peak_torque.az".into(), m.peak_torque[1]));
        if let Some(f) = &m.ftb {
            v.push(("max_xrx".into(), f.max_xrx));
            let w = &f.w_energy;
            for (k, x) in [
                ("w.base", w.base),
                ("w.coulomb", w.coulomb),
                ("w.cable", w.cable),
                ("w.physical", w.physical),
                ("w.residual", w.residual),
            ] {
                v.push((k.into(), x));
            }
        }
        v
    }

    #[test]
    #[ignore]
    fn metrics_against_a_fine_step() {
        let at = |dt: f64| {
            let opts = Options { dt: Some(dt), csv_every: Some(1_000_000), ..Options::default() };
            reproduce(&opts).unwrap()
        };
        let reference = at(1e-5);
        println!("| dt (s) | worst relative deviation from dt = 1e-5 s | where | median over the metrics |");
        println!("| --- | --- | --- | --- |");
        for dt in [1e-3, 5e-4, 4e-4, 2e-4, 1e-4, 5e-5, 2.5e-5] {
            let rep = at(dt);
            let mut all = Vec::new();
            let mut worst = (0.0f64, String::new());
            for (r, q) in rep.runs.iter().zip(&reference.runs) {
                for ((name, a), (_, b)) in metrics(r).into_iter().zip(metrics(q)) {
                    let rel = if a == b { 0.0 } else { (a - b).abs() / b.abs() };
                    all.push(rel);
                    if rel > worst.0 {
                        worst = (rel, format!("{} {name}", q.csv_name().trim_end_matches(".csv")));
                    }
                }
            }
            all.sort_by(f64::total_cmp);
            println!("| {dt:e} | {:.2e} | {} | {:.2e} |", worst.0, worst.1, all[all.len() / 2]);
        }
    }
}
